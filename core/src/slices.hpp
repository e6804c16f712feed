// The thickness of an elongated target, measured slice by slice (internal header, both backends).
//
// A lying pen, a marker, a pen box is measured across its long axis. The projection of the
// whole region onto the short axis is the wrong measure of its thickness: a shadow patch or a
// ragged bit of the edge band anywhere along the length widens it, and so does any error of the
// long axis' angle (0.5 degree over 240 px is 2 px). Across each 1 px slice of the long axis the
// target is one segment instead, bounded on either side by its edge band; the object's boundary
// is the middle of that band (the mean of the outer and the inner extent of the slice, as for the
// whole region in subpixel_extents). The thickness is taken over the middle 70 % of the slices
// (caps and tips left out) where their widths agree most: the median of the densest third of
// them (the median slice when no third agrees, as on a tapered object). A shadow patch or a bit of background texture joined to the outline widens the slices it
// touches, each by its own amount; the slices that hold the object alone agree with each other.
#pragma once
#include <algorithm>
#include <cmath>

namespace cvs::detail {

constexpr double kSliceMinElongation = 3.0;  ///< targets at least this elongated (L / S) are sliced
constexpr double kSliceMaxBandPx = 12.0;     ///< a slice whose edge band is wider has no usable interior
constexpr double kSliceEndFraction = 0.15;   ///< slices dropped at either end of the long axis
constexpr double kSliceAgreePx = 2.0;         ///< the densest third agrees within this many px ...
constexpr double kSliceAgreeFraction = 0.1;   ///< ... or this fraction of its width, else the median

/// Per-slice outer and inner extents of a target along its short axis. `buf` holds 4 * nb floats;
/// slices are 1 px wide along the long axis, from u0 (the target's smallest long-axis coordinate).
class SliceWidths {
 public:
  SliceWidths(float* buf, int nb, double u0) noexcept
      : omin_(buf), omax_(buf + nb), imin_(buf + 2 * nb), imax_(buf + 3 * nb), nb_(nb), u0_(u0) {
    for (int i = 0; i < nb; ++i) {
      omin_[i] = imin_[i] = 1e30f;
      omax_[i] = imax_[i] = -1e30f;
    }
  }

  /// A target pixel at (pu, pv) in axis coordinates; `inner`: it is not an edge pixel.
  void offer(double pu, double pv, bool inner) noexcept {
    const double f = std::floor(pu - u0_);
    if (!(f >= 0.0 && f < static_cast<double>(nb_))) return;
    const int b = static_cast<int>(f);
    const float v = static_cast<float>(pv);
    omin_[b] = std::min(omin_[b], v);
    omax_[b] = std::max(omax_[b], v);
    if (inner) {
      imin_[b] = std::min(imin_[b], v);
      imax_[b] = std::max(imax_[b], v);
    }
  }

  /// The thickness [px]: the median of the densest third of the widths of the middle slices that
  /// have an interior when that third agrees (within 2 px or 10 %), else the median of them all;
  /// -1 when fewer than 5 slices (or fewer than 40 % of the middle slices) have an interior.
  /// Reuses the buffer: call once.
  double thickness() noexcept {
    int first = -1, last = -1;
    for (int i = 0; i < nb_; ++i)
      if (omin_[i] <= omax_[i]) {
        if (first < 0) first = i;
        last = i;
      }
    if (first < 0) return -1.0;
    const int n = last - first + 1;
    const int cut = static_cast<int>(kSliceEndFraction * n);
    const int a = first + cut, b = last - cut;
    int n_mid = 0, k = 0;
    for (int i = a; i <= b; ++i) {
      if (!(omin_[i] <= omax_[i])) continue;
      ++n_mid;
      if (!(imin_[i] <= imax_[i])) continue;
      const double top = imin_[i] - omin_[i], bottom = omax_[i] - imax_[i];
      if (top > kSliceMaxBandPx || bottom > kSliceMaxBandPx) continue;
      // outer width (pixel centres + 1) and inner width averaged: the middle of each band
      omin_[k++] = static_cast<float>(0.5 * ((omax_[i] - omin_[i]) + (imax_[i] - imin_[i])) + 1.0);
    }
    if (k < 5 || 5 * k < 2 * n_mid) return -1.0;
    std::sort(omin_, omin_ + k);
    // the densest third of the widths: the slices that hold the object alone agree with each
    // other; those widened by a shadow patch or a bit of texture joined to the outline do not
    const int m = (k + 2) / 3;
    int best = 0;
    for (int i = 1; i + m - 1 < k; ++i)
      if (omin_[i + m - 1] - omin_[i] < omin_[best + m - 1] - omin_[best]) best = i;
    // an object of one thickness: its slices agree within a few pixels. A tapered one (a cone, a
    // tapering bottle) has no such cluster: its thickness is the median slice's
    const double spread = omin_[best + m - 1] - omin_[best], at = omin_[best + m / 2];
    if (spread <= (kSliceAgreePx > kSliceAgreeFraction * at ? kSliceAgreePx : kSliceAgreeFraction * at)) return at;
    return omin_[k / 2];
  }

 private:
  float* omin_;
  float* omax_;
  float* imin_;
  float* imax_;
  int nb_;
  double u0_;
};

}  // namespace cvs::detail
