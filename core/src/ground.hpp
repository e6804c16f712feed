// The table in front of the target, shared by both backends.
//
// With the lens' height above the table known (VisionConfig::camera_height_m, the optical axis
// parallel to it), a target standing or lying on the table at depth d has its base at the row
// cy + fy * height / d, and nothing of it lies lower in the image: the rows below are the table
// nearer than the target, which the ranger's nearest echo says is empty. A region under the spot
// that reaches well below that row has leaked through a gap in the target's lower outline into
// the table in front (a rubber on a maze-patterned cloth, whose grey lines have the rubber's
// shade; a pen on a wood-grain table). Where the region widens near the base row -- the table
// spreading beside the target's base, or an abrupt widening -- it is cut there (base_cut_row):
// the target is what lies above the cut. The band around the base row allows for the hand's pitch (a degree or two
// moves every row by fy * tan) and its height (some percent); a region that only reaches into
// the band, or does not widen so within it (a bottle's body under its neck), is left alone. A
// long misread (the wall behind) puts the base row above the spot, where no cut is sought.
//
// Above the spot the same widening marks another object: one standing behind the target rises
// over its top, and where it joined the target's outline (the two edge bands meet) the region
// widens abruptly from the target's width to the other's (a rubber at 0.5 m under the can behind
// it, 18 px wide below and 110 above). Objects are not twice as wide anywhere above the row the
// spot is on as they are there: a bottle narrows to its neck, a cup's rim is a little wider, a
// ball is widest at its middle, where the spot is aimed; so the region is cut below the first
// row above the spot from which two successive rows are wider than kBaseWidening times the
// region at the spot (top_cut_row). An object behind and as wide as the target at the spot's
// rows (the two side by side), or narrower than it, is left to the parts stage. Only on a plain
// ground (the threshold at its floor): on a textured one the region's rows are ragged with the
// texture's cells that joined it, and a bottle at 0.5 m on a check cloth lost its body so.
#pragma once

#include <algorithm>
#include <cmath>

namespace cvs {
namespace detail {

constexpr double kBasePitchTan = 0.035;   ///< the hand's pitch allowance, tan of 2 degrees
constexpr double kBaseHeightFrac = 0.15;  ///< ... and its height's, as a fraction of the base row's depth below the axis
constexpr double kBaseWidening = 2.0;     ///< the table's rows are this much wider than the region at the spot
constexpr int kBaseAboveRows = 3;         ///< ... or than the row this far above (a blurred base widens over a row or two)
constexpr int kBaseSpotRows = 2;          ///< the region's width at the spot: its widest row within this of the spot's

constexpr double kBaseMinWidth = 1.0 / 3.0;  ///< the base's row holds this fraction of the region's widest row
constexpr int kBaseArcRows = 3;  ///< rows below base_row_of that are still the base's arc (the round-object probe's)

/// The row of the region's base, for the check of the ranger's distance against the table
/// (checked_depth): its lowest row holding at least kBaseMinWidth of the pixels of its widest
/// row. A strip of the table joined under the target through a gap in its lower outline (a
/// check cloth's column under a cylinder, 40 px wide under its 160) or a sliver of its shadow is
/// not where it stands; its base is as wide as the target, or nearly (an ellipse's lowest rows,
/// a ball's, narrow to a third of the widest over a twentieth of its radius).
/// The outline probe of the round-object correction (the sag of the base arc, the straight
/// sides) looks no lower than kBaseArcRows below it, past the arc's narrowest rows.
/// `count(y)`: the region's pixels in row y, for rows y0..y1 (y0 <= y1).
template <class Count>
int base_row_of(Count&& count, int y0, int y1) {
  double widest = 0.0;
  for (int y = y0; y <= y1; ++y) widest = std::max(widest, static_cast<double>(count(y)));
  for (int y = y1; y > y0; --y)
    if (static_cast<double>(count(y)) >= kBaseMinWidth * widest) return y;
  return y0;
}

/// The row of the target's base for a target at depth `depth_m` [m] seen by a lens `height_m`
/// above the table (fy, cy: the camera's), and the band's half-width around it [rows].
inline void base_row_band(double fy, double cy, double height_m, double depth_m, double& row, double& band) {
  const double below = fy * height_m / depth_m;
  row = cy + below;
  band = kBasePitchTan * fy + kBaseHeightFrac * below;
}

/// The first row at which to cut the region away from the table in front of it, or -1 for none.
/// `width(y)`: the region's pixels in row y; y0, y1: its first and last rows; sy: the spot's row;
/// row, band: base_row_band(). The region must reach below the band; the cut is the first row
/// within the band, below the spot, from which two successive rows are more than kBaseWidening
/// times as wide as the region at the spot (the widest row within kBaseSpotRows of it) where the
/// row above is not -- the table joined at the target's lower corners spreads beside its base --
/// or as wide as the row kBaseAboveRows above: an abrupt widening. Not the target's own shape: a
/// bottle's body below the neck the spot is on widens above the band, a cup's rim is above the spot.
template <class Width>
int base_cut_row(Width&& width, int y0, int y1, int sy, double row, double band) {
  if (!(y1 > row + band) || sy < y0 || sy > y1) return -1;
  int at_spot = 0;
  for (int y = std::max(y0, sy - kBaseSpotRows); y <= std::min(y1, sy + kBaseSpotRows); ++y)
    at_spot = std::max(at_spot, static_cast<int>(width(y)));
  const double spread = kBaseWidening * at_spot;
  const int lo = std::max({sy + 1, y0 + kBaseAboveRows, static_cast<int>(std::ceil(row - band))});
  const int hi = std::min(y1 - 1, static_cast<int>(std::floor(row + band)));
  for (int y = lo; y <= hi; ++y) {
    const double w0 = static_cast<double>(width(y)), w1 = static_cast<double>(width(y + 1));
    if (w0 > spread && w1 > spread && static_cast<double>(width(y - 1)) <= spread) return y;
    const double abrupt = kBaseWidening * static_cast<double>(width(y - kBaseAboveRows));
    if (w0 > abrupt && w1 > abrupt) return y;
  }
  return -1;
}

/// The last row of the region to cut away above the target (the rows from y0 to it go), or -1
/// for none. `width`, y0, y1, sy: as for base_cut_row. The cut is at the first row above the spot
/// from which two successive rows, going up, are more than kBaseWidening times as wide as the
/// region at the spot where the row below is not.
template <class Width>
int top_cut_row(Width&& width, int y0, int y1, int sy) {
  if (sy < y0 || sy > y1) return -1;
  int at_spot = 0;
  for (int y = std::max(y0, sy - kBaseSpotRows); y <= std::min(y1, sy + kBaseSpotRows); ++y)
    at_spot = std::max(at_spot, static_cast<int>(width(y)));
  const double spread = kBaseWidening * at_spot;
  for (int y = std::min(y1 - 1, sy - kBaseSpotRows - 1); y > y0; --y) {
    if (static_cast<double>(width(y)) > spread && static_cast<double>(width(y - 1)) > spread &&
        static_cast<double>(width(y + 1)) <= spread)
      return y;
  }
  return -1;
}

}  // namespace detail
}  // namespace cvs
