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

inline VisionConfig default_vision_config() noexcept {
  namespace d = cvs::defaults::vision;
  VisionConfig c;
  c.edge_threshold_min = static_cast<float>(d::edge_threshold_min);
  c.edge_noise_factor = static_cast<float>(d::edge_noise_factor);
  c.close_radius_px = d::close_radius_px;
  c.open_radius_px = d::open_radius_px;
  c.min_region_px = d::min_region_px;
  c.max_region_fraction = static_cast<float>(d::max_region_fraction);
  c.seed_search_radius = static_cast<float>(d::seed_search_radius);
  c.laser_enabled = d::laser_enabled;
  c.laser_min_red = static_cast<std::uint8_t>(d::laser_min_red);
  c.laser_min_excess = static_cast<std::uint8_t>(d::laser_min_excess);
  c.laser_max_pixels = d::laser_max_pixels;
  c.laser_search_fraction = static_cast<float>(d::laser_search_fraction);
  c.subpixel_extents = d::subpixel_extents;
  c.distance_min_m = static_cast<float>(d::distance_min_m);
  c.distance_max_m = static_cast<float>(d::distance_max_m);
  return c;
}

inline HandGeometry default_hand_geometry() noexcept {
  namespace d = cvs::defaults::hand;
  HandGeometry h;
  h.palm_width_m = static_cast<float>(d::palm_width_m);
  h.max_aperture_palmar_m = static_cast<float>(d::max_aperture_palmar_m);
  h.max_aperture_lateral_m = static_cast<float>(d::max_aperture_lateral_m);
  h.max_aperture_pad_m = static_cast<float>(d::max_aperture_pad_m);
  return h;
}

inline RuleFractions default_rule_fractions() noexcept {
  namespace d = cvs::defaults::rules;
  RuleFractions f;
  f.large_of_palm = static_cast<float>(d::large_of_palm);
  f.wide_of_palmar = static_cast<float>(d::wide_of_palmar);
  f.palmar_small_of_palmar = static_cast<float>(d::palmar_small_of_palmar);
  f.palmar_medium_of_palmar = static_cast<float>(d::palmar_medium_of_palmar);
  f.lateral_small_of_lateral = static_cast<float>(d::lateral_small_of_lateral);
  f.lateral_medium_of_lateral = static_cast<float>(d::lateral_medium_of_lateral);
  f.pinch_of_pad = static_cast<float>(d::pinch_of_pad);
  f.tripod_small_of_pad = static_cast<float>(d::tripod_small_of_pad);
  return f;
}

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
