// The per-sample paths of the EMG decoder and the state machine allocate nothing: every operator
// new in this executable is counted, and the counts must not move across a long run.
#include <doctest/doctest.h>

#include <cstdint>
#include <cstdlib>
#include <new>

#include "cvs/emg.hpp"
#include "cvs/state_machine.hpp"

namespace {
long g_news = 0;
}

void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

TEST_CASE("EMG decoder and state machine: no allocation per sample, per block or per step") {
  // state lives in caller-owned objects (here: static storage, as on a microcontroller)
  static cvs::EmgDecoder dec;
  static cvs::StateMachine sm;
  cvs::EmgConfig ec;
  ec.dc_alpha = 0.9691f;
  REQUIRE(dec.init(ec) == cvs::Status::Ok);
  REQUIRE(sm.init({}, 0) == cvs::Status::Ok);
  static float x[2 * 4000];
  static std::uint8_t codes[4000];
  std::uint32_t lcg = 1;
  const long before = g_news;
  cvs::StepOutput out;
  std::int64_t t_us = 0;
  int transitions = 0;
  for (int rep = 0; rep < 25; ++rep) {  // 50 s of EMG with bursts on both channels
    for (int i = 0; i < 4000; ++i) {
      lcg = lcg * 1664525u + 1013904223u;
      const float noise = static_cast<float>(static_cast<int>(lcg >> 9) - (1 << 22)) / float(1 << 22);
      const bool ext = (i / 700) % 3 == 1, flex = (i / 900) % 4 == 2;
      x[2 * i] = (flex ? 0.6f : 0.01f) * noise;
      x[2 * i + 1] = (ext ? 0.6f : 0.01f) * noise;
    }
    long done = 0;
    REQUIRE(dec.process(x, 2, x + 1, 2, 4000, codes, nullptr, &done) == cvs::Status::Ok);
    long i = 0;
    while (i < 4000) {
      long k = 0;
      REQUIRE(sm.step_block(codes + i, 4000 - i, t_us + i * 500, 500, &k, &out) == cvs::Status::Ok);
      transitions += out.n;
      for (int j = 0; j < out.n; ++j) {
        if (out.t[j].action.kind == cvs::ActionKind::StartEstimate) {
          cvs::Decision d;
          d.grasp = cvs::Grasp::PM;
          d.n_valid = 10;
          d.n_frames = 10;
          cvs::StepOutput o2;
          sm.estimate_done(d, out.t[j].t_us, &o2);
          transitions += o2.n;
        }
      }
      i += k;
    }
    t_us += 4000 * 500;
    sm.tick(t_us, &out);
  }
  CHECK(g_news == before);
  CHECK(transitions > 20);  // the run did exercise the machine
}
