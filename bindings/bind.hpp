// Registration functions, one per bind_*.cpp file.
#pragma once
#include <nanobind/nanobind.h>

void bind_vision(nanobind::module_& m);
void bind_rules(nanobind::module_& m);
void bind_emg(nanobind::module_& m);
void bind_control(nanobind::module_& m);
// Further parts of the core register themselves here (emg, state machine, ...).
