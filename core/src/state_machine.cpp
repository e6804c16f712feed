#include "cvs/state_machine.hpp"

namespace cvs {

namespace {

using S = State;
using E = Event;
using A = ActionKind;
using I = Ignored;

constexpr std::uint8_t st(State s) { return static_cast<std::uint8_t>(s); }
constexpr std::uint8_t ANY = kAnyState;
constexpr std::uint8_t SAME = kSameState;

// The paper's Fig. 6 as a table. First matching row wins; every (state, event) pair has a row
// (checked by the tests), so nothing is ever handled by omission.
constexpr TransitionRow kTransitions[] = {
    // from              event               to                  action              ignored
    {st(S::Idle),       E::ExtensorRise,   st(S::Estimating),  A::StartEstimate,  I::No},
    {st(S::Idle),       E::FlexorRise,     SAME,               A::None,           I::NoPreshape},
    {st(S::Idle),       E::CoContraction,  SAME,               A::None,           I::CoContraction},
    {st(S::Idle),       E::Reset,          SAME,               A::None,           I::RepeatedTrigger},

    {st(S::Estimating), E::EstimateOk,     st(S::Preshaped),   A::Preshape,       I::No},
    {st(S::Estimating), E::EstimateFailed, st(S::Idle),        A::CancelEstimate, I::No},
    {st(S::Estimating), E::Timeout,        st(S::Idle),        A::CancelEstimate, I::No},
    {st(S::Estimating), E::ExtensorRise,   SAME,               A::None,           I::RepeatedTrigger},
    {st(S::Estimating), E::FlexorRise,     SAME,               A::None,           I::NoPreshape},
    {st(S::Estimating), E::CoContraction,  SAME,               A::None,           I::CoContraction},

    {st(S::Preshaped),  E::FlexorRise,     st(S::Grasping),    A::Close,          I::No},
    {st(S::Preshaped),  E::ExtensorRise,   st(S::Estimating),  A::StartEstimate,  I::No},  // re-aim
    {st(S::Preshaped),  E::CoContraction,  SAME,               A::None,           I::CoContraction},

    {st(S::Grasping),   E::Timeout,        st(S::Holding),     A::None,           I::Settled},
    {st(S::Grasping),   E::ExtensorRise,   st(S::Releasing),   A::Open,           I::No},
    {st(S::Grasping),   E::FlexorRise,     SAME,               A::None,           I::RepeatedTrigger},
    {st(S::Grasping),   E::CoContraction,  SAME,               A::None,           I::CoContraction},

    {st(S::Holding),    E::ExtensorRise,   st(S::Releasing),   A::Open,           I::No},
    {st(S::Holding),    E::FlexorRise,     SAME,               A::None,           I::RepeatedTrigger},
    {st(S::Holding),    E::CoContraction,  SAME,               A::None,           I::CoContraction},

    {st(S::Releasing),  E::Timeout,        st(S::Idle),        A::Neutral,        I::No},
    {st(S::Releasing),  E::ExtensorRise,   SAME,               A::None,           I::Busy},
    {st(S::Releasing),  E::FlexorRise,     SAME,               A::None,           I::Busy},
    {st(S::Releasing),  E::CoContraction,  SAME,               A::None,           I::CoContraction},

    {ANY,               E::EstimateOk,     SAME,               A::None,           I::Stale},
    {ANY,               E::EstimateFailed, SAME,               A::None,           I::Stale},
    {ANY,               E::Timeout,        SAME,               A::None,           I::Stale},
    {ANY,               E::Reset,          st(S::Idle),        A::Neutral,        I::No},
};
constexpr int kRowCount = static_cast<int>(sizeof(kTransitions) / sizeof(kTransitions[0]));

constexpr std::int64_t kHourUs = 3600LL * 1000000LL;

}  // namespace

const TransitionRow* transition_table(int* n_rows) noexcept {
  if (n_rows) *n_rows = kRowCount;
  return kTransitions;
}

Status StateMachineConfig::validate() const noexcept {
  auto in_range = [](std::int64_t v, bool zero_ok) {
    return v <= kHourUs && (zero_ok ? v >= 0 : v > 0);
  };
  if (!in_range(release_delay_us, false) || !in_range(grasp_settle_us, false) ||
      !in_range(estimate_timeout_us, false) || !in_range(cocontraction_guard_us, true))
    return Status::InvalidArgument;
  if (min_valid_frames < 1 || min_valid_frames > 256) return Status::InvalidArgument;
  return Status::Ok;
}

int StepOutput::actions() const noexcept {
  int k = 0;
  for (int i = 0; i < n; ++i) k += t[i].action.kind != ActionKind::None;
  return k;
}

Status StateMachine::init(const StateMachineConfig& cfg, std::int64_t t0_us) noexcept {
  ok_ = false;
  const Status s = cfg.validate();
  if (s != Status::Ok) return s;
  cfg_ = cfg;
  state_ = State::Idle;
  grasp_ = Grasp::None;
  code_ = 0;
  now_us_ = t0_us;
  entered_us_ = t0_us;
  pending_ = false;
  ok_ = true;
  return Status::Ok;
}

std::int64_t StateMachine::deadline_us() const noexcept {
  switch (state_) {
    case State::Estimating: return entered_us_ + cfg_.estimate_timeout_us;
    case State::Grasping: return entered_us_ + cfg_.grasp_settle_us;
    case State::Releasing: return entered_us_ + cfg_.release_delay_us;
    default: return -1;
  }
}

Status StateMachine::advance(std::int64_t t_us) noexcept {
  if (!ok_) return Status::NotInitialised;
  if (t_us < now_us_) return Status::InvalidArgument;
  now_us_ = t_us;
  return Status::Ok;
}

void StateMachine::fire(Event e, std::int64_t t_us, Grasp g, FailReason fail,
                        StepOutput* out) noexcept {
  const TransitionRow* row = nullptr;
  for (int i = 0; i < kRowCount; ++i) {
    const TransitionRow& r = kTransitions[i];
    if ((r.from == kAnyState || r.from == st(state_)) && r.event == e) { row = &r; break; }
  }
  if (row == nullptr) return;  // unreachable: the tests check the table is complete
  Transition tr;
  tr.t_us = t_us;
  tr.from = state_;
  tr.event = e;
  tr.to = row->to == kSameState ? state_ : static_cast<State>(row->to);
  tr.action.kind = row->action;
  tr.action.ignored = row->ignored;
  tr.action.fail = fail;
  if (row->action == ActionKind::Preshape) grasp_ = g;
  if (row->action == ActionKind::Preshape || row->action == ActionKind::Close)
    tr.action.grasp = grasp_;
  if (tr.to == State::Idle) grasp_ = Grasp::None;
  if (tr.to != state_ || row->action != ActionKind::None) {
    // a state change or a command restarts the state's timer (re-aim re-enters ESTIMATING)
    entered_us_ = t_us;
  }
  state_ = tr.to;
  if (out && out->n < kMaxTransitionsPerStep) out->t[out->n++] = tr;
}

void StateMachine::fire_timers(std::int64_t t_us, StepOutput* out) noexcept {
  // bounded: no state's timer leads into another timed state
  for (int k = 0; k < 2; ++k) {
    const std::int64_t d = deadline_us();
    if (d < 0 || t_us < d) return;
    fire(Event::Timeout, d, Grasp::None,
         state_ == State::Estimating ? FailReason::Timeout : FailReason::None, out);
  }
}

Status StateMachine::tick(std::int64_t t_us, StepOutput* out) noexcept {
  if (out) out->n = 0;
  const Status s = advance(t_us);
  if (s != Status::Ok) return s;
  fire_timers(t_us, out);
  if (pending_ && t_us >= pending_us_ + cfg_.cocontraction_guard_us) {
    pending_ = false;
    fire(pending_event_, t_us, Grasp::None, FailReason::None, out);
  }
  return Status::Ok;
}

Status StateMachine::step(std::uint8_t code, std::int64_t t_us, StepOutput* out) noexcept {
  if (out) out->n = 0;
  if (code > 3) return Status::InvalidArgument;
  if (!ok_) return Status::NotInitialised;
  if (t_us < now_us_) return Status::InvalidArgument;
  StepOutput local;
  StepOutput* o = out ? out : &local;
  tick(t_us, o);
  const std::uint8_t prev = code_;
  const std::uint8_t rise = static_cast<std::uint8_t>(code & ~prev);
  code_ = code;
  // the other bit of a pending edge rose within the guard: co-contraction, drop the edge
  if (pending_) {
    const std::uint8_t other =
        pending_event_ == Event::ExtensorRise ? kCodeFlexor : kCodeExtensor;
    if (rise & other) {
      pending_ = false;
      fire(Event::CoContraction, t_us, Grasp::None, FailReason::None, o);
      return Status::Ok;
    }
  }
  if (rise == 0) return Status::Ok;
  Event e;
  if (rise == (kCodeFlexor | kCodeExtensor)) {
    e = Event::CoContraction;
  } else {
    const std::uint8_t other = rise == kCodeFlexor ? kCodeExtensor : kCodeFlexor;
    if (prev & other) {
      e = Event::CoContraction;
    } else {
      e = rise == kCodeFlexor ? Event::FlexorRise : Event::ExtensorRise;
    }
  }
  if (e != Event::CoContraction && cfg_.cocontraction_guard_us > 0) {
    if (!pending_) {
      pending_ = true;
      pending_event_ = e;
      pending_us_ = t_us;
    }
    return Status::Ok;
  }
  fire(e, t_us, Grasp::None, FailReason::None, o);
  return Status::Ok;
}

Status StateMachine::step_block(const std::uint8_t* codes, long n, std::int64_t t0_us,
                                std::int64_t dt_us, long* consumed, StepOutput* out) noexcept {
  if (consumed) *consumed = 0;
  if (out) out->n = 0;
  if (!ok_) return Status::NotInitialised;
  if (n < 0 || (n > 0 && codes == nullptr) || dt_us < 0) return Status::InvalidArgument;
  StepOutput local;
  StepOutput* o = out ? out : &local;
  for (long i = 0; i < n; ++i) {
    const Status s = step(codes[i], t0_us + static_cast<std::int64_t>(i) * dt_us, o);
    if (s != Status::Ok) {
      if (consumed) *consumed = i;
      return s;
    }
    if (o->n > 0) {
      if (consumed) *consumed = i + 1;
      return Status::Ok;
    }
  }
  if (consumed) *consumed = n;
  return Status::Ok;
}

Status StateMachine::estimate_done(const Decision& d, std::int64_t t_us, StepOutput* out) noexcept {
  if (out) out->n = 0;
  const Status s = advance(t_us);
  if (s != Status::Ok) return s;
  StepOutput local;
  StepOutput* o = out ? out : &local;
  fire_timers(t_us, o);
  FailReason why = FailReason::None;
  if (d.n_valid <= 0) {
    why = FailReason::NothingFound;
  } else if (d.n_valid < cfg_.min_valid_frames) {
    why = FailReason::TooFewValid;
  } else if (d.grasp == Grasp::None || static_cast<int>(d.grasp) >= kGraspCount) {
    why = FailReason::NoGrasp;
  }
  if (why == FailReason::None) {
    fire(Event::EstimateOk, t_us, d.grasp, why, o);
  } else {
    fire(Event::EstimateFailed, t_us, Grasp::None, why, o);
  }
  return Status::Ok;
}

Status StateMachine::reset(std::int64_t t_us, StepOutput* out) noexcept {
  if (out) out->n = 0;
  const Status s = advance(t_us);
  if (s != Status::Ok) return s;
  pending_ = false;
  fire(Event::Reset, t_us, Grasp::None, FailReason::None, out);
  return Status::Ok;
}

const char* state_name(State s) noexcept {
  switch (s) {
    case State::Idle: return "IDLE";
    case State::Estimating: return "ESTIMATING";
    case State::Preshaped: return "PRESHAPED";
    case State::Grasping: return "GRASPING";
    case State::Holding: return "HOLDING";
    case State::Releasing: return "RELEASING";
  }
  return "?";
}

const char* event_name(Event e) noexcept {
  switch (e) {
    case Event::ExtensorRise: return "EXTENSOR";
    case Event::FlexorRise: return "FLEXOR";
    case Event::CoContraction: return "CO_CONTRACTION";
    case Event::EstimateOk: return "ESTIMATE_OK";
    case Event::EstimateFailed: return "ESTIMATE_FAILED";
    case Event::Timeout: return "TIMEOUT";
    case Event::Reset: return "RESET";
  }
  return "?";
}

const char* action_name(ActionKind a) noexcept {
  switch (a) {
    case ActionKind::None: return "NONE";
    case ActionKind::StartEstimate: return "START_ESTIMATE";
    case ActionKind::CancelEstimate: return "CANCEL_ESTIMATE";
    case ActionKind::Preshape: return "PRESHAPE";
    case ActionKind::Close: return "CLOSE";
    case ActionKind::Open: return "OPEN";
    case ActionKind::Neutral: return "NEUTRAL";
  }
  return "?";
}

const char* ignored_name(Ignored i) noexcept {
  switch (i) {
    case Ignored::No: return "";
    case Ignored::NoPreshape: return "no preshape";
    case Ignored::RepeatedTrigger: return "repeated trigger";
    case Ignored::CoContraction: return "co-contraction";
    case Ignored::Busy: return "releasing";
    case Ignored::Stale: return "stale";
    case Ignored::Settled: return "settled";
  }
  return "?";
}

const char* fail_name(FailReason f) noexcept {
  switch (f) {
    case FailReason::None: return "";
    case FailReason::NothingFound: return "nothing found";
    case FailReason::TooFewValid: return "too few valid frames";
    case FailReason::NoGrasp: return "no grasp";
    case FailReason::Timeout: return "timeout";
  }
  return "?";
}

}  // namespace cvs
