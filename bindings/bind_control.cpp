// Control: the Fig. 6 state machine, stepped from Python with times in microseconds.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bind.hpp"
#include "cvs/state_machine.hpp"

namespace nb = nanobind;

namespace {

using CodeBlock = nb::ndarray<const std::uint8_t, nb::shape<-1>, nb::device::cpu>;

std::vector<cvs::Transition> to_list(const cvs::StepOutput& o) {
  return std::vector<cvs::Transition>(o.t, o.t + o.n);
}

class PyStateMachine {
 public:
  PyStateMachine(std::int64_t release_delay_us, std::int64_t grasp_settle_us, std::int64_t estimate_timeout_us,
                 std::int64_t cocontraction_guard_us, int min_valid_frames, std::int64_t t0_us) {
    cvs::StateMachineConfig c;
    c.release_delay_us = release_delay_us;
    c.grasp_settle_us = grasp_settle_us;
    c.estimate_timeout_us = estimate_timeout_us;
    c.cocontraction_guard_us = cocontraction_guard_us;
    c.min_valid_frames = min_valid_frames;
    if (c.validate() != cvs::Status::Ok)
      throw std::invalid_argument(
          "release_delay_us, grasp_settle_us and estimate_timeout_us must be in (0, 1 h], "
          "cocontraction_guard_us in [0, 1 h] and min_valid_frames in [1, 256]");
    sm_.init(c, t0_us);
  }

  void check_time(std::int64_t t_us) const {
    if (t_us < sm_.now_us())
      throw std::invalid_argument("time went backwards: t_us " + std::to_string(t_us) + " < last " +
                                  std::to_string(sm_.now_us()));
  }

  std::vector<cvs::Transition> step(int code, std::int64_t t_us) {
    if (code < 0 || code > 3) throw std::invalid_argument("code must be in 0..3, got " + std::to_string(code));
    check_time(t_us);
    cvs::StepOutput o;
    sm_.step(static_cast<std::uint8_t>(code), t_us, &o);
    return to_list(o);
  }

  std::pair<long, std::vector<cvs::Transition>> step_block(const CodeBlock& codes, std::int64_t t0_us,
                                                           std::int64_t dt_us) {
    if (dt_us < 0) throw std::invalid_argument("dt_us must be >= 0");
    check_time(t0_us);
    const std::uint8_t* p = codes.data();
    const long n = static_cast<long>(codes.shape(0));
    const std::int64_t s = codes.stride(0);
    cvs::StepOutput o;
    long i = 0;
    {
      nb::gil_scoped_release release;
      for (; i < n; ++i) {
        const std::uint8_t c = p[i * s];
        if (c > 3) break;
        sm_.step(c, t0_us + static_cast<std::int64_t>(i) * dt_us, &o);
        if (o.n > 0) { ++i; break; }
      }
    }
    if (i < n && p[i * s] > 3 && o.n == 0)
      throw std::invalid_argument("codes[" + std::to_string(i) + "] = " + std::to_string(p[i * s]) +
                                  " is not a 2-bit code");
    return {i, to_list(o)};
  }

  std::vector<cvs::Transition> tick(std::int64_t t_us) {
    check_time(t_us);
    cvs::StepOutput o;
    sm_.tick(t_us, &o);
    return to_list(o);
  }

  std::vector<cvs::Transition> estimate_done(int grasp, int n_valid, int n_frames, float short_m, float long_m,
                                             std::int64_t t_us) {
    if (grasp < 0 || grasp > cvs::kGraspCount)
      throw std::invalid_argument("grasp index must be in 0..9 (9 = none), got " + std::to_string(grasp));
    check_time(t_us);
    cvs::Decision d;
    d.grasp = static_cast<cvs::Grasp>(grasp);
    d.n_valid = n_valid;
    d.n_frames = n_frames;
    d.short_m = short_m;
    d.long_m = long_m;
    cvs::StepOutput o;
    sm_.estimate_done(d, t_us, &o);
    return to_list(o);
  }

  std::vector<cvs::Transition> reset(std::int64_t t_us) {
    check_time(t_us);
    cvs::StepOutput o;
    sm_.reset(t_us, &o);
    return to_list(o);
  }

  cvs::StateMachine sm_;
};

}  // namespace

void bind_control(nb::module_& m) {
  nb::enum_<cvs::State>(m, "State")
      .value("IDLE", cvs::State::Idle)
      .value("ESTIMATING", cvs::State::Estimating)
      .value("PRESHAPED", cvs::State::Preshaped)
      .value("GRASPING", cvs::State::Grasping)
      .value("HOLDING", cvs::State::Holding)
      .value("RELEASING", cvs::State::Releasing);
  nb::enum_<cvs::Event>(m, "Event")
      .value("EXTENSOR", cvs::Event::ExtensorRise)
      .value("FLEXOR", cvs::Event::FlexorRise)
      .value("CO_CONTRACTION", cvs::Event::CoContraction)
      .value("ESTIMATE_OK", cvs::Event::EstimateOk)
      .value("ESTIMATE_FAILED", cvs::Event::EstimateFailed)
      .value("TIMEOUT", cvs::Event::Timeout)
      .value("RESET", cvs::Event::Reset);
  nb::enum_<cvs::ActionKind>(m, "ActionKind")
      .value("NONE", cvs::ActionKind::None)
      .value("START_ESTIMATE", cvs::ActionKind::StartEstimate)
      .value("CANCEL_ESTIMATE", cvs::ActionKind::CancelEstimate)
      .value("PRESHAPE", cvs::ActionKind::Preshape)
      .value("CLOSE", cvs::ActionKind::Close)
      .value("OPEN", cvs::ActionKind::Open)
      .value("NEUTRAL", cvs::ActionKind::Neutral);
  nb::enum_<cvs::Ignored>(m, "Ignored")
      .value("NO", cvs::Ignored::No)
      .value("NO_PRESHAPE", cvs::Ignored::NoPreshape)
      .value("REPEATED_TRIGGER", cvs::Ignored::RepeatedTrigger)
      .value("CO_CONTRACTION", cvs::Ignored::CoContraction)
      .value("BUSY", cvs::Ignored::Busy)
      .value("STALE", cvs::Ignored::Stale)
      .value("SETTLED", cvs::Ignored::Settled);
  nb::enum_<cvs::FailReason>(m, "FailReason")
      .value("NONE", cvs::FailReason::None)
      .value("NOTHING_FOUND", cvs::FailReason::NothingFound)
      .value("TOO_FEW_VALID", cvs::FailReason::TooFewValid)
      .value("NO_GRASP", cvs::FailReason::NoGrasp)
      .value("TIMEOUT", cvs::FailReason::Timeout);

  nb::class_<cvs::Transition>(m, "Transition", "One transition of the state machine and its action.")
      .def_ro("t_us", &cvs::Transition::t_us)
      .def_ro("source", &cvs::Transition::from)
      .def_ro("target", &cvs::Transition::to)
      .def_ro("event", &cvs::Transition::event)
      .def_prop_ro("action", [](const cvs::Transition& t) { return t.action.kind; })
      .def_prop_ro("grasp", [](const cvs::Transition& t) { return static_cast<int>(t.action.grasp); },
                   "grasp index (0..8) of a PRESHAPE/CLOSE, 9 otherwise")
      .def_prop_ro("ignored", [](const cvs::Transition& t) { return t.action.ignored; })
      .def_prop_ro("fail", [](const cvs::Transition& t) { return t.action.fail; })
      .def("__repr__", [](const cvs::Transition& t) {
        std::string s = "Transition(" + std::to_string(t.t_us) + " us, " + cvs::state_name(t.from) + " --" +
                        cvs::event_name(t.event) + "--> " + cvs::state_name(t.to) + ", " +
                        cvs::action_name(t.action.kind);
        if (t.action.grasp != cvs::Grasp::None) s += std::string(" ") + cvs::grasp_name(t.action.grasp);
        if (t.action.ignored != cvs::Ignored::No) s += std::string(" [") + cvs::ignored_name(t.action.ignored) + "]";
        if (t.action.fail != cvs::FailReason::None) s += std::string(" (") + cvs::fail_name(t.action.fail) + ")";
        return s + ")";
      });

  nb::class_<PyStateMachine>(m, "StateMachine", "The paper's Fig. 6 state machine (time passed in, in us).")
      .def(nb::init<std::int64_t, std::int64_t, std::int64_t, std::int64_t, int, std::int64_t>(), nb::kw_only(),
           nb::arg("release_delay_us") = 3000000, nb::arg("grasp_settle_us") = 1000000,
           nb::arg("estimate_timeout_us") = 6000000, nb::arg("cocontraction_guard_us") = 0,
           nb::arg("min_valid_frames") = 3, nb::arg("t0_us") = 0)
      .def("step", &PyStateMachine::step, nb::arg("code"), nb::arg("t_us"))
      .def("step_block", &PyStateMachine::step_block, nb::arg("codes"), nb::arg("t0_us"), nb::arg("dt_us"),
           "Step codes[i] at t0_us + i*dt_us; stops after the first sample with a transition. "
           "Returns (consumed, transitions).")
      .def("tick", &PyStateMachine::tick, nb::arg("t_us"))
      .def("estimate_done", &PyStateMachine::estimate_done, nb::arg("grasp"), nb::arg("n_valid"),
           nb::arg("n_frames"), nb::arg("short_m"), nb::arg("long_m"), nb::arg("t_us"))
      .def("reset", &PyStateMachine::reset, nb::arg("t_us"))
      .def_prop_ro("state", [](const PyStateMachine& p) { return p.sm_.state(); })
      .def_prop_ro("grasp", [](const PyStateMachine& p) { return static_cast<int>(p.sm_.grasp()); })
      .def_prop_ro("now_us", [](const PyStateMachine& p) { return p.sm_.now_us(); })
      .def_prop_ro("entered_us", [](const PyStateMachine& p) { return p.sm_.entered_us(); })
      .def_prop_ro("deadline_us", [](const PyStateMachine& p) { return p.sm_.deadline_us(); })
      .def_prop_ro("last_code", [](const PyStateMachine& p) { return p.sm_.last_code(); });

  m.def("transition_table", []() {
    int n = 0;
    const cvs::TransitionRow* rows = cvs::transition_table(&n);
    std::vector<std::tuple<std::string, std::string, std::string, std::string, std::string>> out;
    for (int i = 0; i < n; ++i) {
      const auto& r = rows[i];
      out.emplace_back(r.from == cvs::kAnyState ? "*" : cvs::state_name(static_cast<cvs::State>(r.from)),
                       cvs::event_name(r.event),
                       r.to == cvs::kSameState ? "=" : cvs::state_name(static_cast<cvs::State>(r.to)),
                       cvs::action_name(r.action), cvs::ignored_name(r.ignored));
    }
    return out;
  }, "The transition table as (from, event, to, action, ignored-because) rows; '*' any, '=' same.");
}
