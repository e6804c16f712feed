#include "cvs/distance.hpp"

#include <cmath>

namespace cvs {

namespace {
inline float tolerance(float x, float gap_m, float gap_fraction) {
  const float t = gap_fraction * x;
  return t > gap_m ? t : gap_m;
}
}  // namespace

DistanceConsensus distance_consensus(const float* readings, int n, float min_m, float max_m, int min_agree,
                                     float gap_m, float gap_fraction) noexcept {
  DistanceConsensus c;
  if (readings == nullptr || n <= 0) return c;
  if (n > 256) n = 256;
  float v[256];
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const float r = readings[i];
    if (r >= min_m && r <= max_m) v[m++] = r;  // also drops NaN
  }
  c.n_valid = m;
  if (m == 0) return c;
  for (int i = 1; i < m; ++i) {  // insertion sort: m is usually 10
    const float x = v[i];
    int j = i - 1;
    while (j >= 0 && v[j] > x) { v[j + 1] = v[j]; --j; }
    v[j + 1] = x;
  }
  const int need_fraction = (m + 4) / 5;
  const int need = min_agree > need_fraction ? min_agree : need_fraction;
  int best_a = -1, best_b = -1;       // the nearest qualifying cluster [a, b)
  int big_a = 0, big_b = 0;           // the largest one (the fallback)
  for (int a = 0; a < m;) {
    int b = a + 1;
    while (b < m && v[b] - v[b - 1] <= tolerance(v[b - 1], gap_m, gap_fraction)) ++b;
    if (best_a < 0 && b - a >= need) { best_a = a; best_b = b; }
    if (b - a > big_b - big_a) { big_a = a; big_b = b; }
    a = b;
  }
  if (best_a < 0) { best_a = big_a; best_b = big_b; }
  const int k = best_b - best_a;
  c.ok = best_a >= 0 && k >= 1;
  c.n_agree = k;
  c.distance_m = (k & 1) ? v[best_a + k / 2] : 0.5f * (v[best_a + k / 2 - 1] + v[best_a + k / 2]);
  return c;
}

bool agrees_with(const DistanceConsensus& c, float reading, float gap_m, float gap_fraction) noexcept {
  if (!c.ok || !(reading == reading)) return false;
  return std::fabs(reading - c.distance_m) <= 2.0f * tolerance(c.distance_m, gap_m, gap_fraction);
}

float range_to_depth(const CameraModel& cam, float ox_m, float oy_m, float oz_m, float range_m, float px,
                     float py) noexcept {
  const double xn = (static_cast<double>(px) - cam.cx) / cam.fx, yn = (static_cast<double>(py) - cam.cy) / cam.fy;
  const double ox = ox_m, oy = oy_m, oz = oz_m, r = range_m;
  const double a = xn * xn + yn * yn + 1.0;
  const double b = xn * ox + yn * oy + oz;  // half the linear coefficient, sign flipped
  const double disc = b * b - a * (ox * ox + oy * oy + oz * oz - r * r);
  if (!(disc >= 0.0) || !std::isfinite(disc)) return range_m;
  const double z = (b + std::sqrt(disc)) / a;
  return z > 0.0 && std::isfinite(z) ? static_cast<float>(z) : range_m;
}

}  // namespace cvs
