// The cast-shadow decision for one candidate region, shared by both backends (internal header).
#pragma once

#include "cvs/vision.hpp"

namespace cvs::detail {

/// Whether the enclosed region with bounding box [x0, x1] x [y0, y1] and mean colour `c` (B, G, R)
/// is the object's cast shadow. It must stick out of the columns [sx0, sx1] of the region under
/// the seed by more than 3 px, start no higher than that region's middle row `mid_y`, and look
/// like a shadow (looks_like_shadow) on the ground just outside it: left, right and below, 4, 7
/// or 11 px past its edge band, the first probe of each direction that lands on open ground.
/// `ground_at(x, y, g)` fills g with the ground colour there and returns false where there is
/// none. At least one probe must agree, and no more disagree than agree.
template <class GroundAt>
bool is_cast_shadow(const VisionConfig& cfg, int x0, int x1, int y0, int y1, const float c[3], int sx0, int sx1,
                    int mid_y, GroundAt&& ground_at) {
  constexpr int kMargin = 3;
  if (sx0 - kMargin - x0 <= 0 && x1 - (sx1 + kMargin) <= 0) return false;  // within the seed region's columns
  if (y0 < mid_y) return false;                                           // not in the lower part
  const int xm = (x0 + x1) / 2, ym = (y0 + y1) / 2;
  int agree = 0, disagree = 0;
  const int dirs[3][2] = {{-1, 0}, {1, 0}, {0, 1}};
  for (const auto& d : dirs) {
    for (int dist : {4, 7, 11}) {
      const int x = d[0] < 0 ? x0 - dist : (d[0] > 0 ? x1 + dist : xm);
      const int y = d[1] > 0 ? y1 + dist : ym;
      float g[3];
      if (!ground_at(x, y, g)) continue;
      if (looks_like_shadow(cfg, c, g)) ++agree; else ++disagree;
      break;
    }
  }
  return agree > 0 && agree >= disagree;
}

}  // namespace cvs::detail
