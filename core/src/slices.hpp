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
#include <cstddef>
#include <cstdint>

namespace cvs::detail {

constexpr double kSliceMinElongation = 3.0;  ///< targets at least this elongated (L / S) are sliced
constexpr double kSliceMaxBandPx = 12.0;     ///< a slice whose edge band is wider has no usable interior
constexpr double kSliceEndFraction = 0.15;   ///< slices dropped at either end of the long axis
constexpr double kSliceAgreePx = 2.0;         ///< the densest third agrees within this many px ...
constexpr double kSliceAgreeFraction = 0.1;   ///< ... or this fraction of its width, else the median

/// The thickness of an object from k >= 1 widths (sorted in place): the median of their densest
/// third when that third agrees (within kSliceAgreePx or kSliceAgreeFraction), else the median.
/// The slices that hold the object alone agree with each other; those widened by a shadow patch
/// or a bit of texture joined to the outline do not. A tapered object (a cone, a tapering bottle)
/// has no such cluster: its thickness is the median slice's.
inline double agreed_width(float* w, int k) noexcept {
  std::sort(w, w + k);
  const int m = (k + 2) / 3;
  int best = 0;
  for (int i = 1; i + m - 1 < k; ++i)
    if (w[i + m - 1] - w[i] < w[best + m - 1] - w[best]) best = i;
  const double spread = w[best + m - 1] - w[best], at = w[best + m / 2];
  if (spread <= (kSliceAgreePx > kSliceAgreeFraction * at ? kSliceAgreePx : kSliceAgreeFraction * at)) return at;
  return w[k / 2];
}

/// The middle of the lines [0, n) that hold the target (`holds(i)`): from its first to its last
/// such line, kSliceEndFraction of them left out at either end (caps and tips). False when none.
template <class Holds>
inline bool middle_lines(int n, Holds&& holds, int& a, int& b) noexcept {
  int first = -1, last = -1;
  for (int i = 0; i < n; ++i)
    if (holds(i)) {
      if (first < 0) first = i;
      last = i;
    }
  if (first < 0) return false;
  const int cut = static_cast<int>(kSliceEndFraction * (last - first + 1));
  a = first + cut;
  b = last - cut;
  return true;
}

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
    int a, b;
    if (!middle_lines(nb_, [&](int i) { return omin_[i] <= omax_[i]; }, a, b)) return -1.0;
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
    return agreed_width(omin_, k);
  }

 private:
  float* omin_;
  float* omax_;
  float* imin_;
  float* imax_;
  int nb_;
  double u0_;
};

/// Squared colour gradient (3x3 Sobel, summed over B, G, R) at pixel (x, y), 1 <= x < w - 1 and
/// 1 <= y < h - 1: the integers of the edge map.
template <class View>
inline std::int32_t grad2_at(const View& f, int x, int y) noexcept {
  std::int32_t m2 = 0;
  const std::ptrdiff_t cs = f.channel_stride;
  for (int c = 0; c < 3; ++c) {
    auto px = [&](int xx, int yy) { return static_cast<int>(f.pixel(xx, yy)[c * cs]); };
    const int gx = (px(x + 1, y - 1) - px(x - 1, y - 1)) + 2 * (px(x + 1, y) - px(x - 1, y)) +
                   (px(x + 1, y + 1) - px(x - 1, y + 1));
    const int gy = (px(x - 1, y + 1) + 2 * px(x, y + 1) + px(x + 1, y + 1)) -
                   (px(x - 1, y - 1) + 2 * px(x, y - 1) + px(x + 1, y - 1));
    m2 += gx * gx + gy * gy;
  }
  return m2;
}

/// The object's edge on one image line, from outside: the first position from `from` towards
/// `to` (exclusive) whose squared gradient exceeds t2, then uphill to the gradient's peak, refined
/// to a fraction of a pixel by a parabola through the peak's magnitude and its neighbours'. The
/// outermost peak, not the strongest: the shading of a round object can change faster inside it
/// than its outline does against a table of nearly its colour. -1e30 when there is none.
/// `g2(j)` is the squared gradient at position j, valid for j in [lo, hi].
template <class G2>
inline double edge_peak(G2&& g2, int from, int to, int lo, int hi, std::int32_t t2) noexcept {
  const int step = to > from ? 1 : -1;
  int j = from < lo ? lo : (from > hi ? hi : from);
  auto before_end = [&](int k) { return (step > 0 ? k < to : k > to) && k >= lo && k <= hi; };
  while (before_end(j) && g2(j) <= t2) j += step;
  if (!before_end(j)) return -1e30;
  std::int32_t gj = g2(j);
  while (before_end(j + step)) {
    const std::int32_t gn = g2(j + step);
    if (gn <= gj) break;
    j += step;
    gj = gn;
  }
  if (j - 1 < lo || j + 1 > hi) return j;
  const double a = std::sqrt(static_cast<double>(g2(j - 1))), b = std::sqrt(static_cast<double>(gj)),
               c = std::sqrt(static_cast<double>(g2(j + 1)));
  const double den = a - 2.0 * b + c;
  return den < 0.0 ? j + 0.5 * (a - c) / den : j;
}

/// Edge-to-edge thickness [px] of an elongated target whose long axis makes angle theta with
/// the image x axis: across each image column (a target nearer horizontal) or row (nearer
/// vertical) of the middle 70 % of its length, the distance between the gradient peaks of its two
/// outer edges (edge_peak from 2 px outside the target's extent on that line, inwards to its
/// middle), times |cos theta| (|sin theta|) for the slant; then agreed_width. The middle of the
/// edge band (SliceWidths) is the boundary only while the band has an interior and straddles
/// the edge evenly; a thin dark pen at half a metre is edge band through and through, and its
/// band reaches further out on its high-contrast side. -1 when fewer than 5 lines (or 40 % of
/// the middle ones) give both edges.
/// `lo`, `hi`: per line, the target's first and last pixel along it (lo > hi: none), n lines;
/// `len` positions per line; `g2(line, j)` the squared gradient; `out` n floats.
template <class G2>
inline double peak_thickness(const float* lo, const float* hi, int n, int len, double theta, std::int32_t t2,
                             G2&& g2, float* out) noexcept {
  int a0, b0;
  if (!middle_lines(n, [&](int i) { return lo[i] <= hi[i]; }, a0, b0)) return -1.0;
  const double slant = std::fabs(std::cos(theta)) >= std::fabs(std::sin(theta)) ? std::fabs(std::cos(theta))
                                                                                  : std::fabs(std::sin(theta));
  int n_mid = 0, k = 0;
  for (int i = a0; i <= b0; ++i) {
    if (!(lo[i] <= hi[i])) continue;
    ++n_mid;
    const int a = static_cast<int>(lo[i]), b = static_cast<int>(hi[i]);
    const int mid = (a + b) / 2;
    auto line = [&](int j) { return g2(i, j); };
    const double e0 = edge_peak(line, a - 2, mid + 1, 1, len - 2, t2);
    const double e1 = edge_peak(line, b + 2, mid, 1, len - 2, t2);
    if (e0 < -1e29 || e1 < -1e29 || !(e1 > e0)) continue;
    out[k++] = static_cast<float>((e1 - e0) * slant);
  }
  if (k < 5 || 5 * k < 2 * n_mid) return -1.0;
  return agreed_width(out, k);
}

}  // namespace cvs::detail
