// The result of measuring one frame.
#pragma once
#include <cstdint>

namespace cvs {

/// Why a frame gave no measurement (Reason::None when found).
enum class Reason : std::uint8_t {
  None = 0,
  NoRegion,         ///< no closed region at or near the seed
  RegionTooSmall,   ///< the region under the seed is below min_region_px
  RegionTooLarge,   ///< the region covers most of the frame (no object boundary)
  TooComplex,       ///< more runs than the workspace holds (extreme texture)
  InvalidDistance,  ///< distance NaN, non-positive or outside the sensor range
  InvalidFrame,     ///< null or empty frame
  FrameTooLarge,    ///< frame larger than the workspace
  NotInitialised,   ///< engine not initialised
};

const char* reason_name(Reason r) noexcept;

/// Where the seed point (the pointed-at pixel) came from.
enum class SeedSource : std::uint8_t { Laser = 0, Aim, Centre };

struct Measurement {
  bool found = false;
  Reason reason = Reason::None;
  float short_m = 0.0f;    ///< short axis S [m]
  float long_m = 0.0f;     ///< long axis L [m]
  float short_px = 0.0f;   ///< short axis [px]
  float long_px = 0.0f;    ///< long axis [px]
  float angle_rad = 0.0f;  ///< orientation of the long axis from the image x axis (y down), in (-pi/2, pi/2]
  float centroid_x = 0.0f; ///< region centroid [px]
  float centroid_y = 0.0f;
  std::int32_t area_px = 0;
  float seed_x = 0.0f;     ///< the seed point used [px]
  float seed_y = 0.0f;
  SeedSource seed_source = SeedSource::Centre;
  bool truncated = false;  ///< the region touches the frame border: L (and S) are lower bounds
  float distance_m = 0.0f; ///< the distance used for the metric size
  float edge_threshold = 0.0f;  ///< the colour-gradient threshold used on this frame
  float depth_factor = 1.0f;    ///< round-object correction applied to short_m (1: none)
  /// distance_m is the depth of the target's base on the table (VisionConfig::camera_height_m),
  /// the distance given being that far from it (an echo of the wall behind a small target)
  bool distance_from_image = false;
};

}  // namespace cvs
