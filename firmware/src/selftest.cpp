// The embedded self-test: the whole control chain of the paper on the shared test vectors, in one
// program that is built for the Cortex-M7 (QEMU mps2-an500), for aarch64 Linux and for the host.
//
//   frames (tests/data/embedded, embedded at build time) --PortableVision--> Measurement
//   --MedianFilter (the ultrasound readings of a frame, one a drop-out)--> Decision --rules--> Grasp
//   EMG trace --EmgDecoder (MAV, thresholds)--> 2-bit code --StateMachine--> actions
//
// Every allocation comes from static storage sized at compile time for the profile; the image links
// an allocator that traps (platform/mps2_an500/no_heap.cpp). It prints one line per result, the
// budgets (instructions per frame, stack), and the pass string that ctest looks for.
// firmware/tools/compare_runs.py compares the lines of two platforms.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>

#include "cvs/emg.hpp"
#include "cvs/median.hpp"
#include "cvs/rules.hpp"
#include "cvs/state_machine.hpp"
#include "cvs/vision.hpp"
#include "cvs_fw/defaults.hpp"
#include "cvs_fw/platform.hpp"
#include "cvs_fw/text.hpp"
#include "cvs_fw/vectors.hpp"
#include "cvs_fw/workspace_sizes.hpp"

namespace cvs::fw {
namespace {

namespace vec = cvs::fw::vectors;
constexpr int kW = vec::kWidth;
constexpr int kH = vec::kHeight;
constexpr int kMaxRuns = workspace::kMaxRuns<kW, kH>;
constexpr std::size_t kArenaBytes = workspace::kArenaBytes<kW, kH>;
static_assert(kArenaBytes > 0, "no workspace size for this profile in cvs_fw/workspace_sizes.hpp");

// ---- static storage: the only memory the pipeline uses --------------------------------------
alignas(64) std::uint8_t g_arena[kArenaBytes];
/// The camera's frame buffer (in a board this is where the DMA writes a frame).
alignas(8) std::uint8_t g_frame[static_cast<std::size_t>(kW) * kH * 3];

struct Pipeline {
  PortableVision vision;
  MedianFilter<vec::kReadings> median;
  RuleTable rules;
  EmgDecoder emg;
  StateMachine sm;
};
alignas(Pipeline) std::uint8_t g_pipeline_storage[sizeof(Pipeline)];

int g_failures = 0;

// Per-stage instruction counts, when the core marks its stage boundaries: a core built with
// stage marks calls cvs_stage_mark(k) at the end of stage k (weak reference, no cost otherwise).
constexpr int kStages = 8;
const char* const kStageNames[kStages] = {"setup", "laser", "threshold", "edge_map", "label_background",
                                          "label_foreground", "pick_target", "measure_target"};
std::uint64_t g_marks[kStages];
bool g_marked = false;
}  // namespace
}  // namespace cvs::fw

extern "C" void cvs_stage_mark(int k) {
  if (k >= 0 && k < cvs::fw::kStages) {
    cvs::fw::g_marks[k] = cvs::fw::instructions();
    cvs::fw::g_marked = true;
  }
}

namespace cvs::fw {
namespace {

void fail(const char* what, const char* detail = "") {
  ++g_failures;
  Line().s("FAIL ").s(what).s(" ").s(detail).end();
}

const char* seed_name(SeedSource s) {
  switch (s) {
    case SeedSource::Laser: return "laser";
    case SeedSource::Aim: return "aim";
    case SeedSource::Centre: return "centre";
  }
  return "?";
}

/// Names with spaces (ignored/fail reasons) as one token.
Line& token(Line& l, const char* s) {
  if (*s == '\0') return l.s("-");
  char buf[40];
  std::size_t n = 0;
  for (; s[n] != '\0' && n + 1 < sizeof buf; ++n) buf[n] = s[n] == ' ' ? '_' : s[n];
  buf[n] = '\0';
  return l.s(buf);
}

struct FrameBudget {
  std::uint64_t instructions;
  std::size_t stack_bytes;
};

std::uint64_t g_instr[vec::kFrameCount * vec::kReadings];
int g_n_instr = 0;
std::size_t g_stack_peak = 0;

Measurement measure_one(Pipeline& p, const vec::Frame& f, int reading) {
  const ImageView view = ImageView::packed(g_frame, kW, kH);
  stack_paint();
  const std::size_t base = stack_in_use();
  g_marked = false;
  const std::uint64_t t0 = instructions();
  const Measurement m = p.vision.measure(view, f.readings_m[reading], nullptr);
  const std::uint64_t t1 = instructions();
  const std::size_t high = stack_high_water();
  const std::size_t own = high > base ? high - base : 0;
  if (own > g_stack_peak) g_stack_peak = own;
  // a drop-out is rejected before any pixel is read: not a frame's cost
  if (m.reason != Reason::InvalidDistance) g_instr[g_n_instr++] = t1 - t0;

  Line l;
  l.s("frame").k("id").s(f.id).k("reading").i(reading).k("dist").f(f.readings_m[reading], 4);
  l.k("found").i(m.found).k("reason").s(reason_name(m.reason)).k("seed").s(seed_name(m.seed_source));
  l.k("S").f(m.short_m).k("L").f(m.long_m).k("S_px").f(m.short_px, 3).k("L_px").f(m.long_px, 3);
  l.k("angle").f(m.angle_rad).k("cx").f(m.centroid_x, 3).k("cy").f(m.centroid_y, 3);
  l.k("area").i(m.area_px).k("truncated").i(m.truncated).k("thr").f(m.edge_threshold, 3);
  l.end();
  Line b;
  b.s("budget frame").k("id").s(f.id).k("reading").i(reading).k("instructions").u(t1 - t0);
  b.k("stack_bytes").u(own).end();
  if (g_marked && counts_instructions() && m.found) {
    Line st;
    st.s("budget stages").k("id").s(f.id).k("reading").i(reading);
    std::uint64_t prev = t0;
    for (int k = 0; k < kStages; ++k) {
      st.k(kStageNames[k]).u(g_marks[k] - prev);
      prev = g_marks[k];
    }
    st.end();
  }
  return m;
}

void expand_expected(const char* pattern, const char* grasp, char* out, std::size_t cap) {
  std::size_t n = 0;
  for (const char* s = pattern; *s != '\0' && n + 1 < cap;) {
    if (std::strncmp(s, "{grasp}", 7) == 0) {
      for (const char* g = grasp; *g != '\0' && n + 1 < cap; ++g) out[n++] = *g;
      s += 7;
    } else {
      out[n++] = *s++;
    }
  }
  out[n] = '\0';
}

struct ActionLog {
  static constexpr int kMax = 16;
  char items[kMax][24];
  int n = 0;
  void add(const Action& a) {
    if (a.kind == ActionKind::None || n >= kMax) return;
    char* d = items[n++];
    std::size_t k = 0;
    for (const char* s = action_name(a.kind); *s != '\0' && k < 16; ++s) d[k++] = *s;
    if (a.kind == ActionKind::Preshape || a.kind == ActionKind::Close) {
      d[k++] = ':';
      for (const char* s = grasp_name(a.grasp); *s != '\0' && k < 20; ++s) d[k++] = *s;
    }
    d[k] = '\0';
  }
};

void print_transitions(const StepOutput& out, const char* id, ActionLog& log) {
  for (int i = 0; i < out.n; ++i) {
    const Transition& t = out.t[i];
    Line l;
    l.s("sm").k("id").s(id).k("t_us").i(t.t_us).k("from").s(state_name(t.from)).k("to").s(state_name(t.to));
    l.k("event").s(event_name(t.event)).k("action").s(action_name(t.action.kind)).k("grasp").s(grasp_name(t.action.grasp));
    l.k("ignored");
    token(l, ignored_name(t.action.ignored));
    l.k("fail");
    token(l, fail_name(t.action.fail));
    l.end();
    log.add(t.action);
  }
}

/// The EMG trace through decoder and state machine; the estimate is answered with `decision`.
void run_control(Pipeline& p, const vec::Frame& f, const Decision& decision, bool print_codes) {
  if (p.emg.init(default_emg_config()) != Status::Ok) { fail("emg.init"); return; }
  if (p.sm.init(default_state_machine_config(), 0) != Status::Ok) { fail("sm.init"); return; }
  const std::int64_t dt_us = emg_sample_period_us();
  ActionLog log;
  std::uint8_t last = 0;
  for (long i = 0; i < vec::kEmgSamples; ++i) {
    std::uint8_t code = 0;
    if (p.emg.push(vec::kEmg[2 * i], vec::kEmg[2 * i + 1], &code) != Status::Ok) { fail("emg.push"); return; }
    const std::int64_t t = i * dt_us;
    if (print_codes && code != last) {
      Line().s("emg").k("t_us").i(t).k("code").u(code).k("mav_flexor").f(p.emg.mav(EmgChannel::Flexor))
          .k("mav_extensor").f(p.emg.mav(EmgChannel::Extensor)).end();
    }
    last = code;
    StepOutput out;
    if (p.sm.step(code, t, &out) != Status::Ok) { fail("sm.step"); return; }
    print_transitions(out, f.id, log);
    for (int k = 0; k < out.n; ++k) {
      if (out.t[k].action.kind != ActionKind::StartEstimate) continue;
      StepOutput est;
      if (p.sm.estimate_done(decision, t, &est) != Status::Ok) { fail("sm.estimate_done"); return; }
      print_transitions(est, f.id, log);
    }
  }
  // the actions, against the manifest
  bool ok = log.n == vec::kExpectedActionCount;
  Line l;
  l.s("actions").k("id").s(f.id).k("got");
  for (int i = 0; i < log.n; ++i) l.s(i ? "," : "").s(log.items[i]);
  l.k("expected");
  for (int i = 0; i < vec::kExpectedActionCount; ++i) {
    char want[32];
    expand_expected(vec::kExpectedActions[i], f.expected_grasp, want, sizeof want);
    l.s(i ? "," : "").s(want);
    if (i < log.n && std::strcmp(want, log.items[i]) != 0) ok = false;
  }
  l.k("result").s(ok ? "ok" : "MISMATCH").end();
  if (!ok) fail("actions", f.id);
}

/// Instructions per EMG sample (decoder + state machine), without printing.
void emg_budget(Pipeline& p) {
  if (!counts_instructions()) return;
  p.emg.init(default_emg_config());
  p.sm.init(default_state_machine_config(), 0);
  const std::int64_t dt_us = emg_sample_period_us();
  const std::uint64_t t0 = instructions();
  for (long i = 0; i < vec::kEmgSamples; ++i) {
    std::uint8_t code = 0;
    p.emg.push(vec::kEmg[2 * i], vec::kEmg[2 * i + 1], &code);
    StepOutput out;
    p.sm.step(code, i * dt_us, &out);
  }
  const std::uint64_t t1 = instructions();
  Line().s("budget emg").k("samples").i(vec::kEmgSamples).k("instructions").u(t1 - t0)
      .k("instructions_per_sample").fixed(static_cast<double>(t1 - t0) / vec::kEmgSamples, 1).end();
}

void sort_u64(std::uint64_t* v, int n) {
  for (int i = 1; i < n; ++i) {
    const std::uint64_t x = v[i];
    int j = i - 1;
    while (j >= 0 && v[j] > x) { v[j + 1] = v[j]; --j; }
    v[j + 1] = x;
  }
}

}  // namespace

int selftest_main() {
  platform_init();
  Line().s("selftest").k("profile").s(vec::kProfile).k("platform").s(platform_name())
      .k("defaults_sha256").s(cvs::defaults::kSourceSha256).end();

  Pipeline& p = *new (g_pipeline_storage) Pipeline{};  // placement: no allocation
  const CameraModel cam{kW, kH, vec::kFx, vec::kFy, vec::kCx, vec::kCy};
  const VisionConfig vcfg = default_vision_config();
  const std::size_t need = PortableVision::required_bytes(kW, kH, kMaxRuns);
  Line().s("budget workspace").k("arena_required").u(need).k("arena_static").u(kArenaBytes).k("max_runs").i(kMaxRuns)
      .k("frame_buffer").u(sizeof g_frame).k("pipeline_object").u(sizeof(Pipeline)).end();
  if (need > kArenaBytes) fail("workspace", "the static arena is smaller than PortableVision::required_bytes()");
  const Status st = p.vision.init(cam, vcfg, kW, kH, kMaxRuns, g_arena, sizeof g_arena);
  if (st != Status::Ok) {
    fail("vision.init", status_name(st));
    Line().s("CVS-EMBEDDED-SELFTEST: FAIL").k("failures").i(g_failures).end();
    return 1;
  }
  p.rules = RuleTable::from(default_hand_geometry(), default_rule_fractions());
  if (p.rules.validate() != Status::Ok) fail("rules.validate");
  const int min_valid = cvs::defaults::vision::min_valid_frames;

  Decision decisions[vec::kFrameCount];
  for (int k = 0; k < vec::kFrameCount; ++k) {
    const vec::Frame& f = vec::kFrames[k];
    std::memcpy(g_frame, f.bgr, sizeof g_frame);  // the camera delivers a frame
    p.median.reset();
    for (int r = 0; r < vec::kReadings; ++r) p.median.offer(measure_one(p, f, r));
    const Decision d = p.median.decide(p.rules, min_valid);
    decisions[k] = d;
    const bool ok = std::strcmp(grasp_name(d.grasp), f.expected_grasp) == 0;
    Line().s("decision").k("id").s(f.id).k("grasp").s(grasp_name(d.grasp)).k("expected").s(f.expected_grasp)
        .k("S").f(d.short_m).k("L").f(d.long_m).k("n_valid").i(d.n_valid).k("n_frames").i(d.n_frames)
        .k("result").s(ok ? "ok" : "MISMATCH").end();
    if (!ok) fail("decision", f.id);
  }
  for (int k = 0; k < vec::kFrameCount; ++k) run_control(p, vec::kFrames[k], decisions[k], k == 0);
  emg_budget(p);

  if (counts_instructions() && g_n_instr > 0) {
    sort_u64(g_instr, g_n_instr);
    Line().s("budget summary").k("profile").s(vec::kProfile).k("frames").i(g_n_instr)
        .k("instructions_min").u(g_instr[0]).k("instructions_median").u(g_instr[g_n_instr / 2])
        .k("instructions_max").u(g_instr[g_n_instr - 1]).k("granularity").u(instruction_granularity())
        .k("stack_peak_measure").u(g_stack_peak).k("stack_size").u(stack_size()).end();
  }
  Line().s(g_failures == 0 ? "CVS-EMBEDDED-SELFTEST: PASS" : "CVS-EMBEDDED-SELFTEST: FAIL")
      .k("failures").i(g_failures).end();
  return g_failures == 0 ? 0 : 1;
}

}  // namespace cvs::fw

int main() { cvs::fw::platform_exit(cvs::fw::selftest_main()); }
