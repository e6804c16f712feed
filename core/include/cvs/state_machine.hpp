// The control state machine of the paper's Fig. 6, driven by the 2-bit EMG code.
//
//   IDLE (neutral, all fingers 60 %) --extensor--> ESTIMATING --decision--> PRESHAPED
//   --flexor--> GRASPING --settled--> HOLDING --extensor--> RELEASING --3 s--> IDLE
//
// It reacts to rising edges of the two bits, never to levels; a rising edge while the other bit is
// (or becomes, within the co-contraction guard) active is a co-contraction and is ignored in every
// state. It has no clock: time is passed in (microseconds, monotonic). It touches no I/O: every
// step returns the transitions it took, each with the action the controller must carry out.
// The whole behaviour is the table kTransitions in state_machine.cpp.
#pragma once
#include <cstdint>

#include "cvs/emg.hpp"
#include "cvs/median.hpp"
#include "cvs/rules.hpp"
#include "cvs/status.hpp"

namespace cvs {

enum class State : std::uint8_t { Idle = 0, Estimating, Preshaped, Grasping, Holding, Releasing };
constexpr int kStateCount = 6;

/// What the machine recognised in its input.
enum class Event : std::uint8_t {
  ExtensorRise = 0,  ///< bit 1 rose while bit 0 stayed off
  FlexorRise,        ///< bit 0 rose while bit 1 stayed off
  CoContraction,     ///< a rise while the other bit was active, or both within the guard
  EstimateOk,        ///< estimate_done() with a grasp and enough valid frames
  EstimateFailed,    ///< estimate_done() with no grasp or too few valid frames
  Timeout,           ///< the current state's timer ran out
  Reset,             ///< reset() from the controller (e.g. a hand fault)
};
constexpr int kEventCount = 7;

/// What the controller must do.
enum class ActionKind : std::uint8_t {
  None = 0,        ///< nothing (the event was ignored; `ignored` says why)
  StartEstimate,   ///< run the vision estimate (rolling: decide now; paper: collect N frames)
  CancelEstimate,  ///< stop collecting frames; the hand stays neutral
  Preshape,        ///< move the fingers to grasp's preshape (position control)
  Close,           ///< close with grasp's forces (force control)
  Open,            ///< open the hand, release the object
  Neutral,         ///< back to the neutral posture (all fingers 60 %)
};

/// Why an event produced no action (ActionKind::None).
enum class Ignored : std::uint8_t {
  No = 0,
  NoPreshape,       ///< flexor before any preshape: never a close without a preshape
  RepeatedTrigger,  ///< the same command again while it is being carried out
  CoContraction,    ///< ambiguous command
  Busy,             ///< the hand is releasing; commands wait for IDLE
  Stale,            ///< an estimate result arrived outside ESTIMATING
  Settled,          ///< GRASPING -> HOLDING: no command needed
};

/// Why an estimate failed (Event::EstimateFailed / Timeout in ESTIMATING).
enum class FailReason : std::uint8_t { None = 0, NothingFound, TooFewValid, NoGrasp, Timeout };

struct Action {
  ActionKind kind = ActionKind::None;
  Grasp grasp = Grasp::None;           ///< Preshape / Close
  Ignored ignored = Ignored::No;
  FailReason fail = FailReason::None;  ///< CancelEstimate after a failed estimate or a timeout
};

struct Transition {
  std::int64_t t_us = 0;
  State from = State::Idle;
  State to = State::Idle;
  Event event = Event::Reset;
  Action action{};
};

/// Timers [microseconds]. 0 disables a timer where noted.
struct StateMachineConfig {
  std::int64_t release_delay_us = 3000000;    ///< RELEASING -> IDLE (the paper: 3 s)
  std::int64_t grasp_settle_us = 1000000;     ///< GRASPING -> HOLDING
  std::int64_t estimate_timeout_us = 6000000; ///< ESTIMATING without a result -> IDLE
  std::int64_t cocontraction_guard_us = 0;    ///< hold an edge this long; drop it if the other bit rises
  int min_valid_frames = 3;                   ///< fewer valid frames in a decision: failed estimate
  /// Ok when every timer is in [0, 1 h], release/settle/timeout positive, min_valid_frames in [1, 256].
  Status validate() const noexcept;
};

/// Capacity of one step's output: at most a timer, a pending edge and a new edge.
constexpr int kMaxTransitionsPerStep = 4;

struct StepOutput {
  int n = 0;
  Transition t[kMaxTransitionsPerStep];
  /// Non-None actions among the transitions.
  int actions() const noexcept;
};

/// One row of the transition table. `from` / `to` may be kAnyState / kSameState.
struct TransitionRow {
  std::uint8_t from;
  Event event;
  std::uint8_t to;
  ActionKind action;
  Ignored ignored;
};
constexpr std::uint8_t kAnyState = 0xFF;
constexpr std::uint8_t kSameState = 0xFF;
/// The table itself (first matching row wins), for documentation and tests.
const TransitionRow* transition_table(int* n_rows) noexcept;

const char* state_name(State s) noexcept;
const char* event_name(Event e) noexcept;
const char* action_name(ActionKind a) noexcept;
const char* ignored_name(Ignored i) noexcept;
const char* fail_name(FailReason f) noexcept;

class StateMachine {
 public:
  /// Validates cfg and starts in IDLE at time t0_us (the hand is assumed neutral).
  Status init(const StateMachineConfig& cfg, std::int64_t t0_us = 0) noexcept;

  /// Feed the 2-bit code valid at time t_us (non-decreasing). Fires due timers first, then edges.
  /// InvalidArgument (and no change) for a code above 3 or time going backwards.
  Status step(std::uint8_t code, std::int64_t t_us, StepOutput* out) noexcept;
  /// Timers only (no new code), e.g. between EMG blocks.
  Status tick(std::int64_t t_us, StepOutput* out) noexcept;
  /// Step over a block of codes at t0_us + i * dt_us, stopping after the first sample whose step
  /// produced a transition (so the controller can act on it, e.g. answer with estimate_done(),
  /// before the next sample). `*consumed` is the number of codes processed; `out` holds that
  /// sample's transitions (n = 0 when the whole block passed without one).
  Status step_block(const std::uint8_t* codes, long n, std::int64_t t0_us, std::int64_t dt_us,
                    long* consumed, StepOutput* out) noexcept;
  /// The result of the estimate asked for by StartEstimate.
  Status estimate_done(const Decision& d, std::int64_t t_us, StepOutput* out) noexcept;
  /// Back to IDLE from any state (emits Neutral unless already idle).
  Status reset(std::int64_t t_us, StepOutput* out) noexcept;

  State state() const noexcept { return state_; }
  Grasp grasp() const noexcept { return grasp_; }
  std::uint8_t last_code() const noexcept { return code_; }
  std::int64_t entered_us() const noexcept { return entered_us_; }
  std::int64_t now_us() const noexcept { return now_us_; }
  /// Time of the state's timer, or -1 when it has none.
  std::int64_t deadline_us() const noexcept;
  const StateMachineConfig& config() const noexcept { return cfg_; }

 private:
  Status advance(std::int64_t t_us) noexcept;
  void fire(Event e, std::int64_t t_us, Grasp g, FailReason fail, StepOutput* out) noexcept;
  void fire_timers(std::int64_t t_us, StepOutput* out) noexcept;

  StateMachineConfig cfg_{};
  State state_ = State::Idle;
  Grasp grasp_ = Grasp::None;
  std::uint8_t code_ = 0;
  std::int64_t now_us_ = 0;
  std::int64_t entered_us_ = 0;
  // an edge held for the co-contraction guard
  bool pending_ = false;
  Event pending_event_ = Event::ExtensorRise;
  std::int64_t pending_us_ = 0;
  bool ok_ = false;
};

}  // namespace cvs
