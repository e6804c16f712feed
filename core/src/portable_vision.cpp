// Portable backend of the vision pipeline.
//
//   frame --(fused colour Sobel, row kernel)--> edge bitmap (1 bit / pixel)
//         --(closing)--> closed edges --(runs of non-edge pixels, union-find, 4-connected)-->
//         background = non-edge regions that reach the frame border
//         foreground = everything else (objects filled together with their outline)
//         --(opening)--> thin lines (table edge, texture strokes) removed
//         --(runs, union-find, 8-connected)--> regions --(seed: laser spot / aim / centre)-->
//         target --(moments, Eigen 2x2 eigen-decomposition)--> principal axes
//         --(extents of the outer and the inner boundary of the edge band)--> S, L [px]
//         --(pinhole model)--> S, L [m]
//
// Every buffer lives in the arena handed to init(); measure() allocates nothing.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "cvs/distance.hpp"
#include "cvs/vision.hpp"
#include "axes_refine.hpp"
#include "bar.hpp"
#include "ground.hpp"
#include "parts.hpp"
#include "slices.hpp"
#include "shadows.hpp"
#include "thin.hpp"

#if defined(__SSE2__) && !defined(CVS_NO_SIMD)
#include <emmintrin.h>
#define CVS_SIMD_SSE2 1
#elif defined(__ARM_FEATURE_SIMD32) && !defined(CVS_NO_SIMD)
#include <arm_acle.h>
#define CVS_SIMD_ARM_DSP 1  // Armv7E-M DSP extension (Cortex-M4/M7): two 16-bit lanes per register
#endif

namespace cvs {
namespace {

constexpr int kSampleRowStep = 8;  // threshold estimate: every 8th row ...
constexpr int kSampleColStep = 4;  // ... and every 4th pixel
constexpr std::uint64_t kOnes = ~std::uint64_t{0};
constexpr double kPi = 3.14159265358979323846;
using detail::kPartAdjacencyPx;
using detail::kPartBandPx;

inline std::size_t align_up(std::size_t n) { return (n + 63u) & ~std::size_t{63}; }

/// Bins of one extent profile: the frame diagonal plus margins.
inline int profile_bins(int w, int h) {
  return static_cast<int>(std::sqrt(static_cast<double>(w) * w + static_cast<double>(h) * h)) + 8;
}

inline int ctz64(std::uint64_t v) { return __builtin_ctzll(v); }

/// Mask of the valid bits in the last word of a row of `w` pixels.
inline std::uint64_t last_word_mask(int w) {
  const int r = w & 63;
  return r == 0 ? kOnes : ((std::uint64_t{1} << r) - 1);
}

/// Per-byte squared colour gradient of one row: g2[i] = gx^2 + gy^2 for every byte i of the
/// interleaved BGR row (3x3 Sobel: horizontal neighbours are +-3 bytes away), for
/// i in [3, n_bytes - 3). The scalar loop is the reference; the SSE2 path computes the same
/// integers 16 bytes at a time (int16 gradients, pmaddwd for gx^2 + gy^2).
inline void sobel_row_scalar(const std::uint8_t* __restrict r0, const std::uint8_t* __restrict r1,
                             const std::uint8_t* __restrict r2, int begin, int end, std::int32_t* __restrict g2) {
  for (int i = begin; i < end; ++i) {
    const int gx = (r0[i + 3] - r0[i - 3]) + 2 * (r1[i + 3] - r1[i - 3]) + (r2[i + 3] - r2[i - 3]);
    const int gy = (r2[i - 3] + 2 * r2[i] + r2[i + 3]) - (r0[i - 3] + 2 * r0[i] + r0[i + 3]);
    g2[i] = gx * gx + gy * gy;
  }
}

#if defined(CVS_SIMD_SSE2)
inline void sobel_row(const std::uint8_t* __restrict r0, const std::uint8_t* __restrict r1,
                      const std::uint8_t* __restrict r2, int n_bytes, std::int32_t* __restrict g2) {
  const __m128i zero = _mm_setzero_si128();
  int i = 3;
  auto ld = [](const std::uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  for (; i + 16 + 3 <= n_bytes; i += 16) {
    const __m128i a0 = ld(r0 + i - 3), a1 = ld(r0 + i), a2 = ld(r0 + i + 3);
    const __m128i b0 = ld(r1 + i - 3), b2 = ld(r1 + i + 3);
    const __m128i c0 = ld(r2 + i - 3), c1 = ld(r2 + i), c2 = ld(r2 + i + 3);
    for (int half = 0; half < 2; ++half) {
      auto w = [&](__m128i v) { return half ? _mm_unpackhi_epi8(v, zero) : _mm_unpacklo_epi8(v, zero); };
      const __m128i A0 = w(a0), A1 = w(a1), A2 = w(a2), B0 = w(b0), B2 = w(b2), C0 = w(c0), C1 = w(c1), C2 = w(c2);
      const __m128i gx = _mm_add_epi16(_mm_add_epi16(_mm_sub_epi16(A2, A0), _mm_sub_epi16(C2, C0)),
                                       _mm_slli_epi16(_mm_sub_epi16(B2, B0), 1));
      const __m128i gy = _mm_sub_epi16(_mm_add_epi16(_mm_add_epi16(C0, C2), _mm_slli_epi16(C1, 1)),
                                       _mm_add_epi16(_mm_add_epi16(A0, A2), _mm_slli_epi16(A1, 1)));
      const __m128i lo = _mm_unpacklo_epi16(gx, gy), hi = _mm_unpackhi_epi16(gx, gy);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(g2 + i + 8 * half), _mm_madd_epi16(lo, lo));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(g2 + i + 8 * half + 4), _mm_madd_epi16(hi, hi));
    }
  }
  sobel_row_scalar(r0, r1, r2, i, n_bytes - 3, g2);
}
#else
inline void sobel_row(const std::uint8_t* __restrict r0, const std::uint8_t* __restrict r1,
                      const std::uint8_t* __restrict r2, int n_bytes, std::int32_t* __restrict g2) {
  sobel_row_scalar(r0, r1, r2, 3, n_bytes - 3, g2);
}
#endif

/// Copy row y of a strided view into a packed BGR row.
inline void gather_row(const ImageView& f, int y, std::uint8_t* dst) {
  const std::uint8_t* p = f.row(y);
  const std::ptrdiff_t cs = f.channel_stride;
  for (int x = 0; x < f.width; ++x, p += f.pixel_stride) {
    dst[3 * x] = p[0];
    dst[3 * x + 1] = p[cs];
    dst[3 * x + 2] = p[2 * cs];
  }
}

/// Provides packed rows y-1, y, y+1 either straight from the frame or through a 3-row ring.
class RowSource {
 public:
  RowSource(const ImageView& f, std::uint8_t* ring) : f_(f), ring_(ring), packed_(f.pixels_packed()) {}
  const std::uint8_t* row(int y) {
    if (packed_) return f_.row(y);
    std::uint8_t* slot = ring_ + static_cast<std::size_t>(y % 3) * 3u * static_cast<std::size_t>(f_.width);
    if (cached_[y % 3] != y) {
      gather_row(f_, y, slot);
      cached_[y % 3] = y;
    }
    return slot;
  }

 private:
  const ImageView& f_;
  std::uint8_t* ring_;
  bool packed_;
  int cached_[3] = {-1, -1, -1};
};

// ---- bitmap morphology (square structuring element, separable) -----------------------------

/// Horizontal dilation (op=or) or erosion (op=and) by radius r of one row of `words` words.
/// Outside the frame counts as 0 for dilation and 1 for erosion (the border does not erode).
template <bool Dilate>
void morph_row_h(const std::uint64_t* src, std::uint64_t* dst, int words, int r, std::uint64_t last_mask) {
  for (int w = 0; w < words; ++w) {
    const std::uint64_t fill = Dilate ? 0 : kOnes;
    std::uint64_t cur = src[w];
    if (!Dilate && w == words - 1) cur |= ~last_mask;  // bits past the frame count as outside
    const std::uint64_t prev = w > 0 ? src[w - 1] : fill;
    std::uint64_t next = w + 1 < words ? src[w + 1] : fill;
    if (!Dilate && w + 1 == words - 1) next |= ~last_mask;
    std::uint64_t acc = cur;
    for (int k = 1; k <= r; ++k) {
      const std::uint64_t left = (cur << k) | (prev >> (64 - k));   // pixel x-k moved to x
      const std::uint64_t right = (cur >> k) | (next << (64 - k));  // pixel x+k moved to x
      if (Dilate) acc |= left | right; else acc &= left & right;
    }
    dst[w] = acc;
  }
  dst[words - 1] &= last_mask;
}

template <bool Dilate>
void morph(std::uint64_t* bits, std::uint64_t* tmp, int words, int h, int r, std::uint64_t last_mask) {
  if (r <= 0) return;
  for (int y = 0; y < h; ++y) {
    morph_row_h<Dilate>(bits + static_cast<std::size_t>(y) * words, tmp + static_cast<std::size_t>(y) * words,
                        words, r, last_mask);
  }
  for (int y = 0; y < h; ++y) {
    std::uint64_t* out = bits + static_cast<std::size_t>(y) * words;
    const int y0 = y - r < 0 ? 0 : y - r;
    const int y1 = y + r >= h ? h - 1 : y + r;
    for (int w = 0; w < words; ++w) {
      std::uint64_t acc = tmp[static_cast<std::size_t>(y0) * words + w];
      for (int yy = y0 + 1; yy <= y1; ++yy) {
        const std::uint64_t v = tmp[static_cast<std::size_t>(yy) * words + w];
        if (Dilate) acc |= v; else acc &= v;
      }
      out[w] = acc;
    }
  }
}

// ---- union-find over runs --------------------------------------------------------------------

inline std::int32_t find_root(PortableVision::Run* runs, std::int32_t i) {
  while (runs[i].parent != i) {
    runs[i].parent = runs[runs[i].parent].parent;  // path halving
    i = runs[i].parent;
  }
  return i;
}

inline void unite(PortableVision::Run* runs, std::int32_t a, std::int32_t b) {
  a = find_root(runs, a);
  b = find_root(runs, b);
  if (a == b) return;
  if (a < b) runs[b].parent = a; else runs[a].parent = b;  // smaller index is the root
}

/// Extract the runs of set bits of a bitmap (invert=false) or of clear bits (invert=true),
/// link each run with the overlapping runs of the previous row (`diag`: 8-connectivity), and
/// leave every run pointing at its root with the region's area, border contact and sides on the
/// root. Returns false when the run capacity is exhausted.
bool extract_and_link(const std::uint64_t* bits, int words, int w, int h, bool invert, bool diag,
                      PortableVision::Run* runs, std::int32_t* row_start, int max_runs, std::int32_t& n_runs) {
  const std::uint64_t last_mask = last_word_mask(w);
  std::int32_t n = 0;
  std::int32_t prev_begin = 0, prev_end = 0;
  const int reach = diag ? 1 : 0;
  for (int y = 0; y < h; ++y) {
    row_start[y] = n;
    const std::uint64_t* row = bits + static_cast<std::size_t>(y) * words;
    int x = 0;
    while (x < w) {
      // find the start of the next run at or after x
      int wi = x >> 6;
      std::uint64_t word = invert ? ~row[wi] : row[wi];
      if (wi == words - 1) word &= last_mask;
      word &= kOnes << (x & 63);
      while (word == 0 && ++wi < words) {
        word = invert ? ~row[wi] : row[wi];
        if (wi == words - 1) word &= last_mask;
      }
      if (word == 0) break;
      const int start = (wi << 6) + ctz64(word);
      // find its end: the first clear bit after start
      std::uint64_t inv = ~word & (kOnes << (start & 63));
      if (wi == words - 1) inv |= ~last_mask;
      while (inv == 0 && ++wi < words) {
        std::uint64_t word2 = invert ? ~row[wi] : row[wi];
        if (wi == words - 1) word2 &= last_mask;
        inv = ~word2;
        if (wi == words - 1) inv |= ~last_mask;
      }
      const int stop = inv == 0 ? w : std::min(w, (wi << 6) + ctz64(inv));  // one past the end
      if (n >= max_runs) return false;
      PortableVision::Run& r = runs[n];
      r.x0 = static_cast<std::int16_t>(start);
      r.x1 = static_cast<std::int16_t>(stop - 1);
      r.y = static_cast<std::int16_t>(y);
      r.sides = static_cast<std::uint16_t>((y == 0 ? 1 : 0) | (y == h - 1 ? 2 : 0) | (start == 0 ? 4 : 0) |
                                           (stop == w ? 8 : 0));
      r.parent = n;
      r.area = 0;
      r.contact = 0;
      // link with overlapping runs of the previous row (two-pointer sweep)
      for (std::int32_t p = prev_begin; p < prev_end; ++p) {
        if (runs[p].x1 + reach < start) { prev_begin = p + 1; continue; }
        if (runs[p].x0 - reach > stop - 1) break;
        unite(runs, p, n);
      }
      ++n;
      x = stop;
    }
    prev_begin = row_start[y];
    prev_end = n;
  }
  row_start[h] = n;
  // flatten (every run points at its root) and gather the region statistics on the roots
  for (std::int32_t i = 0; i < n; ++i) runs[i].parent = find_root(runs, runs[i].parent);
  for (std::int32_t i = 0; i < n; ++i) {
    PortableVision::Run& r = runs[i];
    PortableVision::Run& root = runs[r.parent];
    const int len = r.x1 - r.x0 + 1;
    root.area += len;
    if (r.sides) {
      root.contact += ((r.sides & 3) ? len : 0) + ((r.sides & 4) ? 1 : 0) + ((r.sides & 8) ? 1 : 0);
      if (&root != &r) root.sides = static_cast<std::uint16_t>(root.sides | r.sides);
    }
  }
  n_runs = n;
  return true;
}

/// Sub-pixel correction of an extreme of pixel-centre projections: the true boundary lies beyond
/// the extreme by about 1/(k+1) pixel, k being the number of distinct projections within one pixel
/// of it (one phase on an axis-aligned edge: half a pixel; many on a slanted edge: almost none).
struct ExtremeWindow {
  ExtremeWindow(double e, bool up) : extreme(e), upper(up) {}
  double extreme;
  bool upper;  // the max side (else the min side)
  double vals[32] = {};
  int n = 0;
  void offer(double t) {
    const double d = upper ? extreme - t : t - extreme;
    if (d < 0.0 || d > 1.0 || n >= 32) return;
    for (int i = 0; i < n; ++i) if (std::fabs(vals[i] - t) < 1e-3) return;
    vals[n++] = t;
  }
  double correction() const { return 1.0 / (n + 1); }
};

/// The run of row y containing x, or -1.
inline std::int32_t run_at(const PortableVision::Run* runs, const std::int32_t* row_start, int x, int y) {
  for (std::int32_t i = row_start[y]; i < row_start[y + 1]; ++i) {
    if (runs[i].x0 <= x && x <= runs[i].x1) return i;
  }
  return -1;
}

inline void clear_bits(std::uint64_t* row, int x0, int x1) {  // inclusive range
  int w0 = x0 >> 6, w1 = x1 >> 6;
  const std::uint64_t m0 = kOnes << (x0 & 63);
  const std::uint64_t m1 = (x1 & 63) == 63 ? kOnes : ((std::uint64_t{1} << ((x1 & 63) + 1)) - 1);
  if (w0 == w1) { row[w0] &= ~(m0 & m1); return; }
  row[w0] &= ~m0;
  for (int w = w0 + 1; w < w1; ++w) row[w] = 0;
  row[w1] &= ~m1;
}

/// Mask of the bits of word `wi` within the pixel range [x0, x1] (inclusive).
inline std::uint64_t range_mask(int wi, int x0, int x1) {
  const int a = std::max(x0, wi << 6) - (wi << 6), b = std::min(x1, (wi << 6) + 63) - (wi << 6);
  const std::uint64_t hi = b == 63 ? kOnes : ((std::uint64_t{1} << (b + 1)) - 1);
  return hi & (kOnes << a);
}

/// First and last clear bit of `row` in [x0, x1]; false when all set.
inline bool clear_span(const std::uint64_t* row, int x0, int x1, int& first, int& last) {
  first = -1;
  for (int x = x0; x <= x1;) {
    const int wi = x >> 6;
    std::uint64_t word = ~row[wi] & (kOnes << (x & 63));
    if (word != 0) {
      const int c = (wi << 6) + ctz64(word);
      if (c <= x1) first = c;
      break;
    }
    x = (wi + 1) << 6;
  }
  if (first < 0) return false;
  for (int x = x1; x >= first;) {
    const int wi = x >> 6;
    const int b = x & 63;
    std::uint64_t word = ~row[wi] & (b == 63 ? kOnes : ((std::uint64_t{1} << (b + 1)) - 1));
    if (word != 0) {
      last = (wi << 6) + 63 - __builtin_clzll(word);
      return true;
    }
    x = (wi << 6) - 1;
  }
  last = first;
  return true;
}

}  // namespace

// ---- set-up ------------------------------------------------------------------------------------

int PortableVision::default_max_runs(int max_width, int max_height) noexcept {
  const long r = 8L * max_height + static_cast<long>(max_width) * max_height / 64;
  return static_cast<int>(r < 4096 ? 4096 : r);
}

std::size_t PortableVision::required_bytes(int w, int h, int max_runs) noexcept {
  if (w <= 0 || h <= 0 || max_runs <= 0) return 0;
  const std::size_t words = static_cast<std::size_t>((w + 63) / 64);
  const std::size_t bitmap = align_up(words * static_cast<std::size_t>(h) * sizeof(std::uint64_t));
  const std::size_t samples = static_cast<std::size_t>(w / kSampleColStep + 1) * (h / kSampleRowStep + 1);
  return 3 * bitmap + align_up(static_cast<std::size_t>(max_runs) * sizeof(Run)) +
         align_up(static_cast<std::size_t>(h + 1) * sizeof(std::int32_t)) +
         align_up(3u * 3u * static_cast<std::size_t>(w)) +
         align_up(3u * static_cast<std::size_t>(w) * sizeof(std::int32_t)) +
         align_up(samples * sizeof(std::uint32_t)) + align_up(4u * profile_bins(w, h) * sizeof(float)) +
         align_up(static_cast<std::size_t>(kMaxRegionStats) * sizeof(RegionStats)) +
         2 * align_up(static_cast<std::size_t>(h) * sizeof(std::int16_t)) +
         2 * align_up(static_cast<std::size_t>(h) * sizeof(detail::Span)) +
         align_up(8u * static_cast<std::size_t>(h + 2) * sizeof(detail::HullPt)) +
         align_up(static_cast<std::size_t>(kMaxParts) * sizeof(detail::PartStat)) + 64;
}

Status PortableVision::init(const CameraModel& cam, const VisionConfig& cfg, int max_width, int max_height,
                            int max_runs, void* arena, std::size_t arena_bytes) noexcept {
  ready_ = false;
  if (cfg.validate() != Status::Ok) return Status::InvalidArgument;
  if (!(cam.fx > 0.0f && cam.fy > 0.0f && std::isfinite(cam.fx) && std::isfinite(cam.fy) &&
        std::isfinite(cam.cx) && std::isfinite(cam.cy)))
    return Status::InvalidArgument;
  if (max_width < 8 || max_height < 8 || max_width > 32767 || max_height > 32767 || max_runs < 16)
    return Status::InvalidArgument;
  const std::size_t need = required_bytes(max_width, max_height, max_runs);
  if (arena == nullptr || arena_bytes < need) return Status::NoMemory;
  cam_ = cam;
  cfg_ = cfg;
  max_w_ = max_width;
  max_h_ = max_height;
  max_runs_ = max_runs;
  words_ = (max_width + 63) / 64;
  auto* base = reinterpret_cast<std::uint8_t*>(
      (reinterpret_cast<std::uintptr_t>(arena) + 63u) & ~static_cast<std::uintptr_t>(63));
  const std::size_t bitmap = align_up(static_cast<std::size_t>(words_) * max_height * sizeof(std::uint64_t));
  edges_ = reinterpret_cast<std::uint64_t*>(base); base += bitmap;
  work_a_ = reinterpret_cast<std::uint64_t*>(base); base += bitmap;
  work_b_ = reinterpret_cast<std::uint64_t*>(base); base += bitmap;
  runs_ = reinterpret_cast<Run*>(base); base += align_up(static_cast<std::size_t>(max_runs) * sizeof(Run));
  row_start_ = reinterpret_cast<std::int32_t*>(base);
  base += align_up(static_cast<std::size_t>(max_height + 1) * sizeof(std::int32_t));
  rowbuf_ = base; base += align_up(9u * static_cast<std::size_t>(max_width));
  grad_ = reinterpret_cast<std::int32_t*>(base);
  base += align_up(3u * static_cast<std::size_t>(max_width) * sizeof(std::int32_t));
  hist_ = reinterpret_cast<std::uint32_t*>(base);
  base += align_up(static_cast<std::size_t>(max_width / kSampleColStep + 1) * (max_height / kSampleRowStep + 1) *
                   sizeof(std::uint32_t));
  prof_ = reinterpret_cast<float*>(base);
  prof_bins_ = profile_bins(max_width, max_height);
  base += align_up(4u * static_cast<std::size_t>(prof_bins_) * sizeof(float));  // profiles, then slices
  stats_ = reinterpret_cast<RegionStats*>(base);
  base += align_up(static_cast<std::size_t>(kMaxRegionStats) * sizeof(RegionStats));
  face_x0_ = reinterpret_cast<std::int16_t*>(base);
  base += align_up(static_cast<std::size_t>(max_height) * sizeof(std::int16_t));
  face_x1_ = reinterpret_cast<std::int16_t*>(base);
  base += align_up(static_cast<std::size_t>(max_height) * sizeof(std::int16_t));
  parts_u_ = base;
  base += align_up(static_cast<std::size_t>(max_height) * sizeof(detail::Span));
  parts_tmp_ = base;
  base += align_up(static_cast<std::size_t>(max_height) * sizeof(detail::Span));
  hull_pts_ = base;
  base += align_up(8u * static_cast<std::size_t>(max_height + 2) * sizeof(detail::HullPt));
  part_stats_ = base;
  n_runs_ = 0;
  target_root_ = -1;
  ready_ = true;
  return Status::Ok;
}

// ---- stages ------------------------------------------------------------------------------------

/// Squared colour gradient of pixel x with neighbours clamped to the row (frame border = replicate).
inline std::int32_t mag2_clamped(const std::uint8_t* r0, const std::uint8_t* r1, const std::uint8_t* r2, int x,
                                 int w) {
  const int xm = x > 0 ? x - 1 : 0, xp = x < w - 1 ? x + 1 : w - 1;
  std::int32_t m2 = 0;
  for (int c = 0; c < 3; ++c) {
    const int a = 3 * xm + c, b = 3 * x + c, d = 3 * xp + c;
    const int gx = (r0[d] - r0[a]) + 2 * (r1[d] - r1[a]) + (r2[d] - r2[a]);
    const int gy = (r2[a] + 2 * r2[b] + r2[d]) - (r0[a] + 2 * r0[b] + r0[d]);
    m2 += gx * gx + gy * gy;
  }
  return m2;
}

float PortableVision::estimate_threshold(const ImageView& f) noexcept {
  const float tmin = cfg_.edge_threshold_min;
  if (cfg_.edge_noise_factor <= 0.0f) return tmin;
  RowSource src(f, rowbuf_);
  const int n_bytes = 3 * f.width;
  std::uint32_t* samples = hist_;
  int n = 0;
  (void)n_bytes;
  for (int y = 1; y < f.height - 1; y += kSampleRowStep) {
    const std::uint8_t* r0 = src.row(y - 1);
    const std::uint8_t* r1 = src.row(y);
    const std::uint8_t* r2 = src.row(y + 1);
    // only the sampled pixels (interior: the clamped form equals the plain one there)
    for (int x = 1 + (y & 3); x < f.width - 1; x += kSampleColStep)
      samples[n++] = static_cast<std::uint32_t>(mag2_clamped(r0, r1, r2, x, f.width));
  }
  if (n == 0) return tmin;
  std::nth_element(samples, samples + n / 2, samples + n);
  const float median = std::sqrt(static_cast<float>(samples[n / 2]));
  const float t = cfg_.edge_noise_factor * median;
  return t > tmin ? t : tmin;
}

/// Edge bits of pixels 1 .. w-2 of one row, fused: the separable form of the 3x3 colour Sobel
/// (V = r0 + 2 r1 + r2 per byte, gx = V(x+1) - V(x-1); D = r2 - r0, gy = D(x-1) + 2 D(x) + D(x+1))
/// over a sliding window of three pixels, the squared magnitude compared with t2 in registers.
/// The same integers as sobel_row_scalar, without the row of gradients: the kernel for targets
/// without SSE2 (the Cortex-M7 build spends most of a frame here).
#if defined(CVS_SIMD_ARM_DSP)
inline std::uint32_t load_u32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);  // an unaligned LDR on the M7
  return v;
}

/// edge_row_fused on the DSP extension: channels B and R of a pixel share a register (UXTB16
/// picks bytes 0 and 2 of a word), G stays scalar; V, D, gx, gy in 16-bit lanes (|.| <= 1020)
/// and SMLAD for the squares. The same integers as the scalar kernel.
inline void edge_row_dsp(const std::uint8_t* __restrict r0, const std::uint8_t* __restrict r1,
                         const std::uint8_t* __restrict r2, int w, std::int32_t t2, std::uint64_t* __restrict out,
                         int words) {
  auto vd = [&](int j, std::uint32_t& v02, std::uint32_t& d02, int& v1, int& d1) {
    const std::uint32_t a = __uxtb16(load_u32(r0 + j)), b = __uxtb16(load_u32(r1 + j)),
                        c = __uxtb16(load_u32(r2 + j));
    v02 = __uadd16(__uadd16(a, c), __uadd16(b, b));
    d02 = static_cast<std::uint32_t>(__ssub16(static_cast<std::int32_t>(c), static_cast<std::int32_t>(a)));
    v1 = r0[j + 1] + 2 * r1[j + 1] + r2[j + 1];
    d1 = r2[j + 1] - r0[j + 1];
  };
  std::uint32_t va, da, vb, db;
  int va1, da1, vb1, db1;
  vd(0, va, da, va1, da1);
  vd(3, vb, db, vb1, db1);
  const int x_last = w - 3;  // word loads of pixel x + 1 stay inside the row up to here
  std::uint32_t half[2] = {0, 0};
  for (int wi = 0; wi < words; ++wi) {
    for (int hh = 0; hh < 2; ++hh) {
      const int x0 = 64 * wi + 32 * hh;
      const int xa = x0 < 1 ? 1 : x0;
      const int xb = x0 + 32 < x_last + 1 ? x0 + 32 : x_last + 1;
      std::uint32_t bits = 0;
      for (int x = xa; x < xb; ++x) {
        std::uint32_t vc, dc;
        int vc1, dc1;
        vd(3 * (x + 1), vc, dc, vc1, dc1);
        const std::int32_t gx = __ssub16(static_cast<std::int32_t>(vc), static_cast<std::int32_t>(va));
        const std::int32_t gy = __sadd16(__sadd16(static_cast<std::int32_t>(da), static_cast<std::int32_t>(dc)),
                                         __sadd16(static_cast<std::int32_t>(db), static_cast<std::int32_t>(db)));
        const int gx1 = vc1 - va1, gy1 = da1 + 2 * db1 + dc1;
        const std::int32_t m2 = __smlad(gx, gx, __smlad(gy, gy, gx1 * gx1 + gy1 * gy1));
        bits |= static_cast<std::uint32_t>(m2 > t2) << (x - x0);
        va = vb; vb = vc; da = db; db = dc; va1 = vb1; vb1 = vc1; da1 = db1; db1 = dc1;
      }
      half[hh] = bits;
    }
    out[wi] = static_cast<std::uint64_t>(half[0]) | (static_cast<std::uint64_t>(half[1]) << 32);
  }
  // pixel w - 2 (its right neighbour is the last pixel of the row): the plain form
  const int x = w - 2;
  if (x >= 1 && x > x_last)
    out[x >> 6] |= static_cast<std::uint64_t>(mag2_clamped(r0, r1, r2, x, w) > t2) << (x & 63);
}
#endif

inline void edge_row_fused(const std::uint8_t* __restrict r0, const std::uint8_t* __restrict r1,
                           const std::uint8_t* __restrict r2, int w, std::int32_t t2, std::uint64_t* __restrict out,
                           int words) {
  int va0 = r0[0] + 2 * r1[0] + r2[0], va1 = r0[1] + 2 * r1[1] + r2[1], va2 = r0[2] + 2 * r1[2] + r2[2];
  int da0 = r2[0] - r0[0], da1 = r2[1] - r0[1], da2 = r2[2] - r0[2];
  int vb0 = r0[3] + 2 * r1[3] + r2[3], vb1 = r0[4] + 2 * r1[4] + r2[4], vb2 = r0[5] + 2 * r1[5] + r2[5];
  int db0 = r2[3] - r0[3], db1 = r2[4] - r0[4], db2 = r2[5] - r0[5];
  // bits gathered 32 at a time in a 32-bit register (no 64-bit shifts on a 32-bit core)
  std::uint32_t half[2] = {0, 0};
  for (int wi = 0; wi < words; ++wi) {
    for (int hh = 0; hh < 2; ++hh) {
      const int x0 = 64 * wi + 32 * hh;
      const int xa = x0 < 1 ? 1 : x0;
      const int xb = x0 + 32 < w - 1 ? x0 + 32 : w - 1;
      std::uint32_t bits = 0;
      for (int x = xa; x < xb; ++x) {
        const int j = 3 * (x + 1);
        const int vc0 = r0[j] + 2 * r1[j] + r2[j], vc1 = r0[j + 1] + 2 * r1[j + 1] + r2[j + 1],
                  vc2 = r0[j + 2] + 2 * r1[j + 2] + r2[j + 2];
        const int dc0 = r2[j] - r0[j], dc1 = r2[j + 1] - r0[j + 1], dc2 = r2[j + 2] - r0[j + 2];
        const int gx0 = vc0 - va0, gx1 = vc1 - va1, gx2 = vc2 - va2;
        const int gy0 = da0 + 2 * db0 + dc0, gy1 = da1 + 2 * db1 + dc1, gy2 = da2 + 2 * db2 + dc2;
        const std::int32_t m2 = gx0 * gx0 + gy0 * gy0 + gx1 * gx1 + gy1 * gy1 + gx2 * gx2 + gy2 * gy2;
        bits |= static_cast<std::uint32_t>(m2 > t2) << (x - x0);
        va0 = vb0; va1 = vb1; va2 = vb2; vb0 = vc0; vb1 = vc1; vb2 = vc2;
        da0 = db0; da1 = db1; da2 = db2; db0 = dc0; db1 = dc1; db2 = dc2;
      }
      half[hh] = bits;
    }
    out[wi] = static_cast<std::uint64_t>(half[0]) | (static_cast<std::uint64_t>(half[1]) << 32);
  }
}

void PortableVision::edge_map(const ImageView& f, float threshold) noexcept {
  // Edges everywhere, the frame border included (replicated neighbours), so that an object cut
  // by the border stays separated from the background along the border rows too.
  const int w = f.width, h = f.height, words = cur_words_;
  const double t2d = static_cast<double>(threshold) * threshold;
  const std::int32_t t2 = t2d > 2.0e9 ? 2000000000 : static_cast<std::int32_t>(t2d);
  RowSource src(f, rowbuf_);
  const int n_bytes = 3 * w;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* r0 = src.row(y > 0 ? y - 1 : 0);
    const std::uint8_t* r1 = src.row(y);
    const std::uint8_t* r2 = src.row(y < h - 1 ? y + 1 : h - 1);
    std::uint64_t* out = edges_ + static_cast<std::size_t>(y) * words;
#if defined(CVS_SIMD_SSE2)
    sobel_row(r0, r1, r2, n_bytes, grad_);
    const std::int32_t* g = grad_;
    for (int x0 = 0; x0 < w; x0 += 64) {
      const int xa = x0 == 0 ? 1 : x0;
      const int xb = std::min(x0 + 64, w - 1);
      std::uint64_t word = 0;
      for (int x = xa; x < xb; ++x) {
        const std::int32_t m2 = g[3 * x] + g[3 * x + 1] + g[3 * x + 2];  // <= 6 * 1020^2
        word |= static_cast<std::uint64_t>(m2 > t2) << (x & 63);
      }
      out[x0 >> 6] = word;
    }
#elif defined(CVS_SIMD_ARM_DSP)
    (void)n_bytes;
    edge_row_dsp(r0, r1, r2, w, t2, out, words);
#else
    (void)n_bytes;
    edge_row_fused(r0, r1, r2, w, t2, out, words);
#endif
    out[0] |= static_cast<std::uint64_t>(mag2_clamped(r0, r1, r2, 0, w) > t2);
    out[(w - 1) >> 6] |= static_cast<std::uint64_t>(mag2_clamped(r0, r1, r2, w - 1, w) > t2) << ((w - 1) & 63);
  }
}

bool PortableVision::label_background(const ImageView& f, const LaserSpot& spot, float sx, float sy) noexcept {
  const int w = f.width, h = f.height;
  // closing of the edge map into work_a_
  const std::size_t n = static_cast<std::size_t>(cur_words_) * h;
  std::memcpy(work_a_, edges_, n * sizeof(std::uint64_t));
  const std::uint64_t lm = last_word_mask(w);
  morph<true>(work_a_, work_b_, cur_words_, h, cfg_.close_radius_px, lm);
  morph<false>(work_a_, work_b_, cur_words_, h, cfg_.close_radius_px, lm);
  // non-edge regions, 4-connected
  if (!extract_and_link(work_a_, cur_words_, w, h, /*invert=*/true, /*diag=*/false, runs_, row_start_, max_runs_,
                        n_runs_))
    return false;
  // The region under the seed is kept when it looks like an object cut by the frame border. When
  // the seed sits in the laser spot's own little region, the region around the spot counts.
  std::int32_t keep = -1;
  std::int32_t seed_root = -1;
  auto root_at = [&](float fx, float fy) -> std::int32_t {
    const int ix = static_cast<int>(std::lround(fx)), iy = static_cast<int>(std::lround(fy));
    if (iy < 0 || iy >= h || ix < 0 || ix >= w) return -1;
    const std::int32_t i = run_at(runs_, row_start_, ix, iy);
    return i < 0 ? -1 : runs_[i].parent;
  };
  seed_root = root_at(sx, sy);
  const float r = laser_spot_radius(spot);
  if (spot.found && (seed_root < 0 || runs_[seed_root].area <= 3.2f * r * r)) {
    const std::int32_t spot_root = seed_root;
    // the regions at the 8 points r + 1 px from the spot's centre; a point on edge pixels looks up
    // to `walk` px further out along its ray, and one in an enclosed piece smaller than
    // `min_piece` px counts for none
    std::int32_t votes_root[8];
    int votes[8];
    int n_roots = 0;
    auto vote = [&](int walk, float min_piece) {
      n_roots = 0;
      for (int k = 0; k < 8; ++k) {
        const float a = 0.785398163f * static_cast<float>(k);
        std::int32_t rt = -1;
        for (int d = 0; d <= walk && rt < 0; ++d)
          rt = root_at(sx + (r + 1.0f + d) * std::cos(a), sy + (r + 1.0f + d) * std::sin(a));
        if (rt < 0 || rt == spot_root) continue;
        if (runs_[rt].sides == 0 && static_cast<float>(runs_[rt].area) < min_piece) continue;
        int j = 0;
        while (j < n_roots && votes_root[j] != rt) ++j;
        if (j == n_roots) { votes_root[n_roots] = rt; votes[n_roots++] = 0; }
        ++votes[j];
      }
    };
    // the enclosed pieces among them: how many, and the points they hold
    auto pieces = [&](int& piece_votes) {
      int n = 0;
      piece_votes = 0;
      for (int j = 0; j < n_roots; ++j)
        if (runs_[votes_root[j]].sides == 0) { ++n; piece_votes += votes[j]; }
      return n;
    };
    // the enclosed pieces (and the spot's own little region) as one face, under the root that
    // comes first (a region's root is its first run)
    auto merge_pieces = [&]() {
      std::int32_t merge[9];
      int n_merge = 0;
      for (int j = 0; j < n_roots; ++j)
        if (runs_[votes_root[j]].sides == 0) merge[n_merge++] = votes_root[j];
      if (spot_root >= 0 && runs_[spot_root].sides == 0) merge[n_merge++] = spot_root;
      std::int32_t r0 = merge[0];
      for (int j = 1; j < n_merge; ++j) r0 = std::min(r0, merge[j]);
      std::int32_t area = 0;
      for (int j = 0; j < n_merge; ++j) area += runs_[merge[j]].area;
      for (std::int32_t i = 0; i < n_runs_; ++i) {
        const std::int32_t p = runs_[i].parent;
        for (int j = 0; j < n_merge; ++j)
          if (p == merge[j]) { runs_[i].parent = r0; break; }
      }
      runs_[r0].area = area;
      seed_root = r0;
    };
    vote(0, 0.0f);
    int best = -1;
    for (int j = 0; j < n_roots; ++j) if (votes[j] >= 3 && (best < 0 || votes[j] > votes[best])) best = j;
    int n_major = 0;  // enclosed pieces holding three points or more, none larger than kSplitPieceArea r^2
    for (int j = 0; j < n_roots; ++j) {
      if (votes[j] < 3) continue;
      if (runs_[votes_root[j]].sides != 0 || runs_[votes_root[j]].area > detail::kSplitPieceArea * r * r) {
        n_major = 0;
        break;
      }
      ++n_major;
    }
    if (best >= 0 && n_major < 2) {
      seed_root = votes_root[best];
    } else {
      // No region holds three of the points, or two enclosed pieces of at most
      // detail::kSplitPieceArea r^2 each (about twice the halo's disc) hold three each, and
      // enclosed pieces (and the spot's own little region) hold detail::kSplitFaceVotes together:
      // the halo's edge ring split the face under it (a matchbox's label and side; a can at
      // 160 x 120 whose face is hardly wider than the halo) -- they are one face. Larger pieces
      // are faces of their own (the label band and a panel of a box).
      int piece_votes = 0;
      if (pieces(piece_votes) >= 2 && piece_votes >= detail::kSplitFaceVotes) merge_pieces();
    }
    if (seed_root < 0 || runs_[seed_root].sides != 0) {
      // No face yet: the points beyond the ring (detail::split_face_beyond_ring).
      vote(detail::kHaloWalkPx, detail::kRingPieceArea * r * r);
      int piece_votes = 0, border_votes = 0;
      const int n_pieces = pieces(piece_votes);
      for (int j = 0; j < n_roots; ++j)
        if (runs_[votes_root[j]].sides != 0) border_votes = std::max(border_votes, votes[j]);
      if (detail::ring_face_votes(n_pieces, piece_votes, border_votes)) {  // before the pieces' scan
        float reach = 0.0f, area = 0.0f;
        for (int j = 0; j < n_roots; ++j)
          if (runs_[votes_root[j]].sides == 0) area += static_cast<float>(runs_[votes_root[j]].area);
        for (std::int32_t i = 0; i < n_runs_; ++i) {
          const std::int32_t p = runs_[i].parent;
          if (runs_[p].sides != 0) continue;
          int j = 0;
          while (j < n_roots && votes_root[j] != p) ++j;
          if (j == n_roots) continue;
          reach = std::max({reach, std::fabs(static_cast<float>(runs_[i].x0) - sx),
                            std::fabs(static_cast<float>(runs_[i].x1) - sx),
                            std::fabs(static_cast<float>(runs_[i].y) - sy)});
        }
        if (detail::split_face_beyond_ring(n_pieces, piece_votes, border_votes, reach, area, r)) merge_pieces();
      }
    }
  }
  if (seed_root >= 0) {
    const Run& root = runs_[seed_root];
    const unsigned sides = root.sides;
    const bool one_side = sides != 0 && (sides & (sides - 1)) == 0;
    const int side_len = (sides & 3) ? w : h;
    if (one_side && root.contact <= cfg_.cut_object_max_fraction * side_len &&
        root.area <= cfg_.cut_object_max_fraction * static_cast<float>(w) * h)
      keep = seed_root;
  }
  if (cfg_.shadow_rejection && seed_root >= 0) reject_shadows(f, seed_root, keep);
  // the face under the seed, row by row (not when it is an object cut by the border)
  have_face_ = seed_root >= 0 && runs_[seed_root].sides == 0;
  seed_enclosed_ = have_face_;
  seed_area_ = seed_root >= 0 ? runs_[seed_root].area : 0;
  if (have_face_) {
    for (int y = 0; y < h; ++y) { face_x0_[y] = 32767; face_x1_[y] = -1; }
    for (std::int32_t i = 0; i < n_runs_; ++i) {
      const Run& r = runs_[i];
      if (r.parent != seed_root) continue;
      face_x0_[r.y] = std::min(face_x0_[r.y], r.x0);
      face_x1_[r.y] = std::max(face_x1_[r.y], r.x1);
    }
  }
  // the target's parts: grown from the region under the seed (also when it is a cut object)
  auto* u = static_cast<detail::Span*>(parts_u_);
  grouped_ = cfg_.part_grouping && seed_root >= 0 && (runs_[seed_root].sides == 0 || seed_root == keep);
  foreign_area_ = union_area_ = 0;
  union_x0_ = union_y0_ = 0;
  union_x1_ = union_y1_ = -1;
  if (grouped_) {
    const detail::PartsGrown g = detail::grow_parts(
        runs_, n_runs_, h, seed_root, [&](std::int32_t p) { return runs_[p].sides == 0 && p != keep; },
        [&](std::int32_t p) -> std::int32_t& { return runs_[p].contact; }, u,
        static_cast<detail::Span*>(parts_tmp_), static_cast<detail::HullPt*>(hull_pts_),
        static_cast<detail::PartStat*>(part_stats_), kMaxParts, cfg_.part_min_solidity,
        kPartAdjacencyPx);
    foreign_area_ = g.foreign_area;
    union_area_ = g.union_area;
    union_x0_ = g.x0;
    union_y0_ = g.y0;
    union_x1_ = g.x1;
    union_y1_ = g.y1;
  }
  // foreground = all pixels minus the background regions, then opened
  for (int y = 0; y < h; ++y) {
    std::uint64_t* row = work_a_ + static_cast<std::size_t>(y) * cur_words_;
    for (int i = 0; i < cur_words_; ++i) row[i] = kOnes;
    row[cur_words_ - 1] = lm;
  }
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const std::int32_t root = runs_[i].parent;
    if (runs_[root].sides != 0 && root != keep) {
      clear_bits(work_a_ + static_cast<std::size_t>(runs_[i].y) * cur_words_, runs_[i].x0, runs_[i].x1);
    }
  }
  morph<false>(work_a_, work_b_, cur_words_, h, cfg_.open_radius_px, lm);
  morph<true>(work_a_, work_b_, cur_words_, h, cfg_.open_radius_px, lm);
  return true;
}

/// Mark the cast shadows among the enclosed non-edge regions as background (sides bit 16): a
/// region in the lower half of the seed's region or below it, sticking out of its column span
/// (a shadow falls on the table beside the object; a label band or a cap lies within its width),
/// whose mean colour is that of the ground just outside it, darker (looks_like_shadow).
void PortableVision::reject_shadows(const ImageView& f, std::int32_t seed_root, std::int32_t keep) noexcept {
  const int w = f.width, h = f.height;
  // the seed region's box (its runs) and the candidates' statistics, in one pass over the runs
  int sx0 = w, sx1 = -1, sy0 = h, sy1 = -1;
  int n_stats = 0;
  const std::int32_t min_area = std::max(16, cfg_.min_region_px);
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    const std::int32_t root = r.parent;
    if (root == seed_root) {
      sx0 = std::min(sx0, static_cast<int>(r.x0)); sx1 = std::max(sx1, static_cast<int>(r.x1));
      sy0 = std::min(sy0, static_cast<int>(r.y)); sy1 = std::max(sy1, static_cast<int>(r.y));
      continue;
    }
    if (runs_[root].sides != 0 || root == keep || runs_[root].area < min_area) continue;
    if (root == i) {  // the first run of a region is its root: open a slot
      if (n_stats >= kMaxRegionStats) { runs_[root].contact = -1; continue; }
      RegionStats& st = stats_[n_stats];
      st.root = root;
      st.x0 = r.x0; st.x1 = r.x1; st.y0 = r.y; st.y1 = r.y;
      st.n = 0;
      st.sum[0] = st.sum[1] = st.sum[2] = 0;
      runs_[root].contact = n_stats++;  // enclosed regions have no border contact: the slot
    }
    const std::int32_t slot = runs_[root].contact;
    if (slot < 0) continue;
    RegionStats& st = stats_[slot];
    st.x0 = std::min(st.x0, r.x0); st.x1 = std::max(st.x1, r.x1); st.y1 = r.y;
    const std::uint8_t* p = f.pixel(r.x0, r.y);
    const std::ptrdiff_t cs = f.channel_stride;
    std::int32_t b = 0, g = 0, rr = 0;
    for (int x = r.x0; x <= r.x1; ++x, p += f.pixel_stride) { b += p[0]; g += p[cs]; rr += p[2 * cs]; }
    st.sum[0] += b; st.sum[1] += g; st.sum[2] += rr;
    st.n += r.x1 - r.x0 + 1;
  }
  if (sx1 < 0) return;
  const int mid_y = (sy0 + sy1) / 2;
  auto ground_at = [&](int x, int y, float out[3]) {
    if (x < 1 || x >= w - 1 || y < 1 || y >= h - 1) return false;
    const std::int32_t i = run_at(runs_, row_start_, x, y);
    if (i < 0) return false;
    const std::int32_t rt = runs_[i].parent;
    if (runs_[rt].sides == 0 || rt == keep || (runs_[rt].sides & 16)) return false;  // not open ground
    float acc[3] = {0, 0, 0};
    for (int yy = y - 1; yy <= y + 1; ++yy) {
      const std::uint8_t* p = f.pixel(x - 1, yy);
      for (int k = 0; k < 3; ++k, p += f.pixel_stride)
        for (int c = 0; c < 3; ++c) acc[c] += p[c * f.channel_stride];
    }
    for (int c = 0; c < 3; ++c) out[c] = acc[c] / 9.0f;
    return true;
  };
  for (int k = 0; k < n_stats; ++k) {
    RegionStats& st = stats_[k];
    runs_[st.root].contact = 0;
    const float inv = 1.0f / static_cast<float>(st.n);
    const float c[3] = {st.sum[0] * inv, st.sum[1] * inv, st.sum[2] * inv};
    if (detail::is_cast_shadow(cfg_, st.x0, st.x1, st.y0, st.y1, c, sx0, sx1, mid_y, ground_at))
      runs_[st.root].sides = 16;
  }
  for (std::int32_t i = 0; i < n_runs_; ++i)
    if (runs_[i].parent == i && runs_[i].contact < 0) runs_[i].contact = 0;  // slots beyond capacity
}

/// Cut the foreground down to the target's parts: each row to the parts' span there (rows within
/// kPartBandPx), widened by kPartBandPx on both sides (the edge band around and between them).
void PortableVision::restrict_to_parts(int w, int h) noexcept {
  const auto* u = static_cast<const detail::Span*>(parts_u_);
  for (int y = 0; y < h; ++y) {
    int x0, x1;
    detail::band_span(u, h, y, kPartBandPx, x0, x1);
    std::uint64_t* row = work_a_ + static_cast<std::size_t>(y) * cur_words_;
    if (x1 < 0) { for (int i = 0; i < cur_words_; ++i) row[i] = 0; continue; }
    if (x0 > 0) clear_bits(row, 0, x0 - 1);
    if (x1 < w - 1) clear_bits(row, x1 + 1, w - 1);
  }
}

/// The region is not one object: its outline is far from convex (another object beside or behind
/// the target makes an L or a step), or it reaches the frame border while the face under the seed
/// does not (texture cells joined up to the border), or on a plain ground it is far larger than
/// the target's parts (detail::overgrown_region).
bool PortableVision::looks_merged(std::int32_t root, int w, int h) noexcept {
  long area = 0;
  bool border = false;
  const double solidity = region_solidity(root, w, h, area, border);
  if (solidity < 0.0) return false;
  if (detail::merged_region(border && seed_enclosed_, solidity, area, seed_area_, union_area_, foreign_area_,
                            static_cast<long>(w) * h))
    return true;
  if (!plain_ground_) return false;  // (overgrown_region holds only on a plain ground)
  // the region's columns and top row, and its columns above the parts' band
  int x0 = w, x1 = -1, y0 = h, ax0 = w, ax1 = -1;
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    if (r.parent != root) continue;
    x0 = std::min(x0, static_cast<int>(r.x0));
    x1 = std::max(x1, static_cast<int>(r.x1));
    y0 = std::min(y0, static_cast<int>(r.y));
    if (r.y < union_y0_ - detail::kPartBandPx) {
      ax0 = std::min(ax0, static_cast<int>(r.x0));
      ax1 = std::max(ax1, static_cast<int>(r.x1));
    }
  }
  return detail::overgrown_region(plain_ground_, solidity, area, x0, y0, x1, ax0, ax1,
                                  detail::PartsGrown{0, static_cast<std::int32_t>(foreign_area_),
                                                     static_cast<std::int32_t>(union_area_), union_x0_, union_y0_,
                                                     union_x1_, union_y1_});
}

double PortableVision::region_solidity(std::int32_t root, int w, int h, long& area, bool& border) noexcept {
  auto* sp = static_cast<detail::Span*>(parts_tmp_);
  for (int y = 0; y < h; ++y) sp[y] = detail::Span{1, 0};
  int y0 = h, y1 = -1;
  area = 0;
  border = false;
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    if (r.parent != root) continue;
    detail::Span& s = sp[r.y];
    if (detail::span_empty(s)) s = detail::Span{r.x0, r.x1};
    else { s.x0 = std::min(s.x0, r.x0); s.x1 = std::max(s.x1, r.x1); }
    y0 = std::min(y0, static_cast<int>(r.y));
    y1 = std::max(y1, static_cast<int>(r.y));
    area += r.x1 - r.x0 + 1;
    if (r.x0 == 0 || r.x1 == w - 1 || r.y == 0 || r.y == h - 1) border = true;
  }
  if (y1 < 0) return -1.0;
  return detail::span_solidity(sp, y0, y1, static_cast<detail::HullPt*>(hull_pts_));
}

bool PortableVision::split_thin_part(std::int32_t root, int w, int h, float sx, float sy, double& chord) noexcept {
  const int words = cur_words_;
  const std::size_t n = static_cast<std::size_t>(words) * h;
  const std::uint64_t lm = last_word_mask(w);
  // the region into work_a_
  std::memset(work_a_, 0, n * sizeof(std::uint64_t));
  int ry0 = h, ry1 = -1;
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    if (r.parent != root) continue;
    std::uint64_t* row = work_a_ + static_cast<std::size_t>(r.y) * words;
    for (int wi = r.x0 >> 6; wi <= (r.x1 >> 6); ++wi) row[wi] |= range_mask(wi, r.x0, r.x1);
    ry0 = std::min(ry0, static_cast<int>(r.y));
    ry1 = std::max(ry1, static_cast<int>(r.y));
  }
  chord = detail::chord_thickness(sx, sy, [&](int x, int y) {
    return x >= 0 && x < w && y >= 0 && y < h &&
           ((work_a_[static_cast<std::size_t>(y) * words + (x >> 6)] >> (x & 63)) & 1u) != 0;
  });
  if (!detail::thin_chord_ok(chord, w, h)) return false;
  // Its thick core (opened, grown by the junction) in work_a_, over the region's rows and a
  // margin the operations cannot reach past: the same bits as over the whole frame, whose other
  // rows are empty (at a frame border the margin stops there, as the frame's operations do).
  const int r = detail::thin_part_radius(chord);
  const int margin = r + detail::kThinJunctionPx + 1;
  const int ya = std::max(0, ry0 - margin), yb = std::min(h - 1, ry1 + margin);
  std::uint64_t* band = work_a_ + static_cast<std::size_t>(ya) * words;
  const int band_h = yb - ya + 1;
  morph<false>(band, work_b_, words, band_h, r, lm);
  bool any = false;  // nothing survives the erosion: no core (a pen alone), no split
  for (std::size_t i = 0; i < static_cast<std::size_t>(words) * band_h && !any; ++i) any = band[i] != 0;
  if (!any) return false;
  morph<true>(band, work_b_, words, band_h, r, lm);
  morph<true>(band, work_b_, words, band_h, detail::kThinJunctionPx, lm);
  // the region without its core into work_b_, the core within the region kept in work_a_
  std::memset(work_b_, 0, n * sizeof(std::uint64_t));
  auto* keep = reinterpret_cast<std::uint64_t*>(grad_);  // one row
  bool core = false;
  for (int y = ya; y <= yb; ++y) {
    std::uint64_t* yr = work_a_ + static_cast<std::size_t>(y) * words;
    std::uint64_t* zb = work_b_ + static_cast<std::size_t>(y) * words;
    for (int wi = 0; wi < words; ++wi) keep[wi] = 0;
    for (std::int32_t i = row_start_[y]; i < row_start_[y + 1]; ++i) {
      const Run& rr = runs_[i];
      if (rr.parent != root) continue;
      for (int wi = rr.x0 >> 6; wi <= (rr.x1 >> 6); ++wi) {
        const std::uint64_t mk = range_mask(wi, rr.x0, rr.x1);
        zb[wi] |= mk & ~yr[wi];
        keep[wi] |= mk & yr[wi];
      }
    }
    for (int wi = 0; wi < words; ++wi) { yr[wi] = keep[wi]; core = core || keep[wi] != 0; }
  }
  std::swap(work_a_, work_b_);  // work_a_: the region without its core; work_b_: the core
  return core;
}

bool PortableVision::cut_to_target_rows(std::int32_t& root, int w, int h, float sx, float sy, float distance_m) noexcept {
  if (!(cfg_.camera_height_m > 0.0f) || root < 0) return true;
  double row = 0.0, band = 0.0;
  detail::base_row_band(cam_.fy, cam_.cy, cfg_.camera_height_m, distance_m, row, band);
  float* width = prof_;  // one count per row; the profiles are filled later, by measure_target
  std::fill(width, width + h, 0.0f);
  int y0 = h, y1 = -1;
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    if (r.parent != root) continue;
    width[r.y] += static_cast<float>(r.x1 - r.x0 + 1);
    y0 = std::min(y0, static_cast<int>(r.y));
    y1 = std::max(y1, static_cast<int>(r.y));
  }
  const int iy = static_cast<int>(std::lround(sy));
  const int cut = detail::base_cut_row([&](int y) { return width[y]; }, y0, y1, iy, row, band);
  const int top = plain_ground_ ? detail::top_cut_row([&](int y) { return width[y]; }, y0, y1, iy) : -1;
  if (cut < 0 && top < 0) return true;
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    if (r.parent == root && ((cut >= 0 && r.y >= cut) || r.y <= top))
      clear_bits(work_a_ + static_cast<std::size_t>(r.y) * cur_words_, r.x0, r.x1);
  }
  if (!label_foreground(w, h)) return false;
  root = pick_target(w, h, sx, sy);
  return true;
}

void PortableVision::unsplit_thin_part(int h) noexcept {
  const std::size_t n = static_cast<std::size_t>(cur_words_) * h;
  for (std::size_t i = 0; i < n; ++i) work_a_[i] |= work_b_[i];
}

bool PortableVision::label_foreground(int w, int h) noexcept {
  return extract_and_link(work_a_, cur_words_, w, h, /*invert=*/false, /*diag=*/true, runs_, row_start_, max_runs_,
                          n_runs_);
}

std::int32_t PortableVision::pick_target(int w, int h, float sx, float sy) noexcept {
  const int iy = static_cast<int>(std::lround(sy));
  const int ix = static_cast<int>(std::lround(sx));
  if (iy >= 0 && iy < h) {
    const std::int32_t i = run_at(runs_, row_start_, ix, iy);
    if (i >= 0) return runs_[i].parent;
  }
  // nearest region within the search radius
  const float diag = std::sqrt(static_cast<float>(w) * w + static_cast<float>(h) * h);
  const float radius = cfg_.seed_search_radius * diag;
  const int ya = std::max(0, static_cast<int>(std::floor(sy - radius)));
  const int yb = std::min(h - 1, static_cast<int>(std::ceil(sy + radius)));
  float best = radius * radius;
  std::int32_t root = -1;
  for (int y = ya; y <= yb; ++y) {
    const float dy = static_cast<float>(y) - sy;
    for (std::int32_t i = row_start_[y]; i < row_start_[y + 1]; ++i) {
      const float x0 = runs_[i].x0, x1 = runs_[i].x1;
      const float dx = sx < x0 ? x0 - sx : (sx > x1 ? sx - x1 : 0.0f);
      const float d2 = dx * dx + dy * dy;
      if (d2 <= best) { best = d2; root = runs_[i].parent; }
    }
  }
  return root;
}

void PortableVision::measure_target(const ImageView& f, std::int32_t root, float distance_m, Measurement& m) noexcept {
  const int w = f.width, h = f.height;
  // moments of the region from its runs (closed forms per run)
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  bool truncated = false;
  int bottom_row = -1, top_row = h;
  float* row_px = prof_;  // the region's pixels per row, for its base (detail::base_row_of)
  for (int y = 0; y < h; ++y) row_px[y] = 0.0f;
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    if (r.parent != root) continue;
    row_px[r.y] += static_cast<float>(r.x1 - r.x0 + 1);
    if (r.y < top_row) top_row = r.y;
    const double a = r.x0, b = r.x1, y = r.y;
    const double k = b - a + 1.0;
    const double s1 = 0.5 * k * (a + b);
    const double s2 = (b * (b + 1.0) * (2.0 * b + 1.0) - (a - 1.0) * a * (2.0 * a - 1.0)) / 6.0;
    n += k; sx += s1; sy += k * y; sxx += s2; syy += k * y * y; sxy += y * s1;
    if (r.x0 == 0 || r.x1 == w - 1 || r.y == 0 || r.y == h - 1) truncated = true;
    if (r.y > bottom_row) bottom_row = r.y;
  }
  m.area_px = static_cast<std::int32_t>(n);
  if (n < cfg_.min_region_px) { m.reason = Reason::RegionTooSmall; return; }
  const int base_row = detail::base_row_of([&](int y) { return row_px[y]; }, top_row, bottom_row);
  if (n > cfg_.max_region_fraction * static_cast<double>(w) * h) { m.reason = Reason::RegionTooLarge; return; }
  Eigen::Vector2d u, v;
  double mx = 0, my = 0;
  auto axes_from_moments = [&](double n0, double sx0, double sy0, double sxx0, double syy0, double sxy0) {
    mx = sx0 / n0;
    my = sy0 / n0;
    Eigen::Matrix2d cov;
    cov(0, 0) = sxx0 / n0 - mx * mx;
    cov(1, 1) = syy0 / n0 - my * my;
    cov(0, 1) = cov(1, 0) = sxy0 / n0 - mx * my;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);  // fixed size: no heap
    u = es.eigenvectors().col(1);                             // largest eigenvalue: long axis
    if (detail::near_isotropic(cov(0, 0), cov(1, 1), cov(0, 1))) {
      const double th = detail::min_area_direction(std::atan2(u.y(), u.x()), mx, my, [&](auto&& fn) {
        for (std::int32_t i = 0; i < n_runs_; ++i) {
          const Run& r = runs_[i];
          if (r.parent != root) continue;
          fn(static_cast<double>(r.x0), static_cast<double>(r.y));
          fn(static_cast<double>(r.x1), static_cast<double>(r.y));
        }
      });
      u = Eigen::Vector2d(std::cos(th), std::sin(th));
    }
    if (u.x() < 0 || (u.x() == 0 && u.y() < 0)) u = -u;
    v = Eigen::Vector2d(-u.y(), u.x());
  };
  axes_from_moments(n, sx, sy, sxx, syy, sxy);
  // extents of the outer boundary (band included) and of the inner one (non-edge pixels)
  double ou0, ou1, ov0, ov1, iu0, iu1, iv0, iv1;
  bool inner;
  auto project = [&](double x, double y, double& pu, double& pv) {
    pu = (x - mx) * u.x() + (y - my) * u.y();
    pv = (x - mx) * v.x() + (y - my) * v.y();
  };
  for (int pass = 0; pass < 2; ++pass) {
  ou0 = iu0 = ov0 = iv0 = 1e30;
  ou1 = iu1 = ov1 = iv1 = -1e30;
  inner = false;
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    if (r.parent != root) continue;
    double pu, pv;
    project(r.x0, r.y, pu, pv);
    ou0 = std::min(ou0, pu); ou1 = std::max(ou1, pu); ov0 = std::min(ov0, pv); ov1 = std::max(ov1, pv);
    project(r.x1, r.y, pu, pv);
    ou0 = std::min(ou0, pu); ou1 = std::max(ou1, pu); ov0 = std::min(ov0, pv); ov1 = std::max(ov1, pv);
    int first, last;
    if (clear_span(edges_ + static_cast<std::size_t>(r.y) * cur_words_, r.x0, r.x1, first, last)) {
      inner = true;
      project(first, r.y, pu, pv);
      iu0 = std::min(iu0, pu); iu1 = std::max(iu1, pu); iv0 = std::min(iv0, pv); iv1 = std::max(iv1, pv);
      project(last, r.y, pu, pv);
      iu0 = std::min(iu0, pu); iu1 = std::max(iu1, pu); iv0 = std::min(iv0, pv); iv1 = std::max(iv1, pv);
    }
  }
  // Robust outer extents: ignore thin stubs at the ends of the profile along each axis (the
  // remains of a table edge or shadow line joined to the outline), i.e. profile bins holding less
  // than extent_profile_fraction of the fullest bin.
  if (cfg_.extent_profile_fraction > 0.0f) {
    const int nbu = std::min(prof_bins_ - 2, static_cast<int>(ou1 - ou0) + 1);
    const int nbv = std::min(prof_bins_ - 2, static_cast<int>(ov1 - ov0) + 1);
    float* pu_ = prof_;
    float* pv_ = prof_ + prof_bins_;
    std::fill(pu_, pu_ + nbu + 2, 0.0f);
    std::fill(pv_, pv_ + nbv + 2, 0.0f);
    auto spread = [](float* d, int nb, double a, double b, float len) {
      if (a > b) std::swap(a, b);
      int ba = static_cast<int>(a), bb = static_cast<int>(b);
      ba = ba < 0 ? 0 : (ba > nb ? nb : ba);
      bb = bb < 0 ? 0 : (bb > nb ? nb : bb);
      const float dens = len / static_cast<float>(bb - ba + 1);
      d[ba] += dens;
      d[bb + 1] -= dens;
    };
    for (std::int32_t i = 0; i < n_runs_; ++i) {
      const Run& r = runs_[i];
      if (r.parent != root) continue;
      double a0, b0, a1, b1;
      project(r.x0, r.y, a0, b0);
      project(r.x1, r.y, a1, b1);
      const float len = static_cast<float>(r.x1 - r.x0 + 1);
      spread(pu_, nbu, a0 - ou0, a1 - ou0, len);
      spread(pv_, nbv, b0 - ov0, b1 - ov0, len);
    }
    auto robust = [&](float* d, int nb, double& lo_t, double& hi_t, double base, bool short_axis) {
      int lo, hi;
      profile_range(d, nb, cfg_.extent_profile_fraction, short_axis, lo, hi);
      lo_t = base + lo;
      hi_t = base + hi + 1.0;
    };
    double ulo, uhi, vlo, vhi;
    robust(pu_, nbu, ulo, uhi, ou0, false);
    robust(pv_, nbv, vlo, vhi, ov0, true);
    double nu0 = 1e30, nu1 = -1e30, nv0 = 1e30, nv1 = -1e30;
    for (std::int32_t i = 0; i < n_runs_; ++i) {
      const Run& r = runs_[i];
      if (r.parent != root) continue;
      for (int x : {static_cast<int>(r.x0), static_cast<int>(r.x1)}) {
        double pu, pv;
        project(x, r.y, pu, pv);
        if (pu >= ulo && pu < uhi) { nu0 = std::min(nu0, pu); nu1 = std::max(nu1, pu); }
        if (pv >= vlo && pv < vhi) { nv0 = std::min(nv0, pv); nv1 = std::max(nv1, pv); }
      }
    }
    if (nu1 >= nu0) { ou0 = nu0; ou1 = nu1; }
    if (nv1 >= nv0) { ov0 = nv0; ov1 = nv1; }
    // the inner boundary within the same ranges
    double mu0 = 1e30, mu1 = -1e30, mv0 = 1e30, mv1 = -1e30;
    for (std::int32_t i = 0; inner && i < n_runs_; ++i) {
      const Run& r = runs_[i];
      if (r.parent != root) continue;
      int first, last;
      if (!clear_span(edges_ + static_cast<std::size_t>(r.y) * cur_words_, r.x0, r.x1, first, last)) continue;
      for (int x : {first, last}) {
        double pu, pv;
        project(x, r.y, pu, pv);
        if (pu >= ulo && pu < uhi) { mu0 = std::min(mu0, pu); mu1 = std::max(mu1, pu); }
        if (pv >= vlo && pv < vhi) { mv0 = std::min(mv0, pv); mv1 = std::max(mv1, pv); }
      }
    }
    // (no inner pixel within a range: no inner boundary to take the band from, as in the OpenCV
    // backend -- the inner pixels outside it belong to the stubs the ranges leave out)
    if (mu1 >= mu0 && mv1 >= mv0) { iu0 = mu0; iu1 = mu1; iv0 = mv0; iv1 = mv1; }
    else inner = false;
    if (pass == 0) {
      // Second pass: the axes again from the moments of the region clipped to the robust
      // ranges, so that a blob joined at one end (a cast shadow at the base) does not tilt them.
      double cn = 0, csx = 0, csy = 0, csxx = 0, csyy = 0, csxy = 0;
      for (std::int32_t i = 0; i < n_runs_; ++i) {
        const Run& r = runs_[i];
        if (r.parent != root) continue;
        // projections are linear in x along the run: clip [x0, x1] to both slabs by division,
        // then settle the ends with the exact per-pixel test (the OpenCV backend's)
        double xa = r.x0, xb = r.x1;
        auto clip = [&](double px0, double dpdx, double lo, double hi) {
          if (std::fabs(dpdx) < 1e-12) { if (px0 < lo || px0 > hi) xb = xa - 1; return; }
          double t0 = (lo - px0) / dpdx, t1 = (hi - px0) / dpdx;
          if (t0 > t1) std::swap(t0, t1);
          xa = std::max(xa, r.x0 + std::ceil(t0));
          xb = std::min(xb, r.x0 + std::floor(t1));
        };
        double pu0, pv0;
        project(r.x0, r.y, pu0, pv0);
        clip(pu0, u.x(), ulo, uhi);
        clip(pv0, v.x(), vlo, vhi);
        auto in_slab = [&](int x) {
          double pu, pv;
          project(x, r.y, pu, pv);
          return pu >= ulo && pu <= uhi && pv >= vlo && pv <= vhi;
        };
        // the division is exact to ~1e-12: start one pixel early, settle on the predicate
        const int x0 = r.x0, x1 = r.x1;
        int ia = std::max(x0, static_cast<int>(std::min(xa, static_cast<double>(x1))) - 1);
        while (ia <= x1 && !in_slab(ia)) ++ia;
        if (ia > x1) continue;
        int ib = std::min(x1, static_cast<int>(std::max(xb, static_cast<double>(ia))) + 1);
        while (ib > ia && !in_slab(ib)) --ib;
        xa = ia;
        xb = ib;
        const double a = xa, b = xb, y = r.y, k = b - a + 1.0;
        const double s1 = 0.5 * k * (a + b);
        const double s2 = (b * (b + 1.0) * (2.0 * b + 1.0) - (a - 1.0) * a * (2.0 * a - 1.0)) / 6.0;
        cn += k; csx += s1; csy += k * y; csxx += s2; csyy += k * y * y; csxy += y * s1;
      }
      if (cn >= cfg_.min_region_px) {
        axes_from_moments(cn, csx, csy, csxx, csyy, csxy);
        continue;
      }
    }
  }
  break;
  }
  // A pixel-centre extreme falls short of the boundary by a phase-dependent fraction of a pixel.
  ExtremeWindow ow[4] = {ExtremeWindow(ou0, false), ExtremeWindow(ou1, true), ExtremeWindow(ov0, false),
                         ExtremeWindow(ov1, true)};
  ExtremeWindow iw[4] = {ExtremeWindow(iu0, false), ExtremeWindow(iu1, true), ExtremeWindow(iv0, false),
                         ExtremeWindow(iv1, true)};
  double u_min = 1e30;  // the region's smallest long-axis coordinate (the first slice)
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    if (r.parent != root) continue;
    double pu, pv;
    for (int x : {static_cast<int>(r.x0), static_cast<int>(r.x1)}) {
      project(x, r.y, pu, pv);
      ow[0].offer(pu); ow[1].offer(pu); ow[2].offer(pv); ow[3].offer(pv);
      u_min = std::min(u_min, pu);
    }
    int first, last;
    if (inner && clear_span(edges_ + static_cast<std::size_t>(r.y) * cur_words_, r.x0, r.x1, first, last)) {
      for (int x : {first, last}) {
        project(x, r.y, pu, pv);
        iw[0].offer(pu); iw[1].offer(pu); iw[2].offer(pv); iw[3].offer(pv);
      }
    }
  }
  auto span = [](const ExtremeWindow& lo, const ExtremeWindow& hi) {
    return (hi.extreme + hi.correction()) - (lo.extreme - lo.correction());
  };
  double long_px = span(ow[0], ow[1]);
  double short_px = span(ow[2], ow[3]);
  double band_u = 0.0, band_v = 0.0;
  if (cfg_.subpixel_extents && inner) {
    // The edge band straddles the true boundary symmetrically: its middle is the boundary.
    const double ol = long_px, il = span(iw[0], iw[1]), os = short_px, is = span(iw[2], iw[3]);
    band_u = edge_band(ol, il, os, is);
    long_px = ol - 0.5 * band_u;
    band_v = edge_band(os, is, ol, il);
    short_px = os - 0.5 * band_v;
  }
  if (cfg_.slice_widths && inner && long_px >= detail::kSliceMinElongation * short_px) {
    // an elongated target: its thickness edge to edge across its columns (rows), where the
    // gradient peaks; else slice by slice from the middle of the edge bands (core/src/slices.hpp)
    const bool cols = std::fabs(u.x()) >= std::fabs(u.y());
    const int n = cols ? w : h, len = cols ? h : w;
    float* lo = prof_;
    float* hi = prof_ + n;
    for (int i = 0; i < n; ++i) { lo[i] = 1e30f; hi[i] = -1e30f; }
    for (std::int32_t i = 0; i < n_runs_; ++i) {
      const Run& r = runs_[i];
      if (r.parent != root) continue;
      if (cols) {
        const float y = r.y;
        for (int x = r.x0; x <= r.x1; ++x) { lo[x] = std::min(lo[x], y); hi[x] = std::max(hi[x], y); }
      } else {
        lo[r.y] = std::min(lo[r.y], static_cast<float>(r.x0));
        hi[r.y] = std::max(hi[r.y], static_cast<float>(r.x1));
      }
    }
    const auto t2 = static_cast<std::int32_t>(static_cast<double>(m.edge_threshold) * m.edge_threshold);
    const double pk = detail::peak_thickness(lo, hi, n, len, std::atan2(u.y(), u.x()), t2, [&](int line, int j) {
      return cols ? detail::grad2_at(f, line, j) : detail::grad2_at(f, j, line);
    }, prof_ + 2 * n);
    double s = pk;
    if (!(pk > 0.0)) {
      detail::SliceWidths sw(prof_, prof_bins_, u_min - 0.5);
      for (std::int32_t i = 0; i < n_runs_; ++i) {
        const Run& r = runs_[i];
        if (r.parent != root) continue;
        const std::uint64_t* row = edges_ + static_cast<std::size_t>(r.y) * cur_words_;
        for (int x = r.x0; x <= r.x1; ++x) {
          double pu, pv;
          project(x, r.y, pu, pv);
          sw.offer(pu, pv, ((row[x >> 6] >> (x & 63)) & 1u) == 0);
        }
      }
      s = sw.thickness();
    }
    if (s > 0.0) short_px = s;
  }
  if (cfg_.face_refinement) {
    // the face's length first (the S refinement below reuses the face buffer for the parts)
    const double l = have_face_ ? face_long_extent(face_x0_, face_x1_, h, mx, my, u.x(), u.y(), long_px, short_px, band_u)
                                : long_px;
    double s = have_face_ ? face_short_extent(face_x0_, face_x1_, h, mx, my, u.x(), u.y(), long_px, short_px, band_v)
                          : short_px;
    if (s == short_px && grouped_) {
      // the face alone does not span the target (a pen split by its shading into strips): the
      // union of its parts, which holds no shadow region and no edge-only band below it
      const auto* up = static_cast<const detail::Span*>(parts_u_);
      for (int y = 0; y < h; ++y) { face_x0_[y] = up[y].x0; face_x1_[y] = up[y].x1; }
      s = face_short_extent(face_x0_, face_x1_, h, mx, my, u.x(), u.y(), long_px, short_px, band_v);
    }
    short_px = s;
    long_px = l;
  }
  if (short_px > long_px) {  // nearly round and measured the other way: S <= L by definition
    std::swap(short_px, long_px);
    const Eigen::Vector2d t = u;
    u = v;
    v = -t;
    if (u.x() < 0 || (u.x() == 0 && u.y() < 0)) { u = -u; v = -v; }
  }
  m.found = true;
  m.reason = Reason::None;
  m.truncated = truncated;
  m.centroid_x = static_cast<float>(mx);
  m.centroid_y = static_cast<float>(my);
  m.long_px = static_cast<float>(long_px);
  m.short_px = static_cast<float>(short_px);
  double angle = std::atan2(u.y(), u.x());
  if (angle <= -kPi / 2) angle += kPi;
  if (angle > kPi / 2) angle -= kPi;
  m.angle_rad = static_cast<float>(angle);
  // a ranger's range: the depth of the target's centroid at it
  const float range_depth_m =
      cfg_.ranger_parallax
          ? range_to_depth(cam_, cfg_.ranger_x_m, cfg_.ranger_y_m, cfg_.ranger_z_m, distance_m, m.centroid_x, m.centroid_y)
          : distance_m;
  // the base on the table overrules a distance far beyond its depth
  const float depth_m = checked_depth(cam_, cfg_, range_depth_m, base_row, truncated, m.distance_from_image);
  m.distance_m = depth_m;
  m.long_m = extent_to_metres(cam_, m.long_px, static_cast<float>(u.x()), static_cast<float>(u.y()), depth_m);
  m.short_m = extent_to_metres(cam_, m.short_px, static_cast<float>(v.x()), static_cast<float>(v.y()), depth_m);
  // the outline probe of the depth model
  OutlineProbe pr{};
  pr.centre_x = m.centroid_x;
  pr.half_width = 0.5f * m.short_px;
  const float xs[3] = {pr.centre_x, pr.centre_x - 0.7f * pr.half_width, pr.centre_x + 0.7f * pr.half_width};
  int bottom[3] = {-1, -1, -1};
  int top_y = h, bottom_y = -1;
  const int lowest = std::min(bottom_row, base_row + detail::kBaseArcRows);  // not a strip of the table below
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    if (r.parent != root || r.y > lowest) continue;
    top_y = std::min(top_y, static_cast<int>(r.y));
    bottom_y = std::max(bottom_y, static_cast<int>(r.y));
    for (int k = 0; k < 3; ++k) {
      const int xk = static_cast<int>(std::lround(xs[k]));
      if (r.x0 <= xk && xk <= r.x1 && r.y > bottom[k]) bottom[k] = r.y;
    }
  }
  pr.top_y = top_y;
  pr.bottom_y = bottom_y;
  pr.bottom_centre_y = static_cast<float>(bottom[0]);
  pr.bottom_left_y = static_cast<float>(bottom[1]);
  pr.bottom_right_y = static_cast<float>(bottom[2]);
  auto width_at = [&](int y) {
    int lo = w, hi = -1;
    for (std::int32_t i = row_start_[y]; i < row_start_[y + 1]; ++i) {
      if (runs_[i].parent != root) continue;
      lo = std::min(lo, static_cast<int>(runs_[i].x0));
      hi = std::max(hi, static_cast<int>(runs_[i].x1));
    }
    return hi >= lo ? static_cast<float>(hi - lo + 1) : 0.0f;
  };
  pr.width_low = width_at(top_y + (85 * (bottom_y - top_y)) / 100);
  pr.width_mid = middle_width(top_y, bottom_y, width_at);
  m.depth_factor = round_object_factor(cam_, cfg_, depth_m, m.short_m, m.angle_rad, truncated, pr);
  m.short_m *= m.depth_factor;
}

// ---- the per-frame call --------------------------------------------------------------------

// Stage marks for profiling on a target without a profiler: a firmware that defines
// cvs_stage_mark(k) learns when stage k ends (the embedded self-test counts instructions between
// marks); without a definition the weak reference is null and costs one compare per stage.
extern "C" void cvs_stage_mark(int stage) __attribute__((weak));
namespace {
inline void stage_mark(int k) noexcept {
  if (cvs_stage_mark) cvs_stage_mark(k);
}
}  // namespace

Measurement PortableVision::measure(const ImageView& f, float distance_m, const AimPoint* aim) noexcept {
  Measurement m;
  m.distance_m = distance_m;
  target_root_ = -1;
  n_runs_ = 0;
  have_face_ = false;
  grouped_ = false;
  seed_enclosed_ = false;
  if (!ready_) { m.reason = Reason::NotInitialised; return m; }
  if (f.data == nullptr || f.width < 8 || f.height < 8) { m.reason = Reason::InvalidFrame; return m; }
  if (f.width > max_w_ || f.height > max_h_) { m.reason = Reason::FrameTooLarge; return m; }
  if (!(distance_m >= cfg_.distance_min_m && distance_m <= cfg_.distance_max_m)) {  // also rejects NaN
    m.reason = Reason::InvalidDistance;
    return m;
  }
  cur_w_ = f.width;
  cur_h_ = f.height;
  cur_words_ = (f.width + 63) / 64;

  // seed: the laser spot near the aim point (or the image centre)
  const float ax = aim ? aim->x : 0.5f * static_cast<float>(f.width - 1);
  const float ay = aim ? aim->y : 0.5f * static_cast<float>(f.height - 1);
  stage_mark(0);
  const LaserSpot spot = find_laser_spot(f, cfg_, ax, ay);
  stage_mark(1);
  if (spot.found) { m.seed_x = spot.x; m.seed_y = spot.y; m.seed_source = SeedSource::Laser; }
  else { m.seed_x = ax; m.seed_y = ay; m.seed_source = aim ? SeedSource::Aim : SeedSource::Centre; }

  const float threshold = estimate_threshold(f);
  stage_mark(2);
  const Measurement none = m;
  measure_region(f, spot, threshold, distance_m, m);
  if (spot.found && cfg_.bar_tracking && cfg_.camera_height_m > 0.0f) measure_bar(f, spot, threshold, distance_m, none, m);
  return m;
}

void PortableVision::measure_region(const ImageView& f, const LaserSpot& spot, float threshold, float distance_m,
                                    Measurement& m) noexcept {
  attempt(f, spot, threshold, distance_m, m);
  // Texture or noise raised the threshold over the object's own outline: its face leaked into the
  // background and only the spot's halo (or nothing) is left. Again at lower thresholds, down to
  // the noise floor of the face around the spot (retry_threshold), at most kMaxRetries times; the
  // parts stage then keeps the texture out. Not a retry that leaked to the border where the first
  // region did not (retry_leaked): that first region was a target as small as the halo.
  if (spot.found && (!m.found ? (m.reason == Reason::NoRegion || m.reason == Reason::RegionTooSmall)
                              : is_spot_only(spot, m.long_px))) {
    const float face = cfg_.edge_noise_factor > 0.0f ? face_gradient(f, spot) : -1.0f;
    float t_prev = threshold;
    bool retried = false, better = false;
    for (int k = 0; k < kMaxRetries && !better; ++k) {
      const float t2 = retry_threshold(cfg_, t_prev, face);
      if (!(t2 > 0.0f)) break;
      retried = true;
      Measurement m2 = m;
      m2.found = false;
      m2.reason = Reason::None;
      attempt(f, spot, t2, distance_m, m2);
      if (m2.found && !is_spot_only(spot, m2.long_px)) {
        if (retry_leaked(spot, m, m2, threshold > cfg_.edge_threshold_min)) break;  // lower still leaks more
        m = m2;
        better = true;
      }
      t_prev = t2;
    }
    if (retried && !better) {
      if (m.found) attempt(f, spot, threshold, distance_m, m);  // keep the first result, the mask with it
      else target_root_ = -1;                                   // nothing, as the first time
    }
    return;
  }
  // Texture raised the threshold (its gradients set the median) and the region under the spot
  // reaches the frame border: the face leaked through the texture's edges into the table or the
  // wall (a rubber on a gingham cloth, a pen on a wood-grain table, whose few pixels are nearly
  // all outline), or it is an object cut by the border (a tall bottle at 30 cm). Once more at
  // kLeakRetry times the threshold, where the texture's edges fall below it and the object's own
  // outline does not; kept when its region no longer reaches the border and is smaller (a cut
  // object still reaches it: the first result stands, the mask with it). The smaller region may
  // be no larger than the spot's halo: a target that small is what its outline says, where a
  // region reaching the border is not; but not only the spot's bright core, which its own ring
  // closes at any threshold (is_spot_core: the face of a cylinder on gingham is lost at twice the
  // threshold). Not on a plain ground (the threshold at its floor): there a region reaching the
  // border is an object cut by it or joined to its neighbours, and the retry took part of one for
  // the whole (a glue stick in clutter, 6.4 cm long of 9).
  if (spot.found && m.found && m.truncated && threshold > cfg_.edge_threshold_min) {
    Measurement m2 = m;
    m2.found = false;
    m2.reason = Reason::None;
    attempt(f, spot, kLeakRetry * threshold, distance_m, m2);
    if (m2.found && !m2.truncated && m2.area_px < m.area_px && !is_spot_core(spot, m2.long_px)) { m = m2; return; }
    attempt(f, spot, threshold, distance_m, m);
  }
  // No face under the spot, and a region that looks like more than one object (it fills less
  // than its S x L box: an L, a T, a step; detail::looks_several): the spot sits in edge band
  // through and through -- a ball, a small lying cylinder, whose shading across its few pixels is
  // as steep as an outline; a very small bottle whose face is mostly the spot's halo -- and the
  // region under it is whatever the fill joined to it (the bottle behind it, the can beside it).
  // Once more at kFacelessRetry times the threshold, where the shading falls below it and the
  // outline does not; kept when it gives the spot a face, or a smaller region that is one object
  // (faceless_retry_kept; else the first result, the mask with it). A region that fills its box
  // is left alone: it is the target (a can at 160 x 120
  // whose spot covers its width; a pen alone, its outline dented by the spot's halo).
  // The same for a face too small to be the base of its region (detail::face_too_small: the region
  // then stands, detail::merged_region), which the retry must cut down to a fraction of it: a
  // rubber's white band under the spot, its blue ends joined to the table through a gap in the
  // outline, the region the rubber and the box standing beside it (310 px of 39179).
  const bool small_face = have_face_ && detail::face_too_small(seed_area_, m.area_px);
  if (!spot.found || !m.found || (have_face_ && !small_face) || target_root_ < 0) return;
  if (!detail::looks_several(m.area_px, m.short_px, m.long_px)) return;
  Measurement m2 = m;
  m2.found = false;
  m2.reason = Reason::None;
  attempt(f, spot, kFacelessRetry * threshold, distance_m, m2);
  if (faceless_retry_kept(spot, m, m2, have_face_, small_face)) m = m2;
  else attempt(f, spot, threshold, distance_m, m);
}

void PortableVision::measure_bar(const ImageView& f, const LaserSpot& spot, float threshold, float distance_m,
                                 const Measurement& none, Measurement& m) noexcept {
  // A target lying across the view, followed along its outline (core/src/bar.hpp): a bar resting
  // on the table measures the target in place of a region that does not (detail::bar_replaces),
  // as a region of its own.
  const int w = f.width, h = f.height;
  const int tmax = static_cast<int>(cam_.fy * detail::kBarMaxThickM / distance_m) + 2;
  if (!detail::bar_sought(m.found, m.truncated, m.short_px, m.long_px, tmax)) return;
  double row = 0.0, band = 0.0;
  detail::base_row_band(cam_.fy, cam_.cy, cfg_.camera_height_m, distance_m, row, band);
  float* top = prof_ + h;
  float* bot = top + w;
  detail::Bar b;
  detail::find_bar(w, h, spot.x, spot.y, laser_spot_radius(spot), threshold, cfg_.edge_threshold_min, tmax, row,
                   band, [&](int x, int y) { return detail::grad_y_at(f, x, y); }, prof_, top, bot, bot + w, b);
  if (!detail::bar_replaces(b, m.found, m.truncated, m.short_px, m.long_px, threshold <= cfg_.edge_threshold_min)) return;
  // the bar's pixels, edge bands included, into work_a_ (columns not followed: the last followed)
  const std::size_t n = static_cast<std::size_t>(cur_words_) * h;
  std::memset(work_a_, 0, n * sizeof(std::uint64_t));
  detail::bar_rows(b, top, bot, w, h, [&](int x, int y0, int y1) {
    for (int y = y0; y <= y1; ++y) work_a_[static_cast<std::size_t>(y) * cur_words_ + (x >> 6)] |= std::uint64_t{1} << (x & 63);
  });
  Measurement m2 = none;
  m2.edge_threshold = threshold;
  target_root_ = -1;
  have_face_ = grouped_ = seed_enclosed_ = false;
  edge_map(f, threshold);
  const std::int32_t root = label_foreground(w, h) ? pick_target(w, h, m.seed_x, m.seed_y) : -1;
  if (root >= 0) measure_target(f, root, distance_m, m2);
  if (root >= 0 && m2.found) {
    m = m2;
    target_root_ = root;
    return;
  }
  m = none;
  measure_region(f, spot, threshold, distance_m, m);  // the region's result again, the mask with it
}

float PortableVision::face_gradient(const ImageView& f, const LaserSpot& spot) noexcept {
  const int cap = (max_w_ / kSampleColStep + 1) * (max_h_ / kSampleRowStep + 1);
  int n = 0;
  for_each_local_sample(spot, f.width, f.height, [&](int x, int y) {
    if (n < cap) hist_[n++] = static_cast<std::uint32_t>(detail::grad2_at(f, x, y));
  });
  if (n < 16) return -1.0f;
  std::nth_element(hist_, hist_ + n / 4, hist_ + n);
  return std::sqrt(static_cast<float>(hist_[n / 4]));
}

void PortableVision::attempt(const ImageView& f, const LaserSpot& spot, float threshold, float distance_m,
                             Measurement& m) noexcept {
  target_root_ = -1;
  n_runs_ = 0;
  have_face_ = false;
  grouped_ = false;
  seed_enclosed_ = false;
  seed_area_ = 0;
  m.edge_threshold = threshold;
  plain_ground_ = threshold <= cfg_.edge_threshold_min;
  edge_map(f, threshold);
  stage_mark(3);
  const bool background_ok = label_background(f, spot, m.seed_x, m.seed_y);
  stage_mark(4);
  const bool foreground_ok = background_ok && label_foreground(f.width, f.height);
  stage_mark(5);
  if (!background_ok || !foreground_ok) {
    m.reason = Reason::TooComplex;
    n_runs_ = 0;
    return;
  }
  std::int32_t root = pick_target(f.width, f.height, m.seed_x, m.seed_y);
  if (root >= 0 && grouped_ && looks_merged(root, f.width, f.height)) {
    // the target's parts only (core/src/parts.hpp), labelled again
    restrict_to_parts(f.width, f.height);
    if (!label_foreground(f.width, f.height)) {
      m.reason = Reason::TooComplex;
      n_runs_ = 0;
      return;
    }
    root = pick_target(f.width, f.height, m.seed_x, m.seed_y);
  }
  if (!cut_to_target_rows(root, f.width, f.height, m.seed_x, m.seed_y, distance_m)) {
    m.reason = Reason::TooComplex;
    n_runs_ = 0;
    return;
  }
  if (root < 0) { m.reason = Reason::NoRegion; return; }
  stage_mark(6);
  measure_target(f, root, distance_m, m);
  stage_mark(7);
  if (m.found && spot.found && !have_face_ && cfg_.part_grouping) {
    // a faceless spot on a region far from convex: the thin part under the spot (core/src/thin.hpp)
    long area = 0;
    bool border = false;
    const double solidity = region_solidity(root, f.width, f.height, area, border);
    double chord = 0.0;
    if (solidity >= 0.0 && solidity < detail::kMergedSolidity &&
        split_thin_part(root, f.width, f.height, m.seed_x, m.seed_y, chord)) {
      Measurement m2 = m;
      m2.found = false;
      m2.reason = Reason::None;
      const bool was_grouped = grouped_;
      grouped_ = false;  // the parts union holds the core
      std::int32_t r2 = label_foreground(f.width, f.height) ? pick_target(f.width, f.height, m.seed_x, m.seed_y) : -1;
      if (r2 >= 0) measure_target(f, r2, distance_m, m2);
      if (r2 >= 0 && m2.found && detail::thin_part_accepted(chord, m2.short_px, m2.long_px, m.long_px)) {
        m = m2;
        root = r2;
      } else {
        grouped_ = was_grouped;
        unsplit_thin_part(f.height);
        root = label_foreground(f.width, f.height) ? pick_target(f.width, f.height, m.seed_x, m.seed_y) : -1;
        if (root < 0) { m.found = false; m.reason = Reason::TooComplex; n_runs_ = 0; return; }
        measure_target(f, root, distance_m, m);
      }
    }
  }
  if (m.found) target_root_ = root;
}

bool PortableVision::target_mask(std::uint8_t* out, int width, int height, std::ptrdiff_t stride) const noexcept {
  if (out == nullptr || width != cur_w_ || height != cur_h_) return false;
  for (int y = 0; y < height; ++y) std::memset(out + y * stride, 0, static_cast<std::size_t>(width));
  if (target_root_ < 0) return false;
  for (std::int32_t i = 0; i < n_runs_; ++i) {
    const Run& r = runs_[i];
    if (r.parent == target_root_) std::memset(out + r.y * stride + r.x0, 1, static_cast<std::size_t>(r.x1 - r.x0 + 1));
  }
  return true;
}

}  // namespace cvs
