// A target lying across the view, followed along its own outline (internal header, both backends).
//
// A pen, a marker, a rod lying on the table is a bar in the image: two long, nearly parallel
// edges -- its top against the wall or the table behind, its bottom against the table in front
// -- a few pixels to a few tens apart, that end where the object ends. On a plain ground its
// region is what the edge map encloses. On a textured one the edge map is the texture's as much
// as the object's: the pen's face joins the checks of a cloth beside it (a pen 1 cm thick
// measured 4.8 cm), or its dark half alone is enclosed (13 cm measured 7); in clutter its region
// joins the box behind it, or stops where a two-coloured pen changes colour. The bar's own edges
// are none of these: they run straight along the object, across its colour changes, and stop
// at its ends; a texture's edges cross them or lie beside them.
//
// find_bar: from the rows around the laser spot, the pair of horizontal edges that brackets the
// spot (the mean vertical colour gradient over the columns on either side of the spot's halo: a
// long edge adds up over them, the texture's short ones do not), then each edge followed column
// by column outwards, a pixel up or down at a time, while both stay as strong as a fraction of
// their start and as far apart as at the start; an edge lost for more than kBarGap columns ends
// the bar. The thickness is the median distance between the two edges over the columns followed,
// the length the span of those columns. A bar is a target when it is at least kBarMinElongation
// times as long as it is thick, lies within the frame and rests on the table: its bottom edge at
// the row of a base at the ranger's depth (ground.hpp's base_row_band). A label band or a stripe
// on a standing object is above its base; a bottle is not four times as wide as tall.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace cvs::detail {

constexpr double kBarMaxThickM = 0.035;   ///< the thickest bar sought [m]: more than a marker, less than a box
constexpr int kBarWindow = 2;              ///< the profile's columns: this many times the thickest bar on either side
constexpr float kBarHaloMarginPx = 2.0f;   ///< columns within the spot's radius plus this are the spot's halo
constexpr int kBarMinSepPx = 3;            ///< the thinnest bar [px]
constexpr float kBarTrackOfThreshold = 0.5f;  ///< a followed edge stays above this fraction of the edge threshold ...
constexpr float kBarTrackOfStart = 0.4f;      ///< ... and of its strength in the profile
constexpr int kBarGap = 1;                 ///< columns an edge may be lost for before the bar ends
constexpr float kBarThickLo = 0.7f;        ///< the edges stay this far apart (of the start) ...
constexpr float kBarThickHi = 1.3f;        ///< ... to this, plus a pixel
constexpr double kBarMinElongation = 4.0;  ///< a bar is at least this many times as long as thick
constexpr int kBarTries = 6;               ///< pairs of edges tried, the strongest first
constexpr int kBarRunOnPx = 3;             ///< one edge alone this many columns past an end runs on
constexpr float kBarSameLength = 0.9f;     ///< bars this much of the longest are as long
constexpr double kBarRegionElongation = 3.0;  ///< a region less elongated is a compact object, not a bar
constexpr double kBarAgree = 0.25;         ///< a region this close to the bar's thickness agrees with it
constexpr double kBarFragment = 1.0 / 3.0;  ///< a bar shorter than this of its region is a strip within it
constexpr double kBarThicker = 3.5;        ///< a region this much thicker than the bar ...
constexpr double kBarLonger = 2.0;         ///< ... and this much longer holds another object
constexpr float kBarProfileNoise = 3.0f;   ///< a profile's peak stands this many times above its median
constexpr double kBarLeakLonger = 1.1;     ///< on a textured ground a thicker region this much longer than the bar ...
constexpr double kBarLeakLongest = 1.5;    ///< ... and not this much is the bar with the ground leaked in around it

/// The vertical colour gradient's magnitude at an interior pixel (1 <= x <= w-2, 1 <= y <= h-2):
/// the y half of grad2_at, square-rooted.
template <class View>
inline float grad_y_at(const View& f, int x, int y) noexcept {
  std::int32_t m2 = 0;
  const std::ptrdiff_t cs = f.channel_stride;
  for (int c = 0; c < 3; ++c) {
    auto px = [&](int xx, int yy) { return static_cast<int>(f.pixel(xx, yy)[c * cs]); };
    const int gy = (px(x - 1, y + 1) + 2 * px(x, y + 1) + px(x + 1, y + 1)) -
                   (px(x - 1, y - 1) + 2 * px(x, y - 1) + px(x + 1, y - 1));
    m2 += gy * gy;
  }
  return std::sqrt(static_cast<float>(m2));
}

struct Bar {
  int x0 = 0, x1 = -1;        ///< the first and last column followed
  float thickness_px = 0.0f;  ///< median distance between the edges
  float base_row = 0.0f;      ///< median row of the bottom edge
  bool accepted = false;      ///< elongated, within the frame, on the table
  bool clean_ends = false;    ///< neither edge goes on past either end (kBarRunOnPx columns)
};

/// The edge's row near `y` in column x: the strongest of y - 1, y, y + 1 (interior rows only).
template <class Gy>
inline int follow_row(Gy&& gy, int x, int y, int h, float& g) noexcept {
  int best = -1;
  g = -1.0f;
  for (int yy = y - 1; yy <= y + 1; ++yy) {
    if (yy < 1 || yy > h - 2) continue;
    const float v = gy(x, yy);
    if (v > g) { g = v; best = yy; }
  }
  return best;
}

/// Subpixel row of a peak at y in column x (a parabola through it and its neighbours).
template <class Gy>
inline float peak_row(Gy&& gy, int x, int y, int h) noexcept {
  if (y < 2 || y > h - 3) return static_cast<float>(y);
  const float a = gy(x, y - 1), b = gy(x, y), c = gy(x, y + 1);
  const float den = a - 2.0f * b + c;
  const float off = den < 0.0f ? 0.5f * (a - c) / den : 0.0f;
  return static_cast<float>(y) + (off > 0.5f ? 0.5f : (off < -0.5f ? -0.5f : off));
}

/// Both edges of the pair (a, c) at the spot's column followed outwards (find_bar); `pa`, `pc`:
/// their strength in the profile. Fills top, bot (-1 where not followed) and b.
template <class Gy>
void follow_bar(int w, int h, float sx, float halo, float t, int a, int c, float pa, float pc, double base_row,
                double band, Gy&& gy, float* top, float* bot, float* thick, Bar& b) noexcept {
  b = Bar{};
  const int isx = static_cast<int>(std::lround(sx));
  const float th0 = static_cast<float>(c - a);
  const float ka = std::max(kBarTrackOfThreshold * t, kBarTrackOfStart * pa);
  const float kc = std::max(kBarTrackOfThreshold * t, kBarTrackOfStart * pc);
  for (int x = 0; x < w; ++x) top[x] = bot[x] = -1.0f;
  // both edges followed outwards from the spot's column, across the halo
  int ends[2] = {isx, isx};
  bool run_on = false;
  bool clean = true;  // past each end a column where neither edge goes on
  for (int side = 0; side < 2; ++side) {
    const int step = side == 0 ? -1 : 1;
    int yt = a, yb = c, miss = 0, last = isx;
    for (int x = isx + step; x >= 1 && x <= w - 2; x += step) {
      if (std::fabs(static_cast<float>(x) - sx) <= halo) { last = x; continue; }
      float gt, gb;
      const int nt = follow_row(gy, x, yt, h, gt);
      const int nb = follow_row(gy, x, yb, h, gb);
      const float sep = static_cast<float>(nb - nt);
      if (nt < 0 || nb < 0 || gt < ka || gb < kc || sep < kBarThickLo * th0 || sep > kBarThickHi * th0 + 1.0f) {
        if (++miss > kBarGap) break;
        continue;
      }
      miss = 0;
      yt = nt;
      yb = nb;
      last = x;
      top[x] = peak_row(gy, x, nt, h);
      bot[x] = peak_row(gy, x, nb, h);
    }
    ends[side] = last;
    // one edge running on past the end where the other stopped: a line of the ground's, not the
    // bar's outline (a cloth's line and the pen's bottom edge make a bar as long as the pen)
    int alone = 0, going_on = 0;
    for (int j = 1; j <= kBarRunOnPx; ++j) {
      const int x = last + j * step;
      if (x < 1 || x > w - 2) break;
      float gt, gb;
      follow_row(gy, x, yt, h, gt);
      follow_row(gy, x, yb, h, gb);
      alone += (gt >= ka) != (gb >= kc);
      going_on += (gt >= ka) || (gb >= kc);
    }
    if (alone == kBarRunOnPx) run_on = true;
    if (going_on == kBarRunOnPx) clean = false;
  }
  b.x0 = ends[0];
  b.x1 = ends[1];
  int k = 0;
  for (int x = b.x0; x <= b.x1; ++x)
    if (top[x] >= 0.0f) thick[k++] = bot[x] - top[x];
  if (k == 0) return;
  std::nth_element(thick, thick + k / 2, thick + k);
  b.thickness_px = thick[k / 2];
  k = 0;
  for (int x = b.x0; x <= b.x1; ++x)
    if (top[x] >= 0.0f) thick[k++] = bot[x];
  std::nth_element(thick, thick + k / 2, thick + k);
  b.base_row = thick[k / 2];
  const double len = static_cast<double>(b.x1 - b.x0 + 1);
  b.accepted = len >= kBarMinElongation * b.thickness_px && std::fabs(b.base_row - base_row) <= band &&
               b.x0 > 1 && b.x1 < w - 2 && !run_on;
  b.clean_ends = clean;
}

/// The bar through the spot at (sx, sy), radius spot_r, edge threshold t, in a w x h frame
/// (see the header's comment; t_floor: the threshold on a plain ground, the profile's threshold
/// lies between the two). `gy(x, y)`: grad_y_at for interior pixels. `tmax_px`: the
/// thickest bar [px] at the target's depth; base row and band: base_row_band(). Scratch:
/// `prof` holds h floats, `top` and `bot` w floats each (the edges' subpixel rows per column,
/// -1 where not followed), `thick` w floats. Of the kBarTries strongest pairs of edges, the
/// one whose accepted bar is longest, else the strongest pair's bar (b.accepted false); false
/// when there is no pair of edges around the spot.
template <class Gy>
bool find_bar(int w, int h, float sx, float sy, float spot_r, float t, float t_floor, int tmax_px, double base_row,
              double band, Gy&& gy, float* prof, float* top, float* bot, float* thick, Bar& b) noexcept {
  b = Bar{};
  if (w < 8 || h < 8 || !(t > 0.0f) || tmax_px < kBarMinSepPx) return false;
  const int isx = static_cast<int>(std::lround(sx)), isy = static_cast<int>(std::lround(sy));
  if (isx < 1 || isx > w - 2 || isy < 1 || isy > h - 2) return false;
  const float halo = spot_r + kBarHaloMarginPx;
  // the mean vertical gradient per row over the columns beside the halo
  const int ylo = std::max(1, isy - tmax_px), yhi = std::min(h - 2, isy + tmax_px);
  const int xa = std::max(1, isx - kBarWindow * tmax_px), xb = std::min(w - 2, isx + kBarWindow * tmax_px);
  int n_cols = 0;
  for (int y = ylo; y <= yhi; ++y) prof[y] = 0.0f;
  for (int x = xa; x <= xb; ++x) {
    if (std::fabs(static_cast<float>(x) - sx) <= halo) continue;
    ++n_cols;
    for (int y = ylo; y <= yhi; ++y) prof[y] += gy(x, y);
  }
  if (n_cols < 4) return false;
  for (int y = ylo; y <= yhi; ++y) prof[y] /= static_cast<float>(n_cols);
  // the profile's threshold: the mean over the columns averages a texture's short edges down to
  // its level, where a long edge keeps its strength; a texture that raised the edge map's
  // threshold over the pen's outline does not raise the profile's so far (kBarProfileNoise
  // times its median row, not under t_floor nor over t)
  float tp = t;
  if (t > t_floor) {
    const int n = yhi - ylo + 1, step = (n + w - 1) / w;  // thick holds w floats
    int k = 0;
    for (int y = ylo; y <= yhi; y += step) thick[k++] = prof[y];
    std::nth_element(thick, thick + k / 2, thick + k);
    tp = std::min(t, std::max(t_floor, kBarProfileNoise * thick[k / 2]));
  }
  // the pairs of peaks above the threshold around the spot's row, the strongest first (by the
  // weaker of the two): the pen's outline, or the lines of a striped cloth running across the
  // view beside it (their bar reaches the border), or a highlight along the pen
  struct Pair { int a, c; float s; };
  Pair pairs[kBarTries];
  int n_pairs = 0;
  auto is_peak = [&](int y) {
    return y > ylo && y < yhi && prof[y] > tp && prof[y] >= prof[y - 1] && prof[y] > prof[y + 1];
  };
  const int reach = 1 + static_cast<int>(spot_r);  // the spot's centre may sit just outside the bar
  for (int y0 = ylo + 1; y0 <= std::min(yhi - 1, isy + reach); ++y0) {
    if (!is_peak(y0)) continue;
    for (int y1 = std::max(y0 + kBarMinSepPx, isy - reach); y1 <= std::min(yhi - 1, y0 + tmax_px); ++y1) {
      if (!is_peak(y1)) continue;
      const Pair p{y0, y1, std::min(prof[y0], prof[y1])};
      int k = n_pairs < kBarTries ? n_pairs++ : kBarTries;
      while (k > 0 && pairs[k - 1].s < p.s) {
        if (k < kBarTries) pairs[k] = pairs[k - 1];
        --k;
      }
      if (k < kBarTries) pairs[k] = p;
    }
  }
  if (n_pairs == 0) return false;
  // the longest accepted bar: the outline spans the object, a highlight along it or the edge
  // between a pen's colours and its outline only part of it; of bars nearly as long as the longest
  // (kBarSameLength) the thickest: the outline is outermost, a highlight lies within it
  int pick = 0;
  Bar bars[kBarTries];
  float best_len = -1.0f;
  for (int i = 0; i < n_pairs; ++i) {
    follow_bar(w, h, sx, halo, t, pairs[i].a, pairs[i].c, prof[pairs[i].a], prof[pairs[i].c], base_row, band, gy, top,
               bot, thick, bars[i]);
    if (bars[i].accepted) best_len = std::max(best_len, static_cast<float>(bars[i].x1 - bars[i].x0 + 1));
  }
  float best_th = -1.0f;
  for (int i = 0; i < n_pairs; ++i)
    if (bars[i].accepted && static_cast<float>(bars[i].x1 - bars[i].x0 + 1) >= kBarSameLength * best_len &&
        bars[i].thickness_px > best_th) {
      best_th = bars[i].thickness_px;
      pick = i;
    }
  b = bars[pick];
  // the chosen pair's rows in top, bot (else the strongest's, for the caller to see), unless it
  // was the last one followed
  if (pick != n_pairs - 1)
    follow_bar(w, h, sx, halo, t, pairs[pick].a, pairs[pick].c, prof[pairs[pick].a], prof[pairs[pick].c], base_row,
               band, gy, top, bot, thick, b);
  return true;
}

/// The bar's pixels column by column, for its region: `fn(x, y0, y1)` for the columns x0 - 1 to
/// x1 + 1, rows from a pixel above the top edge to a pixel below the bottom one (the edge bands
/// are the region's outline, as in a region of the edge map); a column not followed (the spot's
/// halo, a gap) takes the rows of the last one followed.
template <class Fn>
inline void bar_rows(const Bar& b, const float* top, const float* bot, int w, int h, Fn&& fn) noexcept {
  int first = b.x0;
  while (first <= b.x1 && top[first] < 0.0f) ++first;
  if (first > b.x1) return;
  float t = top[first], u = bot[first];
  for (int x = std::max(0, b.x0 - 1); x <= std::min(w - 1, b.x1 + 1); ++x) {
    if (x >= b.x0 && x <= b.x1 && top[x] >= 0.0f) { t = top[x]; u = bot[x]; }
    const int y0 = std::max(0, static_cast<int>(std::lround(t)) - 1);
    const int y1 = std::min(h - 1, static_cast<int>(std::lround(u)) + 1);
    fn(x, y0, y1);
  }
}

/// Whether the bar `b` measures the target in place of the region under the spot (found,
/// truncated, short_px, long_px: the region's measurement; plain_ground: the edge threshold at
/// its floor). A bar replaces a region that failed or runs into the frame border, and an
/// elongated one (a lying pen's region) thinner than the bar (one strip of its shading) or
/// both much thicker and much longer (the box behind joined to its outline: 4.7 times as thick,
/// 2.5 times as long), or on a textured ground thicker and somewhat longer, kBarLeakLonger to
/// kBarLeakLongest times (the ground leaked in around the pen through the faint outline of its
/// pale cap, on marble or wood: twice as thick, a third longer; the bar's ends are the pen's,
/// where its outline stops, the region's are the leak's). A region thicker than the bar but not
/// so is the pen, and the bar a pair
/// of edges within it: the shading of a marker 2.5 cm thick whose top outline fades along its
/// white cap, a highlight's strip along a pen (2.5 times thinner, a sixth of its length), a pen
/// box's lid (texture joined to a pen's outline on a check cloth is left to the region's own
/// stages). Nor does a bar a third as long as its region replace it.
/// A compact region is a compact object (a brick, a
/// rubber on a check cloth, whose edges the cloth's lines carry on into a bar), unless it is
/// thinner than a bar whose edges both stop at its ends (clean_ends): a sliver of the pen's edge
/// band under a spot aimed at its bottom edge (0.5 x 1.5 cm of a pen 1 x 13 on marble); the
/// cloth's lines beside a rubber go on past the ends of the bar they make. One as thick as
/// the bar stands on a textured ground, where a bar longer than the region can run on along the
/// cloth's lines; on a plain ground the longer of the two is the target (one colour of a
/// two-coloured pen is a region of its own). region_compact: no bar is sought for such a region.
inline bool region_compact(bool found, bool truncated, double short_px, double long_px) noexcept {
  return found && !truncated && long_px < kBarRegionElongation * short_px;
}
/// Whether a bar is sought for the region: not for a compact one too thick to be a sliver of
/// the thickest bar (tmax_px).
inline bool bar_sought(bool found, bool truncated, double short_px, double long_px, int tmax_px) noexcept {
  return !region_compact(found, truncated, short_px, long_px) || short_px < (1.0 - kBarAgree) * tmax_px;
}
inline bool bar_replaces(const Bar& b, bool found, bool truncated, double short_px, double long_px,
                         bool plain_ground) noexcept {
  if (!b.accepted) return false;
  const double len = static_cast<double>(b.x1 - b.x0 + 1), th = b.thickness_px;
  if (region_compact(found, truncated, short_px, long_px))
    return b.clean_ends && short_px < (1.0 - kBarAgree) * th;
  if (!found || truncated) return true;
  if (len < kBarFragment * long_px) return false;
  if (short_px > (1.0 + kBarAgree) * th)
    return (short_px >= kBarThicker * th && long_px >= kBarLonger * len) ||
           (!plain_ground && long_px >= kBarLeakLonger * len && long_px <= kBarLeakLongest * len);
  if (short_px < (1.0 - kBarAgree) * th) return true;
  return plain_ground && len > long_px;
}

}  // namespace cvs::detail
