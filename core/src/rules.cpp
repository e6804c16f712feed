#include "cvs/rules.hpp"

#include <cmath>

namespace cvs {

RuleTable RuleTable::from(const HandGeometry& h, const RuleFractions& f) noexcept {
  RuleTable t{};
  t.large_long_m = f.large_of_palm * h.palm_width_m;
  t.pinch_long_m = f.pinch_of_pad * h.max_aperture_pad_m;
  t.tripod_small_short_m = f.tripod_small_of_pad * h.max_aperture_pad_m;
  t.wide_short_m = f.wide_of_palmar * h.max_aperture_palmar_m;
  t.palmar_small_short_m = f.palmar_small_of_palmar * h.max_aperture_palmar_m;
  t.palmar_medium_short_m = f.palmar_medium_of_palmar * h.max_aperture_palmar_m;
  t.lateral_small_short_m = f.lateral_small_of_lateral * h.max_aperture_lateral_m;
  t.lateral_medium_short_m = f.lateral_medium_of_lateral * h.max_aperture_lateral_m;
  return t;
}

Status RuleTable::validate() const noexcept {
  const float all[] = {large_long_m, pinch_long_m, tripod_small_short_m, wide_short_m,
                       palmar_small_short_m, palmar_medium_short_m, lateral_small_short_m,
                       lateral_medium_short_m};
  for (float v : all) {
    if (!std::isfinite(v) || v <= 0.0f) return Status::InvalidArgument;
  }
  // every grasp owns a non-empty region of the (S, L) plane
  if (!(lateral_small_short_m < lateral_medium_short_m)) return Status::InvalidArgument;
  if (!(lateral_medium_short_m < wide_short_m)) return Status::InvalidArgument;
  if (!(wide_short_m < palmar_small_short_m)) return Status::InvalidArgument;
  if (!(palmar_small_short_m < palmar_medium_short_m)) return Status::InvalidArgument;
  if (!(pinch_long_m < large_long_m)) return Status::InvalidArgument;
  if (!(tripod_small_short_m < large_long_m)) return Status::InvalidArgument;
  return Status::Ok;
}

// The rule table of docs/rules.md, one line per rule.
Grasp select_grasp(const RuleTable& t, float s, float l) noexcept {
  if (!std::isfinite(s) || !std::isfinite(l) || s <= 0.0f || l <= 0.0f) return Grasp::None;
  if (l < t.large_long_m) {                          // small object: pad opposition
    if (l < t.pinch_long_m) return Grasp::B;          //   very small: 2-digit
    return s < t.tripod_small_short_m ? Grasp::TS : Grasp::TM;
  }
  if (s >= t.wide_short_m) {                          // large and wide: palm opposition
    if (s < t.palmar_small_short_m) return Grasp::PS;
    if (s < t.palmar_medium_short_m) return Grasp::PM;
    return Grasp::PL;
  }
  if (s < t.lateral_small_short_m) return Grasp::LS; // large and thin: side opposition
  if (s < t.lateral_medium_short_m) return Grasp::LM;
  return Grasp::LL;
}

}  // namespace cvs
