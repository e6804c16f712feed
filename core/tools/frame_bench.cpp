// Times PortableVision::measure on a raw BGR frame (or a generated one): a tool for profiling
// (e.g. under valgrind --tool=callgrind) and for the embedded budget, not a test.
//   cvs_frame_bench [WIDTH HEIGHT [RAW_BGR_FILE [DISTANCE_M [REPEATS]]]]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>
#include <algorithm>

#include "cvs/vision.hpp"

int main(int argc, char** argv) {
  const int w = argc > 2 ? std::atoi(argv[1]) : 640;
  const int h = argc > 2 ? std::atoi(argv[2]) : 480;
  const float dist = argc > 4 ? static_cast<float>(std::atof(argv[4])) : 0.5f;
  const int reps = argc > 5 ? std::atoi(argv[5]) : 200;
  std::vector<std::uint8_t> img(static_cast<std::size_t>(w) * h * 3);
  if (argc > 3 && std::string(argv[3]) != "-") {
    FILE* f = std::fopen(argv[3], "rb");
    if (!f || std::fread(img.data(), 1, img.size(), f) != img.size()) { std::fprintf(stderr, "cannot read %s\n", argv[3]); return 2; }
    std::fclose(f);
  } else {
    unsigned s = 12345;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool obj = std::abs(x - w / 2) < w / 12 && std::abs(y - h / 2) < h / 4;
        for (int c = 0; c < 3; ++c) {
          s = s * 1103515245u + 12345u;
          const int noise = static_cast<int>((s >> 16) % 5) - 2;
          const int base = obj ? 60 + 40 * c : (y > h * 6 / 10 ? 160 : 205);
          img[(static_cast<std::size_t>(y) * w + x) * 3 + c] = static_cast<std::uint8_t>(base + noise);
        }
      }
  }
  cvs::CameraModel cam{w, h, 554.3f * w / 640.f, 554.3f * w / 640.f, (w - 1) / 2.f, (h - 1) / 2.f};
  cvs::VisionConfig cfg;
  const int runs = cvs::PortableVision::default_max_runs(w, h);
  std::vector<std::uint8_t> arena(cvs::PortableVision::required_bytes(w, h, runs));
  cvs::PortableVision v;
  if (v.init(cam, cfg, w, h, runs, arena.data(), arena.size()) != cvs::Status::Ok) return 3;
  const cvs::ImageView view = cvs::ImageView::packed(img.data(), w, h);
  std::vector<double> t;
  cvs::Measurement m;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    m = v.measure(view, dist, nullptr);
    t.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  std::printf("%dx%d found=%d S=%.4f L=%.4f median=%.1f us arena=%zu bytes\n", w, h, m.found, m.short_m, m.long_m,
              t[t.size() / 2], arena.size());
  return 0;
}
