// The IF-THEN rule table of the paper: object size (S, L) -> one of nine grasps.
#pragma once
#include <cstdint>

#include "cvs/status.hpp"

namespace cvs {

/// The nine grasps of the paper's Table 1 (contract: names and order).
enum class Grasp : std::uint8_t { PL = 0, PM, PS, LL, LM, LS, TM, TS, B, None };
constexpr int kGraspCount = 9;

const char* grasp_name(Grasp g) noexcept;

/// Hand geometry the thresholds are expressed against [m].
struct HandGeometry {
  float palm_width_m = 0.089f;
  float max_aperture_palmar_m = 0.100f;
  float max_aperture_lateral_m = 0.050f;
  float max_aperture_pad_m = 0.085f;
};

/// Thresholds as fractions of the hand geometry (the paper's form: "T_LARGE = 90 % of palm width").
struct RuleFractions {
  float large_of_palm = 0.90f;             ///< L >= this * palm width: palm or side opposition
  float wide_of_palmar = 0.50f;            ///< S >= this * palmar aperture: palm opposition
  float palmar_small_of_palmar = 0.70f;    ///< S < this * palmar aperture: PS
  float palmar_medium_of_palmar = 0.90f;   ///< S < this * palmar aperture: PM, else PL
  float lateral_small_of_lateral = 0.35f;  ///< S < this * lateral aperture: LS
  float lateral_medium_of_lateral = 0.60f; ///< S < this * lateral aperture: LM, else LL
  float pinch_of_pad = 0.50f;              ///< L < this * pad aperture: B (2-digit)
  float tripod_small_of_pad = 0.47f;       ///< S < this * pad aperture: TS, else TM
};

/// The thresholds in metres, derived from geometry and fractions.
struct RuleTable {
  float large_long_m;        ///< L below: pad opposition
  float pinch_long_m;        ///< L below (pad): B
  float tripod_small_short_m;///< S below (pad, not B): TS, else TM
  float wide_short_m;        ///< S at or above (not pad): palm opposition, else side
  float palmar_small_short_m;
  float palmar_medium_short_m;
  float lateral_small_short_m;
  float lateral_medium_short_m;

  static RuleTable from(const HandGeometry& h, const RuleFractions& f) noexcept;
  /// Ok when every threshold is positive and finite and each of the nine grasps owns a
  /// non-empty region of the (S, L) plane, i.e. the thresholds are ordered.
  Status validate() const noexcept;
};

/// Select the grasp for an object of short axis S and long axis L [m].
/// Returns Grasp::None for non-finite or non-positive input.
Grasp select_grasp(const RuleTable& t, float short_m, float long_m) noexcept;

}  // namespace cvs
