// Test images for the C++ tests: an anti-aliased rectangle or ellipse on a two-tone background.
#pragma once
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace cvs_test {

struct Scene {
  int w = 640, h = 480;
  double cx = 319.5, cy = 239.5;  // object centre [px]
  double long_px = 200, short_px = 60, angle_rad = 0.0;
  bool ellipse = false;
  std::uint8_t obj[3] = {40, 140, 60};
  std::uint8_t wall[3] = {205, 210, 215};
  std::uint8_t table[3] = {150, 160, 170};
  double horizon = 0.7;  // fraction of height where the table starts
  double noise = 2.0;
  bool laser = true;
  double laser_x = 319.5, laser_y = 239.5;
  unsigned seed = 1;
};

inline std::vector<std::uint8_t> render(const Scene& s) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(s.w) * s.h * 3);
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> nd(0.0, s.noise);
  const double ux = std::cos(s.angle_rad), uy = std::sin(s.angle_rad);
  const int ss = 4;
  for (int y = 0; y < s.h; ++y) {
    for (int x = 0; x < s.w; ++x) {
      double cov = 0;
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          const double px = x - 0.5 + (i + 0.5) / ss, py = y - 0.5 + (j + 0.5) / ss;
          const double du = (px - s.cx) * ux + (py - s.cy) * uy;
          const double dv = -(px - s.cx) * uy + (py - s.cy) * ux;
          const double a = du / (s.long_px / 2), b = dv / (s.short_px / 2);
          const bool in = s.ellipse ? (a * a + b * b <= 1.0) : (std::fabs(a) <= 1.0 && std::fabs(b) <= 1.0);
          cov += in;
        }
      cov /= ss * ss;
      const std::uint8_t* bg = (y >= s.horizon * s.h) ? s.table : s.wall;
      double r2 = (x - s.laser_x) * (x - s.laser_x) + (y - s.laser_y) * (y - s.laser_y);
      const double spot = s.laser ? std::exp(-r2 / 8.0) : 0.0;
      const double red[3] = {30, 40, 255};
      for (int c = 0; c < 3; ++c) {
        double v = cov * s.obj[c] + (1 - cov) * bg[c];
        v = v * (1 - spot) + red[c] * spot + (s.noise > 0 ? nd(rng) : 0.0);
        img[(static_cast<std::size_t>(y) * s.w + x) * 3 + c] =
            static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : std::lround(v)));
      }
    }
  }
  return img;
}

}  // namespace cvs_test
