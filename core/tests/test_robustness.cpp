// The robustness pieces of the vision core, each against a case worked by hand: the distance
// consensus, the profile range with its plateau cut, the shadow colour test, the face extent and
// the orientation of nearly square regions, the slice and the edge-to-edge thickness of
// elongated targets.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "cvs/distance.hpp"
#include "cvs/vision.hpp"
#include "../src/axes_refine.hpp"
#include "../src/bar.hpp"
#include "../src/ground.hpp"
#include "../src/parts.hpp"
#include "../src/slices.hpp"
#include "../src/thin.hpp"

TEST_CASE("distance consensus: the nearest cluster shared by enough frames wins") {
  // a tennis ball at 0.55 m answered in two frames; the wall at 0.865 m in the other eight
  const float r[10] = {0.550f, 0.864f, 0.865f, 0.865f, 0.555f, 0.866f, 0.866f, 0.867f, 0.866f, 0.867f};
  const cvs::DistanceConsensus c = cvs::distance_consensus(r, 10, 0.03f, 3.0f);
  REQUIRE(c.ok);
  CHECK(c.n_valid == 10);
  CHECK(c.n_agree == 2);
  CHECK(c.distance_m == doctest::Approx(0.5525f));
  CHECK(cvs::agrees_with(c, 0.56f));
  CHECK_FALSE(cvs::agrees_with(c, 0.866f));
}

TEST_CASE("distance consensus: one stray near reading does not outvote the rest") {
  const float r[10] = {0.31f, 0.50f, 0.51f, 0.50f, 0.505f, 0.51f, 0.50f, 0.495f, 0.50f, 0.51f};
  const cvs::DistanceConsensus c = cvs::distance_consensus(r, 10, 0.03f, 3.0f);
  REQUIRE(c.ok);
  CHECK(c.n_agree == 9);
  CHECK(c.distance_m == doctest::Approx(0.50f));
}

TEST_CASE("distance consensus: NaN and out-of-range readings are ignored; nothing valid is not ok") {
  const float nan = std::nanf("");
  const float r[4] = {nan, 5.0f, 0.01f, 0.40f};
  const cvs::DistanceConsensus c = cvs::distance_consensus(r, 4, 0.03f, 3.0f);
  REQUIRE(c.ok);
  CHECK(c.n_valid == 1);
  CHECK(c.distance_m == doctest::Approx(0.40f));  // a single reading: the largest cluster
  const float none[2] = {nan, 9.0f};
  CHECK_FALSE(cvs::distance_consensus(none, 2, 0.03f, 3.0f).ok);
  CHECK_FALSE(cvs::distance_consensus(nullptr, 3, 0.03f, 3.0f).ok);
  CHECK_FALSE(cvs::agrees_with(cvs::DistanceConsensus{}, 0.4f));
}

namespace {
/// profile_range() on a profile given bin by bin (turned into the increments it expects).
void range_of(const std::vector<float>& prof, bool cut, int& lo, int& hi) {
  std::vector<float> d(prof.size() + 2, 0.0f);
  float prev = 0.0f;
  for (std::size_t i = 0; i < prof.size(); ++i) { d[i] = prof[i] - prev; prev = prof[i]; }
  cvs::profile_range(d.data(), static_cast<int>(prof.size()) - 1, 0.12f, cut, lo, hi);
}
}  // namespace

TEST_CASE("profile range: a low flat plateau beside a step is cut; a ball's flank is not") {
  // an upright box 100 px wide and 170 tall with a shadow 24 px wide and 28 px tall at its side
  std::vector<float> box(24, 28.0f);
  box.insert(box.end(), 100, 170.0f);
  int lo, hi;
  range_of(box, false, lo, hi);
  CHECK(lo == 0);  // 28 / 170 is above the 12 % threshold: kept without the plateau cut
  range_of(box, true, lo, hi);
  CHECK(lo == 24);
  CHECK(hi == 123);
  // a disc of radius 60: column heights 2 sqrt(r^2 - x^2)
  std::vector<float> disc;
  for (int x = -60; x <= 60; ++x) disc.push_back(2.0f * std::sqrt(std::max(0.0f, 3600.0f - x * x)));
  range_of(disc, true, lo, hi);
  int lo0, hi0;
  range_of(disc, false, lo0, hi0);
  CHECK(lo == lo0);
  CHECK(hi == hi0);
}

TEST_CASE("shadow colour: darker ground of the same chromaticity, not another colour") {
  const cvs::VisionConfig cfg;
  const float table[3] = {218.0f, 220.0f, 223.0f};
  const float shadow[3] = {127.0f, 124.0f, 122.0f};
  const float green[3] = {60.0f, 140.0f, 50.0f};
  const float brighter[3] = {240.0f, 241.0f, 245.0f};
  const float black[3] = {5.0f, 5.0f, 5.0f};
  CHECK(cvs::looks_like_shadow(cfg, shadow, table));
  CHECK_FALSE(cvs::looks_like_shadow(cfg, green, table));
  CHECK_FALSE(cvs::looks_like_shadow(cfg, brighter, table));
  CHECK_FALSE(cvs::looks_like_shadow(cfg, black, table));  // below shadow_min_ratio
  const float dark_ground[3] = {8.0f, 8.0f, 8.0f};
  CHECK_FALSE(cvs::looks_like_shadow(cfg, black, dark_ground));  // no light to take away
}

TEST_CASE("face extent: the face under the laser sets S when it spans the target") {
  // a lying box: front face rows 100..139 and columns 50..249; the target also holds its top
  // face (rows 80..99), so the target's outline is 60 px tall
  const int h = 200;
  std::vector<std::int16_t> x0(h, 32767), x1(h, -1);
  for (int y = 100; y < 140; ++y) { x0[y] = 50; x1[y] = 249; }
  const double mx = 150, my = 110;
  const double s = cvs::face_short_extent(x0.data(), x1.data(), h, mx, my, 1.0, 0.0, 204.0, 64.0, 4.0);
  CHECK(s == doctest::Approx(44.0));  // 40 rows + the 4 px band
  // a stripe a third of the width does not set S (it does not cover half of it)
  std::vector<std::int16_t> y0(h, 32767), y1(h, -1);
  for (int y = 20; y < 180; ++y) { y0[y] = 100; y1[y] = 150; }
  CHECK(cvs::face_short_extent(y0.data(), y1.data(), h, 125, 100, 0.0, 1.0, 164.0, 154.0, 4.0) == 154.0);
  // no face: unchanged
  CHECK(cvs::face_short_extent(nullptr, nullptr, h, 0, 0, 1.0, 0.0, 100.0, 50.0, 4.0) == 50.0);
}

TEST_CASE("face extent: the front face of an upright box sets L when it is nearly its whole length") {
  // an upright box: front face rows 60..159 and columns 80..139 (u = y, the long axis); its top
  // face above (rows 48..59) makes the target 112 + 4 px tall
  const int h = 200;
  std::vector<std::int16_t> x0(h, 32767), x1(h, -1);
  for (int y = 60; y < 160; ++y) { x0[y] = 80; x1[y] = 139; }
  const double l = cvs::face_long_extent(x0.data(), x1.data(), h, 110, 104, 0.0, 1.0, 116.0, 64.0, 4.0);
  CHECK(l == doctest::Approx(104.0));  // 100 rows + the 4 px band
  // a bottle's body without its neck (under 85 % of the length) does not set L
  CHECK(cvs::face_long_extent(x0.data(), x1.data(), h, 110, 104, 0.0, 1.0, 150.0, 64.0, 4.0) == 150.0);
  // nor does a face narrower than half the target
  std::vector<std::int16_t> n0(h, 32767), n1(h, -1);
  for (int y = 60; y < 160; ++y) { n0[y] = 100; n1[y] = 120; }
  CHECK(cvs::face_long_extent(n0.data(), n1.data(), h, 110, 104, 0.0, 1.0, 116.0, 64.0, 4.0) == 116.0);
  CHECK(cvs::face_long_extent(nullptr, nullptr, h, 0, 0, 1.0, 0.0, 100.0, 50.0, 4.0) == 100.0);
}

TEST_CASE("nearly square regions are oriented by their minimum-area rectangle") {
  // a square 80 x 90 rotated by 10 degrees, as row ends
  const double th = 10.0 * 3.14159265358979 / 180.0;
  std::vector<double> px, py;
  for (int i = -40; i <= 40; ++i)
    for (int j = -45; j <= 45; ++j) {
      if (std::abs(i) != 40 && std::abs(j) != 45) continue;
      px.push_back(200 + j * std::cos(th) - i * std::sin(th));
      py.push_back(200 + j * std::sin(th) + i * std::cos(th));
    }
  CHECK(cvs::detail::near_isotropic(1.0, 0.9, 0.05));
  CHECK_FALSE(cvs::detail::near_isotropic(1.0, 0.3, 0.0));
  const double got = cvs::detail::min_area_direction(0.3, 200, 200, [&](auto&& fn) {
    for (std::size_t k = 0; k < px.size(); ++k) fn(px[k], py[k]);
  });
  CHECK(std::remainder(got - th, 3.14159265358979) == doctest::Approx(0.0).epsilon(0.01));
}

namespace {
// A horizontal bar 200 px long: rows [top, bottom] inclusive, an edge band of `band` px on either
// side, offered pixel by pixel as a backend does (u = x, v = y).
void offer_bar(cvs::detail::SliceWidths& sw, int x0, int x1, int top, int bottom, int band) {
  for (int x = x0; x <= x1; ++x)
    for (int y = top; y <= bottom; ++y)
      sw.offer(x, y, y >= top + band && y <= bottom - band);
}
}  // namespace

TEST_CASE("slice widths: the thickness where the slices agree, unmoved by a shadow patch or texture") {
  std::vector<float> buf(4 * 256);
  {
    cvs::detail::SliceWidths sw(buf.data(), 256, -0.5);
    offer_bar(sw, 0, 199, 10, 33, 3);  // outer 24 px, inner 18 px: the boundary 21 px apart
    CHECK(sw.thickness() == doctest::Approx(21.0));
  }
  {
    cvs::detail::SliceWidths sw(buf.data(), 256, -0.5);
    offer_bar(sw, 0, 199, 10, 33, 3);
    for (int x = 120; x < 170; ++x)  // a shadow patch below a quarter of the length: 6 px of band more
      for (int y = 34; y < 40; ++y) sw.offer(x, y, false);
    CHECK(sw.thickness() == doctest::Approx(21.0));
  }
  {
    // bits of background texture joined to the outline over 57 % of the middle slices, each
    // widening its 8 slices by its own 2-9 px (the median is moved): the bar's slices still agree
    cvs::detail::SliceWidths sw(buf.data(), 256, -0.5);
    offer_bar(sw, 0, 199, 10, 33, 3);
    for (int x = 60; x < 140; ++x)
      for (int y = 34; y < 36 + (x / 8) % 8; ++y) sw.offer(x, y, false);
    CHECK(sw.thickness() == doctest::Approx(21.0));
  }
  {
    // a tapered object (20 px thick at one end, 40 at the other): no third of its slices agrees,
    // and its thickness is the median slice's (30 px in the middle), not its thinnest third's
    cvs::detail::SliceWidths sw(buf.data(), 256, -0.5);
    for (int x = 0; x < 200; ++x) {
      const int half = 10 + x / 20;  // 10 .. 19
      for (int y = 100 - half; y <= 100 + half; ++y) sw.offer(x, y, y >= 100 - half + 3 && y <= 100 + half - 3);
    }
    const double t = sw.thickness();
    CHECK(t > 26.0);
    CHECK(t < 32.0);
  }
  {
    cvs::detail::SliceWidths sw(buf.data(), 256, -0.5);
    offer_bar(sw, 0, 199, 10, 15, 3);  // all edge band (a thin dark pen): no interior, no answer
    CHECK(sw.thickness() < 0.0);
  }
  {
    cvs::detail::SliceWidths sw(buf.data(), 256, -0.5);
    offer_bar(sw, 0, 199, 10, 49, 14);  // bands wider than kSliceMaxBandPx are no interior either
    CHECK(sw.thickness() < 0.0);
  }
}

namespace {
// A bar across the frame, `top` .. `bottom` (real edges), blurred: the profile across it is
// `fg` inside and `bg` outside, with a linear ramp of `ramp` px centred on each edge; `shade`
// adds a darkening ramp inside (a round object's shading) from `top` + 3 to the middle.
struct BarImage {
  int w, h;
  std::vector<std::uint8_t> px;
  struct View {
    const std::uint8_t* data;
    int w;
    std::ptrdiff_t channel_stride = 1;
    const std::uint8_t* pixel(int x, int y) const { return data + 3 * (static_cast<std::ptrdiff_t>(y) * w + x); }
  };
  BarImage(int w_, int h_, double top, double bottom, double ramp, int fg, int bg, int shade = 0) : w(w_), h(h_) {
    px.resize(static_cast<std::size_t>(3 * w * h));
    for (int y = 0; y < h; ++y) {
      const double c = y;  // pixel centre
      auto inside = [&](double e, double dir) {  // 0 outside .. 1 inside across edge e
        const double t = 0.5 + dir * (c - e) / ramp;
        return t < 0 ? 0.0 : (t > 1 ? 1.0 : t);
      };
      const double a = std::min(inside(top, 1.0), inside(bottom, -1.0));
      double v = bg + a * (fg - bg);
      const double mid = 0.5 * (top + bottom);
      if (shade && c > top + 3 && c < mid) v -= shade * (c - top - 3) / (mid - top - 3);
      for (int x = 0; x < w; ++x)
        for (int k = 0; k < 3; ++k) px[static_cast<std::size_t>(3 * (y * w + x) + k)] = static_cast<std::uint8_t>(std::lround(v));
    }
  }
  View view() const { return View{px.data(), w}; }
};

double bar_thickness(const BarImage& im, float mask_top, float mask_bottom, std::int32_t t2) {
  std::vector<float> lo(static_cast<std::size_t>(im.w), mask_top), hi(static_cast<std::size_t>(im.w), mask_bottom),
      out(static_cast<std::size_t>(im.w));
  const auto v = im.view();
  return cvs::detail::peak_thickness(lo.data(), hi.data(), im.w, im.h, 0.0, t2,
                                     [&](int line, int j) { return cvs::detail::grad2_at(v, line, j); }, out.data());
}
}  // namespace

TEST_CASE("edge-to-edge thickness: the gradient peaks of the outline, whatever the band") {
  // a thin dark pen, 11 px, edges 4 px wide: the band at a low threshold covers it all
  const BarImage pen(120, 60, 24.5, 35.5, 4.0, 40, 200);
  CHECK(bar_thickness(pen, 21, 39, 48 * 48) == doctest::Approx(11.0).epsilon(0.03));
  // the mask's extent reaching a few px beyond the edge band does not move the peaks
  CHECK(bar_thickness(pen, 19, 41, 48 * 48) == doctest::Approx(11.0).epsilon(0.03));
  // a soft top edge against a table of nearly its colour, steeper shading inside: the outermost
  // peak above the threshold is the edge, not the strongest one
  const BarImage lit(120, 80, 20.5, 50.5, 2.0, 170, 150, 150);
  CHECK(bar_thickness(lit, 18, 53, 48 * 48) == doctest::Approx(30.0).epsilon(0.05));
  // slanted by 30 degrees: the column distance times cos(30)
  {
    std::vector<float> lo(120, 21), hi(120, 39), out(120);
    const auto v = pen.view();
    const double t = cvs::detail::peak_thickness(lo.data(), hi.data(), 120, 60, 0.5235987756, 48 * 48,
                                                 [&](int line, int j) { return cvs::detail::grad2_at(v, line, j); },
                                                 out.data());
    CHECK(t == doctest::Approx(11.0 * 0.8660254).epsilon(0.03));
  }
  // nothing above the threshold (a flat frame), or a target at the frame's last row: no answer,
  // and no scan past the frame
  const BarImage flat(60, 40, 10.0, 20.0, 2.0, 120, 120);
  CHECK(bar_thickness(flat, 8, 22, 48 * 48) < 0.0);
  CHECK(bar_thickness(flat, 39, 39, 48 * 48) < 0.0);
}

TEST_CASE("range to depth: the ranger's offset and the target's ray") {
  const cvs::CameraModel cam;  // 640 x 480, f = 554.3, centre (319.5, 239.5)
  // on the axis, the ranger 3 cm to the side: r = sqrt(z^2 + 0.03^2)
  CHECK(cvs::range_to_depth(cam, 0.03f, 0.0f, 0.0f, std::sqrt(0.09f + 0.0009f), 319.5f, 239.5f) ==
        doctest::Approx(0.30f).epsilon(1e-5));
  // at the lens, off the axis: the range is along the ray, z = r / |(xn, yn, 1)|
  const float xn = 100.0f / 554.3f, yn = 60.0f / 554.3f;
  CHECK(cvs::range_to_depth(cam, 0.0f, 0.0f, 0.0f, 0.5f, 419.5f, 299.5f) ==
        doctest::Approx(0.5f / std::sqrt(1.0f + xn * xn + yn * yn)).epsilon(1e-5));
  // the ranger 5 cm behind the lens on its axis: z = r - 0.05
  CHECK(cvs::range_to_depth(cam, 0.0f, 0.0f, -0.05f, 0.45f, 319.5f, 239.5f) == doctest::Approx(0.40f).epsilon(1e-5));
  // a range shorter than the ray ever passes the ranger: no depth, the range itself
  CHECK(cvs::range_to_depth(cam, 0.2f, 0.0f, 0.0f, 0.05f, 319.5f, 239.5f) == 0.05f);
  CHECK(std::isnan(cvs::range_to_depth(cam, 0.03f, 0.0f, 0.0f, std::nanf(""), 319.5f, 239.5f)));
}

namespace {
struct PartRun {
  std::int16_t x0, x1, y;
  std::int32_t parent;
};
void add_rect(std::vector<PartRun>& runs, int part, int x0, int x1, int y0, int y1) {
  for (int y = y0; y <= y1; ++y) runs.push_back(PartRun{static_cast<std::int16_t>(x0), static_cast<std::int16_t>(x1),
                                                         static_cast<std::int16_t>(y), part});
}
cvs::detail::PartsGrown grow(std::vector<PartRun> runs, int h, int n_parts = 8, int max_stats = 8) {
  // raster order, as the labelling leaves them
  std::sort(runs.begin(), runs.end(), [](const PartRun& a, const PartRun& b) {
    return a.y != b.y ? a.y < b.y : a.x0 < b.x0;
  });
  std::vector<std::int32_t> slots(static_cast<std::size_t>(n_parts), 0);
  std::vector<cvs::detail::Span> u(static_cast<std::size_t>(h)), tmp(static_cast<std::size_t>(h));
  std::vector<cvs::detail::HullPt> pts(8u * static_cast<std::size_t>(h + 2));
  std::vector<cvs::detail::PartStat> stats(static_cast<std::size_t>(max_stats));
  const cvs::detail::PartsGrown g = cvs::detail::grow_parts(
      runs.data(), static_cast<int>(runs.size()), h, 1, [](std::int32_t) { return true; },
      [&](std::int32_t p) -> std::int32_t& { return slots[static_cast<std::size_t>(p)]; }, u.data(), tmp.data(),
      pts.data(), stats.data(), max_stats, 0.9, 10);
  for (std::int32_t v : slots) CHECK(v == 0);  // the slots are reset
  return g;
}
}  // namespace

TEST_CASE("parts: a label band joins; another object's face beside the target is foreign") {
  // the face under the laser (part 1), a label band below it within its columns (part 2)
  std::vector<PartRun> runs;
  add_rect(runs, 1, 100, 179, 50, 149);
  add_rect(runs, 2, 100, 179, 154, 189);
  cvs::detail::PartsGrown g = grow(runs, 300);
  CHECK(g.joined == 1);
  CHECK(g.foreign_area == 0);
  // a box behind, seen beside and above the target: it overhangs the union both ways
  add_rect(runs, 3, 184, 259, 20, 119);
  g = grow(runs, 300);
  CHECK(g.joined == 1);
  CHECK(g.foreign_area == 76 * 100);
  CHECK(g.union_area == 80 * 100 + 80 * 36);
  // the region is flagged as merged by that face alone, its outline convex or not
  CHECK(cvs::detail::merged_region(false, 0.95, 30000, 8000, g.union_area, g.foreign_area, 640L * 480));
  CHECK_FALSE(cvs::detail::merged_region(false, 0.95, 30000, 8000, g.union_area, 0, 640L * 480));
  // a small foreign piece (a speck beside the outline) is not another object
  CHECK_FALSE(cvs::detail::merged_region(false, 0.95, 30000, 8000, g.union_area, 1500, 640L * 480));
  // a narrow face (a matchbox's label under the laser, 3 % of the region) is no base to grow
  // from alone, but the box its parts make up is: a tall can behind it is foreign
  CHECK(cvs::detail::merged_region(false, 0.95, 30000, 900, 2400, 7600, 640L * 480));
  CHECK_FALSE(cvs::detail::merged_region(false, 0.95, 30000, 900, 900, 0, 640L * 480));
  // nor is anything next to a union too small to be the target
  CHECK_FALSE(cvs::detail::merged_region(false, 0.95, 30000, 1000, 1000, 7600, 640L * 480));
  // ... unless the region covers more than a quarter of the frame: a wall's texture filled in by
  // a low threshold around a box whose face under the laser is a few hundred pixels
  CHECK(cvs::detail::merged_region(false, 0.97, 196000, 750, 3700, 200, 640L * 480));
  CHECK_FALSE(cvs::detail::merged_region(false, 0.97, 76000, 750, 3700, 200, 640L * 480));
}

TEST_CASE("parts: the budget goes to the parts nearest the face; texture cells beside it stay out") {
  // 40 cells of a textured wall above the target, first in raster order, more than the budget of 8
  std::vector<PartRun> runs;
  int id = 3;
  for (int k = 0; k < 40; ++k, ++id) add_rect(runs, id, 10 * k, 10 * k + 5, 10 + 10 * (k % 3), 15 + 10 * (k % 3));
  add_rect(runs, 1, 100, 179, 100, 199);  // the face under the laser
  add_rect(runs, 2, 100, 179, 204, 239);  // a band below it, within its columns
  cvs::detail::PartsGrown g = grow(runs, 300, 64, 8);
  CHECK(g.joined == 1);
  CHECK(g.union_area == 80 * 100 + 80 * 36);
  // cells of a check tablecloth beside the target, 6 px of its 140: each would keep the union
  // convex, but none spans a tenth of the side it joins
  for (int k = 0; k < 3; ++k, ++id) add_rect(runs, id, 183 + 8 * k, 188 + 8 * k, 150, 155);
  g = grow(runs, 300, 64, 8);
  CHECK(g.joined == 1);
  CHECK(g.union_area == 80 * 100 + 80 * 36);
  // a side face beside the target spanning its height does join
  add_rect(runs, id, 80, 96, 100, 239);
  g = grow(runs, 300, 64, 8);
  CHECK(g.joined == 2);
  // on a plain ground (no more candidates than the budget) the small pieces at the outline are the
  // object's own (the studs on a brick) and join by solidity alone
  std::vector<PartRun> brick;
  add_rect(brick, 1, 100, 179, 100, 149);
  for (int k = 0; k < 3; ++k) add_rect(brick, 2 + k, 104 + 28 * k, 109 + 28 * k, 94, 97);
  CHECK(grow(brick, 300, 8, 8).joined == 3);
  CHECK(grow(brick, 300, 8, 2).joined == 0);  // (crowded: the budget of 2 is exceeded)
}

TEST_CASE("parts: a side panel and its top face join as a pair; a short lid centred above joins") {
  // a box seen on its corner: the face under the laser (part 1) is the middle panel; the left
  // panel (part 3) and its top face (part 2) each leave the union far from convex alone (the
  // face's top-left corner, or the panel's, is missing) and close it together
  std::vector<PartRun> runs;
  add_rect(runs, 1, 100, 139, 100, 199);
  add_rect(runs, 2, 60, 99, 100, 139);
  add_rect(runs, 3, 60, 99, 146, 199);
  cvs::detail::PartsGrown g = grow(runs, 300);
  CHECK(g.joined == 2);
  CHECK(g.union_area == 40 * 100 + 40 * 40 + 40 * 54);
  CHECK(g.x0 == 60);
  CHECK(g.x1 == 139);
  CHECK(g.y0 == 100);
  CHECK(g.y1 == 199);
  // not among a texture's cells (more candidates than the budget): neither joins
  g = grow(runs, 300, 8, 1);
  CHECK(g.joined == 0);
  CHECK(g.x0 == 100);
  // two pieces that do not touch each other are no pair (the panel beside, a cell of the wall
  // above the other corner)
  std::vector<PartRun> apart;
  add_rect(apart, 1, 100, 139, 100, 199);
  add_rect(apart, 2, 140, 179, 70, 109);
  add_rect(apart, 3, 60, 99, 146, 199);
  CHECK(grow(apart, 300).joined == 0);
  // a jar: the face is its body and narrow neck, the lid centred above them so close that it
  // lies within the union's rows; it is the jar's own, though the union with it is far from
  // convex (0.89: the lid overhangs the neck)
  std::vector<PartRun> jar;
  add_rect(jar, 1, 60, 179, 130, 279);
  add_rect(jar, 1, 110, 129, 100, 129);
  add_rect(jar, 2, 100, 139, 88, 97);
  g = grow(jar, 300);
  CHECK(g.joined == 1);
  CHECK(g.y0 == 88);
}

TEST_CASE("parts: a region far larger than its parts on a plain ground holds the neighbours") {
  // an apple's parts, 80 x 80 px at (100, 100); edge band included, 88 x 88
  const cvs::detail::PartsGrown apple{2, 0, 5000, 100, 100, 179, 179};
  // the region 200 px wide (a pen and a ball beside it), nearly convex: more than the apple
  CHECK(cvs::detail::overgrown_region(true, 0.92, 12000, 40, 96, 239, 40, 239, apple));
  // within 1.5 times the parts and their band: the target (its outline's band, a shadow)
  CHECK_FALSE(cvs::detail::overgrown_region(true, 0.92, 9000, 70, 96, 201, 70, 201, apple));
  // reaching 50 px above the parts' band (a bottle standing behind, to the right): more than the
  // apple ...
  CHECK(cvs::detail::overgrown_region(true, 0.92, 12000, 96, 46, 183, 150, 183, apple));
  // ... but not 40 px, nor any way below them (a ball's shaded half, out of reach of its lit one)
  CHECK_FALSE(cvs::detail::overgrown_region(true, 0.92, 12000, 96, 56, 183, 150, 183, apple));
  CHECK_FALSE(cvs::detail::overgrown_region(true, 0.92, 12000, 96, 96, 183, 1, 0, apple));
  // nor what reaches above them centred on them and within their columns: the target's own top
  // (a jar's shoulder and lid, cut off from its body by the spot's halo)
  CHECK_FALSE(cvs::detail::overgrown_region(true, 0.92, 12000, 96, 46, 183, 115, 164, apple));
  CHECK(cvs::detail::overgrown_region(true, 0.92, 12000, 96, 46, 183, 130, 179, apple));  // off-centre
  CHECK(cvs::detail::overgrown_region(true, 0.92, 12000, 90, 46, 189, 90, 189, apple));   // wider
  // on a textured ground the region holds the texture and stands; so does a convex region
  CHECK_FALSE(cvs::detail::overgrown_region(false, 0.92, 12000, 40, 96, 239, 40, 239, apple));
  CHECK_FALSE(cvs::detail::overgrown_region(true, 0.96, 12000, 40, 96, 239, 40, 239, apple));
  // nor around parts too small to be the target (3 % of the region), nor no parts at all
  const cvs::detail::PartsGrown speck{0, 0, 360, 100, 100, 119, 119};
  CHECK_FALSE(cvs::detail::overgrown_region(true, 0.92, 12000, 40, 96, 239, 40, 239, speck));
  const cvs::detail::PartsGrown none{0, 0, 0};
  CHECK_FALSE(cvs::detail::overgrown_region(true, 0.92, 12000, 40, 96, 239, 40, 239, none));
}

TEST_CASE("middle width: a patch joined beside a cup's upper half does not widen its middle") {
  // rows 200..380: a cup 126 px wide, with a patch of the wall joined beside rows 200..295
  auto cup = [](int y) { return y < 200 || y > 380 ? 0.0f : (y <= 295 ? 146.0f : 126.0f); };
  CHECK(cvs::middle_width(200, 380, cup) == 126.0f);
  // a ball of radius 60 centred on row 300: its middle is still wider than its row at 85 %
  auto ball = [](int y) {
    const double d = (y - 300) / 60.0;
    return d * d >= 1.0 ? 0.0f : static_cast<float>(120.0 * std::sqrt(1.0 - d * d));
  };
  const float mid = cvs::middle_width(240, 360, ball);
  CHECK(mid > 110.0f);
  CHECK(ball(240 + 85 * 120 / 100) < 0.85f * mid);
  // a row with nothing (a gap) is no width
  auto gap = [](int y) { return y == 260 ? 0.0f : 50.0f; };
  CHECK(cvs::middle_width(200, 320, gap) == 50.0f);
}

TEST_CASE("looks like several objects: an L or a T of objects, not one object dented by the spot's halo") {
  // a pen with its edge band, 12 x 140 px of region in a measured 8 x 140 box: fuller than the box
  CHECK_FALSE(cvs::detail::looks_several(12 * 140, 8.0f, 140.0f));
  // a ball with a bottle behind it and a box beside it: 8000 px in a 100 x 150 box
  CHECK(cvs::detail::looks_several(8000, 100.0f, 150.0f));
  // a very small bottle and the can beside it: 0.88 of its box
  CHECK(cvs::detail::looks_several(8800, 100.0f, 100.0f));
  // a box filling its box, band included
  CHECK_FALSE(cvs::detail::looks_several(10500, 100.0f, 100.0f));
}

TEST_CASE("the face beyond the halo's ring: pieces of a small object near the spot, not a cylinder's strips") {
  using cvs::detail::split_face_beyond_ring;
  const float r = 12.0f;  // the halo's outline radius under a rubber 58 px long at 0.3 m
  // the rubber's two blue ends and its white band: 3 pieces holding 5 of the 8 points, 3 on the
  // table; 788 px (5.5 r^2), none of their pixels more than 30 px (2.5 r) from the spot's centre
  CHECK(split_face_beyond_ring(3, 5, 3, 30.0f, 788.0f, r));
  // two pieces holding 4 points against 3 on the table
  CHECK(split_face_beyond_ring(2, 4, 3, 30.0f, 600.0f, r));
  // a single piece is no split face, and the table holding as many points wins
  CHECK_FALSE(split_face_beyond_ring(1, 5, 3, 30.0f, 788.0f, r));
  CHECK_FALSE(split_face_beyond_ring(2, 4, 4, 30.0f, 600.0f, r));
  // fewer than 4 points in the pieces, with none on the table (the rest on edge pixels)
  CHECK_FALSE(split_face_beyond_ring(2, 3, 0, 30.0f, 600.0f, r));
  // the strips between a lying cylinder's shading bands reach far along it (6 r and more) ...
  CHECK_FALSE(split_face_beyond_ring(3, 5, 0, 6.0f * r, 788.0f, r));
  CHECK(split_face_beyond_ring(3, 5, 0, 3.0f * r, 788.0f, r));
  // ... and its slivers at 0.5 m in dim light cover less than the halo's disc (2.9 r^2)
  CHECK_FALSE(split_face_beyond_ring(3, 5, 0, 2.0f * r, 2.9f * r * r, r));
  CHECK(split_face_beyond_ring(3, 5, 0, 2.0f * r, 3.0f * r * r, r));
}

TEST_CASE("a face too small to be its region's base: under 4 % of it") {
  // a rubber's white band under the spot (310 px) in the region of the rubber and the box beside it
  CHECK(cvs::detail::face_too_small(310, 39179));
  // the rubber alone (its band is a fifth of it)
  CHECK_FALSE(cvs::detail::face_too_small(310, 1600));
  CHECK_FALSE(cvs::detail::face_too_small(400, 10000));
  CHECK(cvs::detail::face_too_small(399, 10000));
}

TEST_CASE("a retry that leaked to the border loses to a first region as small as the halo") {
  // a rubber 18 px long at 0.5 m on marble, under a spot of 86 red pixels (core 15.7 px across):
  // the first attempt found it whole; the retry at a lower threshold ran through the marble's
  // veins into the frame border (187809 px)
  const cvs::LaserSpot spot{true, 320.0f, 240.0f, 86};
  cvs::Measurement first, retry;
  first.found = true;
  first.long_px = 17.4f;
  retry.found = true;
  retry.truncated = true;
  retry.long_px = 900.0f;
  CHECK(cvs::retry_leaked(spot, first, retry, /*textured=*/true));
  // on a plain ground the retry stands (the threshold was at its floor: no texture to leak through)
  CHECK_FALSE(cvs::retry_leaked(spot, first, retry, /*textured=*/false));
  // a retry that closes on the object, not reaching the border, stands
  retry.truncated = false;
  CHECK_FALSE(cvs::retry_leaked(spot, first, retry, true));
  // an object cut by the border: the first region reached it too
  retry.truncated = true;
  first.truncated = true;
  CHECK_FALSE(cvs::retry_leaked(spot, first, retry, true));
  // only the spot's bright core found first: nothing was found, the retry stands
  first.truncated = false;
  first.long_px = 12.0f;
  CHECK_FALSE(cvs::retry_leaked(spot, first, retry, true));
  // nothing found first
  first.found = false;
  first.long_px = 0.0f;
  CHECK_FALSE(cvs::retry_leaked(spot, first, retry, true));
}

namespace {
// a region found: its area and its S x L box [px]
cvs::Measurement region(long area_px, float short_px, float long_px) {
  cvs::Measurement m;
  m.found = true;
  m.area_px = area_px;
  m.short_px = short_px;
  m.long_px = long_px;
  return m;
}
}  // namespace

TEST_CASE("a faceless retry is kept with a face, or without one when it is one smaller object") {
  const cvs::LaserSpot spot{true, 320.0f, 240.0f, 30};  // the halo's outline: 23.6 px across at most
  // the first region: a lying pen 13 px thick joined to the table beside it, 10638 px
  const cvs::Measurement first = region(10638, 56.0f, 208.0f);
  // the retry: the pen alone, 1782 px in its 12 x 126 px box (its edge band included), no face
  cvs::Measurement retry = region(1782, 12.0f, 126.0f);
  CHECK(cvs::faceless_retry_kept(spot, first, retry, /*retry_face=*/false));
  // with a face it is kept whatever its shape
  retry.area_px = 1000;
  CHECK(cvs::faceless_retry_kept(spot, first, retry, true));
  // without one: not when it still looks like several objects (fills less than its box) ...
  CHECK_FALSE(cvs::faceless_retry_kept(spot, first, retry, false));
  // ... nor when it reaches the frame border, nor when it is no smaller than the first
  retry.area_px = 1782;
  retry.truncated = true;
  CHECK_FALSE(cvs::faceless_retry_kept(spot, first, retry, false));
  retry.truncated = false;
  retry.area_px = 11000;
  retry.short_px = 60.0f;
  retry.long_px = 150.0f;
  CHECK_FALSE(cvs::faceless_retry_kept(spot, first, retry, false));
  // nothing more than the spot's halo, or nothing at all, is never kept
  retry.area_px = 500;
  retry.short_px = 18.0f;
  retry.long_px = 22.0f;
  CHECK_FALSE(cvs::faceless_retry_kept(spot, first, retry, true));
  retry.found = false;
  retry.long_px = 126.0f;
  CHECK_FALSE(cvs::faceless_retry_kept(spot, first, retry, true));
}

TEST_CASE("a retry for a face too small for its region is kept when it cuts the region down") {
  const cvs::LaserSpot spot{true, 320.0f, 240.0f, 55};
  // the first region: a rubber 1.8 x 3.1 cm at 0.3 m joined to the box beside it (39179 px), the
  // face under the spot its white band alone
  const cvs::Measurement first = region(39179, 160.0f, 291.0f);
  // the retry at 2.5 times the threshold: the rubber alone, with a face (2106 px)
  cvs::Measurement retry = region(2106, 32.0f, 58.0f);
  CHECK(cvs::faceless_retry_kept(spot, first, retry, /*retry_face=*/true, /*first_face=*/true));
  // the same region read a little smaller (a box standing on edge, 6.9 of 7.2 cm) is not kept ...
  retry.area_px = 36000;
  retry.short_px = 150.0f;
  retry.long_px = 288.0f;
  CHECK_FALSE(cvs::faceless_retry_kept(spot, first, retry, true, true));
  // ... though it would be after a faceless first attempt
  CHECK(cvs::faceless_retry_kept(spot, first, retry, true, false));
  // half the region or more is not a cut
  retry.area_px = 19590;
  CHECK_FALSE(cvs::faceless_retry_kept(spot, first, retry, true, true));
  retry.area_px = 19589;
  CHECK(cvs::faceless_retry_kept(spot, first, retry, true, true));
}

TEST_CASE("parts: a neck centred above the body joins however narrow; a speck of noise does not") {
  std::vector<PartRun> runs;
  add_rect(runs, 1, 100, 179, 100, 249);  // a bottle's body, 80 px wide
  add_rect(runs, 2, 128, 151, 60, 95);    // its neck, 24 px wide, centred: joins, the outline however concave
  CHECK(grow(runs, 300).joined == 1);
  // a lying pen's dark strip, 136 px long and 4 px thick, and a 3 px speck of noise in the band
  // 7 px above its middle: not centred (too narrow), and the spike it would add to the outline
  // keeps it out
  std::vector<PartRun> pen;
  add_rect(pen, 1, 100, 235, 100, 103);
  add_rect(pen, 2, 166, 168, 90, 92);
  CHECK(grow(pen, 300).joined == 0);
}

TEST_CASE("base check: the row of the target's base overrules a distance far beyond it") {
  const cvs::CameraModel cam;  // fy = 554.3, cy = 239.5
  cvs::VisionConfig cfg;
  cfg.camera_height_m = 0.08f;
  // the base's lower edge 147.8 px below the axis: 0.30 m away on a table 8 cm below the lens
  const int row = static_cast<int>(std::lround(239.5 + 554.3 * 0.08 / 0.30 - 0.5));
  const float base = 554.3f * 0.08f / (static_cast<float>(row) + 0.5f - 239.5f);
  bool img = false;
  CHECK(cvs::checked_depth(cam, cfg, 0.85f, row, false, img) == doctest::Approx(base));
  CHECK(img);
  CHECK(base == doctest::Approx(0.30f).epsilon(0.01));
  // within the ratio, or short of the base (the base of a label band lies higher up): unchanged
  CHECK(cvs::checked_depth(cam, cfg, 0.40f, row, false, img) == 0.40f);
  CHECK_FALSE(img);
  CHECK(cvs::checked_depth(cam, cfg, 0.12f, row, false, img) == 0.12f);
  CHECK_FALSE(img);
  // cut by the frame border, at the horizon, or no camera height: no check
  CHECK(cvs::checked_depth(cam, cfg, 0.85f, row, true, img) == 0.85f);
  CHECK(cvs::checked_depth(cam, cfg, 0.85f, 241, false, img) == 0.85f);
  cfg.camera_height_m = 0.0f;
  CHECK(cvs::checked_depth(cam, cfg, 0.85f, row, false, img) == 0.85f);
  CHECK_FALSE(img);
  cfg.camera_height_m = -0.1f;
  CHECK(cfg.validate() != cvs::Status::Ok);
}

TEST_CASE("base row: a strip of the table joined under the target is not its base") {
  // a cylinder 160 px wide over rows 100..300, its elliptical base narrowing over its last rows,
  // and a strip of a check cloth 40 px wide joined under it down to row 380
  auto cyl = [](int y) -> int {
    if (y <= 290) return 160;
    if (y <= 300) return 160 - 12 * (y - 290);  // 148 .. 40
    return y <= 380 ? 40 : 0;
  };
  CHECK(cvs::detail::base_row_of(cyl, 100, 380) == 298);  // the last row with 160 / 3 px or more (64)
  // the strip wider than a third of the widest: the region's lowest row, as before
  auto wide = [&](int y) { return y > 300 ? 60 : cyl(y); };
  CHECK(cvs::detail::base_row_of(wide, 100, 380) == 380);
  // a box: its lowest row is its base; a single row
  CHECK(cvs::detail::base_row_of([](int) { return 50; }, 200, 260) == 260);
  CHECK(cvs::detail::base_row_of([](int) { return 50; }, 200, 200) == 200);
}

TEST_CASE("thin part: the shortest chord through the spot, the opening wider than it, an elongated piece") {
  // a bar 12 px thick (rows 100..111) and 80 long (x 20..99), the spot at (50, 105)
  auto bar = [](int x, int y) { return x >= 20 && x <= 99 && y >= 100 && y <= 111; };
  CHECK(cvs::detail::chord_thickness(50.0f, 105.0f, bar) == doctest::Approx(12.0));
  CHECK(cvs::detail::chord_thickness(10.0f, 105.0f, bar) == 0.0);  // not inside: no chord
  // a diagonal band 10 px across (|x - y| <= 7): the 45-degree chord is along it, the
  // horizontal and vertical ones are 15 px, the 135-degree one 7 pixels of sqrt 2 (|2k| <= 7)
  auto diag = [](int x, int y) { return std::abs(x - y) <= 7 && x >= 0 && x < 200; };
  CHECK(cvs::detail::chord_thickness(100.0f, 100.0f, diag) == doctest::Approx(7 * 1.41421356));
  // a chord beyond an eighth of the frame is no thin part (80 px at 640 x 480, 20 at 160 x 120)
  CHECK(cvs::detail::thin_chord_ok(12.0, 640, 480));
  CHECK(cvs::detail::thin_chord_ok(80.0, 640, 480));
  CHECK_FALSE(cvs::detail::thin_chord_ok(81.0, 640, 480));
  CHECK_FALSE(cvs::detail::thin_chord_ok(24.0, 160, 120));
  CHECK_FALSE(cvs::detail::thin_chord_ok(0.0, 640, 480));
  // the square of the opening is at least three pixels wider than the chord
  for (double c : {4.0, 11.0, 12.0, 25.5}) CHECK(2 * cvs::detail::thin_part_radius(c) + 1 >= c + 3);
  // a pen (12 x 80 from a region 140 long) is kept; a ball's disc (as long as thick) is not, nor
  // a piece thicker than twice the chord, nor one as long as the region it came from
  CHECK(cvs::detail::thin_part_accepted(12.0, 12.5, 80.0, 140.0));
  CHECK_FALSE(cvs::detail::thin_part_accepted(30.0, 30.0, 31.0, 140.0));
  CHECK_FALSE(cvs::detail::thin_part_accepted(12.0, 30.0, 80.0, 140.0));
  CHECK_FALSE(cvs::detail::thin_part_accepted(12.0, 12.0, 140.0, 140.0));
}

TEST_CASE("minimum-area direction: a square's answer does not depend on the quarter turn it starts from") {
  // the row ends of a 60 x 60 square: its moments are isotropic, the eigen solver may give 0 or 90
  auto each = [](auto&& fn) {
    for (int y = 0; y < 60; ++y) { fn(0.0, static_cast<double>(y)); fn(59.0, static_cast<double>(y)); }
  };
  const double a = cvs::detail::min_area_direction(0.0, 29.5, 29.5, each);
  const double b = cvs::detail::min_area_direction(1.5707963267948966, 29.5, 29.5, each);
  const double c = cvs::detail::min_area_direction(-1.5707963267948966, 29.5, 29.5, each);
  CHECK(a == doctest::Approx(b));
  CHECK(a == doctest::Approx(c));
}

TEST_CASE("ground: a region reaching below the target's base is cut where it widens into the table") {
  // the base row of a target 0.30 m away, the lens 8 cm above the table (fy 554.3, cy 239.5)
  double row = 0.0, band = 0.0;
  cvs::detail::base_row_band(554.3, 239.5, 0.08, 0.30, row, band);
  CHECK(row == doctest::Approx(239.5 + 554.3 * 0.08 / 0.30));
  CHECK(band == doctest::Approx(0.035 * 554.3 + 0.15 * 554.3 * 0.08 / 0.30));
  // a rubber 26 px wide from row 360 to its base at 386, then the table in front, 400 px wide, to
  // the frame's bottom row
  auto rubber = [](int y) { return y <= 386 ? 26 : 400; };
  CHECK(cvs::detail::base_cut_row(rubber, 360, 479, 372, row, band) == 387);
  // the same rubber alone ends within the band: nothing to cut
  CHECK(cvs::detail::base_cut_row(rubber, 360, 386, 372, row, band) == -1);
  // a leak that widens only far below the band (the rubber's own rows go on): no cut
  auto late = [&](int y) { return y <= static_cast<int>(row + band) + 5 ? 26 : 400; };
  CHECK(cvs::detail::base_cut_row(late, 360, 479, 372, row, band) == -1);
  // a widening above the band is the target's own shape (a bottle's body below the neck the spot
  // is on), and so is a gradual one within it (a cone): no cut
  auto bottle = [](int y) { return y < 200 ? 30 : (y <= 386 ? 120 : 400); };
  CHECK(cvs::detail::base_cut_row(bottle, 100, 479, 150, row, band) == 387);
  auto cone = [](int y) { return 60 + (y - 300) / 2; };
  CHECK(cvs::detail::base_cut_row(cone, 300, 479, 320, row, band) == -1);
  // the table joined at a rubber's lower corners spreads beside it over some rows: the cut is
  // where the region grows past twice its width at the spot, with two rows to confirm it
  auto spread = [](int y) { return y < 356 ? 60 : 60 + 40 * (y - 356); };
  CHECK(cvs::detail::base_cut_row(spread, 340, 479, 354, row, band) == 358);
  // one wide row is noise, two in succession are the table
  auto speck = [](int y) { return y == 390 ? 300 : (y <= 395 ? 26 : 400); };
  CHECK(cvs::detail::base_cut_row(speck, 360, 479, 372, row, band) == 396);
  // a long misread (the wall at 0.85 m) puts the base row above the spot: no cut below it
  cvs::detail::base_row_band(554.3, 239.5, 0.08, 0.85, row, band);
  CHECK(cvs::detail::base_cut_row(rubber, 360, 479, 372, row, band) == -1);
}

TEST_CASE("ground: a region that widens above the spot is cut below the object behind the target") {
  // a rubber 18 px wide from row 312 to 330, the spot at 322; the can behind it joined at the
  // rubber's top, 110 px wide from row 150 to 311
  auto rubber = [](int y) { return y >= 312 ? 18 : 110; };
  CHECK(cvs::detail::top_cut_row(rubber, 150, 330, 322) == 311);
  // the rubber alone: nothing to cut
  CHECK(cvs::detail::top_cut_row(rubber, 312, 330, 322) == -1);
  // a bottle narrows to its neck above the spot and a cup's rim is a little wider: no cut
  auto bottle = [](int y) { return y < 200 ? 30 : 120; };
  CHECK(cvs::detail::top_cut_row(bottle, 100, 400, 300) == -1);
  auto cup = [](int y) { return 100 + (300 - y) / 5; };
  CHECK(cvs::detail::top_cut_row(cup, 200, 300, 280) == -1);
  // a ball is widest at its middle, where the spot is aimed: no cut
  auto ball = [](int y) {
    const double r = 60.0, dy = y - 240.0;
    return static_cast<int>(2.0 * std::sqrt(std::max(0.0, r * r - dy * dy)));
  };
  CHECK(cvs::detail::top_cut_row(ball, 180, 300, 240) == -1);
  // one wide row is noise (an edge band's speck), two in succession are the other object
  auto speck = [](int y) { return y == 300 ? 200 : (y >= 290 ? 18 : 110); };
  CHECK(cvs::detail::top_cut_row(speck, 150, 330, 322) == 289);
  // a widening within the spot's own rows is the region at the spot: no cut
  auto near = [](int y) { return y >= 321 ? 18 : 110; };
  CHECK(cvs::detail::top_cut_row(near, 150, 330, 322) == -1);
  // a spot outside the region's rows: nothing is cut
  CHECK(cvs::detail::top_cut_row(rubber, 150, 330, 340) == -1);
}

namespace {
/// A vertical-gradient field of horizontal edges: each {x0, x1, row, strength} is an edge of that
/// strength on its row (half of it a row either side: a blurred step), on a ground of `noise`.
struct HEdge { int x0, x1, y; float g; };
float edge_field(const std::vector<HEdge>& es, int x, int y, float noise) {
  float v = noise;
  for (const HEdge& e : es) {
    if (x < e.x0 || x > e.x1) continue;
    if (y == e.y) v = std::max(v, e.g);
    else if (std::abs(y - e.y) == 1) v = std::max(v, 0.5f * e.g);
  }
  return v;
}
struct BarRun {
  cvs::detail::Bar b;
  bool found = false;
  std::vector<float> top, bot;
};
BarRun run_bar(const std::vector<HEdge>& es, float sx, float sy, float noise = 10.0f, float t = 40.0f) {
  const int w = 640, h = 480;
  double row = 0.0, band = 0.0;
  cvs::detail::base_row_band(554.3, 239.5, 0.08, 0.5, row, band);  // row 328, band 33
  std::vector<float> prof(h), thick(w);
  BarRun r;
  r.top.assign(w, 0.0f);
  r.bot.assign(w, 0.0f);
  r.found = cvs::detail::find_bar(w, h, sx, sy, 3.0f, t, 40.0f, 41, row, band,
                                  [&](int x, int y) { return edge_field(es, x, y, noise); }, prof.data(),
                                  r.top.data(), r.bot.data(), thick.data(), r.b);
  return r;
}
}  // namespace

TEST_CASE("bar: a pen lying on the table is followed along both edges to its ends") {
  // a pen 12 px thick from column 200 to 400, its bottom on row 312 (the base row at 0.5 m is
  // 328, within the band); a striped cloth's lines run across the view 8 px above and below
  // it, stronger than the pen's outline: the bar between them reaches the border, and each
  // with one of the pen's edges makes a bar whose other edge runs on past the pen's ends
  const std::vector<HEdge> pen = {{200, 400, 300, 100.0f}, {200, 400, 312, 120.0f}, {0, 639, 292, 140.0f},
                                  {0, 639, 320, 140.0f}};
  const BarRun r = run_bar(pen, 330.0f, 306.0f);
  REQUIRE(r.found);
  CHECK(r.b.accepted);
  CHECK(r.b.x0 == 200);
  CHECK(r.b.x1 == 400);
  CHECK(r.b.thickness_px == doctest::Approx(12.0f));
  CHECK(r.b.base_row == doctest::Approx(312.0f));
  CHECK(r.top[250] == doctest::Approx(300.0f));
  CHECK(r.top[330] == -1.0f);  // the spot's halo: not followed
  CHECK(r.b.clean_ends);       // past its ends the table: neither edge goes on
  // the region handed to the measurement: a pixel beyond each edge and each end, the halo filled
  int cols = 0, y0_min = 480, y1_max = -1, halo_rows = 0;
  cvs::detail::bar_rows(r.b, r.top.data(), r.bot.data(), 640, 480, [&](int x, int y0, int y1) {
    ++cols;
    y0_min = std::min(y0_min, y0);
    y1_max = std::max(y1_max, y1);
    if (x == 330) halo_rows = y1 - y0 + 1;
  });
  CHECK(cols == 203);
  CHECK(y0_min == 299);
  CHECK(y1_max == 313);
  CHECK(halo_rows == 15);
}

TEST_CASE("bar: the spot on the pen's top edge, a colour change along it, a gap of a column") {
  // a two-coloured pen: its top edge half as strong over the cap (columns 200-259), the bottom
  // edge missing in column 300 (a speck of the table's colour); the spot on the top edge
  const std::vector<HEdge> pen = {{200, 259, 300, 60.0f}, {260, 400, 300, 120.0f}, {200, 299, 312, 120.0f},
                                  {301, 400, 312, 120.0f}};
  const BarRun r = run_bar(pen, 330.0f, 300.0f);
  REQUIRE(r.found);
  CHECK(r.b.accepted);
  CHECK(r.b.x0 == 200);
  CHECK(r.b.x1 == 400);
  CHECK(r.b.thickness_px == doctest::Approx(12.0f));
}

TEST_CASE("bar: a texture that raised the edge threshold over the pen's outline does not hide it") {
  // the edge map's threshold at 150 (a busy cloth), the pen's outline at 100 and 120: in the
  // profile, the mean over the columns, the cloth stands at its own level (10), so the outline
  // stands out of it; a cloth as strong as the outline everywhere (60) leaves the threshold at 150
  const std::vector<HEdge> pen = {{200, 400, 300, 100.0f}, {200, 400, 312, 120.0f}};
  const BarRun r = run_bar(pen, 330.0f, 306.0f, 10.0f, 150.0f);
  REQUIRE(r.found);
  CHECK(r.b.accepted);
  CHECK(r.b.x0 == 200);
  CHECK(r.b.x1 == 400);
  CHECK(r.b.thickness_px == doctest::Approx(12.0f));
  CHECK_FALSE(run_bar(pen, 330.0f, 306.0f, 60.0f, 150.0f).found);
  // on a plain ground (the threshold at its floor) nothing changes
  CHECK(run_bar(pen, 330.0f, 306.0f, 10.0f, 40.0f).b.accepted);
}

TEST_CASE("bar: two lines of the ground that break off together have no clean ends") {
  // the table's far edge across the whole view (row 300) and a cloth's line 12 px below it that
  // fades for two columns at 198-199 and 340-341: a bar from 200 to 339, its edges going on past
  // both ends (the spot on a rubber between them)
  const std::vector<HEdge> lines = {{0, 639, 300, 120.0f}, {0, 197, 312, 120.0f}, {200, 339, 312, 120.0f},
                                    {342, 639, 312, 120.0f}};
  const BarRun r = run_bar(lines, 300.0f, 306.0f);
  REQUIRE(r.found);
  CHECK(r.b.accepted);
  CHECK(r.b.x0 == 200);
  CHECK(r.b.x1 == 339);
  CHECK_FALSE(r.b.clean_ends);
}

TEST_CASE("bar: a band above the table, a short bar, a bar cut by the border are not targets") {
  // a label band on a bottle: its lower edge 80 rows above the base row
  const BarRun label = run_bar({{200, 400, 236, 100.0f}, {200, 400, 248, 100.0f}}, 300.0f, 242.0f);
  REQUIRE(label.found);
  CHECK_FALSE(label.b.accepted);
  // a rubber 12 px thick and 40 px long: less than four times as long as thick
  const BarRun rubber = run_bar({{300, 339, 300, 100.0f}, {300, 339, 312, 100.0f}}, 320.0f, 306.0f);
  CHECK_FALSE((rubber.found && rubber.b.accepted));
  const BarRun stub = run_bar({{300, 339, 300, 300.0f}, {300, 339, 312, 300.0f}}, 320.0f, 306.0f);
  REQUIRE(stub.found);  // strong enough to stand out of the profile, still too short
  CHECK_FALSE(stub.b.accepted);
  // a pen running out of the frame
  const BarRun cut = run_bar({{1, 400, 300, 100.0f}, {1, 400, 312, 100.0f}}, 330.0f, 306.0f);
  REQUIRE(cut.found);
  CHECK_FALSE(cut.b.accepted);
  // no pair of edges around the spot: no bar
  CHECK_FALSE(run_bar({{200, 400, 300, 100.0f}}, 330.0f, 306.0f).found);
  CHECK_FALSE(run_bar({}, 330.0f, 306.0f).found);
}

TEST_CASE("bar: it replaces a region that failed, a pen's region of another thickness, a shorter one on plain ground") {
  cvs::detail::Bar b;
  b.x0 = 200;
  b.x1 = 399;  // 200 px long
  b.thickness_px = 12.0f;
  b.accepted = true;
  using cvs::detail::bar_replaces;
  CHECK(bar_replaces(b, false, false, 0.0, 0.0, true));     // no region
  CHECK(bar_replaces(b, true, true, 120.0, 300.0, false));  // a region leaked to the border
  CHECK_FALSE(bar_replaces(b, true, false, 36.0, 66.0, false));  // a compact region: a brick, a rubber
  CHECK_FALSE(bar_replaces(b, true, false, 5.0, 12.0, false));   // ... a sliver under the spot, but the
  b.clean_ends = true;                                            // bar's lines go on past its ends
  CHECK(bar_replaces(b, true, false, 5.0, 12.0, false));         // a sliver of the pen's edge band
  CHECK_FALSE(bar_replaces(b, true, false, 36.0, 66.0, false));  // as thick as the bar or more: itself
  CHECK_FALSE(bar_replaces(b, true, false, 10.0, 12.0, false));
  CHECK(bar_replaces(b, true, false, 50.0, 410.0, true));   // the box behind joined to the pen
  CHECK_FALSE(bar_replaces(b, true, false, 30.0, 1300.0, true));  // a highlight's strip along the pen
  CHECK_FALSE(bar_replaces(b, true, false, 39.0, 440.0, false));  // a pen box's lid
  CHECK_FALSE(bar_replaces(b, true, false, 30.0, 210.0, true));   // a marker, the bar its shading within
  CHECK_FALSE(bar_replaces(b, true, false, 30.0, 350.0, false));  // ... shorter than its region
  CHECK_FALSE(bar_replaces(b, true, false, 17.0, 410.0, true));   // long, but hardly thicker
  CHECK(bar_replaces(b, true, false, 4.0, 110.0, true));    // one strip of the pen's shading
  // as thick as the bar: on a plain ground the longer of the two, on a textured one the region
  CHECK(bar_replaces(b, true, false, 13.0, 140.0, true));
  CHECK_FALSE(bar_replaces(b, true, false, 13.0, 210.0, true));
  CHECK_FALSE(bar_replaces(b, true, false, 13.0, 140.0, false));
  // thicker and a fifth longer: on a textured ground the ground leaked in around the pen, on a
  // plain one the pen with what lies on it; twice as long on either: another object's
  CHECK(bar_replaces(b, true, false, 26.0, 240.0, false));
  CHECK_FALSE(bar_replaces(b, true, false, 26.0, 240.0, true));
  CHECK_FALSE(bar_replaces(b, true, false, 26.0, 212.0, false));  // hardly longer: the pen's shading
  CHECK_FALSE(bar_replaces(b, true, false, 26.0, 320.0, false));
  b.accepted = false;
  CHECK_FALSE(bar_replaces(b, false, false, 0.0, 0.0, true));
}
