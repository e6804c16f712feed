#include "bind.hpp"

NB_MODULE(_core, m) {
  m.doc() = "cvs-embedded C++ core: vision pipeline, rules, EMG and the control state machine";
  bind_rules(m);
  bind_vision(m);
  bind_emg(m);
  bind_control(m);
}
