#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <vector>

#include "cvs/vision.hpp"
#include "synthetic.hpp"

// ---- allocation counting: every malloc/new in this executable, the static core included ------
static long g_allocs = 0;
extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __wrap_malloc(std::size_t n) { ++g_allocs; return __real_malloc(n); }
void* __wrap_calloc(std::size_t a, std::size_t b) { ++g_allocs; return __real_calloc(a, b); }
void* __wrap_realloc(void* p, std::size_t n) { ++g_allocs; return __real_realloc(p, n); }
}
void* operator new(std::size_t n) { ++g_allocs; if (void* p = std::malloc(n)) return p; throw std::bad_alloc(); }
void* operator new[](std::size_t n) { ++g_allocs; if (void* p = std::malloc(n)) return p; throw std::bad_alloc(); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { ++g_allocs; return std::malloc(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { ++g_allocs; return std::malloc(n); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

struct Portable {
  std::vector<std::uint8_t> arena;
  cvs::PortableVision v;
  explicit Portable(int w = 640, int h = 480, cvs::VisionConfig cfg = {}, int runs = 0) {
    cvs::CameraModel cam{w, h, 554.3f * w / 640.f, 554.3f * w / 640.f, (w - 1) / 2.f, (h - 1) / 2.f};
    if (runs == 0) runs = cvs::PortableVision::default_max_runs(w, h);
    arena.resize(cvs::PortableVision::required_bytes(w, h, runs));
    REQUIRE(v.init(cam, cfg, w, h, runs, arena.data(), arena.size()) == cvs::Status::Ok);
  }
};

cvs::ImageView packed(const std::vector<std::uint8_t>& img, int w, int h) {
  return cvs::ImageView::packed(img.data(), w, h);
}

}  // namespace

TEST_CASE("sizes of known rectangles and ellipses in pixels and metres") {
  Portable p;
  struct Case { double l, s, a; bool ell; };
  const Case cases[] = {{200, 60, 0.0, false}, {300, 25, 0.0, false}, {150, 80, 0.5, false},
                        {120, 120, 0.0, true}, {90, 40, 1.2, true},   {30, 18, 0.0, false}};
  for (const Case& c : cases) {
    cvs_test::Scene s;
    s.long_px = c.l; s.short_px = c.s; s.angle_rad = c.a; s.ellipse = c.ell;
    const auto img = cvs_test::render(s);
    const cvs::Measurement m = p.v.measure(packed(img, s.w, s.h), 0.4f, nullptr);
    CAPTURE(c.l); CAPTURE(c.s); CAPTURE(c.a);
    REQUIRE(m.found);
    CHECK(m.seed_source == cvs::SeedSource::Laser);
    CHECK(m.long_px == doctest::Approx(c.l).epsilon(0.02));
    CHECK(m.short_px == doctest::Approx(c.s).epsilon(0.04));
    CHECK(m.long_m == doctest::Approx(c.l * 0.4 / 554.3).epsilon(0.02));
    CHECK(m.short_px <= m.long_px);
    CHECK(m.short_m <= m.long_m * 1.2f);  // the round-object depth factor may lift S a little
    if (!c.ell || c.l != c.s) {
      const double da = std::remainder(m.angle_rad - c.a, M_PI);
      CHECK(std::fabs(da) < 0.03);
    }
    CHECK_FALSE(m.truncated);
  }
}

TEST_CASE("the per-frame call allocates nothing") {
  Portable p;
  cvs_test::Scene s;
  const auto img = cvs_test::render(s);
  const cvs::ImageView v = packed(img, s.w, s.h);
  (void)p.v.measure(v, 0.3f, nullptr);
  const long before = g_allocs;
  for (int i = 0; i < 5; ++i) REQUIRE(p.v.measure(v, 0.3f, nullptr).found);
  CHECK(g_allocs == before);
}

TEST_CASE("strided views measure exactly like packed frames") {
  Portable p;
  cvs_test::Scene s;
  s.angle_rad = 0.3;
  const auto img = cvs_test::render(s);
  const cvs::Measurement a = p.v.measure(packed(img, s.w, s.h), 0.3f, nullptr);
  // the same pixels as RGBX (pixel stride 4) with reversed channel order (channel stride -1)
  std::vector<std::uint8_t> rgbx(static_cast<std::size_t>(s.w) * s.h * 4 + 16);
  for (int i = 0; i < s.w * s.h; ++i) {
    rgbx[4 * i + 0] = img[3 * i + 2];
    rgbx[4 * i + 1] = img[3 * i + 1];
    rgbx[4 * i + 2] = img[3 * i + 0];
    rgbx[4 * i + 3] = 7;
  }
  cvs::ImageView v{rgbx.data() + 2, s.w, s.h, 4 * s.w, 4, -1};
  const cvs::Measurement b = p.v.measure(v, 0.3f, nullptr);
  REQUIRE(b.found);
  CHECK(a.short_px == b.short_px);
  CHECK(a.long_px == b.long_px);
  CHECK(a.angle_rad == b.angle_rad);
  CHECK(a.area_px == b.area_px);
}

#if defined(CVS_HAVE_OPENCV)
TEST_CASE("portable and opencv backends agree (each is the other's oracle)") {
  Portable p;
  cvs::CameraModel cam{640, 480, 554.3f, 554.3f, 319.5f, 239.5f};
  std::unique_ptr<cvs::VisionEngine> cv(cvs::make_opencv_vision(cam, cvs::VisionConfig{}));
  REQUIRE(cv);
  std::vector<std::uint8_t> ma(640 * 480), mb(640 * 480);
  for (unsigned seed = 1; seed <= 6; ++seed) {
    cvs_test::Scene s;
    s.seed = seed;
    s.long_px = 60 + 40 * seed; s.short_px = 14 + 9 * seed; s.angle_rad = 0.4 * seed;
    s.ellipse = seed % 2;
    s.horizon = 0.55;
    s.noise = 1.0 + seed;
    const auto img = cvs_test::render(s);
    const cvs::Measurement a = p.v.measure(packed(img, 640, 480), 0.35f, nullptr);
    const cvs::Measurement b = cv->measure(packed(img, 640, 480), 0.35f, nullptr);
    CAPTURE(seed);
    REQUIRE(a.found == b.found);
    CHECK(a.edge_threshold == doctest::Approx(b.edge_threshold).epsilon(1e-5));
    CHECK(a.area_px == b.area_px);
    // same mask, same binning of the profiles, same corrections
    CHECK(std::fabs(a.long_px - b.long_px) < 1e-3);
    CHECK(std::fabs(a.short_px - b.short_px) < 1e-3);
    CHECK(a.angle_rad == doctest::Approx(b.angle_rad).epsilon(1e-4));
    REQUIRE(p.v.target_mask(ma.data(), 640, 480, 640));
    REQUIRE(cv->target_mask(mb.data(), 640, 480, 640));
    CHECK(std::memcmp(ma.data(), mb.data(), ma.size()) == 0);
  }
}

TEST_CASE("a square target: both backends orient it alike (its moments leave the angle open)") {
  Portable p;
  cvs::CameraModel cam{640, 480, 554.3f, 554.3f, 319.5f, 239.5f};
  std::unique_ptr<cvs::VisionEngine> cv(cvs::make_opencv_vision(cam, cvs::VisionConfig{}));
  REQUIRE(cv);
  for (double side : {40.0, 60.0, 80.0}) {
    cvs_test::Scene s;
    s.long_px = s.short_px = side;
    s.cx = 319.5; s.cy = 249.5; s.laser_x = 319.5; s.laser_y = 249.5;  // square on the pixel grid,
    s.noise = 0.0;                                                       // spot at its centre: symmetric
    const auto img = cvs_test::render(s);
    const cvs::Measurement a = p.v.measure(packed(img, 640, 480), 0.35f, nullptr);
    const cvs::Measurement b = cv->measure(packed(img, 640, 480), 0.35f, nullptr);
    CAPTURE(side);
    REQUIRE(a.found);
    REQUIRE(b.found);
    CHECK(a.angle_rad == doctest::Approx(b.angle_rad).epsilon(1e-4));
    CHECK(std::fabs(a.long_px - b.long_px) < 1e-3);
    CHECK(std::fabs(a.short_px - b.short_px) < 1e-3);
    CHECK(a.short_px == doctest::Approx(side).epsilon(0.03));
  }
}
#endif

TEST_CASE("bad input gives a status or a reason, never a crash") {
  Portable p(320, 240);
  cvs_test::Scene s;
  const auto img = cvs_test::render(s);  // 640x480: larger than the 320x240 workspace
  CHECK(p.v.measure(packed(img, 640, 480), 0.3f, nullptr).reason == cvs::Reason::FrameTooLarge);
  CHECK(p.v.measure(cvs::ImageView{}, 0.3f, nullptr).reason == cvs::Reason::InvalidFrame);
  const cvs::ImageView small = packed(img, 320, 240);  // the top-left quarter (a valid view)
  CHECK(p.v.measure(small, NAN, nullptr).reason == cvs::Reason::InvalidDistance);
  CHECK(p.v.measure(small, -0.3f, nullptr).reason == cvs::Reason::InvalidDistance);
  CHECK(p.v.measure(small, 0.0f, nullptr).reason == cvs::Reason::InvalidDistance);
  CHECK(p.v.measure(small, 40.0f, nullptr).reason == cvs::Reason::InvalidDistance);
  CHECK_FALSE(p.v.measure(small, 40.0f, nullptr).found);
}

TEST_CASE("set-up rejects bad workspaces and configurations") {
  cvs::PortableVision v;
  cvs::CameraModel cam;
  std::vector<std::uint8_t> arena(1024);
  CHECK(v.init(cam, cvs::VisionConfig{}, 640, 480, 4096, arena.data(), arena.size()) == cvs::Status::NoMemory);
  cvs::VisionConfig bad;
  bad.distance_min_m = 2.0f;
  bad.distance_max_m = 1.0f;
  CHECK(v.init(cam, bad, 64, 64, 4096, arena.data(), arena.size()) == cvs::Status::InvalidArgument);
  cam.fx = -1.0f;
  CHECK(v.init(cam, cvs::VisionConfig{}, 64, 64, 4096, arena.data(), arena.size()) == cvs::Status::InvalidArgument);
  // not initialised: measure reports it
  std::vector<std::uint8_t> img(64 * 64 * 3, 100);
  CHECK(v.measure(cvs::ImageView::packed(img.data(), 64, 64), 0.3f, nullptr).reason == cvs::Reason::NotInitialised);
}

TEST_CASE("run capacity exhausted by extreme texture is reported as too complex") {
  Portable p(320, 240, cvs::VisionConfig{}, 64);
  std::vector<std::uint8_t> img(320 * 240 * 3);
  std::mt19937 rng(3);
  for (auto& b : img) b = static_cast<std::uint8_t>(rng() & 0xff);
  cvs::VisionConfig cfg;
  const cvs::Measurement m = p.v.measure(cvs::ImageView::packed(img.data(), 320, 240), 0.3f, nullptr);
  CHECK_FALSE(m.found);
  CHECK(m.reason == cvs::Reason::TooComplex);
}

TEST_CASE("the seed: laser spot, else aim point, else centre; a miss picks the nearest region") {
  Portable p;
  cvs_test::Scene s;
  s.cx = 200; s.cy = 200; s.long_px = 120; s.short_px = 50;
  s.laser_x = 205; s.laser_y = 195;
  auto img = cvs_test::render(s);
  cvs::Measurement m = p.v.measure(packed(img, s.w, s.h), 0.3f, nullptr);
  REQUIRE(m.found);
  CHECK(m.seed_source == cvs::SeedSource::Laser);
  CHECK(m.seed_x == doctest::Approx(205).epsilon(0.01));
  CHECK(m.seed_y == doctest::Approx(195).epsilon(0.01));
  s.laser = false;
  img = cvs_test::render(s);
  m = p.v.measure(packed(img, s.w, s.h), 0.3f, nullptr);
  CHECK_FALSE(m.found);  // the centre (319.5, 239.5) is far from the object
  const cvs::AimPoint aim{190, 205};
  m = p.v.measure(packed(img, s.w, s.h), 0.3f, &aim);
  CHECK(m.found);
  CHECK(m.seed_source == cvs::SeedSource::Aim);
  const cvs::AimPoint near{200, 240};  // 15 px below the object's lower edge
  m = p.v.measure(packed(img, s.w, s.h), 0.3f, &near);
  CHECK(m.found);
  CHECK(m.long_px == doctest::Approx(120).epsilon(0.03));
}

TEST_CASE("a red object is not mistaken for the laser spot") {
  Portable p;
  cvs_test::Scene s;
  s.obj[0] = 30; s.obj[1] = 40; s.obj[2] = 210;  // red object, no spot
  s.laser = false;
  s.cx = 330; s.cy = 250;
  const auto img = cvs_test::render(s);
  const cvs::Measurement m = p.v.measure(packed(img, s.w, s.h), 0.3f, nullptr);
  CHECK(m.seed_source == cvs::SeedSource::Centre);
  CHECK(m.found);
}

namespace {
// a spot as a camera sees it: a core bloomed white, a halo of saturated red
void paint_spot(std::vector<std::uint8_t>& img, int w, double sx, double sy) {
  for (int y = static_cast<int>(sy) - 8; y <= static_cast<int>(sy) + 8; ++y)
    for (int x = static_cast<int>(sx) - 8; x <= static_cast<int>(sx) + 8; ++x) {
      const double r = std::hypot(x - sx, y - sy);
      std::uint8_t* p = &img[(static_cast<std::size_t>(y) * w + x) * 3];
      if (r <= 3.0) { p[0] = p[1] = p[2] = 255; }
      else if (r <= 6.0) { p[0] = 150; p[1] = 160; p[2] = 255; }
    }
}
}  // namespace

TEST_CASE("the spot on a red object: the compact saturated blob, not a highlight along it") {
  Portable p;
  cvs_test::Scene s;
  s.obj[0] = 30; s.obj[1] = 40; s.obj[2] = 210;  // a red object: redder than the spot's halo over its whole face
  s.laser = false;
  s.cx = 330; s.cy = 250;
  auto img = cvs_test::render(s);
  auto with_spot = img;
  paint_spot(with_spot, s.w, 350.3, 244.6);
  cvs::Measurement m = p.v.measure(packed(with_spot, s.w, s.h), 0.3f, nullptr);
  CHECK(m.seed_source == cvs::SeedSource::Laser);
  CHECK(m.seed_x == doctest::Approx(350.3).epsilon(0.003));
  CHECK(m.seed_y == doctest::Approx(244.6).epsilon(0.004));
  CHECK(m.found);
  // a white highlight along the object, 4 px high and 120 px long: bright, saturated, but not
  // isolated in every direction
  for (int y = 236; y < 240; ++y)
    for (int x = 270; x < 390; ++x)
      for (int c = 0; c < 3; ++c) img[(static_cast<std::size_t>(y) * s.w + x) * 3 + c] = 255;
  m = p.v.measure(packed(img, s.w, s.h), 0.3f, nullptr);
  CHECK(m.seed_source == cvs::SeedSource::Centre);
  // a white glint without the red rim, on a green object and no laser in the frame: no spot
  cvs_test::Scene g;
  g.laser = false;
  auto glint = cvs_test::render(g);
  for (int y = 230; y <= 236; ++y)
    for (int x = 290; x <= 296; ++x)
      if ((x - 293) * (x - 293) + (y - 233) * (y - 233) <= 9)
        for (int c = 0; c < 3; ++c) glint[(static_cast<std::size_t>(y) * g.w + x) * 3 + c] = 255;
  m = p.v.measure(packed(glint, g.w, g.h), 0.3f, nullptr);
  CHECK(m.seed_source == cvs::SeedSource::Centre);
}

TEST_CASE("the spot on a white label: a red cap beside it is redder but not the spot") {
  Portable p;
  cvs_test::Scene s;
  s.obj[0] = s.obj[1] = s.obj[2] = 190;  // a light grey label
  s.laser = false;
  s.cx = 320; s.cy = 240; s.long_px = 160; s.short_px = 90; s.angle_rad = M_PI / 2;
  auto img = cvs_test::render(s);
  // a red cap 30 x 16 px beside the label (R 200, nowhere saturated; excess 160)
  for (int y = 300; y < 316; ++y)
    for (int x = 250; x < 280; ++x) {
      std::uint8_t* q = &img[(static_cast<std::size_t>(y) * s.w + x) * 3];
      q[0] = 40; q[1] = 40; q[2] = 200;
    }
  // the spot on the label: a core bloomed white, a halo whose G and B the label keeps high
  // (excess 80: half the cap's)
  const double sx = 322.4, sy = 231.7;
  for (int y = 220; y <= 244; ++y)
    for (int x = 310; x <= 334; ++x) {
      const double r = std::hypot(x - sx, y - sy);
      std::uint8_t* q = &img[(static_cast<std::size_t>(y) * s.w + x) * 3];
      if (r <= 3.0) { q[0] = q[1] = q[2] = 255; }
      else if (r <= 6.0) { q[0] = 170; q[1] = 175; q[2] = 255; }
    }
  const cvs::Measurement m = p.v.measure(packed(img, s.w, s.h), 0.3f, nullptr);
  CHECK(m.seed_source == cvs::SeedSource::Laser);
  CHECK(m.seed_x == doctest::Approx(sx).epsilon(0.01));
  CHECK(m.seed_y == doctest::Approx(sy).epsilon(0.01));
  // without the bloom (the cap alone is red in the window), the red cluster is still taken
  cvs_test::Scene c = s;
  auto cap_only = cvs_test::render(c);
  for (int y = 300; y < 316; ++y)
    for (int x = 250; x < 280; ++x) {
      std::uint8_t* q = &cap_only[(static_cast<std::size_t>(y) * s.w + x) * 3];
      q[0] = 40; q[1] = 40; q[2] = 200;
    }
  const cvs::Measurement mc = p.v.measure(packed(cap_only, s.w, s.h), 0.3f, nullptr);
  CHECK(mc.seed_source == cvs::SeedSource::Laser);
  CHECK(mc.seed_y > 299.0f);
}

namespace {
/// A pen lying on the table against the base of a box standing behind it: the pen is 12 px thick
/// and shaded top to bottom in steps of 15 grey levels per row (edge band through and through,
/// as a small cylinder's shading is), the box flat; the spot on the pen.
std::vector<std::uint8_t> pen_against_box(int w, int h, double spot_x, double spot_y) {
  cvs_test::Scene s;
  s.laser = false;
  s.cx = 390; s.cy = 250; s.long_px = 140; s.short_px = 60; s.angle_rad = M_PI / 2;  // x 360..420, y 180..320
  s.obj[0] = 160; s.obj[1] = 90; s.obj[2] = 60;
  s.horizon = 0.55;
  auto img = cvs_test::render(s);
  for (int y = 300; y < 312; ++y)
    for (int x = 200; x <= 361; ++x) {
      const std::uint8_t v = static_cast<std::uint8_t>(40 + 15 * (y - 300));
      std::uint8_t* q = &img[(static_cast<std::size_t>(y) * w + x) * 3];
      q[0] = q[1] = q[2] = v;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double r2 = (x - spot_x) * (x - spot_x) + (y - spot_y) * (y - spot_y);
      const double a = std::exp(-r2 / 8.0);
      if (a < 1e-3) continue;
      std::uint8_t* q = &img[(static_cast<std::size_t>(y) * w + x) * 3];
      const double red[3] = {30, 40, 255};
      for (int c = 0; c < 3; ++c) q[c] = static_cast<std::uint8_t>(std::lround(q[c] * (1 - a) + red[c] * a));
    }
  return img;
}
}  // namespace

TEST_CASE("the spot on a white marker: no brighter than its lit top, beside a glint along a red cap") {
  Portable p;
  cvs_test::Scene s;
  s.obj[0] = s.obj[1] = s.obj[2] = 215;  // a white marker's body
  s.laser = false;
  s.cx = 320; s.cy = 240; s.long_px = 200; s.short_px = 40; s.angle_rad = 0.0;
  auto img = cvs_test::render(s);
  auto px = [&](int x, int y) { return &img[(static_cast<std::size_t>(y) * s.w + x) * 3]; };
  // its lit top saturates white in a band along it (brighter than the spot's core)
  for (int y = 222; y < 228; ++y)
    for (int x = 222; x < 418; ++x) { std::uint8_t* q = px(x, y); q[0] = q[1] = q[2] = 255; }
  // a red cap at its left end (R 190: never saturated) with a glint along its edge that
  // saturates red: a line 2 px high and 40 px long
  for (int y = 222; y < 258; ++y)
    for (int x = 180; x < 222; ++x) { std::uint8_t* q = px(x, y); q[0] = 40; q[1] = 40; q[2] = 190; }
  for (int y = 224; y < 226; ++y)
    for (int x = 181; x < 221; ++x) { std::uint8_t* q = px(x, y); q[0] = 150; q[1] = 150; q[2] = 255; }
  // the spot near the body's lower edge: a core not quite white, a halo saturating red only
  const double sx = 330.4, sy = 250.6;
  for (int y = 242; y <= 259; ++y)
    for (int x = 322; x <= 339; ++x) {
      const double r = std::hypot(x - sx, y - sy);
      std::uint8_t* q = px(x, y);
      if (r <= 2.5) { q[0] = 225; q[1] = 250; q[2] = 255; }
      else if (r <= 5.5) { q[0] = 180; q[1] = 200; q[2] = 255; }
    }
  const cvs::Measurement m = p.v.measure(packed(img, s.w, s.h), 0.3f, nullptr);
  CHECK(m.seed_source == cvs::SeedSource::Laser);
  CHECK(m.seed_x == doctest::Approx(sx).epsilon(0.01));
  CHECK(m.seed_y == doctest::Approx(sy).epsilon(0.01));
  // the glint alone is a line, not a spot (and the cap, red over more pixels than a spot has, is a
  // red object): no spot, the seed falls back to the image centre
  for (int y = 242; y <= 259; ++y)
    for (int x = 322; x <= 339; ++x) {
      std::uint8_t* q = px(x, y);
      if (y >= 258 || std::hypot(x - sx, y - sy) <= 5.5) { q[0] = q[1] = q[2] = 215; }
    }
  const cvs::Measurement mg = p.v.measure(packed(img, s.w, s.h), 0.3f, nullptr);
  CHECK(mg.seed_source == cvs::SeedSource::Centre);
}

TEST_CASE("a faceless spot on a thin part of a region: the part, split from what is thicker") {
  const int w = 640, h = 480;
  const auto img = pen_against_box(w, h, 270.0, 305.5);
  Portable p;
  const cvs::Measurement m = p.v.measure(packed(img, w, h), 0.3f, nullptr);
  REQUIRE(m.found);
  CHECK(m.seed_source == cvs::SeedSource::Laser);
  CHECK(m.long_px == doctest::Approx(160.0).epsilon(0.04));  // the pen, x 200 .. 361, less the junction
  CHECK(m.short_px == doctest::Approx(12.0).epsilon(0.2));
  // without the parts stage (and the split with it): the pen and the box
  cvs::VisionConfig joined;
  joined.part_grouping = false;
  Portable q(w, h, joined);
  const cvs::Measurement mj = q.v.measure(packed(img, w, h), 0.3f, nullptr);
  REQUIRE(mj.found);
  CHECK(mj.long_px > 200.0f);
  // the spot on the box: it has a face there, the region is measured whole as before
  const auto on_box = pen_against_box(w, h, 390.0, 230.0);
  const cvs::Measurement mb = p.v.measure(packed(on_box, w, h), 0.3f, nullptr);
  REQUIRE(mb.found);
  CHECK(mb.long_px > 130.0f);
#if defined(CVS_HAVE_OPENCV)
  cvs::CameraModel cam{w, h, 554.3f, 554.3f, (w - 1) / 2.f, (h - 1) / 2.f};
  std::unique_ptr<cvs::VisionEngine> cv(cvs::make_opencv_vision(cam, cvs::VisionConfig{}));
  REQUIRE(cv);
  const cvs::Measurement mo = cv->measure(packed(img, w, h), 0.3f, nullptr);
  REQUIRE(mo.found);
  CHECK(std::fabs(mo.long_px - m.long_px) < 1e-3);
  CHECK(std::fabs(mo.short_px - m.short_px) < 1e-3);
  std::vector<std::uint8_t> ma(static_cast<std::size_t>(w) * h), mk(static_cast<std::size_t>(w) * h);
  REQUIRE(p.v.measure(packed(img, w, h), 0.3f, nullptr).found);  // (the last frame it measured was on_box)
  REQUIRE(p.v.target_mask(ma.data(), w, h, w));
  REQUIRE(cv->target_mask(mk.data(), w, h, w));
  CHECK(std::memcmp(ma.data(), mk.data(), ma.size()) == 0);
#endif
}

TEST_CASE("an object cut by the frame border is flagged truncated") {
  Portable p;
  cvs_test::Scene s;
  s.cy = 100; s.long_px = 300; s.short_px = 60; s.angle_rad = M_PI / 2;  // spans y = -50 ... 250
  s.laser_y = 150; s.laser_x = 319.5;
  const auto img = cvs_test::render(s);
  const cvs::Measurement m = p.v.measure(packed(img, s.w, s.h), 0.3f, nullptr);
  REQUIRE(m.found);
  CAPTURE(m.area_px); CAPTURE(m.long_px); CAPTURE(m.short_px); CAPTURE(m.centroid_y);
  CHECK(m.truncated);
  CHECK(m.long_px < 260);
}
