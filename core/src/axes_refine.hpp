// Orientation of a nearly square region, shared by both backends (internal header).
//
// The principal axes of the second moments are ill-defined when the two eigenvalues are close:
// a cup 8 x 9 cm or a cube tilts by ten degrees or more for a small cast shadow at one corner.
// Such a region is oriented instead by its minimum-area bounding rectangle over the row ends of
// the region (the run endpoints), which lines up with the straight sides of a box or a cylinder
// and is as good as any orientation for a ball.
#pragma once
#include <cmath>

namespace cvs::detail {

/// The covariance is nearly isotropic: smaller eigenvalue above half the larger (aspect < 1.41).
inline bool near_isotropic(double cxx, double cyy, double cxy) {
  const double m = 0.5 * (cxx + cyy);
  const double d = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
  return m - d > 0.5 * (m + d);
}

/// Angle of the long side of the minimum-area bounding rectangle of the points that
/// `each(fn)` passes to fn(x, y), searched within +-45 degrees of `theta0` (3 degree steps, then
/// 0.5 degree steps around the best).
template <class ForEach>
double min_area_direction(double theta0, double mx, double my, ForEach&& each) {
  // The search grid from theta0 brought into [-45, 45) degrees (the rectangle is the same a
  // quarter turn on; a square's moments leave theta0 to the eigen solver, which may answer 0 or
  // 90 degrees) and rounded to 1e-6 rad: both backends (whose moments agree to far better than
  // that) search the very same angles.
  constexpr double kQuarter = 0.5 * 3.14159265358979323846;
  theta0 -= kQuarter * std::floor(theta0 / kQuarter + 0.5);
  theta0 = std::nearbyint(theta0 * 1e6) * 1e-6;
  auto area = [&](double th, double& lu, double& lv) {
    const double ux = std::cos(th), uy = std::sin(th);
    double u0 = 1e30, u1 = -1e30, v0 = 1e30, v1 = -1e30;
    each([&](double x, double y) {
      const double pu = (x - mx) * ux + (y - my) * uy, pv = -(x - mx) * uy + (y - my) * ux;
      u0 = pu < u0 ? pu : u0; u1 = pu > u1 ? pu : u1; v0 = pv < v0 ? pv : v0; v1 = pv > v1 ? pv : v1;
    });
    lu = u1 - u0 + 1.0;
    lv = v1 - v0 + 1.0;
    return lu * lv;
  };
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  double best_t = 0.0, lu, lv;
  double best = area(theta0, lu, lv);
  auto scan = [&](double centre, double step_deg, int n) {  // centre: offset from theta0 [rad]
    for (int k = -n; k <= n; ++k) {
      if (k == 0) continue;
      const double t = centre + k * step_deg * kDeg;
      const double a = area(theta0 + t, lu, lv);
      if (a < best * (1.0 - 1e-9)) {  // clearly smaller: ties keep the earlier angle
        best = a;
        best_t = t;
      }
    }
  };
  scan(0.0, 3.0, 15);
  scan(best_t, 0.5, 5);
  double th = theta0 + best_t;
  area(th, lu, lv);
  if (lv > lu) th += 0.5 * 3.14159265358979323846;  // the long side is the u axis
  return th;
}

}  // namespace cvs::detail
