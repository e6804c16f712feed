// The vision pipeline: colour edges -> closed regions -> target under the laser spot ->
// principal axes -> metric size. Two backends share this interface.
#pragma once
#include <cstddef>
#include <cstdint>

#include "cvs/camera.hpp"
#include "cvs/image.hpp"
#include "cvs/measurement.hpp"
#include "cvs/status.hpp"
#include "cvs/vision_config.hpp"

namespace cvs {

/// An optional aim point [px]: where the seed is when no laser spot is seen.
struct AimPoint {
  float x;
  float y;
};

/// One interface for both backends. measure() is noexcept, allocates nothing and reports
/// failures in Measurement::reason.
class VisionEngine {
 public:
  virtual ~VisionEngine() = default;
  /// Measure the target in one frame. `distance_m` is the distance from the camera to the
  /// target's silhouette plane along the optical axis (the ultrasound reading).
  virtual Measurement measure(const ImageView& frame, float distance_m, const AimPoint* aim) noexcept = 0;
  /// Write the last target region into `out` (1 inside, 0 outside; `width` x `height` bytes
  /// with row stride `stride`). Returns false when the last frame found nothing.
  virtual bool target_mask(std::uint8_t* out, int width, int height, std::ptrdiff_t stride) const noexcept = 0;
  virtual const char* backend_name() const noexcept = 0;
};

/// Geometry shared by the backends: pixel extents -> metres through the pinhole model.
/// `ux, uy` is the unit direction of the extent in the image.
float extent_to_metres(const CameraModel& cam, float extent_px, float ux, float uy, float distance_m) noexcept;

/// Laser spot detection shared by both backends (a seed is not a segmentation result).
struct LaserSpot {
  bool found;
  float x;
  float y;
  int pixels;  ///< red pixels of the spot (excess at least laser_min_excess) near its peak
};
LaserSpot find_laser_spot(const ImageView& frame, const VisionConfig& cfg, float around_x, float around_y) noexcept;
/// Radius [px] of the laser spot's own outline (its bright core and halo); just outside it the
/// region the spot lies on begins.
float laser_spot_radius(const LaserSpot& spot) noexcept;

/// The robust range [lo, hi] of an extent profile: `d` holds nb + 1 bin increments (a run adds
/// its density at its first bin and subtracts it past its last) and is turned into the profile
/// in place. The ends holding less than `fraction` of the fullest bin are dropped; with
/// `cut_plateaus` (the short-axis profile) so is a low flat plateau at either end that the profile
/// leaves with a step: a cast shadow beside an upright object (a ball or a slanted side rises
/// without a plateau).
void profile_range(float* d, int nb, float fraction, bool cut_plateaus, int& lo, int& hi) noexcept;

/// The edge band along one axis: outer minus inner extent when that is a band (0 .. 12 px), else
/// the other axis's band, else 4 px. A thin dark object (a pen at 0.5 m) is all band over part of
/// its length: its inner pixels do not reach its ends, and outer minus inner is no band there.
double edge_band(double outer, double inner, double other_outer, double other_inner) noexcept;

/// The short extent [px] of the face under the seed when that face spans the target, else
/// `short_px`. The face is the non-edge region the laser spot lies on, given by its first and last
/// pixel per row (`face_x0[y] > face_x1[y]` where absent). A target's outline also holds what
/// lies on it but is not the object's front: the top face of a box seen from above, the shadow
/// along the bottom of a lying pen, a shadow beside a can. When the face covers at least
/// 60 % of the target's long extent and half its short one, the short extent is the face's (its
/// edge band added back, `band_v` px in all, measured on the target), if that is smaller.
double face_short_extent(const std::int16_t* face_x0, const std::int16_t* face_x1, int h, double mx, double my,
                         double ux, double uy, double long_px, double short_px, double band_v) noexcept;

/// The long extent [px] of the face under the seed when that face is the target's whole length,
/// else `long_px`. A box or a can standing on the table, seen from above its top, shows its top
/// face (or the far half of its top ellipse) above its front; the front face alone is the
/// object's height. The face must cover at least 85 % of the target's long extent (a bottle's
/// body without its neck does not) and half its short one; its long extent, with the edge band
/// `band_u` px added back, replaces `long_px` when it is smaller.
double face_long_extent(const std::int16_t* face_x0, const std::int16_t* face_x1, int h, double mx, double my,
                        double ux, double uy, double long_px, double short_px, double band_u) noexcept;

/// The sample points of the local edge threshold around the laser spot: every second pixel of
/// every second row in the ring from laser_spot_radius + 3 to laser_spot_radius + 19 px, inside
/// the frame's interior. Calls fn(x, y) for each; returns how many.
template <class Fn>
int for_each_local_sample(const LaserSpot& spot, int w, int h, Fn&& fn) noexcept {
  const float r0 = laser_spot_radius(spot) + 3.0f, r1 = r0 + 16.0f;
  const int cx = static_cast<int>(spot.x + 0.5f), cy = static_cast<int>(spot.y + 0.5f);
  const int R = static_cast<int>(r1);
  int n = 0;
  for (int dy = -R; dy <= R; dy += 2) {
    const int y = cy + dy;
    if (y < 1 || y >= h - 1) continue;
    for (int dx = -R; dx <= R; dx += 2) {
      const int x = cx + dx;
      if (x < 1 || x >= w - 1) continue;
      const float d2 = static_cast<float>(dx * dx + dy * dy);
      if (d2 < r0 * r0 || d2 > r1 * r1) continue;
      fn(x, y);
      ++n;
    }
  }
  return n;
}

/// The edge threshold of the retry when the first attempt lost the target (no region, or only the
/// laser spot's halo), or 0 for no retry. `face_gradient` is the gradient magnitude of the face
/// around the spot: the lower quartile over for_each_local_sample (the ring reaches past a small
/// object's sides into the ground, whose texture would set a median; a quartile is the face's
/// own as long as a quarter of the ring lies on it), negative when too few samples. The retry
/// runs at edge_noise_factor times it, but at most at 0.7 of `threshold` (texture on the table
/// can set a threshold whose noise multiple is near the face's own, and the weak side of the
/// object's outline lies between the two) and never below twice it (below, the face's noise
/// breaks the face up) nor below half edge_threshold_min. A threshold above 0.75 of `threshold`
/// is no retry at all.
float retry_threshold(const VisionConfig& cfg, float threshold, float face_gradient) noexcept;

/// The depth at which to size a target measured at `depth_m` whose lowest pixel row is
/// `bottom_row` (VisionConfig::camera_height_m): the depth of its base on the table when depth_m
/// lies beyond it by more than base_check_ratio (from_image = true), else depth_m. Unchecked (depth_m)
/// without a camera height, for a target cut by the frame border, or a base within 4 px of the
/// horizon.
float checked_depth(const CameraModel& cam, const VisionConfig& cfg, float depth_m, int bottom_row, bool truncated,
                    bool& from_image) noexcept;

/// The target found is only the laser spot's own outline (its halo closed on itself): the edges
/// around the object were too weak for the threshold, and its face leaked into the background.
bool is_spot_only(const LaserSpot& spot, float long_px) noexcept;

/// The target found is no longer than 1.5 times the disc of the spot's red pixels: the spot's
/// bright core, enclosed by the edge ring of its own flank, not an object (is_spot_only's halo
/// may be one: a rubber 1.5 cm across at 0.5 m is 20 px, the halo's outline 30).
bool is_spot_core(const LaserSpot& spot, float long_px) noexcept;

/// Whether a retry at a lower threshold, after a first attempt that found only as much as the
/// spot's halo (is_spot_only), leaked instead of finding the face: on a textured ground
/// (`textured`: the first threshold above its floor), a retry whose region reaches the frame border
/// when the first one's did not. The texture's weaker edges gave way and the region under the spot
/// ran into the table or the wall; the first region was the object itself, no larger than the halo
/// (a rubber 1.5 cm long at 0.5 m on marble, 18 px: 59 cm long after the retry), unless it was
/// only the spot's core (is_spot_core: then nothing was found, and the retry stands). An object the
/// first attempt lost and the retry finds cut by the border has a first region that reaches it too,
/// or none.
bool retry_leaked(const LaserSpot& spot, const Measurement& first, const Measurement& retry, bool textured) noexcept;

/// Whether the retry at kFacelessRetry times the threshold (a faceless spot on a region that looks
/// like several objects) is kept over the first result: it found more than the spot's halo, and
/// either the spot has a face there, or the spot is still in edge band through and through but the
/// region is one object: smaller than the first, not reaching the frame border, and filling its
/// S x L box (detail::looks_several says no). A lying pen 13 px thick at 0.5 m on a pale check
/// tablecloth is all edge band at any threshold; at the first, the check's faint lines enclosed
/// the table beside it (5 cm thick); at 2.5 times, the pen alone (1.0 x 11.5 cm). `retry_face`:
/// the retry's spot has a face. `first_face`: the first one's spot had a face, too small to be the
/// base of its region; the retry is then kept only below detail::kSmallFaceRetryShrink of the
/// first region's area (a part of the region, not the same region read a little differently).
bool faceless_retry_kept(const LaserSpot& spot, const Measurement& first, const Measurement& retry,
                         bool retry_face, bool first_face = false) noexcept;

/// Whether a region of mean colour `region` (B, G, R) beside ground of colour `ground` looks like
/// the object's cast shadow on that ground: the same chromaticity, darker by a factor in
/// [shadow_min_ratio, shadow_max_ratio] (a shadow takes away light, not colour; a power-law
/// gamma keeps the channel ratios).
bool looks_like_shadow(const VisionConfig& cfg, const float region[3], const float ground[3]) noexcept;

/// What the depth model needs of the target's outline (pixel rows and widths, -1 when absent).
struct OutlineProbe {
  float centre_x;         ///< middle of the region's horizontal span [px]
  float half_width;       ///< half its horizontal span [px]
  float bottom_centre_y;  ///< lowest region row at centre_x
  float bottom_left_y;    ///< lowest region row at centre_x - 0.7 half_width
  float bottom_right_y;   ///< lowest region row at centre_x + 0.7 half_width
  float width_low;        ///< region width at 85 % of its height (from the top)
  float width_mid;        ///< region width in its middle (middle_width)
  int top_y, bottom_y;    ///< the region's first and last rows
};

/// The region's width in its middle, for OutlineProbe::width_mid: the narrowest of its (non-empty)
/// rows at 35, 50 and 65 % of its height, `width_at(y)` the width of row y (0: none). Texture or
/// a neighbour joined to one side widens a row and never narrows it, so a cup with a patch of
/// the wall beside its upper half still has straight sides (a ball's middle is wider than its
/// lower rows at all three heights).
template <class WidthAt>
float middle_width(int top_y, int bottom_y, WidthAt&& width_at) {
  float best = 0.0f;
  for (int pct = 35; pct <= 65; pct += 15) {
    const float wv = width_at(top_y + (pct * (bottom_y - top_y)) / 100);
    if (wv > 0.0f && (best == 0.0f || wv < best)) best = wv;
  }
  return best;
}

/// The silhouette of a round object standing on the table (a bottle, a can, a cup) lies behind
/// its front surface, which the ultrasound measures: a cylinder of diameter S at front distance D
/// shows its sides where the tangents from the camera touch it, about S/2 behind the front, so
/// the pinhole estimate comes out short (a 10 cm cylinder at 0.30 m reads 8.7 cm); the factor
/// inverts that geometry exactly. Roundness is read off the outline: a level camera
/// above the table sees the base of a cylinder as an arc that sags towards the camera by a
/// predictable amount, and a flat face as a straight bottom edge. Returns the factor to apply to
/// the short axis in metres (1 when the object does not look like an upright cylinder).
float round_object_factor(const CameraModel& cam, const VisionConfig& cfg, float distance_m, float short_m,
                          float angle_rad, bool truncated, const OutlineProbe& p) noexcept;

// ---------------------------------------------------------------------------------------------
// Portable backend: fused row kernels over bit-packed maps and run-length regions. No OpenCV,
// no heap: all working memory comes from one arena handed to init().
// ---------------------------------------------------------------------------------------------
class PortableVision final : public VisionEngine {
 public:
  /// Bytes of arena needed for frames up to max_width x max_height with at most max_runs runs.
  static std::size_t required_bytes(int max_width, int max_height, int max_runs) noexcept;
  /// A run capacity that suits most scenes: 8 runs per row on average, at least 4096.
  static int default_max_runs(int max_width, int max_height) noexcept;

  PortableVision() = default;
  PortableVision(const PortableVision&) = delete;
  PortableVision& operator=(const PortableVision&) = delete;

  /// Set up: validate the camera and configuration and carve the workspace out of `arena`.
  Status init(const CameraModel& cam, const VisionConfig& cfg, int max_width, int max_height, int max_runs,
              void* arena, std::size_t arena_bytes) noexcept;
  Measurement measure(const ImageView& frame, float distance_m, const AimPoint* aim) noexcept override;
  bool target_mask(std::uint8_t* out, int width, int height, std::ptrdiff_t stride) const noexcept override;
  const char* backend_name() const noexcept override { return "portable"; }

  int max_width() const noexcept { return max_w_; }
  int max_height() const noexcept { return max_h_; }
  const CameraModel& camera() const noexcept { return cam_; }
  const VisionConfig& config() const noexcept { return cfg_; }

  struct Run {
    std::int16_t x0;  ///< first pixel
    std::int16_t x1;  ///< last pixel (inclusive)
    std::int16_t y;
    std::uint16_t sides;  ///< frame sides the run's region touches (1 top, 2 bottom, 4 left, 8 right)
    std::int32_t parent;  ///< union-find link
    std::int32_t area;    ///< pixels of the region (valid on roots after labelling)
    std::int32_t contact; ///< border pixels of the region (valid on roots)
  };
  /// Statistics of a candidate shadow region (an enclosed non-edge region near the seed).
  struct RegionStats {
    std::int32_t root;
    std::int16_t x0, x1, y0, y1;  ///< bounding box
    std::int32_t n;
    std::int32_t sum[3];          ///< B, G, R sums
  };
  static constexpr int kMaxRegionStats = 384;
  static constexpr int kMaxParts = 256;  ///< candidate parts of the target (core/src/parts.hpp)
  static constexpr int kMaxRetries = 2;  ///< attempts at lower thresholds when the target was lost
  static constexpr float kFacelessRetry = 2.5f;  ///< threshold factor of the attempt when the spot has no face
  static constexpr float kLeakRetry = 2.0f;  ///< threshold factor of the attempt when the target reaches the border

 private:
  // stages (portable/*.cpp)
  float estimate_threshold(const ImageView& f) noexcept;
  void edge_map(const ImageView& f, float threshold) noexcept;
  bool label_background(const ImageView& f, const LaserSpot& spot, float sx, float sy) noexcept;  // non-edge regions reaching the border
  void reject_shadows(const ImageView& f, std::int32_t seed_root, std::int32_t keep) noexcept;
  bool looks_merged(std::int32_t root, int w, int h) noexcept;
  /// Solidity of region `root` (its row spans, core/src/parts.hpp); its area and whether it
  /// reaches the frame border.
  double region_solidity(std::int32_t root, int w, int h, long& area, bool& border) noexcept;
  void attempt(const ImageView& f, const LaserSpot& spot, float threshold, float distance_m, Measurement& m) noexcept;
  /// The region under the spot: attempt() and its retries at other thresholds.
  void measure_region(const ImageView& f, const LaserSpot& spot, float threshold, float distance_m,
                      Measurement& m) noexcept;
  /// A bar resting on the table through the spot (core/src/bar.hpp), measured in place of the
  /// region `m`; `none` is the measurement before measure_region, to measure the region again
  /// when the bar's own measurement fails.
  void measure_bar(const ImageView& f, const LaserSpot& spot, float threshold, float distance_m,
                   const Measurement& none, Measurement& m) noexcept;
  float face_gradient(const ImageView& f, const LaserSpot& spot) noexcept;  // retry_threshold's face_gradient
  void restrict_to_parts(int w, int h) noexcept;
  /// The region `root` without its thick core, into work_a_ for labelling (core/src/thin.hpp);
  /// `chord` is its chord through the seed. False when it has no core (nothing to take out).
  bool split_thin_part(std::int32_t root, int w, int h, float sx, float sy, double& chord) noexcept;
  void unsplit_thin_part(int h) noexcept;  // work_a_: the whole region again
  /// Region `root` cut away from the table in front of it and, on a plain ground, from an object
  /// rising behind it (core/src/ground.hpp), and labelled again: `root` becomes the region under
  /// the seed between the cuts. False when labelling failed.
  bool cut_to_target_rows(std::int32_t& root, int w, int h, float sx, float sy, float distance_m) noexcept;
  bool label_foreground(int w, int h) noexcept;   // runs of the opened foreground
  std::int32_t pick_target(int w, int h, float sx, float sy) noexcept;
  void measure_target(const ImageView& f, std::int32_t root, float distance_m, Measurement& m) noexcept;

  CameraModel cam_{};
  VisionConfig cfg_{};
  bool ready_ = false;
  int max_w_ = 0, max_h_ = 0, max_runs_ = 0;
  int words_ = 0;                  // 64-bit words per bitmap row for max_w_
  int cur_w_ = 0, cur_h_ = 0, cur_words_ = 0;
  std::uint64_t* edges_ = nullptr;    // raw edge bits
  std::uint64_t* work_a_ = nullptr;   // closed edges, then foreground
  std::uint64_t* work_b_ = nullptr;   // morphology scratch
  Run* runs_ = nullptr;
  std::int32_t* row_start_ = nullptr; // first run of each row (+1 sentinel)
  std::int32_t n_runs_ = 0;
  std::int32_t target_root_ = -1;
  std::uint8_t* rowbuf_ = nullptr;    // 3 gathered rows for strided frames
  std::int32_t* grad_ = nullptr;      // one row of per-byte squared gradients
  std::uint32_t* hist_ = nullptr;     // threshold samples
  float* prof_ = nullptr;             // two extent profiles
  RegionStats* stats_ = nullptr;      // candidate shadow regions
  std::int16_t* face_x0_ = nullptr;   // the face under the seed: first pixel per row ...
  std::int16_t* face_x1_ = nullptr;   // ... and last (x0 > x1: none)
  bool have_face_ = false;
  bool grouped_ = false;              // the parts union of this frame is valid
  bool seed_enclosed_ = false;        // the region under the seed reaches no frame border
  long seed_area_ = 0;                // its pixels
  long foreign_area_ = 0;             // the largest other object's face touching the parts (grow_parts)
  long union_area_ = 0;               // the face and the parts joined to it ...
  int union_x0_ = 0, union_y0_ = 0, union_x1_ = -1, union_y1_ = -1;  // ... and their bounding box
  bool plain_ground_ = false;         // this attempt's threshold is at its floor (edge_threshold_min)
  void* parts_u_ = nullptr;           // the target's parts: union span per row (detail::Span) ...
  void* parts_tmp_ = nullptr;         // ... a trial union
  void* hull_pts_ = nullptr;          // convex hull points (detail::HullPt)
  void* part_stats_ = nullptr;        // candidate parts (detail::PartStat)
  int prof_bins_ = 0;
};

#if defined(CVS_HAVE_OPENCV)
/// OpenCV backend (host builds): the same pipeline on cv::Sobel, cv::morphologyEx,
/// cv::floodFill and cv::connectedComponentsWithStats. Buffers are cv::Mat members,
/// allocated on the first frame of a size and reused.
class OpenCvVision;
VisionEngine* make_opencv_vision(const CameraModel& cam, const VisionConfig& cfg) noexcept;
#endif

}  // namespace cvs
