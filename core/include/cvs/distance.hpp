// The distance readings behind one decision: which of them measured the target.
#pragma once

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

}  // namespace cvs
