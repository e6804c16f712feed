// The target as the parts of one object, shared by both backends (internal header).
//
// The fill-based foreground joins everything that is not open background: a can and the box
// behind it that touches it in the image become one region. The object under the laser is
// rebuilt instead from the non-edge regions ("parts": a label, a cap, a body, a top face) that
// touch the face under the spot: a part joins while the union stays nearly convex (its solidity,
// area over convex-hull area, at least `min_solidity`) and the part lies within the union's
// columns or its rows; a part above or below the union and centred on it (within 12 % of its
// width) joins however narrow it is, as a bottle's neck and cap do; two parts that touch each
// other and fail alone join as a pair when together they keep the union convex (a box's side
// panel and its top face). Another object seen beside or behind the target makes an L or a
// step, or overhangs the target's corner, which a single object's parts do not; a shadow, a cap
// or a label band keeps the outline convex. The union is kept as one span per row, from which
// the foreground is cut down to the target (the edge bands between and around the parts
// included). A part that touches the union but could not join it (it overhangs the union both
// ways, or the union with it is far from convex) and is large next to the union is another
// object's face: the region holds more than the target even when its outline is convex (a box
// standing flush beside a cup, a pen box lying against another). So does, on a plain ground, a
// region far wider than the union or reaching far above it (overgrown_region: the neighbours
// beside or behind, joined through the edge band between them).
// On a textured ground (more candidate parts than the budget) the candidates are those nearest
// the face, and a part that widens the union must span a tenth of the side it joins, so that the
// texture's cells do not creep in one by one.
#pragma once
#include <cstdint>

namespace cvs::detail {

constexpr int kSplitFaceVotes = 5;       ///< of the 8 points around the spot, enclosed pieces of a split face hold this many
constexpr float kSplitPieceArea = 6.0f;  ///< two pieces holding 3 points each are one split face when each is at most this x r^2 (the panels of a light bulb box at 0.5 m, 6.0 r^2 and more, are faces of their own)
constexpr int kHaloWalkPx = 2;           ///< a point in the halo's edge ring looks this far further out along its ray (split_face_beyond_ring)
constexpr float kRingPieceArea = 0.5f;   ///< a point so found in an enclosed piece under this x r^2 counts for none (a texture cell, a sliver)
constexpr int kRingFaceVotes = 4;        ///< of the 8 points so found, enclosed pieces of the face beyond the ring hold this many ...
constexpr float kRingFaceReach = 3.0f;   ///< ... lie within this x r of the spot's centre ...
constexpr float kRingFaceArea = 3.0f;    ///< ... and cover this x r^2 together (about the halo's disc)
constexpr int kPartAdjacencyPx = 10;      ///< parts closer than this touch (an edge band between them)
constexpr int kPartBandPx = 4;            ///< the target reaches this far past its parts (its edge band)
constexpr double kMergedSolidity = 0.85;  ///< a target region less convex than this holds more than one object
constexpr double kMinFaceFraction = 0.04; ///< a face under the laser smaller than this is no base to grow from ...
constexpr double kSmallFaceRetryShrink = 0.5; ///< a retry for such a face is kept below this fraction of the first region
constexpr double kTextureRegionFraction = 0.25; ///< ... unless its region covers this much of the frame
constexpr double kForeignSolidity = 0.85; ///< a touching part that left the union less convex than this ...
constexpr double kForeignFraction = 0.25; ///< ... and has this fraction of the union's area is another object's
constexpr int kMinPartExtentPct = 10;     ///< a part that widens the union spans this % of its side (not a texture cell)
constexpr float kPairMinSolidity = 0.5f;  ///< a part that failed alone at this solidity or more may join with another
constexpr int kMaxPairCandidates = 16;    ///< near misses tried in pairs
constexpr double kOvergrownRatio = 1.5;   ///< a region this many times the parts' width (band included), or above them by this less one times their height, ...
constexpr double kOvergrownSolidity = 0.95; ///< ... and less convex than this holds more than the target (plain ground)

struct Span {
  std::int16_t x0, x1;  ///< x0 > x1: no pixel in the row
};
struct HullPt {
  std::int32_t x, y;
};
struct PartStat {
  std::int32_t part;
  std::int32_t first_run, last_run;  ///< the runs of the part lie in [first_run, last_run]
  std::int16_t x0, x1, y0, y1;       ///< bounding box
  bool taken;
  float solidity;                    ///< the best solidity of the union with it so far (-1: not tried)
};

/// What grow_parts found: the parts joined, and the area of the largest part that touches the
/// union but is another object's (kForeignSolidity; 0 when none).
struct PartsGrown {
  int joined;
  std::int32_t foreign_area;
  std::int32_t union_area;  ///< pixels of the face and the parts joined to it
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  ///< the union's bounding box (x1 < x0: none)
};

inline bool span_empty(const Span& s) { return s.x0 > s.x1; }

/// Whether the face under the laser (`face_area` px) is too small to be the base of the region
/// grown around it (`area` px): under kMinFaceFraction of it.
inline bool face_too_small(long face_area, long area) {
  return static_cast<double>(face_area) < kMinFaceFraction * static_cast<double>(area);
}

/// split_face_beyond_ring's vote alone, which needs no scan of the pieces' pixels.
inline bool ring_face_votes(int pieces, int piece_votes, int border_votes) {
  return pieces >= 2 && piece_votes >= kRingFaceVotes && piece_votes > border_votes;
}

/// Whether the enclosed pieces just beyond the halo's edge ring are the face under the spot, when
/// the 8 points at r + 1 px from its centre found none (no enclosed region holds three, or a region
/// reaching the frame border does): each point on edge pixels looked up to kHaloWalkPx further
/// out along its ray (none counted in a piece under kRingPieceArea r^2: the cells of a marble
/// table at a retry's low threshold, 0.1 to 0.5 r^2, around a rubber smaller than the halo),
/// `pieces` enclosed pieces hold `piece_votes` of the points, more than the
/// region reaching the border that holds the most (`border_votes`), and at least kRingFaceVotes;
/// they lie within kRingFaceReach r of the centre (`reach_px`, the farthest of their pixels,
/// Chebyshev) and cover kRingFaceArea r^2 together (`area_px`). That is a small object whose face
/// the halo's ring cuts into two or three pieces, its outline hardly wider than the ring (a rubber
/// 3 cm long at 0.3 m, 58 px, under a halo 24 px across, the spot near its side so that three
/// points fall on the table). The strips between the shading bands of a lying cylinder reach far
/// along it (6 to 9 r), and the slivers of one at 0.5 m in dim light cover 1.5 to 2.9 r^2.
inline bool split_face_beyond_ring(int pieces, int piece_votes, int border_votes, float reach_px, float area_px,
                                   float r) {
  return ring_face_votes(pieces, piece_votes, border_votes) && reach_px <= kRingFaceReach * r &&
         area_px >= kRingFaceArea * r * r;
}

/// The span of row y widened by the edge band: the union of the spans of rows y - b .. y + b,
/// b px wider on each side; x0 > x1 when none.
inline void band_span(const Span* u, int h, int y, int b, int& x0, int& x1) {
  x0 = 32767;
  x1 = -1;
  for (int yy = y - b < 0 ? 0 : y - b; yy <= y + b && yy < h; ++yy) {
    if (span_empty(u[yy])) continue;
    if (u[yy].x0 < x0) x0 = u[yy].x0;
    if (u[yy].x1 > x1) x1 = u[yy].x1;
  }
  if (x1 >= 0) { x0 -= b; x1 += b; }
}

/// Whether the region under the seed holds more than the object: it reaches the frame border
/// from a face that does not (texture joined up to the border), or, grown from a face worth the
/// name, it is far from convex; or another object's face touches the target's parts
/// (`foreign_area` against `union_area`, from grow_parts), the parts being a target worth the
/// name (a narrow label under the laser is no base alone, the box it belongs to is). (Counting the region's pixels
/// outside the parts as well took in more clutter but broke round and lying objects whose
/// shading splits them into parts further apart than kPartAdjacencyPx.) A face too small to grow
/// from is one all the same when its region covers more than kTextureRegionFraction of the frame
/// (`frame_area` px): that region is the texture of a wall or a tablecloth the low threshold of a
/// retry filled in, not an object whose narrow label the laser hit.
inline bool merged_region(bool border_from_enclosed, double solidity, long area, long face_area, long union_area,
                          long foreign_area, long frame_area) {
  if (border_from_enclosed) return true;
  if (!face_too_small(union_area, area) &&
      static_cast<double>(foreign_area) >= kForeignFraction * static_cast<double>(union_area))
    return true;
  if (face_too_small(face_area, area))
    return static_cast<double>(area) > kTextureRegionFraction * static_cast<double>(frame_area);
  return solidity < kMergedSolidity;
}

/// Whether the region under the seed holds more than the target although its outline is nearly
/// convex (merged_region did not say so): on a plain ground (`plain_ground`: the threshold at its
/// floor), a region (`area` px, less convex than kOvergrownSolidity, box columns rx0..rx1 and top
/// row ry0) kOvergrownRatio times the width of the parts' union `g` (grow_parts), its edge band
/// included, or reaching above it by more than kOvergrownRatio - 1 times its height. That is the
/// target's neighbours joined to it through the edge band between them: an apple and the pen and
/// ball beside it, a cup and the bottle beside it, the cans standing behind a pen box. Not what
/// reaches above the union centred on it and within its columns (columns ax0..ax1 of the
/// region's rows above the union's band; ax1 < ax0: none): that is the target's own top, a jar's
/// shoulder and lid whose halves the spot's halo cut apart. Nor a region reaching below the
/// union: the target's own lower part or its shadow (a ball whose shaded half is a part of its
/// own, out of reach of the lit one). On a textured ground the region holds the texture the
/// band joined (a pen on marble, 8 rows of it below), and the union may lack a part that
/// texture's edges cut off (the pen's cap): there the region stands.
inline bool overgrown_region(bool plain_ground, double solidity, long area, int rx0, int ry0, int rx1, int ax0,
                             int ax1, const PartsGrown& g) {
  if (!plain_ground || !(solidity < kOvergrownSolidity) || g.x1 < g.x0) return false;
  if (static_cast<double>(g.union_area) < kMinFaceFraction * static_cast<double>(area)) return false;
  const int uw = g.x1 - g.x0 + 1 + 2 * kPartBandPx, uh = g.y1 - g.y0 + 1 + 2 * kPartBandPx;
  if (rx1 - rx0 + 1 > kOvergrownRatio * uw) return true;
  if ((g.y0 - kPartBandPx) - ry0 <= (kOvergrownRatio - 1.0) * uh || ax1 < ax0) return false;
  const int tc = (g.x1 - g.x0 + 1) * 3 / 25 > 4 ? (g.x1 - g.x0 + 1) * 3 / 25 : 4;
  const int dc = (ax0 + ax1) - (g.x0 + g.x1);
  return !((dc < 0 ? -dc : dc) <= 2 * tc && ax0 >= g.x0 - tc && ax1 <= g.x1 + tc);
}

/// Whether a region of `area` px under a faceless spot looks like more than one object: it fills
/// less than kSeveralFill of its S x L box (`short_px` x `long_px`, the measured extents) -- an
/// L, a T, a step: a ball and the bottle behind it, a very small bottle and the can beside it
/// (0.88 of its box). One object fills its box or more with its edge band (a lying pen 1.1 to
/// 1.4, a can at 160 x 120 whose spot covers its width). (Before, the retry also asked for a
/// region far from convex and filling less than 0.7, which left the very small bottle and the
/// can joined; asking for either, a lying pen whose region is just under the solidity gate was
/// retried, three attempts and 18.95 M instructions on the Cortex-M7 at 320 x 240.)
constexpr double kSeveralFill = 1.0;
inline bool looks_several(long area, float short_px, float long_px) {
  return static_cast<double>(area) < kSeveralFill * static_cast<double>(short_px) * static_cast<double>(long_px);
}

/// Solidity of the union given as row spans over rows [y0, y1]: rows inside with no pixel (the
/// edge band between two stacked parts) count as the union of their nearest non-empty rows.
/// `pts` holds 4 (y1 - y0 + 2) points.
inline double span_solidity(const Span* s, int y0, int y1, HullPt* pts) {
  // filled area, and the extreme points of each pixel-row boundary (level L between rows L-1, L)
  double area = 0.0;
  int n = 0;
  Span prev{1, 0};
  for (int y = y0; y <= y1; ++y) {
    Span cur = s[y];
    if (span_empty(cur)) {
      int k = y + 1;
      while (k <= y1 && span_empty(s[k])) ++k;
      const Span next = k <= y1 ? s[k] : prev;
      cur.x0 = prev.x0 < next.x0 ? prev.x0 : next.x0;
      cur.x1 = prev.x1 > next.x1 ? prev.x1 : next.x1;
      if (span_empty(prev)) cur = next;
    }
    area += cur.x1 - cur.x0 + 1;
    // level y: the boundary between the previous row and this one
    const int xl = span_empty(prev) ? cur.x0 : (prev.x0 < cur.x0 ? prev.x0 : cur.x0);
    const int xr = (span_empty(prev) ? cur.x1 : (prev.x1 > cur.x1 ? prev.x1 : cur.x1)) + 1;
    pts[n++] = HullPt{xl, y};
    pts[n++] = HullPt{xr, y};
    prev = cur;
  }
  pts[n++] = HullPt{prev.x0, y1 + 1};
  pts[n++] = HullPt{prev.x1 + 1, y1 + 1};
  // Andrew's monotone chain over the points in (y, x) order (already sorted), hull after them
  auto cross = [](const HullPt& o, const HullPt& a, const HullPt& b) {
    return static_cast<double>(a.x - o.x) * (b.y - o.y) - static_cast<double>(a.y - o.y) * (b.x - o.x);
  };
  HullPt* hull = pts + n;
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (int i = n - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  double a2 = 0.0;
  for (int i = 0; i + 1 < k; ++i) a2 += static_cast<double>(hull[i].x) * hull[i + 1].y - static_cast<double>(hull[i + 1].x) * hull[i].y;
  const double hull_area = 0.5 * (a2 < 0 ? -a2 : a2);
  return hull_area > 0.0 ? area / hull_area : 1.0;
}

/// Whether part `st` touches the union `u`: one of its runs within `adj` px of the union's span of
/// a row within `adj` rows.
template <class Run>
bool touches_union(const Run* runs, const PartStat& st, const Span* u, int h, int adj) {
  for (int i = st.first_run; i <= st.last_run; ++i) {
    const Run& r = runs[i];
    if (r.parent != st.part) continue;
    const int ya = r.y - adj < 0 ? 0 : r.y - adj, yb = r.y + adj >= h ? h - 1 : r.y + adj;
    for (int y = ya; y <= yb; ++y) {
      const Span& s = u[y];
      if (!span_empty(s) && s.x0 - adj <= r.x1 && r.x0 <= s.x1 + adj) return true;
    }
  }
  return false;
}

/// Grow the target from part `seed` over the runs (raster order; `.parent` is the part of each
/// run). `eligible(p)` says whether part p may join (not background, not a shadow).
/// `slot(p)` is an int32 lvalue per part, 0 on entry for every eligible part, 0 again on return.
/// On return `u[y]` holds the union's span of each row. Returns the parts joined and the largest
/// foreign part's area.
/// Buffers: `tmp` h spans, `pts` 8 (h + 2) points, `stats` max_stats entries.
template <class Run, class Eligible, class Slot>
PartsGrown grow_parts(const Run* runs, int n_runs, int h, std::int32_t seed, Eligible&& eligible, Slot&& slot,
                      Span* u, Span* tmp, HullPt* pts, PartStat* stats, int max_stats, double min_solidity,
                      int adj) {
  for (int y = 0; y < h; ++y) u[y] = Span{1, 0};
  int uy0 = h, uy1 = -1, ux0 = 32767, ux1 = -1;
  int n_stats = 0;
  std::int32_t union_area = 0;
  for (int i = 0; i < n_runs; ++i) {  // the face
    const Run& r = runs[i];
    if (r.parent != seed) continue;
    union_area += r.x1 - r.x0 + 1;
    Span& s = u[r.y];
    if (span_empty(s)) s = Span{r.x0, r.x1};
    else { if (r.x0 < s.x0) s.x0 = r.x0; if (r.x1 > s.x1) s.x1 = r.x1; }
    if (r.y < uy0) uy0 = r.y;
    if (r.y > uy1) uy1 = r.y;
    if (r.x0 < ux0) ux0 = r.x0;
    if (r.x1 > ux1) ux1 = r.x1;
  }
  if (uy1 < 0) return PartsGrown{0, 0, 0};
  // The candidates: every eligible part, or, when there are more than max_stats (the cells of a
  // textured wall or tablecloth), those with a run within a window around the face, narrowed
  // until they fit -- the budget goes to the parts nearest the face, not to the first ones in
  // raster order (which left the bands of a can on a check tablecloth out).
  // slot(p): -2 marks a candidate not yet given a stat.
  auto mark = [&](int wx0, int wx1, int wy0, int wy1) {
    int n = 0;
    for (int i = 0; i < n_runs; ++i) {
      const Run& r = runs[i];
      const std::int32_t p = r.parent;
      if (p == seed || r.y < wy0 || r.y > wy1 || r.x1 < wx0 || r.x0 > wx1 || !eligible(p)) continue;
      std::int32_t& sl = slot(p);
      if (sl == 0) { sl = -2; ++n; }
    }
    return n;
  };
  auto unmark = [&]() {
    for (int i = 0; i < n_runs; ++i) {
      const std::int32_t p = runs[i].parent;
      if (p != seed && eligible(p)) slot(p) = 0;
    }
  };
  const bool crowded = mark(-32768, 32767, -32768, 32767) > max_stats;
  if (crowded) {
    const int fw = ux1 - ux0 + 1, fh = uy1 - uy0 + 1;
    for (int m = 2 * (fw > fh ? fw : fh);; m /= 2) {
      unmark();
      if (mark(ux0 - m, ux1 + m, uy0 - m, uy1 + m) <= max_stats || m <= adj) break;
    }
  }
  for (int i = 0; i < n_runs; ++i) {  // the candidates' stats, over all their runs
    const Run& r = runs[i];
    const std::int32_t p = r.parent;
    if (p == seed || !eligible(p)) continue;
    std::int32_t& sl = slot(p);
    if (sl == 0 || sl == -1) continue;
    if (sl == -2) {
      if (n_stats >= max_stats) { sl = -1; continue; }
      stats[n_stats] = PartStat{p, i, i, r.x0, r.x1, r.y, r.y, false, -1.0f};
      sl = ++n_stats;
    }
    PartStat& st = stats[sl - 1];
    st.last_run = i;
    if (r.x0 < st.x0) st.x0 = r.x0;
    if (r.x1 > st.x1) st.x1 = r.x1;
    st.y1 = r.y;
  }
  unmark();  // reset the slots
  int joined = 0;
  // the trial union: the union with a part's runs added, in tmp over rows [y0, y1]
  auto add_part = [&](const PartStat& st) {
    for (int i = st.first_run; i <= st.last_run; ++i) {
      const Run& r = runs[i];
      if (r.parent != st.part) continue;
      Span& s = tmp[r.y];
      if (span_empty(s)) s = Span{r.x0, r.x1};
      else { if (r.x0 < s.x0) s.x0 = r.x0; if (r.x1 > s.x1) s.x1 = r.x1; }
    }
  };
  auto take = [&](PartStat& st) {  // (its rows already in u)
    if (st.x0 < ux0) ux0 = st.x0;
    if (st.x1 > ux1) ux1 = st.x1;
    if (st.y0 < uy0) uy0 = st.y0;
    if (st.y1 > uy1) uy1 = st.y1;
    st.taken = true;
    for (int i = st.first_run; i <= st.last_run; ++i)
      if (runs[i].parent == st.part) union_area += runs[i].x1 - runs[i].x0 + 1;
    ++joined;
  };
  auto grow_greedy = [&]() {
    for (int pass = 0; pass < 8; ++pass) {
      bool grew = false;
      for (int k = 0; k < n_stats; ++k) {
        PartStat& st = stats[k];
        if (st.taken) continue;
        bool centred = false;
        if (st.x1 < ux0 - adj || st.x0 > ux1 + adj || st.y1 < uy0 - adj || st.y0 > uy1 + adj) continue;
        // A part lies within the union's columns (a cap, a label band, a top face above or below) or
        // within its rows (the sides of a box beside a stripe); a part that overhangs both ways is
        // another object behind the target, seen past its corner.
        {
          const int tx = (ux1 - ux0 + 1) * 3 / 20 > 6 ? (ux1 - ux0 + 1) * 3 / 20 : 6;
          const int ty = (uy1 - uy0 + 1) * 3 / 20 > 6 ? (uy1 - uy0 + 1) * 3 / 20 : 6;
          const bool in_cols = st.x0 >= ux0 - tx && st.x1 <= ux1 + tx;
          const bool in_rows = st.y0 >= uy0 - ty && st.y1 <= uy1 + ty;
          if (!in_cols && !in_rows) continue;
          // a part above or below the union and centred on it (a neck, a lid, a cap on a bottle):
          // the object's own, however much narrower (a bottle's outline is far from convex), also
          // when it is short enough to lie within the union's rows (the lid of a jar at 30 cm)
          const int tc = (ux1 - ux0 + 1) * 3 / 25 > 4 ? (ux1 - ux0 + 1) * 3 / 25 : 4;
          const int dc = (st.x0 + st.x1) - (ux0 + ux1);
          // (a part at least 15 % of the union's width: a speck of noise in the band above is none)
          const int tw = (ux1 - ux0 + 1) * 3 / 20 > 4 ? (ux1 - ux0 + 1) * 3 / 20 : 4;
          centred = in_cols && (st.y1 < uy0 || st.y0 > uy1) && (dc < 0 ? -dc : dc) <= 2 * tc &&
                    st.x1 - st.x0 + 1 >= tw;
        }
        // Among the cells of a textured wall or tablecloth (more candidates than the budget), a part
        // that widens the union spans a good part of the side it joins: a band or a top face above
        // or below spans the union's width, a side face or a cap beside it its height. The cells
        // beside the target do not, and would otherwise creep in one by one, each keeping the union
        // convex. (A centred part above or below is the object's own however narrow; a part within
        // the union's box widens nothing. On a plain ground the few small parts at the outline are
        // the object's own -- the studs on a Lego brick -- and join by solidity alone.)
        if (crowded && !centred) {
          const bool grows_x = st.x0 < ux0 || st.x1 > ux1, grows_y = st.y0 < uy0 || st.y1 > uy1;
          const bool wide = 100 * (st.x1 - st.x0 + 1) >= kMinPartExtentPct * (ux1 - ux0 + 1);
          const bool tall = 100 * (st.y1 - st.y0 + 1) >= kMinPartExtentPct * (uy1 - uy0 + 1);
          if (grows_x && grows_y ? !(wide || tall) : (grows_x && !tall) || (grows_y && !wide)) continue;
        }
        if (!touches_union(runs, st, u, h, adj)) continue;
        const int y0 = st.y0 < uy0 ? st.y0 : uy0, y1 = st.y1 > uy1 ? st.y1 : uy1;
        for (int y = y0; y <= y1; ++y) tmp[y] = u[y];
        add_part(st);
        if (!centred) {
          const double sol = span_solidity(tmp, y0, y1, pts);
          if (sol > st.solidity) st.solidity = static_cast<float>(sol);
          if (sol < min_solidity) continue;
        }
        for (int y = y0; y <= y1; ++y) u[y] = tmp[y];
        take(st);
        grew = true;
      }
      if (!grew) break;
    }
  };
  // Two parts that each failed to keep the union convex but do so together: a box seen on its
  // corner, whose side panel and that panel's own top face each leave a notch at the union's
  // corner alone. Tried among the near misses touching the union whose boxes lie within `adj` of
  // each other, not among a texture's cells (more candidates than the budget: two together would
  // let the texture creep in); the greedy passes go on from the larger union.
  auto join_pair = [&]() {
    int cand[kMaxPairCandidates];
    int n_cand = 0;
    for (int k = 0; k < n_stats && n_cand < kMaxPairCandidates; ++k) {
      const PartStat& st = stats[k];
      if (!st.taken && st.solidity >= kPairMinSolidity && touches_union(runs, st, u, h, adj)) cand[n_cand++] = k;
    }
    bool paired = false;
    for (int a = 0; a < n_cand && !paired; ++a) {
      for (int b = a + 1; b < n_cand && !paired; ++b) {
        PartStat& sa = stats[cand[a]];
        PartStat& sb = stats[cand[b]];
        if (sb.x0 > sa.x1 + adj || sa.x0 > sb.x1 + adj || sb.y0 > sa.y1 + adj || sa.y0 > sb.y1 + adj) continue;
        int y0 = sa.y0 < uy0 ? sa.y0 : uy0, y1 = sa.y1 > uy1 ? sa.y1 : uy1;
        if (sb.y0 < y0) y0 = sb.y0;
        if (sb.y1 > y1) y1 = sb.y1;
        for (int y = y0; y <= y1; ++y) tmp[y] = u[y];
        add_part(sa);
        add_part(sb);
        if (span_solidity(tmp, y0, y1, pts) < min_solidity) continue;
        for (int y = y0; y <= y1; ++y) u[y] = tmp[y];
        take(sa);
        take(sb);
        paired = true;
      }
    }
    return paired;
  };
  for (;;) {
    grow_greedy();
    if (crowded || !join_pair()) break;
  }
  // another object's face: touching the union, never within min_solidity of joining it
  std::int32_t foreign = 0;
  for (int k = 0; k < n_stats; ++k) {
    const PartStat& st = stats[k];
    if (st.taken || st.solidity >= kForeignSolidity) continue;
    if (st.x1 < ux0 - adj || st.x0 > ux1 + adj || st.y1 < uy0 - adj || st.y0 > uy1 + adj) continue;
    if (!touches_union(runs, st, u, h, adj)) continue;
    std::int32_t area = 0;
    for (int i = st.first_run; i <= st.last_run; ++i)
      if (runs[i].parent == st.part) area += runs[i].x1 - runs[i].x0 + 1;
    if (area > foreign) foreign = area;
  }
  return PartsGrown{joined, foreign, union_area, ux0, uy0, ux1, uy1};
}

}  // namespace cvs::detail
