// "No heap in the per-frame and per-sample path", proven on a hosted build (x86-64, and aarch64
// under qemu-user): every malloc/calloc/realloc of this executable (the statically linked core
// included, through -Wl,--wrap) and every global operator new is counted, and the whole chain of
// the test firmware -- measure(), the median, the rules, the EMG decoder, the state machine -- runs
// over the embedded test vectors with the count armed. The Cortex-M7 image proves the same by
// linking an allocator that traps (platform/mps2_an500/no_heap.cpp).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "cvs/emg.hpp"
#include "cvs/median.hpp"
#include "cvs/rules.hpp"
#include "cvs/state_machine.hpp"
#include "cvs/vision.hpp"
#include "cvs_fw/defaults.hpp"
#include "cvs_fw/vectors.hpp"
#include "cvs_fw/workspace_sizes.hpp"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
void count() {
  if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}

/// Counts allocations made while alive.
struct AllocationCounter {
  AllocationCounter() { g_allocations = 0; g_armed = true; }
  ~AllocationCounter() { g_armed = false; }
  long count() const { return g_allocations.load(); }
};
}  // namespace

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __real_aligned_alloc(std::size_t, std::size_t);
int __real_posix_memalign(void**, std::size_t, std::size_t);
void* __wrap_malloc(std::size_t n) { count(); return __real_malloc(n); }
void* __wrap_calloc(std::size_t a, std::size_t b) { count(); return __real_calloc(a, b); }
void* __wrap_realloc(void* p, std::size_t n) { count(); return __real_realloc(p, n); }
void* __wrap_aligned_alloc(std::size_t a, std::size_t n) { count(); return __real_aligned_alloc(a, n); }
int __wrap_posix_memalign(void** p, std::size_t a, std::size_t n) { count(); return __real_posix_memalign(p, a, n); }
}

void* operator new(std::size_t n) {
  count();
  if (void* p = __real_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace vec = cvs::fw::vectors;

TEST_CASE("the counter sees allocations from new, std::vector and malloc") {
  // the control experiment: without it a broken counter would prove nothing
  AllocationCounter c;
  auto p = std::make_unique<int>(3);
  std::vector<float> v(100);
  void* volatile m = std::malloc(32);  // volatile: the compiler may not elide the pair
  std::free(m);
  const long n = c.count();
  CHECK(n >= 3);
  CHECK(*p == 3);
  CHECK(v.size() == 100);
}

TEST_CASE("measure, median, rules, EMG and state machine allocate nothing on the embedded vectors") {
  constexpr int W = vec::kWidth, H = vec::kHeight;
  constexpr int runs = cvs::fw::workspace::kMaxRuns<W, H>;
  static std::uint8_t arena[cvs::fw::workspace::kArenaBytes<W, H>];
  static std::uint8_t frame[static_cast<std::size_t>(W) * H * 3];
  // set-up may allocate (it does not, but it is allowed to)
  auto vision = std::make_unique<cvs::PortableVision>();
  const cvs::CameraModel cam{W, H, vec::kFx, vec::kFy, vec::kCx, vec::kCy};
  REQUIRE(vision->init(cam, cvs::fw::default_vision_config(), W, H, runs, arena, sizeof arena) == cvs::Status::Ok);
  const cvs::RuleTable rules = cvs::RuleTable::from(cvs::fw::default_hand_geometry(), cvs::fw::default_rule_fractions());
  auto emg = std::make_unique<cvs::EmgDecoder>();
  auto sm = std::make_unique<cvs::StateMachine>();
  auto median = std::make_unique<cvs::MedianFilter<vec::kReadings>>();

  // Nothing but the pipeline runs while the counter is armed: results are checked afterwards
  // (a failing doctest assertion allocates its message).
  int found = 0, actions = 0, bad_status = 0;
  cvs::Grasp grasps[vec::kFrameCount] = {};
  long allocations = -1;
  {
    AllocationCounter c;
    int k = 0;
    for (const vec::Frame& f : vec::kFrames) {
      std::memcpy(frame, f.bgr, sizeof frame);
      median->reset();
      for (float d : f.readings_m) {
        const cvs::Measurement m = vision->measure(cvs::ImageView::packed(frame, W, H), d, nullptr);
        found += m.found;
        median->offer(m);
      }
      const cvs::Decision dec = median->decide(rules, cvs::defaults::vision::min_valid_frames);
      grasps[k++] = dec.grasp;
      bad_status += emg->init(cvs::fw::default_emg_config()) != cvs::Status::Ok;
      bad_status += sm->init(cvs::fw::default_state_machine_config(), 0) != cvs::Status::Ok;
      for (long i = 0; i < vec::kEmgSamples; ++i) {
        std::uint8_t code = 0;
        bad_status += emg->push(vec::kEmg[2 * i], vec::kEmg[2 * i + 1], &code) != cvs::Status::Ok;
        cvs::StepOutput out;
        bad_status += sm->step(code, i * cvs::fw::emg_sample_period_us(), &out) != cvs::Status::Ok;
        actions += out.actions();
        for (int t = 0; t < out.n; ++t) {
          if (out.t[t].action.kind != cvs::ActionKind::StartEstimate) continue;
          cvs::StepOutput est;
          bad_status += sm->estimate_done(dec, i * cvs::fw::emg_sample_period_us(), &est) != cvs::Status::Ok;
          actions += est.actions();
        }
      }
    }
    allocations = c.count();
  }
  CHECK(allocations == 0);
  CHECK(bad_status == 0);
  for (int k = 0; k < vec::kFrameCount; ++k) {
    const std::string id = vec::kFrames[k].id;
    INFO("frame ", id);
    CHECK(std::strcmp(cvs::grasp_name(grasps[k]), vec::kFrames[k].expected_grasp) == 0);
  }
  // the run did real work: targets were found and the state machine went round its cycle
  CHECK(found >= vec::kFrameCount * (vec::kReadings - 1));
  CHECK(actions == vec::kFrameCount * vec::kExpectedActionCount);
}
