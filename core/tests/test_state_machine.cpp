// The Fig. 6 state machine: every row of the transition table, co-contraction, failed estimates,
// repeated triggers, timers and input validation.
#include <doctest/doctest.h>

#include <cstdint>
#include <cstring>

#include "cvs/state_machine.hpp"

using namespace cvs;

namespace {
constexpr std::uint8_t F = kCodeFlexor;
constexpr std::uint8_t X = kCodeExtensor;
constexpr std::int64_t ms = 1000;

Decision good(Grasp g, int n_valid = 10) {
  Decision d;
  d.grasp = g;
  d.short_m = 0.06f;
  d.long_m = 0.12f;
  d.n_valid = n_valid;
  d.n_frames = 10;
  return d;
}

struct Rig {
  StateMachine sm;
  StepOutput out;
  std::int64_t t = 0;
  explicit Rig(StateMachineConfig c = {}) { REQUIRE(sm.init(c, 0) == Status::Ok); }
  // step a code at t += dt; return the single transition (n must be 1) or check n == 0
  const Transition& code(std::uint8_t c, std::int64_t dt = 10 * ms) {
    t += dt;
    REQUIRE(sm.step(c, t, &out) == Status::Ok);
    REQUIRE(out.n == 1);
    return out.t[0];
  }
  void quiet(std::uint8_t c, std::int64_t dt = 10 * ms) {
    t += dt;
    REQUIRE(sm.step(c, t, &out) == Status::Ok);
    REQUIRE(out.n == 0);
  }
  const Transition& decide(const Decision& d, std::int64_t dt = 1 * ms) {
    t += dt;
    REQUIRE(sm.estimate_done(d, t, &out) == Status::Ok);
    REQUIRE(out.n == 1);
    return out.t[0];
  }
  // drive to PRESHAPED with grasp g
  void to_preshaped(Grasp g) {
    code(X);
    quiet(0);
    const Transition& tr = decide(good(g));
    REQUIRE(tr.to == State::Preshaped);
  }
  void to_grasping(Grasp g) {
    to_preshaped(g);
    const Transition& tr = code(F);
    REQUIRE(tr.to == State::Grasping);
    quiet(0);
  }
  void to_holding(Grasp g) {
    to_grasping(g);
    t = sm.entered_us() + sm.config().grasp_settle_us;
    REQUIRE(sm.tick(t, &out) == Status::Ok);
    REQUIRE(out.n == 1);
    REQUIRE(sm.state() == State::Holding);
  }
};

void check(const Transition& tr, State from, Event e, State to, ActionKind a,
           Ignored ig = Ignored::No) {
  CHECK(tr.from == from);
  CHECK(tr.event == e);
  CHECK(tr.to == to);
  CHECK(tr.action.kind == a);
  CHECK(tr.action.ignored == ig);
}
}  // namespace

TEST_CASE("the transition table covers every (state, event) pair") {
  int n = 0;
  const TransitionRow* rows = transition_table(&n);
  REQUIRE(n > 0);
  for (int s = 0; s < kStateCount; ++s) {
    for (int e = 0; e < kEventCount; ++e) {
      bool found = false;
      for (int i = 0; i < n && !found; ++i)
        found = (rows[i].from == kAnyState || rows[i].from == s) &&
                static_cast<int>(rows[i].event) == e;
      CAPTURE(state_name(static_cast<State>(s)));
      CAPTURE(event_name(static_cast<Event>(e)));
      CHECK(found);
    }
  }
  // a Close is only ever emitted from PRESHAPED, a Preshape only from ESTIMATING
  for (int i = 0; i < n; ++i) {
    if (rows[i].action == ActionKind::Close) CHECK(rows[i].from == static_cast<int>(State::Preshaped));
    if (rows[i].action == ActionKind::Preshape) CHECK(rows[i].from == static_cast<int>(State::Estimating));
    if (rows[i].action == ActionKind::None) CHECK(rows[i].ignored != Ignored::No);
  }
}

TEST_CASE("config validation") {
  StateMachineConfig c;
  CHECK(c.validate() == Status::Ok);
  c.release_delay_us = 0;
  CHECK(c.validate() == Status::InvalidArgument);
  c = {};
  c.cocontraction_guard_us = -1;
  CHECK(c.validate() == Status::InvalidArgument);
  c = {};
  c.min_valid_frames = 0;
  CHECK(c.validate() == Status::InvalidArgument);
  c = {};
  c.estimate_timeout_us = 3601LL * 1000000;
  CHECK(c.validate() == Status::InvalidArgument);
  StateMachine sm;
  StepOutput out;
  CHECK(sm.step(0, 0, &out) == Status::NotInitialised);
  CHECK(sm.init(c) == Status::InvalidArgument);
  CHECK(sm.step(0, 0, &out) == Status::NotInitialised);
}

TEST_CASE("the paper's cycle: IDLE -> ESTIMATING -> PRESHAPED -> GRASPING -> HOLDING -> RELEASING -> IDLE") {
  Rig r;
  CHECK(r.sm.state() == State::Idle);
  check(r.code(X), State::Idle, Event::ExtensorRise, State::Estimating, ActionKind::StartEstimate);
  r.quiet(X);  // level, not an edge
  r.quiet(0);
  const Transition& p = r.decide(good(Grasp::PM));
  check(p, State::Estimating, Event::EstimateOk, State::Preshaped, ActionKind::Preshape);
  CHECK(p.action.grasp == Grasp::PM);
  CHECK(r.sm.grasp() == Grasp::PM);
  const Transition& c = r.code(F);
  check(c, State::Preshaped, Event::FlexorRise, State::Grasping, ActionKind::Close);
  CHECK(c.action.grasp == Grasp::PM);
  r.quiet(0);
  // GRASPING -> HOLDING exactly at the settle time, stamped with the deadline
  const std::int64_t settle = r.sm.entered_us() + r.sm.config().grasp_settle_us;
  REQUIRE(r.sm.tick(settle - 1, &r.out) == Status::Ok);
  CHECK(r.out.n == 0);
  REQUIRE(r.sm.tick(settle + 5 * ms, &r.out) == Status::Ok);
  REQUIRE(r.out.n == 1);
  check(r.out.t[0], State::Grasping, Event::Timeout, State::Holding, ActionKind::None, Ignored::Settled);
  CHECK(r.out.t[0].t_us == settle);
  r.t = settle + 5 * ms;
  check(r.code(X), State::Holding, Event::ExtensorRise, State::Releasing, ActionKind::Open);
  const std::int64_t released = r.t;
  r.quiet(0);
  // RELEASING -> IDLE after 3 s, with the neutral posture
  REQUIRE(r.sm.step(0, released + 3000 * ms - 1, &r.out) == Status::Ok);
  CHECK(r.out.n == 0);
  REQUIRE(r.sm.step(0, released + 3000 * ms, &r.out) == Status::Ok);
  REQUIRE(r.out.n == 1);
  check(r.out.t[0], State::Releasing, Event::Timeout, State::Idle, ActionKind::Neutral);
  CHECK(r.sm.grasp() == Grasp::None);
}

TEST_CASE("IDLE: flexor, co-contraction and reset are ignored") {
  Rig r;
  check(r.code(F), State::Idle, Event::FlexorRise, State::Idle, ActionKind::None, Ignored::NoPreshape);
  r.quiet(0);
  check(r.code(F | X), State::Idle, Event::CoContraction, State::Idle, ActionKind::None,
        Ignored::CoContraction);
  r.quiet(0);
  // extensor rising while the flexor is held: co-contraction, not a trigger
  r.code(F);
  check(r.code(F | X), State::Idle, Event::CoContraction, State::Idle, ActionKind::None,
        Ignored::CoContraction);
  r.quiet(X);  // flexor released, extensor still on: no new edge
  r.quiet(0);
  r.t += ms;
  REQUIRE(r.sm.reset(r.t, &r.out) == Status::Ok);
  REQUIRE(r.out.n == 1);
  check(r.out.t[0], State::Idle, Event::Reset, State::Idle, ActionKind::None, Ignored::RepeatedTrigger);
}

TEST_CASE("ESTIMATING: repeated trigger, early flexor, co-contraction, timeout") {
  Rig r;
  r.code(X);
  r.quiet(0);
  check(r.code(X), State::Estimating, Event::ExtensorRise, State::Estimating, ActionKind::None,
        Ignored::RepeatedTrigger);
  r.quiet(0);
  check(r.code(F), State::Estimating, Event::FlexorRise, State::Estimating, ActionKind::None,
        Ignored::NoPreshape);
  check(r.code(F | X), State::Estimating, Event::CoContraction, State::Estimating, ActionKind::None,
        Ignored::CoContraction);
  r.quiet(0);
  // the repeated trigger did not restart the timer: timeout counts from the first trigger
  const std::int64_t deadline = r.sm.deadline_us();
  CHECK(deadline == 10 * ms + r.sm.config().estimate_timeout_us);
  REQUIRE(r.sm.tick(deadline, &r.out) == Status::Ok);
  REQUIRE(r.out.n == 1);
  check(r.out.t[0], State::Estimating, Event::Timeout, State::Idle, ActionKind::CancelEstimate);
  CHECK(r.out.t[0].action.fail == FailReason::Timeout);
  // a result arriving after the timeout is stale
  r.t = deadline + ms;
  check(r.decide(good(Grasp::TS)), State::Idle, Event::EstimateOk, State::Idle, ActionKind::None,
        Ignored::Stale);
}

TEST_CASE("ESTIMATING: failed estimates go back to IDLE with the reason") {
  struct Case { int n_valid; Grasp g; FailReason why; };
  const Case cases[] = {
      {0, Grasp::None, FailReason::NothingFound},
      {2, Grasp::PL, FailReason::TooFewValid},  // min_valid_frames = 3
      {5, Grasp::None, FailReason::NoGrasp},
  };
  for (const Case& k : cases) {
    Rig r;
    r.code(X);
    Decision d = good(k.g, k.n_valid);
    const Transition& tr = r.decide(d);
    check(tr, State::Estimating, Event::EstimateFailed, State::Idle, ActionKind::CancelEstimate);
    CHECK(tr.action.fail == k.why);
    CHECK(r.sm.grasp() == Grasp::None);
    // and the user can trigger again
    r.quiet(0);
    check(r.code(X), State::Idle, Event::ExtensorRise, State::Estimating, ActionKind::StartEstimate);
  }
  Rig r;
  r.code(X);
  check(r.decide(good(Grasp::TS, 3)), State::Estimating, Event::EstimateOk, State::Preshaped,
        ActionKind::Preshape);
}

TEST_CASE("PRESHAPED: extensor re-aims (new estimate), co-contraction ignored, stale results ignored") {
  Rig r;
  r.to_preshaped(Grasp::LS);
  check(r.decide(good(Grasp::PL)), State::Preshaped, Event::EstimateOk, State::Preshaped,
        ActionKind::None, Ignored::Stale);
  CHECK(r.sm.grasp() == Grasp::LS);
  check(r.decide(good(Grasp::None, 0)), State::Preshaped, Event::EstimateFailed, State::Preshaped,
        ActionKind::None, Ignored::Stale);
  check(r.code(F | X), State::Preshaped, Event::CoContraction, State::Preshaped, ActionKind::None,
        Ignored::CoContraction);
  r.quiet(0);
  check(r.code(X), State::Preshaped, Event::ExtensorRise, State::Estimating, ActionKind::StartEstimate);
  r.quiet(0);
  const Transition& p = r.decide(good(Grasp::LL));
  check(p, State::Estimating, Event::EstimateOk, State::Preshaped, ActionKind::Preshape);
  CHECK(p.action.grasp == Grasp::LL);
  const Transition& c = r.code(F);
  CHECK(c.action.kind == ActionKind::Close);
  CHECK(c.action.grasp == Grasp::LL);
}

TEST_CASE("GRASPING and HOLDING: repeated close ignored, co-contraction never releases") {
  Rig r;
  r.to_grasping(Grasp::B);
  check(r.code(F), State::Grasping, Event::FlexorRise, State::Grasping, ActionKind::None,
        Ignored::RepeatedTrigger);
  r.quiet(0);
  check(r.code(F | X), State::Grasping, Event::CoContraction, State::Grasping, ActionKind::None,
        Ignored::CoContraction);
  r.quiet(0);
  // extensor during GRASPING (before settled) releases
  check(r.code(X), State::Grasping, Event::ExtensorRise, State::Releasing, ActionKind::Open);

  Rig h;
  h.to_holding(Grasp::TM);
  check(h.code(F), State::Holding, Event::FlexorRise, State::Holding, ActionKind::None,
        Ignored::RepeatedTrigger);
  check(h.code(F | X), State::Holding, Event::CoContraction, State::Holding, ActionKind::None,
        Ignored::CoContraction);
  h.quiet(X);
  h.quiet(0);
  check(h.code(X), State::Holding, Event::ExtensorRise, State::Releasing, ActionKind::Open);
}

TEST_CASE("RELEASING: every command waits for IDLE") {
  Rig r;
  r.to_holding(Grasp::PS);
  r.code(X);
  r.quiet(0);
  check(r.code(X), State::Releasing, Event::ExtensorRise, State::Releasing, ActionKind::None, Ignored::Busy);
  r.quiet(0);
  check(r.code(F), State::Releasing, Event::FlexorRise, State::Releasing, ActionKind::None, Ignored::Busy);
  check(r.code(F | X), State::Releasing, Event::CoContraction, State::Releasing, ActionKind::None,
        Ignored::CoContraction);
  r.quiet(0);
  // the ignored commands did not restart the release timer
  CHECK(r.sm.deadline_us() == r.sm.entered_us() + 3000 * ms);
}

TEST_CASE("a timer and an edge in the same step: the timer fires first") {
  Rig r;
  r.to_holding(Grasp::PM);
  r.code(X);
  r.quiet(0);
  const std::int64_t idle_at = r.sm.deadline_us();
  REQUIRE(r.sm.step(X, idle_at + 20 * ms, &r.out) == Status::Ok);
  REQUIRE(r.out.n == 2);
  check(r.out.t[0], State::Releasing, Event::Timeout, State::Idle, ActionKind::Neutral);
  CHECK(r.out.t[0].t_us == idle_at);
  check(r.out.t[1], State::Idle, Event::ExtensorRise, State::Estimating, ActionKind::StartEstimate);
  CHECK(r.out.actions() == 2);
}

TEST_CASE("reset from every non-idle state goes to IDLE with the neutral posture") {
  for (int target = 1; target < kStateCount; ++target) {
    Rig r;
    const State s = static_cast<State>(target);
    if (s == State::Estimating) r.code(X);
    if (s == State::Preshaped) r.to_preshaped(Grasp::PL);
    if (s == State::Grasping) r.to_grasping(Grasp::PL);
    if (s == State::Holding) r.to_holding(Grasp::PL);
    if (s == State::Releasing) { r.to_holding(Grasp::PL); r.code(X); }
    REQUIRE(r.sm.state() == s);
    r.t += ms;
    REQUIRE(r.sm.reset(r.t, &r.out) == Status::Ok);
    REQUIRE(r.out.n == 1);
    check(r.out.t[0], s, Event::Reset, State::Idle, ActionKind::Neutral);
    CHECK(r.sm.grasp() == Grasp::None);
  }
}

TEST_CASE("co-contraction guard: an edge is held and dropped if the other channel follows") {
  StateMachineConfig c;
  c.cocontraction_guard_us = 50 * ms;
  Rig r(c);
  // extensor, then flexor 30 ms later: one co-contraction, no trigger
  r.quiet(X);
  check(r.code(F | X, 30 * ms), State::Idle, Event::CoContraction, State::Idle, ActionKind::None,
        Ignored::CoContraction);
  r.quiet(0, 100 * ms);
  // extensor alone: fires once the guard has passed, stamped at that step
  r.quiet(X);
  const std::int64_t rose = r.t;
  r.quiet(X, 40 * ms);
  const Transition& tr = r.code(X, 10 * ms);
  check(tr, State::Idle, Event::ExtensorRise, State::Estimating, ActionKind::StartEstimate);
  CHECK(tr.t_us == rose + 50 * ms);
  // tick alone also releases a pending edge
  r.decide(good(Grasp::PM));
  r.quiet(0);
  r.quiet(F);
  r.t += 60 * ms;
  REQUIRE(r.sm.tick(r.t, &r.out) == Status::Ok);
  REQUIRE(r.out.n == 1);
  CHECK(r.out.t[0].action.kind == ActionKind::Close);
}

TEST_CASE("input validation: code range, time going backwards, step_block") {
  Rig r;
  r.t = 100 * ms;
  REQUIRE(r.sm.step(0, r.t, &r.out) == Status::Ok);
  CHECK(r.sm.step(4, r.t + 1, &r.out) == Status::InvalidArgument);
  CHECK(r.sm.step(X, r.t - 1, &r.out) == Status::InvalidArgument);
  CHECK(r.sm.estimate_done(good(Grasp::PL), r.t - 1, &r.out) == Status::InvalidArgument);
  CHECK(r.sm.state() == State::Idle);
  CHECK(r.sm.last_code() == 0);

  // step_block stops after the first sample with a transition
  std::uint8_t codes[100];
  std::memset(codes, 0, sizeof codes);
  codes[37] = X;
  codes[38] = X;
  codes[60] = F;
  long consumed = -1;
  const std::int64_t t0 = 200 * ms;
  REQUIRE(r.sm.step_block(codes, 100, t0, 500, &consumed, &r.out) == Status::Ok);
  CHECK(consumed == 38);
  REQUIRE(r.out.n == 1);
  CHECK(r.out.t[0].action.kind == ActionKind::StartEstimate);
  CHECK(r.out.t[0].t_us == t0 + 37 * 500);
  REQUIRE(r.sm.step_block(codes + 38, 62, t0 + 38 * 500, 500, &consumed, &r.out) == Status::Ok);
  CHECK(consumed == 23);
  CHECK(r.out.t[0].action.ignored == Ignored::NoPreshape);
  REQUIRE(r.sm.step_block(codes + 61, 39, t0 + 61 * 500, 500, &consumed, &r.out) == Status::Ok);
  CHECK(consumed == 39);
  CHECK(r.out.n == 0);
  std::memset(codes, 0, sizeof codes);
  codes[70] = 9;
  StateMachine s2;
  REQUIRE(s2.init({}, 0) == Status::Ok);
  CHECK(s2.step_block(codes, 100, 0, 500, &consumed, &r.out) == Status::InvalidArgument);
  CHECK(consumed == 70);
  CHECK(s2.step_block(codes, 10, 1000000, -1, &consumed, &r.out) == Status::InvalidArgument);
}
