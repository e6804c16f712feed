// EMG: streaming MAV, thresholds with hysteresis and debounce, the 2-bit code.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "cvs/emg.hpp"

using namespace cvs;

namespace {
double brute_mav(const float* x, int end, int window, float full_scale) {
  double s = 0.0;
  for (int i = end - window; i < end; ++i) s += std::fmin(std::fabs(x[i]), full_scale);
  return s / window;
}
}  // namespace

TEST_CASE("MavConfig validation rejects out-of-range values") {
  MavConfig c;
  CHECK(c.validate() == Status::Ok);
  c.window_samples = 0;
  CHECK(c.validate() == Status::InvalidArgument);
  c.window_samples = kMavMaxWindow + 1;
  CHECK(c.validate() == Status::InvalidArgument);
  c = MavConfig{};
  c.hop_samples = 0;
  CHECK(c.validate() == Status::InvalidArgument);
  c.hop_samples = c.window_samples + 1;
  CHECK(c.validate() == Status::InvalidArgument);
  c = MavConfig{};
  c.full_scale = NAN;
  CHECK(c.validate() == Status::InvalidArgument);
  c.full_scale = -1.0f;
  CHECK(c.validate() == Status::InvalidArgument);
  Mav m;
  CHECK(m.push(1.0f) == Status::NotInitialised);
  CHECK(m.init(c) == Status::InvalidArgument);
  CHECK(m.push(1.0f) == Status::NotInitialised);
}

TEST_CASE("MAV equals the brute-force mean of |x| over the window, hop 1") {
  std::mt19937 rng(1);
  std::normal_distribution<float> g(0.0f, 0.3f);
  static float x[5000];
  for (float& v : x) v = g(rng);
  Mav m;
  MavConfig c;
  REQUIRE(m.init(c) == Status::Ok);
  const double q = c.full_scale / kMavQuantSteps;
  for (int i = 0; i < 5000; ++i) {
    bool upd = false;
    REQUIRE(m.push(x[i], &upd) == Status::Ok);
    const int n = i + 1;
    CHECK(upd == (n >= 200));
    CHECK(m.ready() == (n >= 200));
    if (n >= 200) CHECK(std::fabs(m.value() - brute_mav(x, n, 200, c.full_scale)) <= q + 1e-7);
  }
}

TEST_CASE("MAV with a hop reports once the window is full, then every hop samples") {
  MavConfig c;
  c.window_samples = 100;
  c.hop_samples = 25;
  Mav m;
  REQUIRE(m.init(c) == Status::Ok);
  static float x[1000];
  for (int i = 0; i < 1000; ++i) x[i] = std::sin(0.1f * i) * (i % 7);
  int reports = 0;
  for (int i = 0; i < 1000; ++i) {
    bool upd = false;
    m.push(x[i], &upd);
    const int n = i + 1;
    const bool expect = n >= 100 && (n - 100) % 25 == 0;
    CHECK(upd == expect);
    if (upd) {
      ++reports;
      CHECK(std::fabs(m.value() - brute_mav(x, n, 100, c.full_scale)) < 1e-5);
    }
  }
  CHECK(reports == 1 + (1000 - 100) / 25);
}

TEST_CASE("MAV running sum does not drift over ten million samples") {
  Mav m;
  REQUIRE(m.init(MavConfig{}) == Status::Ok);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (long i = 0; i < 10000000; ++i) m.push(u(rng));
  CHECK(m.raw_sum() == m.recompute_sum());
  // then silence: the MAV must come back to exactly zero
  for (int i = 0; i < 200; ++i) m.push(0.0f);
  CHECK(m.raw_sum() == 0);
  CHECK(m.value() == 0.0f);
}

TEST_CASE("MAV clips to full scale and rejects non-finite samples without changing state") {
  MavConfig c;
  c.window_samples = 4;
  c.full_scale = 1.0f;
  Mav m;
  REQUIRE(m.init(c) == Status::Ok);
  for (int i = 0; i < 4; ++i) m.push(i % 2 ? -50.0f : 50.0f);
  CHECK(m.value() == doctest::Approx(1.0f));
  const auto before = m.raw_sum();
  CHECK(m.push(NAN) == Status::InvalidArgument);
  CHECK(m.push(INFINITY) == Status::InvalidArgument);
  CHECK(m.raw_sum() == before);
}

TEST_CASE("Threshold: hysteresis band and minimum durations") {
  ThresholdConfig tc;
  tc.on = 1.0f;
  tc.off = 0.5f;
  tc.min_on_samples = 3;
  tc.min_off_samples = 2;
  Threshold t;
  REQUIRE(t.init(tc) == Status::Ok);
  // two samples above: not yet (debounce), then back below resets the run
  CHECK_FALSE(t.update(1.2f, 1));
  CHECK_FALSE(t.update(1.2f, 1));
  CHECK_FALSE(t.update(0.9f, 1));
  CHECK_FALSE(t.update(1.2f, 1));
  CHECK_FALSE(t.update(1.0f, 1));  // at the level counts as above
  CHECK(t.update(1.1f, 1));        // third in a row
  // in the band [off, on): stays on
  CHECK(t.update(0.7f, 1));
  CHECK(t.update(0.5f, 1));
  // below off once: still on (min_off 2), back in band resets
  CHECK(t.update(0.4f, 1));
  CHECK(t.update(0.6f, 1));
  CHECK(t.update(0.4f, 1));
  CHECK_FALSE(t.update(0.3f, 1));
  // in the band from below: stays off
  CHECK_FALSE(t.update(0.9f, 1));
  // one update covering 5 samples satisfies min_on 3 at once
  CHECK(t.update(1.5f, 5));
}

TEST_CASE("Threshold validation and run-time level changes") {
  ThresholdConfig tc;
  tc.on = 0.5f;
  tc.off = 0.6f;  // off above on: no hysteresis band
  Threshold t;
  CHECK(t.init(tc) == Status::InvalidArgument);
  tc.off = 0.0f;
  CHECK(t.init(tc) == Status::InvalidArgument);
  tc.off = 0.4f;
  tc.min_on_samples = -1;
  CHECK(t.init(tc) == Status::InvalidArgument);
  tc.min_on_samples = 0;
  REQUIRE(t.init(tc) == Status::Ok);
  CHECK(t.update(0.5f, 1));  // min_on 0: immediate
  CHECK(t.set_levels(0.2f, 0.3f) == Status::InvalidArgument);
  CHECK(t.config().on == 0.5f);
  CHECK(t.set_levels(2.0f, 1.0f) == Status::Ok);
  CHECK(t.config().on == 2.0f);
}

TEST_CASE("EmgDecoder: bit 0 is the flexor, bit 1 the extensor") {
  EmgConfig c;
  c.mav.window_samples = 10;
  for (auto& t : c.threshold) { t.on = 0.5f; t.off = 0.3f; t.min_on_samples = 0; t.min_off_samples = 0; }
  EmgDecoder d;
  REQUIRE(d.init(c) == Status::Ok);
  std::uint8_t code = 99;
  for (int i = 0; i < 20; ++i) REQUIRE(d.push(1.0f, 0.0f, &code) == Status::Ok);
  CHECK(code == kCodeFlexor);
  for (int i = 0; i < 20; ++i) d.push(0.0f, -1.0f, &code);
  CHECK(code == kCodeExtensor);
  for (int i = 0; i < 20; ++i) d.push(1.0f, 1.0f, &code);
  CHECK(code == (kCodeFlexor | kCodeExtensor));
  for (int i = 0; i < 20; ++i) d.push(0.0f, 0.0f, &code);
  CHECK(code == 0);
  CHECK(d.samples() == 80);
  CHECK(d.push(NAN, 0.0f, &code) == Status::InvalidArgument);
  CHECK(d.samples() == 80);
}

TEST_CASE("EmgDecoder: onset of a burst, detection delay within the window and debounce") {
  // 2 kHz, window 200, min_on 20: a step from 0 to amplitude A at sample k has MAV crossing `on`
  // after on/A * window samples, then 20 samples of debounce.
  EmgConfig c;  // defaults: window 200, hop 1, on 0.10, off 0.07, min_on 20, min_off 100
  EmgDecoder d;
  REQUIRE(d.init(c) == Status::Ok);
  const int onset = 1000;
  const float amp = 0.5f;
  std::uint8_t code = 0;
  int detected = -1;
  for (int i = 0; i < 3000; ++i) {
    const float x = i >= onset ? ((i & 1) ? amp : -amp) : 0.0f;
    d.push(0.0f, x, &code);
    if (detected < 0 && (code & kCodeExtensor)) detected = i;
  }
  // MAV >= 0.10 after 40 samples (0.10/0.5*200), active after 20 more
  CHECK(detected == onset + 39 + 19);
}

TEST_CASE("EmgDecoder::process matches push sample by sample, honours strides, stops at bad input") {
  EmgConfig c;
  c.mav.window_samples = 50;
  c.mav.hop_samples = 5;
  for (auto& t : c.threshold) { t.on = 0.3f; t.off = 0.2f; t.min_on_samples = 10; t.min_off_samples = 10; }
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.0f, 1.0f);
  constexpr int n = 4000;
  static float inter[2 * n];
  for (int i = 0; i < n; ++i) {
    const float burst_f = (i / 500) % 2 ? 0.8f : 0.05f;
    const float burst_e = (i / 700) % 2 ? 0.8f : 0.05f;
    inter[2 * i] = burst_f * g(rng);
    inter[2 * i + 1] = burst_e * g(rng);
  }
  EmgDecoder a, b;
  REQUIRE(a.init(c) == Status::Ok);
  REQUIRE(b.init(c) == Status::Ok);
  static std::uint8_t codes[n];
  static float mav[2 * n];
  long done = -1;
  REQUIRE(b.process(inter, 2, inter + 1, 2, n, codes, mav, &done) == Status::Ok);
  CHECK(done == n);
  int changes = 0;
  for (int i = 0; i < n; ++i) {
    std::uint8_t code = 0;
    a.push(inter[2 * i], inter[2 * i + 1], &code);
    CHECK(code == codes[i]);
    CHECK(a.mav(EmgChannel::Flexor) == mav[2 * i]);
    CHECK(a.mav(EmgChannel::Extensor) == mav[2 * i + 1]);
    if (i && codes[i] != codes[i - 1]) ++changes;
  }
  CHECK(changes >= 8);
  inter[2 * 10 + 1] = NAN;
  EmgDecoder e;
  REQUIRE(e.init(c) == Status::Ok);
  CHECK(e.process(inter, 2, inter + 1, 2, n, codes, nullptr, &done) == Status::InvalidArgument);
  CHECK(done == 10);
  CHECK(e.samples() == 10);
}

TEST_CASE("DC blocker removes an offset before the MAV") {
  EmgConfig c;
  c.dc_alpha = 0.9691f;  // 10 Hz at 2 kHz
  EmgDecoder with_dc, without;
  REQUIRE(with_dc.init(c) == Status::Ok);
  EmgConfig c0;
  REQUIRE(without.init(c0) == Status::Ok);
  std::uint8_t code_dc = 0, code_raw = 0;
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.0f, 0.01f);
  for (int i = 0; i < 4000; ++i) {
    const float x = 0.5f + g(rng);  // rest noise on a 0.5 V offset
    with_dc.push(x, x, &code_dc);
    without.push(x, x, &code_raw);
  }
  CHECK(code_raw == 3);  // the offset alone crosses the thresholds
  CHECK(code_dc == 0);
  CHECK(with_dc.mav(EmgChannel::Flexor) < 0.02f);
  EmgConfig bad;
  bad.dc_alpha = 1.0f;
  CHECK(bad.validate() == Status::InvalidArgument);
  bad.dc_alpha = NAN;
  CHECK(bad.validate() == Status::InvalidArgument);
}
