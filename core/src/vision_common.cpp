// Pieces shared by both backends: configuration checks, laser spot, pinhole metric size.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>

#include "cvs/vision.hpp"
#include "parts.hpp"

namespace cvs {

Status VisionConfig::validate() const noexcept {
  if (!(edge_threshold_min >= 1.0f && edge_threshold_min <= 2000.0f)) return Status::InvalidArgument;
  if (!(edge_noise_factor >= 0.0f && edge_noise_factor <= 50.0f)) return Status::InvalidArgument;
  if (close_radius_px < 0 || close_radius_px > 8 || open_radius_px < 0 || open_radius_px > 8)
    return Status::InvalidArgument;
  if (min_region_px < 1) return Status::InvalidArgument;
  if (!(max_region_fraction > 0.0f && max_region_fraction <= 1.0f)) return Status::InvalidArgument;
  if (!(cut_object_max_fraction >= 0.0f && cut_object_max_fraction <= 1.0f)) return Status::InvalidArgument;
  if (!(extent_profile_fraction >= 0.0f && extent_profile_fraction < 1.0f)) return Status::InvalidArgument;
  if (!(round_sag_fraction >= 0.0f && round_sag_fraction <= 2.0f)) return Status::InvalidArgument;
  if (!(shadow_min_ratio > 0.0f && shadow_min_ratio < shadow_max_ratio && shadow_max_ratio < 1.0f))
    return Status::InvalidArgument;
  if (!(part_min_solidity >= 0.0f && part_min_solidity <= 1.0f)) return Status::InvalidArgument;
  if (!(shadow_chroma_tolerance >= 0.0f && shadow_chroma_tolerance <= 0.5f)) return Status::InvalidArgument;
  if (!(seed_search_radius >= 0.0f && seed_search_radius <= 1.0f)) return Status::InvalidArgument;
  if (laser_min_excess < 1 || laser_max_pixels < 1) return Status::InvalidArgument;
  if (!(laser_search_fraction > 0.0f && laser_search_fraction <= 1.0f)) return Status::InvalidArgument;
  if (!(distance_min_m > 0.0f && distance_min_m < distance_max_m && std::isfinite(distance_max_m)))
    return Status::InvalidArgument;
  if (!(camera_height_m >= 0.0f && camera_height_m <= 2.0f)) return Status::InvalidArgument;
  if (!(base_check_ratio > 1.0f && base_check_ratio <= 10.0f)) return Status::InvalidArgument;
  for (float o : {ranger_x_m, ranger_y_m, ranger_z_m})
    if (!(std::fabs(o) <= 0.5f)) return Status::InvalidArgument;  // also rejects NaN
  return Status::Ok;
}

float extent_to_metres(const CameraModel& cam, float extent_px, float ux, float uy, float distance_m) noexcept {
  // A segment of extent_px pixels along (ux, uy) on a fronto-parallel plane at depth D spans
  // D * |(dx/fx, dy/fy)| metres.
  const float a = ux / cam.fx;
  const float b = uy / cam.fy;
  return extent_px * distance_m * std::sqrt(a * a + b * b);
}

namespace {
/// The laser spot as the camera sees it whatever it falls on: its core saturates red (and often
/// green and blue: it blooms white), and it is small. A pixel of the window, on every second row
/// and column, with R >= kSpotSaturated whose brightness (B + G + R) exceeds that of all eight
/// points of a ring kSpotRingPx around it by at least kSpotContrast is a compact blob; the one
/// that exceeds its ring the most is the spot, its centre the centroid of the saturated pixels
/// within 12 px that are at least half as much brighter than that ring. It must have a red rim:
/// at least kSpotMinRed pixels within 12 px that pass the spot's red test (laser_min_red,
/// laser_min_excess), so that a white glint on a blue cup is no spot. A highlight along a can or
/// a bright stripe of texture is not isolated in every direction; a white cell of a tablecloth is
/// wider than the ring.
constexpr int kSpotSaturated = 250;
constexpr int kSpotRingPx = 10;
constexpr int kSpotContrast = 120;
constexpr int kSpotMinRed = 4;

/// The spot as an isolated compact cluster of pixels that pass the spot's red test (laser_min_red,
/// laser_min_excess) with their red saturated (R >= kSpotSaturated): the rim of a red laser's
/// spot, on a white marker or label as on anything else, where G and B stay below R. Of the
/// window's such pixels on every other row and column (`sat`, gathered by find_bright_blob's scan,
/// which looks at every pixel whose red saturates; none found when there are more than
/// kSpotSatMax: a red surface saturating over an area), the one with the most others within
/// kSpotSatRadiusPx is the spot's when the ring out to twice that radius holds at most a quarter
/// as many (a glint along a red cap's edge is a line: its ring holds as many as its disc); the
/// centre is the centroid of the full-resolution pixels within the radius.
constexpr int kSpotSatRadiusPx = 12;
constexpr int kSpotSatMax = 256;
/// Whether pixel p passes the spot's red test with its red saturated.
inline bool red_saturated(const std::uint8_t* p, std::ptrdiff_t cs, const VisionConfig& cfg) {
  const int r = p[2 * cs];
  return r >= kSpotSaturated && r >= cfg.laser_min_red && r - std::max<int>(p[0], p[cs]) >= cfg.laser_min_excess;
}

struct SatCandidates {
  struct Pt { std::int16_t x, y; } pt[kSpotSatMax];
  int n = 0;
  bool overflow = false;
};
LaserSpot find_bright_blob(const ImageView& f, const VisionConfig& cfg, int x0, int x1, int y0, int y1,
                           SatCandidates* sat = nullptr) noexcept {
  LaserSpot spot{false, 0.0f, 0.0f, 0};
  const std::ptrdiff_t cs = f.channel_stride;
  auto lum = [&](int x, int y) {
    const std::uint8_t* p = f.pixel(x, y);
    return static_cast<int>(p[0]) + p[cs] + p[2 * cs];
  };
  static constexpr int kRing[8][2] = {{10, 0}, {7, 7}, {0, 10}, {-7, 7}, {-10, 0}, {-7, -7}, {0, -10}, {7, -7}};
  static_assert(kSpotRingPx == 10, "kRing holds the ring of radius kSpotRingPx");
  const int xa = std::max(x0, kSpotRingPx), xb = std::min(x1, f.width - 1 - kSpotRingPx);
  const int ya = std::max(y0, kSpotRingPx), yb = std::min(y1, f.height - 1 - kSpotRingPx);
  int best = -1, bx = 0, by = 0, ring_at_best = 0;
  for (int y = ya; y <= yb; y += 2) {
    for (int x = xa; x <= xb; x += 2) {
      if (f.pixel(x, y)[2 * cs] < kSpotSaturated) continue;
      if (sat != nullptr && red_saturated(f.pixel(x, y), cs, cfg)) {
        if (sat->n < kSpotSatMax) sat->pt[sat->n++] = SatCandidates::Pt{static_cast<std::int16_t>(x), static_cast<std::int16_t>(y)};
        else sat->overflow = true;
      }
      const int l = lum(x, y);
      int ring = 0;
      for (const auto& d : kRing) ring = std::max(ring, lum(x + d[0], y + d[1]));
      if (l - ring > best) { best = l - ring; bx = x; by = y; ring_at_best = ring; }
    }
  }
  if (best < kSpotContrast) return spot;
  constexpr int kRadius = 12;
  const int cut = ring_at_best + best / 2;
  double sx = 0.0, sy = 0.0;
  int n = 0, n_red = 0;
  for (int y = std::max(0, by - kRadius); y <= std::min(f.height - 1, by + kRadius); ++y)
    for (int x = std::max(0, bx - kRadius); x <= std::min(f.width - 1, bx + kRadius); ++x) {
      const std::uint8_t* p = f.pixel(x, y);
      const int r = p[2 * cs], gb = std::max<int>(p[0], p[cs]);
      if (r >= cfg.laser_min_red && r - gb >= cfg.laser_min_excess) ++n_red;
      if (r < kSpotSaturated || lum(x, y) < cut) continue;
      sx += x;
      sy += y;
      ++n;
    }
  if (n == 0 || n_red < kSpotMinRed) return spot;  // (n > 0: the peak pixel itself qualifies)
  spot.found = true;
  spot.x = static_cast<float>(sx / n);
  spot.y = static_cast<float>(sy / n);
  spot.pixels = n;
  return spot;
}

LaserSpot find_saturated_cluster(const ImageView& f, const VisionConfig& cfg, const SatCandidates& sat) noexcept {
  LaserSpot spot{false, 0.0f, 0.0f, 0};
  const std::ptrdiff_t cs = f.channel_stride;
  const SatCandidates::Pt* cand = sat.pt;
  const int n_cand = sat.n;
  if (sat.overflow || n_cand < 1) return spot;
  constexpr int r1 = kSpotSatRadiusPx * kSpotSatRadiusPx, r2 = 4 * r1;
  int best = -1, bi = -1;
  // (the candidates come in raster order: those within 2 radii of i's row are a run around it)
  int lo = 0;
  for (int i = 0; i < n_cand; ++i) {
    while (cand[lo].y < cand[i].y - 2 * kSpotSatRadiusPx) ++lo;
    int disc = 0, ring = 0;
    for (int j = lo; j < n_cand && cand[j].y <= cand[i].y + 2 * kSpotSatRadiusPx; ++j) {
      const int dx = cand[j].x - cand[i].x, dy = cand[j].y - cand[i].y, d2 = dx * dx + dy * dy;
      if (d2 <= r1) ++disc;
      else if (d2 <= r2) ++ring;
    }
    if (4 * ring <= disc && disc > best) { best = disc; bi = i; }
  }
  if (bi < 0) return spot;
  const int mx = cand[bi].x, my = cand[bi].y;
  double sx = 0.0, sy = 0.0;
  int n = 0;
  for (int y = std::max(0, my - kSpotSatRadiusPx); y <= std::min(f.height - 1, my + kSpotSatRadiusPx); ++y)
    for (int x = std::max(0, mx - kSpotSatRadiusPx); x <= std::min(f.width - 1, mx + kSpotSatRadiusPx); ++x) {
      if ((x - mx) * (x - mx) + (y - my) * (y - my) > r1) continue;
      if (!red_saturated(f.pixel(x, y), cs, cfg)) continue;
      sx += x;
      sy += y;
      ++n;
    }
  if (n < kSpotMinRed) return spot;
  spot.found = true;
  spot.x = static_cast<float>(sx / n);
  spot.y = static_cast<float>(sy / n);
  spot.pixels = n;
  return spot;
}
}  // namespace

LaserSpot find_laser_spot(const ImageView& f, const VisionConfig& cfg, float around_x, float around_y) noexcept {
  // The spot is the reddest thing in the window: a small cluster whose excess R - max(G, B) is
  // near the window's maximum. A red object (a can, a red-and-white tablecloth) raises the excess
  // over a large area instead, or outdoes the spot's: then the spot is the brightest compact blob
  // with its red saturated (find_bright_blob), else the isolated cluster of red pixels whose red
  // saturates (find_saturated_cluster: the spot on a white surface beside a glossy red cap, on a
  // wooden table whose red passes the red test), and when there is neither it is not found (the
  // seed falls back).
  LaserSpot spot{false, 0.0f, 0.0f, 0};
  if (!cfg.laser_enabled) return spot;
  const int half_w = static_cast<int>(0.5f * cfg.laser_search_fraction * static_cast<float>(f.width));
  const int half_h = static_cast<int>(0.5f * cfg.laser_search_fraction * static_cast<float>(f.height));
  auto clampi = [](int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); };
  const int x0 = clampi(static_cast<int>(around_x) - half_w, 0, f.width - 1);
  const int x1 = clampi(static_cast<int>(around_x) + half_w, 0, f.width - 1);
  const int y0 = clampi(static_cast<int>(around_y) - half_h, 0, f.height - 1);
  const int y1 = clampi(static_cast<int>(around_y) + half_h, 0, f.height - 1);
  const int min_red = cfg.laser_min_red;
  const int min_excess = cfg.laser_min_excess;
  const std::ptrdiff_t cs = f.channel_stride;
  auto excess_at = [&](const std::uint8_t* p) {
    const int b = p[0], g = p[cs], r = p[2 * cs];
    return r >= min_red ? r - (g > b ? g : b) : -1;
  };
  // pass 1, every other pixel of every other row: histogram of the excess and its maximum
  std::uint32_t hist[256] = {};
  int best = -1, bx = 0, by = 0;
  for (int y = y0; y <= y1; y += 2) {
    const std::uint8_t* p = f.pixel(x0, y);
    const std::ptrdiff_t step = 2 * f.pixel_stride;
    for (int x = x0; x <= x1; x += 2, p += step) {
      const int e = excess_at(p);
      if (e < min_excess) continue;
      ++hist[e];
      if (e > best) { best = e; bx = x; by = y; }
    }
  }
  // no bright blob either: the cluster of red pixels whose red saturates (gathered by the blob's
  // scan, which visits the saturated pixels anyway: counting them in the pass above cost every red
  // pixel of a wooden table)
  auto blob_or_saturated = [&]() {
    SatCandidates sat;
    const LaserSpot blob = find_bright_blob(f, cfg, x0, x1, y0, y1, &sat);
    return blob.found ? blob : find_saturated_cluster(f, cfg, sat);
  };
  if (best < min_excess) return blob_or_saturated();
  constexpr int kBand = 48;  // pixels within this much of the peak excess belong to the spot
  const int thr = best - kBand > min_excess ? best - kBand : min_excess;
  long near_peak = 0;
  for (int e = thr; e < 256; ++e) near_peak += hist[e];
  if (4 * near_peak > cfg.laser_max_pixels) return blob_or_saturated();  // a red object
  // pass 2, full resolution around the peak: weighted centroid
  constexpr int kRadius = 12;
  double sx = 0.0, sy = 0.0, sw = 0.0;
  int n = 0, n_red = 0, max_r = 0;
  for (int y = clampi(by - kRadius, 0, f.height - 1); y <= clampi(by + kRadius, 0, f.height - 1); ++y) {
    const int xa = clampi(bx - kRadius, 0, f.width - 1), xb = clampi(bx + kRadius, 0, f.width - 1);
    const std::uint8_t* p = f.pixel(xa, y);
    for (int x = xa; x <= xb; ++x, p += f.pixel_stride) {
      const int e = excess_at(p);
      if (e >= min_excess) ++n_red;
      if (p[2 * cs] > max_r) max_r = p[2 * cs];
      if (e < thr) continue;
      const double wgt = static_cast<double>(e - thr + 1);
      sx += wgt * x;
      sy += wgt * y;
      sw += wgt;
      ++n;
    }
  }
  if (n == 0) return spot;
  if (max_r < kSpotSaturated) {
    // Nothing near the reddest cluster saturates: it is the surface of a red object (a cap, a
    // label), not the spot, whose core saturates red on anything it falls on. The spot is then
    // where it blooms white (on a white label its red excess is small), or where red pixels
    // saturate in an isolated cluster; when neither is seen, the red cluster it is.
    const LaserSpot blob = blob_or_saturated();
    if (blob.found) return blob;
  }
  spot.found = true;
  spot.x = static_cast<float>(sx / sw);
  spot.y = static_cast<float>(sy / sw);
  spot.pixels = n_red;
  return spot;
}

float round_object_factor(const CameraModel& cam, const VisionConfig& cfg, float distance_m, float short_m,
                          float angle_rad, bool truncated, const OutlineProbe& p) noexcept {
  if (!cfg.round_depth_correction || truncated || !(short_m > 0.0f) || !(distance_m > 0.0f)) return 1.0f;
  // upright: the long axis within 30 degrees of the vertical
  if (std::fabs(std::fabs(angle_rad) - 1.5707963f) > 0.5236f) return 1.0f;
  if (p.bottom_centre_y < 0 || p.bottom_left_y < 0 || p.bottom_right_y < 0 || p.half_width < 4.0f) return 1.0f;
  // straight sides: not a ball (whose width shrinks towards its bottom)
  if (!(p.width_low >= 0.85f * p.width_mid)) return 1.0f;
  // the base must lie clearly below the horizon of a level camera
  const float below = p.bottom_centre_y - cam.cy;
  if (below < 12.0f) return 1.0f;
  // sag of the base arc at +-0.7 of the half width, against a cylinder's of radius S/2:
  // the arc point there lies r*(1 - sqrt(1 - 0.49)) = 0.286 r behind the front point
  const float r = 0.5f * short_m;
  const float sag_cyl = below * (0.2859f * r) / (distance_m + 0.2859f * r);
  const float sag = p.bottom_centre_y - 0.5f * (p.bottom_left_y + p.bottom_right_y);
  if (sag_cyl < 1.0f || sag < cfg.round_sag_fraction * sag_cyl) return 1.0f;
  // A cylinder of radius r whose front is at D has its axis at Z = D + r; its silhouette is the
  // pair of tangents from the camera, at half-angle asin(r / Z), so the pinhole width at D is
  // s0 = 2 D r / sqrt(Z^2 - r^2) = 2 D r / sqrt(D^2 + 2 D r). With q = s0 / (2 D):
  // r^2 - 2 D q^2 r - q^2 D^2 = 0, r = D q (q + sqrt(1 + q^2)), and S = 2 r = s0 (q + sqrt(1 + q^2)).
  const float q = short_m / (2.0f * distance_m);
  return q < 0.5f ? q + std::sqrt(1.0f + q * q) : 1.0f;
}

void profile_range(float* d, int nb, float fraction, bool cut_plateaus, int& lo, int& hi) noexcept {
  float acc = 0.0f, peak = 0.0f;
  for (int b = 0; b <= nb; ++b) { acc += d[b]; d[b] = acc; peak = peak > acc ? peak : acc; }
  const float thr = fraction * peak;
  lo = 0;
  hi = nb;
  while (lo < nb && d[lo] < thr) ++lo;
  while (hi > lo && d[hi] < thr) --hi;
  if (fraction <= 0.0f) return;
  if (!cut_plateaus) return;
  // A plateau: the bins before the profile first reaches half its peak, at least 4 of them and
  // 4 % of the span, low (mean <= 0.3 peak; a ball's flank averages 0.35) and flat (no bin above
  // 0.4 peak before the step).
  const int span = hi - lo + 1;
  const int min_width = span / 25 > 4 ? span / 25 : 4;
  auto cut = [&](int from, int step, int limit) -> int {  // returns the new end (from if no cut)
    int s = from;
    while (s != limit && d[s] < 0.5f * peak) s += step;
    const int width = (s - from) * step;
    if (width < min_width || s == limit) return from;
    float sum = 0.0f;
    for (int i = 0; i < width; ++i) sum += d[from + step * i];
    const float mean = sum / static_cast<float>(width);
    if (mean > 0.3f * peak) return from;
    // the object begins where the profile leaves the plateau level
    int c = s;
    while (c != from && d[c - step] > 1.6f * mean) c -= step;
    // flat: nothing on the plateau proper (up to c) rises above 0.4 of the peak
    const int pw = (c - from) * step;
    if (pw < min_width) return from;
    for (int i = 0; i < pw; ++i) if (d[from + step * i] > 0.4f * peak) return from;
    return c;
  };
  const int new_lo = cut(lo, +1, hi);
  const int new_hi = cut(hi, -1, new_lo);
  if (new_lo <= new_hi) { lo = new_lo; hi = new_hi; }
}

namespace {
constexpr double kMaxBand = 12.0;  ///< wider than this, outer minus inner extent is no edge band
}  // namespace

double edge_band(double outer, double inner, double other_outer, double other_inner) noexcept {
  constexpr double kDefaultBand = 4.0;
  const double d = outer - inner, e = other_outer - other_inner;
  if (d >= 0.0 && d <= kMaxBand) return d;
  if (e >= 0.0 && e <= kMaxBand) return e;
  return kDefaultBand;
}

namespace {
/// The extents [px] of the face given by its row spans along u and v = (-uy, ux): pixel-centre
/// extremes + one pixel. False when the face has no pixel.
bool face_extents(const std::int16_t* face_x0, const std::int16_t* face_x1, int h, double mx, double my, double ux,
                  double uy, double& fu, double& fv) noexcept {
  if (face_x0 == nullptr || face_x1 == nullptr) return false;
  const double vx = -uy, vy = ux;
  double u0 = 1e30, u1 = -1e30, v0 = 1e30, v1 = -1e30;
  for (int y = 0; y < h; ++y) {
    if (face_x0[y] > face_x1[y]) continue;
    for (int x : {static_cast<int>(face_x0[y]), static_cast<int>(face_x1[y])}) {
      const double pu = (x - mx) * ux + (y - my) * uy, pv = (x - mx) * vx + (y - my) * vy;
      u0 = pu < u0 ? pu : u0; u1 = pu > u1 ? pu : u1; v0 = pv < v0 ? pv : v0; v1 = pv > v1 ? pv : v1;
    }
  }
  if (u1 < u0) return false;
  fu = u1 - u0 + 1.0;
  fv = v1 - v0 + 1.0;
  return true;
}

double clamp_band(double band) noexcept { return band < 0.0 ? 0.0 : (band > kMaxBand ? kMaxBand : band); }
}  // namespace

double face_short_extent(const std::int16_t* face_x0, const std::int16_t* face_x1, int h, double mx, double my,
                         double ux, double uy, double long_px, double short_px, double band_v) noexcept {
  double fu, fv;
  if (!face_extents(face_x0, face_x1, h, mx, my, ux, uy, fu, fv)) return short_px;
  if (fu < 0.6 * long_px || fv < 0.5 * short_px) return short_px;
  const double s = fv + clamp_band(band_v);
  return s < short_px - 1.0 ? s : short_px;
}

double face_long_extent(const std::int16_t* face_x0, const std::int16_t* face_x1, int h, double mx, double my,
                        double ux, double uy, double long_px, double short_px, double band_u) noexcept {
  double fu, fv;
  if (!face_extents(face_x0, face_x1, h, mx, my, ux, uy, fu, fv)) return long_px;
  if (fu < 0.85 * long_px || fv < 0.5 * short_px) return long_px;
  const double l = fu + clamp_band(band_u);
  return l < long_px - 1.0 ? l : long_px;
}

bool looks_like_shadow(const VisionConfig& cfg, const float region[3], const float ground[3]) noexcept {
  const float lr = region[0] + region[1] + region[2];
  const float lg = ground[0] + ground[1] + ground[2];
  if (!(lg >= 30.0f) || !(lr > 0.0f)) return false;  // no light to take away
  const float k = lr / lg;
  if (k < cfg.shadow_min_ratio || k > cfg.shadow_max_ratio) return false;
  for (int c = 0; c < 3; ++c) {
    if (std::fabs(region[c] / lr - ground[c] / lg) > cfg.shadow_chroma_tolerance) return false;
  }
  return true;
}

float retry_threshold(const VisionConfig& cfg, float threshold, float face_gradient) noexcept {
  if (cfg.edge_noise_factor <= 0.0f) return 0.0f;  // a fixed threshold: no retry
  const float tmin = 0.5f * cfg.edge_threshold_min;
  float t = tmin;
  if (face_gradient >= 0.0f) {
    const float noise = cfg.edge_noise_factor * face_gradient;
    const float floor = std::max(tmin, 2.0f * face_gradient);
    t = std::max(floor, std::min(noise, 0.7f * threshold));
  }
  return t <= 0.75f * threshold ? t : 0.0f;
}

float checked_depth(const CameraModel& cam, const VisionConfig& cfg, float depth_m, int bottom_row, bool truncated,
                    bool& from_image) noexcept {
  from_image = false;
  if (!(cfg.camera_height_m > 0.0f) || truncated || bottom_row < 0) return depth_m;
  const float below = static_cast<float>(bottom_row) + 0.5f - cam.cy;  // the base's lower edge below the axis
  if (below < 4.0f) return depth_m;  // at the horizon: too far for the row to tell
  const float base = cam.fy * cfg.camera_height_m / below;
  if (!(base >= cfg.distance_min_m && base <= cfg.distance_max_m)) return depth_m;
  // Only a distance beyond the base is overruled: the ranger's first echo is the nearest surface
  // in its beam, so its misreads are long (the wall behind), and a region that holds only part of
  // the target (its label, not its base) has its lowest row higher up, which puts the "base"
  // further away than the target, never nearer.
  if (!(depth_m > cfg.base_check_ratio * base)) return depth_m;
  from_image = true;
  return base;
}

bool is_spot_only(const LaserSpot& spot, float long_px) noexcept {
  return spot.found && long_px <= 2.0f * laser_spot_radius(spot) + 6.0f;
}

bool is_spot_core(const LaserSpot& spot, float long_px) noexcept {
  // the disc of the spot's red pixels is 2 sqrt(pixels / pi) across; a region within half as much
  // again is that disc, enclosed by the edge ring of its own flank
  return spot.found && long_px <= 3.0f * std::sqrt(static_cast<float>(spot.pixels) / 3.14159265f);
}

bool retry_leaked(const LaserSpot& spot, const Measurement& first, const Measurement& retry, bool textured) noexcept {
  return textured && first.found && !first.truncated && !is_spot_core(spot, first.long_px) && retry.found &&
         retry.truncated;
}

bool faceless_retry_kept(const LaserSpot& spot, const Measurement& first, const Measurement& retry,
                         bool retry_face, bool first_face) noexcept {
  if (!retry.found || is_spot_only(spot, retry.long_px)) return false;
  if (first_face && !(static_cast<double>(retry.area_px) <
                      detail::kSmallFaceRetryShrink * static_cast<double>(first.area_px)))
    return false;
  if (retry_face) return true;
  return !retry.truncated && retry.area_px < first.area_px &&
         !detail::looks_several(retry.area_px, retry.short_px, retry.long_px);
}

float laser_spot_radius(const LaserSpot& spot) noexcept {
  if (!spot.found) return 0.0f;
  // The spot's outline (the steep flank of its bright core and halo) reaches about twice the
  // radius of its red pixels.
  const float r = 2.2f * std::sqrt(static_cast<float>(spot.pixels) / 3.14159265f) + 2.0f;
  return r < 12.0f ? r : 12.0f;
}

}  // namespace cvs
