// Median of N measurements, skipping frames where nothing was found, and the frames whose region
// reached the border when enough others did not.
#pragma once
#include <cstddef>

#include "cvs/measurement.hpp"
#include "cvs/rules.hpp"

namespace cvs {

/// A size decision: the median S and L over the valid frames, and the grasp they select.
struct Decision {
  Grasp grasp = Grasp::None;
  float short_m = 0.0f;
  float long_m = 0.0f;
  int n_valid = 0;   ///< frames where the target was found
  int n_frames = 0;  ///< frames offered
};

/// Median of the valid measurements among the last `Capacity` offered (a ring buffer), no heap.
/// The same object serves the paper's mode (reset, offer ten frames, decide) and the rolling
/// mode (keep offering while the user aims, decide at the trigger).
///
/// A region that reaches the frame's border (Measurement::truncated) is either a target the frame
/// cuts or a leak into the table or the wall, which reaches the border by running on. Between the
/// frames of one grasp the hand moves by a few millimetres: a target the frame cuts is cut in most
/// of them, a leak comes and goes with the gaps in the outline. So when at least kMinWhole valid
/// frames are whole and some others reached the border, the median is over the whole ones (a rubber
/// on a gingham cloth at 0.5 m: three frames of 2 x 3 cm, seven of the cloth, 16 x 58 cm).
template <int Capacity>
class MedianFilter {
 public:
  static_assert(Capacity > 0 && Capacity <= 256, "capacity out of range");
  static constexpr int kMinWhole = 3;  ///< whole frames that outvote those reaching the border
  void reset() noexcept { count_ = 0; head_ = 0; offered_ = 0; }
  void offer(const Measurement& m) noexcept {
    Slot& s = slots_[head_];
    s.valid = m.found;
    s.truncated = m.truncated;
    s.short_m = m.short_m;
    s.long_m = m.long_m;
    head_ = (head_ + 1) % Capacity;
    if (count_ < Capacity) ++count_;
    ++offered_;
  }
  int size() const noexcept { return count_; }
  /// Median over the valid frames in the window (the whole ones when at least kMinWhole are and
  /// some are not); grasp None when fewer than min_valid are valid.
  Decision decide(const RuleTable& rules, int min_valid = 1) const noexcept {
    float s[Capacity];
    float l[Capacity];
    int valid = 0, whole = 0;
    for (int i = 0; i < count_; ++i) {
      valid += slots_[i].valid;
      whole += slots_[i].valid && !slots_[i].truncated;
    }
    const bool whole_only = whole >= kMinWhole && whole < valid;
    int n = 0;
    for (int i = 0; i < count_; ++i) {
      if (slots_[i].valid && !(whole_only && slots_[i].truncated)) {
        s[n] = slots_[i].short_m;
        l[n] = slots_[i].long_m;
        ++n;
      }
    }
    Decision d;
    d.n_valid = valid;
    d.n_frames = count_;
    if (valid == 0 || valid < min_valid) return d;
    d.short_m = median_inplace(s, n);
    d.long_m = median_inplace(l, n);
    d.grasp = select_grasp(rules, d.short_m, d.long_m);
    return d;
  }

 private:
  struct Slot { bool valid; bool truncated; float short_m; float long_m; };
  static float median_inplace(float* v, int n) noexcept {
    // insertion sort: n <= 256 and usually 10
    for (int i = 1; i < n; ++i) {
      float x = v[i];
      int j = i - 1;
      while (j >= 0 && v[j] > x) { v[j + 1] = v[j]; --j; }
      v[j + 1] = x;
    }
    return (n & 1) ? v[n / 2] : 0.5f * (v[n / 2 - 1] + v[n / 2]);
  }
  Slot slots_[Capacity] = {};
  int count_ = 0;
  int head_ = 0;
  long offered_ = 0;
};

}  // namespace cvs
