// The distance readings behind one decision: which of them measured the target.
#pragma once

#include "cvs/camera.hpp"

namespace cvs {

/// The reading the frames of one decision agree on, and which frames misread.
///
/// The ultrasound sensor reports the first echo strong enough to cross its threshold. The target
/// the user points at is the nearest thing in the beam, but a small or rounded target returns
/// little energy, and in some frames the echo of a surface behind it (the wall, a background
/// object) is the first to cross: those readings are too long, by much more than the sensor's
/// noise. Over the frames of one decision the readings therefore fall into clusters; the target's
/// is the nearest one that at least `min_agree` frames (and a fifth of the valid readings) share.
struct DistanceConsensus {
  bool ok = false;        ///< some cluster qualified
  float distance_m = 0;   ///< the median of that cluster
  int n_agree = 0;        ///< readings in it
  int n_valid = 0;        ///< finite readings in [min_m, max_m]
};

/// Readings within max(gap_m, gap_fraction * reading) of their neighbour (sorted) are one
/// cluster. `n` may be at most 256; NaN or out-of-range readings are ignored.
DistanceConsensus distance_consensus(const float* readings, int n, float min_m, float max_m, int min_agree = 2,
                                     float gap_m = 0.03f, float gap_fraction = 0.08f) noexcept;

/// Whether `reading` belongs to the consensus cluster (same tolerance as the clustering).
bool agrees_with(const DistanceConsensus& c, float reading, float gap_m = 0.03f, float gap_fraction = 0.08f) noexcept;

/// The depth along the optical axis [m] of the target seen at pixel (px, py), from a range
/// `range_m` measured by a ranger mounted at (ox_m, oy_m, oz_m) (x right, y down, z forward of
/// the lens, in metres; camera axes). An ultrasound ranger reports the length of the echo's path from its
/// own transducer, not the depth the pinhole model scales with: a target below the optical axis
/// and beside the ranger is further from it than its depth (a small object on the table 8 cm
/// below a camera at 30 cm, its ranger 3 cm to the side, reads about 3 % long). The target's
/// point is taken on the ray through (px, py); the depth z > 0 solves |z (xn, yn, 1) - o| =
/// range. `range_m` itself when no such depth exists (a range shorter than the ray passes the
/// ranger) or the input is not finite.
float range_to_depth(const CameraModel& cam, float ox_m, float oy_m, float oz_m, float range_m, float px,
                     float py) noexcept;

}  // namespace cvs
