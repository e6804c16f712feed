// Tunable parameters of the vision pipeline (defaults mirror python/cvs_embedded/data/defaults.toml).
#pragma once
#include <cstdint>

#include "cvs/status.hpp"

namespace cvs {

struct VisionConfig {
  // --- colour edge map (vector Sobel gradient over B, G, R) -------------------------------
  /// Lower bound of the edge threshold on the colour gradient magnitude
  /// sqrt(sum_c gx_c^2 + gy_c^2) with 3x3 Sobel kernels (a step of 10 grey levels in one
  /// channel gives 40).
  float edge_threshold_min = 48.0f;
  /// The threshold is max(edge_threshold_min, edge_noise_factor * median gradient), the median
  /// estimated on a sparse grid: it rises with sensor noise and background texture.
  float edge_noise_factor = 3.0f;
  // --- regions -------------------------------------------------------------------------------
  int close_radius_px = 1;  ///< closing of the edge map: bridges gaps of up to 2r pixels
  int open_radius_px = 2;   ///< opening of the filled regions: removes lines thinner than 2r+1
  int min_region_px = 24;   ///< smallest target region [pixels]
  float max_region_fraction = 0.85f;  ///< a region covering more of the frame is rejected
  /// A non-edge region under the seed that reaches the frame border on one side only, over at
  /// most this fraction of that side, and covers at most this fraction of the frame, is an object
  /// cut by the border (a tall bottle at 30 cm), not background.
  float cut_object_max_fraction = 0.5f;
  /// When the seed falls outside every region, take the nearest one within this radius,
  /// as a fraction of the image diagonal.
  float seed_search_radius = 0.06f;
  /// Cast shadows: an enclosed region beside the object (sticking out of the column span of the
  /// region under the seed, in its lower part) whose colour is the adjacent ground's, darker by a
  /// factor within [shadow_min_ratio, shadow_max_ratio] and with its chromaticity within
  /// shadow_chroma_tolerance, is background.
  bool shadow_rejection = true;
  float shadow_min_ratio = 0.15f;
  float shadow_max_ratio = 0.92f;
  float shadow_chroma_tolerance = 0.035f;
  /// Rebuild the target from the parts (non-edge regions) touching the face under the seed while
  /// their union stays nearly convex (solidity at least part_min_solidity): another object seen
  /// beside or behind the target is not taken in (core/src/parts.hpp).
  bool part_grouping = true;
  float part_min_solidity = 0.9f;
  /// Measure the short axis on the face under the seed when it spans the target
  /// (face_short_extent): excludes top faces seen from above and shadows along the base; and the
  /// long axis when that face is nearly the target's whole length (face_long_extent): an
  /// upright box's or can's front without the top face seen above it.
  bool face_refinement = true;
  /// Measure the short axis of an elongated target (L >= 3 S: a lying pen, a pen box) as the
  /// thickness of its 1 px slices across the long axis (where most agree), each from the middle of its edge
  /// bands (core/src/slices.hpp), not as the projection of the whole region.
  bool slice_widths = true;
  /// A target lying across the view (a pen, a marker) measured along its own two long edges,
  /// followed from the laser spot to the object's ends, when they make a bar at least four times
  /// as long as thick resting on the table (needs camera_height_m; core/src/bar.hpp): the edge
  /// map on a textured cloth or in clutter joins the pen to the checks or the box beside it.
  bool bar_tracking = true;
  // --- laser spot ------------------------------------------------------------------------------
  bool laser_enabled = true;
  std::uint8_t laser_min_red = 180;    ///< R of a spot pixel at least this
  std::uint8_t laser_min_excess = 40;  ///< R - max(G, B) of a spot pixel at least this
  int laser_max_pixels = 900;          ///< more candidate pixels than this means a red object, not a spot
  float laser_search_fraction = 1.0f;  ///< search window (fraction of width and height) around the aim point
  // --- geometry ------------------------------------------------------------------------------
  bool subpixel_extents = true;  ///< average the outer and inner boundary of the edge band
  /// Outer extents ignore the ends of the region's profile along each axis that hold less than
  /// this fraction of its fullest bin (thin stubs of table edges or shadows); 0 disables.
  float extent_profile_fraction = 0.12f;
  /// Correct the short axis of objects whose outline shows an upright round body (see
  /// round_object_factor) for the silhouette lying behind the measured front surface.
  bool round_depth_correction = true;
  /// Roundness: the measured sag of the base arc must reach this fraction of a cylinder's.
  float round_sag_fraction = 0.5f;
  /// estimate(): frames whose reading is not the one most frames agree on (the nearest cluster
  /// shared by at least two frames and a fifth of them; see cvs/distance.hpp) are measured at the
  /// agreed distance.
  bool distance_consensus = true;
  float distance_min_m = 0.03f;  ///< SRF04 range: 3 cm ...
  float distance_max_m = 3.0f;   ///< ... to 3 m
  /// The distance given to measure() is the range of a ranger mounted at ranger_x/y/z_m, not the
  /// target's depth along the optical axis: the target is sized at the depth of its centroid's
  /// ray at that range (range_to_depth, cvs/distance.hpp), which Measurement::distance_m reports.
  bool ranger_parallax = false;
  /// The lens' height above the surface the target stands on [m], the optical axis parallel to
  /// it (the paper's hand, palm down over the table); 0 = unknown. When known, the row of the
  /// target's base gives its depth, fy * height / (row - cy): a distance beyond that depth by
  /// more than the factor base_check_ratio is a misread (the wall behind a small target), and the
  /// target is sized at the base depth instead. A coarse check: the hand's height and pitch vary
  /// by some percent, so the base depth only overrules a distance that is far out; and only a
  /// long one (checked_depth says why). A region reaching well below that row has leaked into
  /// the table in front and is cut where it widens near it; on a plain ground, one widening to
  /// twice its width above the spot is cut below the object behind the target (core/src/ground.hpp).
  float camera_height_m = 0.0f;
  float base_check_ratio = 1.5f;
  /// The ranger's transducer in camera axes (x right, y down, z forward) [m], each within 0.5 m;
  /// the reference rig of cvs_embedded.sim mounts its SRF04 3 cm to the right of the lens.
  float ranger_x_m = 0.03f;
  float ranger_y_m = 0.0f;
  float ranger_z_m = 0.0f;

  Status validate() const noexcept;
};

}  // namespace cvs
