// The core's configuration structs filled from the package's TOML defaults (compiled into
// cvs/defaults_generated.hpp at build time), converted exactly as the Python package converts
// them when it hands them to the core (doubles rounded to float, times in microseconds).
#pragma once
#include <cstdint>

#include "cvs/defaults_generated.hpp"
#include "cvs/emg.hpp"
#include "cvs/rules.hpp"
#include "cvs/state_machine.hpp"
#include "cvs/vision_config.hpp"

namespace cvs::fw {

// vision, hand and rules map key for key onto the core's structs: generated (make_*), and the
// build fails when a struct member has no key in the TOML file.
inline VisionConfig default_vision_config() noexcept { return cvs::defaults::make_vision(); }
inline HandGeometry default_hand_geometry() noexcept { return cvs::defaults::make_hand(); }
inline RuleFractions default_rule_fractions() noexcept { return cvs::defaults::make_rules(); }

inline EmgConfig default_emg_config() noexcept {
  namespace d = cvs::defaults::emg;
  EmgConfig c;
  c.mav.window_samples = d::window_samples;
  c.mav.hop_samples = d::hop_samples;
  c.mav.full_scale = static_cast<float>(d::full_scale_v);
  c.threshold[static_cast<int>(EmgChannel::Flexor)] =
      ThresholdConfig{static_cast<float>(d::flexor_on), static_cast<float>(d::flexor_off), d::min_on_samples,
                      d::min_off_samples};
  c.threshold[static_cast<int>(EmgChannel::Extensor)] =
      ThresholdConfig{static_cast<float>(d::extensor_on), static_cast<float>(d::extensor_off), d::min_on_samples,
                      d::min_off_samples};
  c.dc_alpha = static_cast<float>(d::dc_alpha);
  return c;
}

/// Sample period of the EMG input [us], as the Python controller rounds it.
inline constexpr std::int64_t emg_sample_period_us() noexcept {
  const double us = 1e6 / cvs::defaults::emg::sample_rate_hz;
  return static_cast<std::int64_t>(us + 0.5);
}

inline StateMachineConfig default_state_machine_config() noexcept {
  namespace d = cvs::defaults::control;
  StateMachineConfig c;
  c.release_delay_us = d::release_delay_us;
  c.grasp_settle_us = d::grasp_settle_us;
  c.estimate_timeout_us = d::estimate_timeout_us;
  c.cocontraction_guard_us = d::cocontraction_guard_us;
  c.min_valid_frames = cvs::defaults::vision::min_valid_frames;
  return c;
}

}  // namespace cvs::fw
