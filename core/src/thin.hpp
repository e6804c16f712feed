// The thin part under a faceless laser spot, shared by both backends.
//
// A pen or a glue stick lying in front of a bottle, or among the cells of a textured table, is
// often as thin as the laser spot's halo: the spot has no face under it (its edge band covers the
// pen's width), and the fill joins the pen to whatever it touches into one region far from
// convex. Such a region is split by thickness: an opening whose square is a little wider than
// the region's chord through the spot removes the pen and keeps what is thicker than it (the
// bottle, the texture cells); that core, grown by kThinJunctionPx, is taken out of the region,
// and the piece left under the spot is the target when it is elongated as a pen is
// (thin_part_accepted). A region whose thick core is empty, or whose piece under the spot is not
// elongated (a ball: the retry at a raised threshold handles it), is left as it was.
#pragma once

#include <cmath>

namespace cvs {
namespace detail {

constexpr int kThinJunctionPx = 2;          ///< the thick core grows by this before it is taken out
constexpr double kThinMinElongation = 3.0;  ///< the piece under the spot is this much longer than the chord
constexpr double kThinMaxChordFraction = 0.125;  ///< a chord beyond this fraction of the frame is no thin part

/// Whether a chord of `chord` px in a w x h frame is worth a split: inside the region, and no more
/// than kThinMaxChordFraction of the frame's larger side (a pen at 0.30 m is a fifteenth of it;
/// the opening's cost grows with the chord).
inline bool thin_chord_ok(double chord, int w, int h) {
  return chord > 0.0 && chord <= kThinMaxChordFraction * static_cast<double>(w > h ? w : h);
}

/// The shortest chord through (sx, sy) of the region `inside(x, y)` over the four directions 0,
/// 45, 90 and 135 degrees [px, a diagonal step counting sqrt 2]; 0 when the point is not inside.
template <class Inside>
double chord_thickness(float sx, float sy, Inside&& inside) {
  const int cx = static_cast<int>(std::lround(sx)), cy = static_cast<int>(std::lround(sy));
  if (!inside(cx, cy)) return 0.0;
  constexpr int kDir[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  double best = 1e30;
  for (const auto& d : kDir) {
    int n = 1;
    for (int s = -1; s <= 1; s += 2) {
      int x = cx + s * d[0], y = cy + s * d[1];
      while (inside(x, y)) { ++n; x += s * d[0]; y += s * d[1]; }
    }
    const double len = (d[0] != 0 && d[1] != 0) ? 1.41421356 * n : static_cast<double>(n);
    if (len < best) best = len;
  }
  return best;
}

/// Radius of the opening for a chord of `chord` px: its square (2 r + 1 wide) is wider than the
/// chord by at least three pixels.
inline int thin_part_radius(double chord) { return static_cast<int>(0.5 * chord) + 2; }

/// Whether the piece left under the spot (`short_px` x `long_px`) is the thin target: elongated
/// against the chord, no thicker than twice it, and shorter than the region it came from.
inline bool thin_part_accepted(double chord, double short_px, double long_px, double region_long_px) {
  return long_px >= kThinMinElongation * chord && short_px <= 2.0 * chord && long_px < region_long_px;
}

}  // namespace detail
}  // namespace cvs
