// OpenCV backend of the vision pipeline: the same stages as the portable backend, written with
// OpenCV's own primitives, so that each backend is the other's oracle in the tests.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <new>
#include <vector>

#include "cvs/distance.hpp"
#include "cvs/vision.hpp"
#include "../axes_refine.hpp"
#include "../bar.hpp"
#include "../ground.hpp"
#include "../parts.hpp"
#include "../slices.hpp"
#include "../shadows.hpp"
#include "../thin.hpp"

namespace cvs {

class OpenCvVision final : public VisionEngine {
 public:
  OpenCvVision(const CameraModel& cam, const VisionConfig& cfg) : cam_(cam), cfg_(cfg) {}
  Measurement measure(const ImageView& frame, float distance_m, const AimPoint* aim) noexcept override;
  bool target_mask(std::uint8_t* out, int width, int height, std::ptrdiff_t stride) const noexcept override;
  const char* backend_name() const noexcept override { return "opencv"; }

 private:
  Measurement run(const ImageView& frame, float distance_m, const AimPoint* aim);
  CameraModel cam_;
  VisionConfig cfg_;
  // buffers reused from frame to frame
  cv::Mat packed_, gx_, gy_, mag2_, edges_, closed_, labels_, stats_, centroids_, fg_, target_;
  bool have_target_ = false;
  std::vector<std::int16_t> face_x0_, face_x1_;  // the face under the seed, per row
  bool have_face_ = false;
  std::vector<PortableVision::Run> part_runs_;    // non-edge runs, .parent = label
  std::vector<detail::Span> parts_u_;             // the target's parts: span per row
  std::vector<detail::HullPt> hull_pts_;
  std::vector<float> bar_buf_;                   // find_bar's profile and edge rows
  std::vector<int> row_width_;  // the target's pixels per row (the cut below its base)
  bool grouped_ = false, seed_enclosed_ = false;
  long seed_area_ = 0;
  detail::PartsGrown parts_{0, 0, 0};  // what grow_parts found: the foreign face, the union's area
};

namespace {
constexpr double kPi = 3.14159265358979323846;

cv::Mat rect_kernel(int r) { return cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1)); }

/// Solidity of the pixels where `in(x, y)` holds (their row spans, the portable backend's
/// region_solidity), -1 when there are none; `border`: whether they reach the frame border.
template <class In>
double spans_solidity(int w, int h, In&& in, std::vector<detail::HullPt>& pts, bool& border) {
  std::vector<detail::Span> sp(static_cast<std::size_t>(h), detail::Span{1, 0});
  int y0 = h, y1 = -1;
  border = false;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!in(x, y)) continue;
      detail::Span& s = sp[static_cast<std::size_t>(y)];
      if (detail::span_empty(s)) s = detail::Span{static_cast<std::int16_t>(x), static_cast<std::int16_t>(x)};
      else s.x1 = static_cast<std::int16_t>(x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
      if (x == 0 || x == w - 1 || y == 0 || y == h - 1) border = true;
    }
  }
  if (y1 < 0) return -1.0;
  pts.resize(8u * static_cast<std::size_t>(h + 2));
  return detail::span_solidity(sp.data(), y0, y1, pts.data());
}
}  // namespace

Measurement OpenCvVision::measure(const ImageView& f, float distance_m, const AimPoint* aim) noexcept {
  try {
    return run(f, distance_m, aim);
  } catch (const std::bad_alloc&) {
    Measurement m;
    m.reason = Reason::TooComplex;
    return m;
  } catch (const cv::Exception&) {
    Measurement m;
    m.reason = Reason::InvalidFrame;
    return m;
  }
}

Measurement OpenCvVision::run(const ImageView& f, float distance_m, const AimPoint* aim) {
  Measurement m;
  m.distance_m = distance_m;
  have_target_ = false;
  have_face_ = false;
  grouped_ = false;
  seed_enclosed_ = false;
  if (f.data == nullptr || f.width < 8 || f.height < 8) { m.reason = Reason::InvalidFrame; return m; }
  if (!(distance_m >= cfg_.distance_min_m && distance_m <= cfg_.distance_max_m)) {
    m.reason = Reason::InvalidDistance;
    return m;
  }
  const int w = f.width, h = f.height;
  cv::Mat img;
  if (f.pixels_packed() && f.row_stride > 0) {
    img = cv::Mat(h, w, CV_8UC3, const_cast<std::uint8_t*>(f.data), static_cast<std::size_t>(f.row_stride));
  } else {
    packed_.create(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y) {
      std::uint8_t* d = packed_.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        d[3 * x] = f.b(x, y);
        d[3 * x + 1] = f.g(x, y);
        d[3 * x + 2] = f.r(x, y);
      }
    }
    img = packed_;
  }

  // seed
  const float ax = aim ? aim->x : 0.5f * static_cast<float>(w - 1);
  const float ay = aim ? aim->y : 0.5f * static_cast<float>(h - 1);
  const LaserSpot spot = find_laser_spot(f, cfg_, ax, ay);
  if (spot.found) { m.seed_x = spot.x; m.seed_y = spot.y; m.seed_source = SeedSource::Laser; }
  else { m.seed_x = ax; m.seed_y = ay; m.seed_source = aim ? SeedSource::Aim : SeedSource::Centre; }

  // colour gradient: squared magnitude summed over B, G, R; replicated border
  cv::Sobel(img, gx_, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(img, gy_, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  cv::Mat sq = gx_.mul(gx_) + gy_.mul(gy_);
  cv::transform(sq, mag2_, cv::Matx13f(1.f, 1.f, 1.f));  // sum of channels

  // threshold from the median gradient on the sparse grid (rows 1, 9, ...; every 4th pixel)
  float threshold = cfg_.edge_threshold_min;
  if (cfg_.edge_noise_factor > 0.0f) {
    std::vector<float> samples;
    samples.reserve(static_cast<std::size_t>(w / 4 + 1) * (h / 8 + 1));
    for (int y = 1; y < h - 1; y += 8) {
      const float* row = mag2_.ptr<float>(y);
      for (int x = 1 + (y & 3); x < w - 1; x += 4) samples.push_back(row[x]);
    }
    if (!samples.empty()) {
      std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
      threshold = std::max(threshold, cfg_.edge_noise_factor * std::sqrt(samples[samples.size() / 2]));
    }
  }
  auto attempt = [&](float threshold, Measurement m, const cv::Mat* bar = nullptr) -> Measurement {
  have_target_ = false;
  have_face_ = false;
  grouped_ = false;
  seed_enclosed_ = false;
  seed_area_ = 0;
  m.edge_threshold = threshold;
  const bool plain_ground = threshold <= cfg_.edge_threshold_min;  // the portable backend's plain_ground_
  const double t2 = static_cast<double>(static_cast<std::int64_t>(static_cast<double>(threshold) * threshold));
  cv::threshold(mag2_, edges_, t2, 1.0, cv::THRESH_BINARY);
  edges_.convertTo(edges_, CV_8U);
  // closing, then the background: non-edge 4-connected components that reach the border
  if (cfg_.close_radius_px > 0) cv::morphologyEx(edges_, closed_, cv::MORPH_CLOSE, rect_kernel(cfg_.close_radius_px));
  else edges_.copyTo(closed_);
  cv::Mat non_edge = closed_ == 0;
  const int n_bg = cv::connectedComponentsWithStats(non_edge, labels_, stats_, centroids_, 4, CV_32S);
  std::vector<std::uint8_t> touches(static_cast<std::size_t>(n_bg), 0);  // sides: 1 top 2 bottom 4 left 8 right
  std::vector<int> contact(static_cast<std::size_t>(n_bg), 0);
  for (int x = 0; x < w; ++x) {
    const int a = labels_.at<int>(0, x), b = labels_.at<int>(h - 1, x);
    touches[static_cast<std::size_t>(a)] |= 1; ++contact[static_cast<std::size_t>(a)];
    touches[static_cast<std::size_t>(b)] |= 2; ++contact[static_cast<std::size_t>(b)];
  }
  for (int y = 0; y < h; ++y) {
    const int a = labels_.at<int>(y, 0), b = labels_.at<int>(y, w - 1);
    touches[static_cast<std::size_t>(a)] |= 4; ++contact[static_cast<std::size_t>(a)];
    touches[static_cast<std::size_t>(b)] |= 8; ++contact[static_cast<std::size_t>(b)];
  }
  {  // an object cut by the frame border under the seed (or around the spot) is not background
    auto label_at = [&](float fx, float fy) {
      const int ix = static_cast<int>(std::lround(fx)), iy = static_cast<int>(std::lround(fy));
      return (ix >= 0 && ix < w && iy >= 0 && iy < h) ? labels_.at<int>(iy, ix) : 0;
    };
    int l = label_at(m.seed_x, m.seed_y);
    const float r = laser_spot_radius(spot);
    if (spot.found && (l == 0 || stats_.at<int>(l, cv::CC_STAT_AREA) <= 3.2f * r * r)) {
      const int spot_label = l;
      auto enclosed = [&](int lab) { return touches[static_cast<std::size_t>(lab)] == 0; };
      // the portable backend's 8 points, a point on edge pixels looking up to `walk` px further out
      // and one in an enclosed piece smaller than `min_piece` px counting for none
      std::vector<std::pair<int, int>> votes;
      auto vote = [&](int walk, float min_piece) {
        votes.clear();
        for (int k = 0; k < 8; ++k) {
          const float a = 0.785398163f * static_cast<float>(k);
          int lk = 0;
          for (int d = 0; d <= walk && lk == 0; ++d)
            lk = label_at(m.seed_x + (r + 1.0f + d) * std::cos(a), m.seed_y + (r + 1.0f + d) * std::sin(a));
          if (lk == 0 || lk == spot_label) continue;
          if (enclosed(lk) && static_cast<float>(stats_.at<int>(lk, cv::CC_STAT_AREA)) < min_piece) continue;
          auto it = std::find_if(votes.begin(), votes.end(), [&](const std::pair<int, int>& v) { return v.first == lk; });
          if (it == votes.end()) votes.emplace_back(lk, 1); else ++it->second;
        }
      };
      auto pieces = [&](int& piece_votes) {
        int n = 0;
        piece_votes = 0;
        for (const auto& vt : votes)
          if (enclosed(vt.first)) { ++n; piece_votes += vt.second; }
        return n;
      };
      // the enclosed pieces (and the spot's own little region) as one face, under the label of the
      // piece that comes first in raster order
      auto merge_pieces = [&]() {
        std::vector<int> merge;
        for (const auto& vt : votes)
          if (enclosed(vt.first)) merge.push_back(vt.first);
        if (spot_label > 0 && enclosed(spot_label)) merge.push_back(spot_label);
        std::vector<std::uint8_t> in(static_cast<std::size_t>(n_bg), 0);
        for (int lab : merge) in[static_cast<std::size_t>(lab)] = 1;
        int l0 = 0, area = 0;
        for (int y = 0; y < h && l0 == 0; ++y) {
          const int* lr = labels_.ptr<int>(y);
          for (int x = 0; x < w; ++x)
            if (in[static_cast<std::size_t>(lr[x])]) { l0 = lr[x]; break; }
        }
        for (int lab : merge) area += stats_.at<int>(lab, cv::CC_STAT_AREA);
        for (int y = 0; y < h; ++y) {
          int* lr = labels_.ptr<int>(y);
          for (int x = 0; x < w; ++x)
            if (in[static_cast<std::size_t>(lr[x])]) lr[x] = l0;
        }
        stats_.at<int>(l0, cv::CC_STAT_AREA) = area;
        l = l0;
      };
      vote(0, 0.0f);
      int best = -1, best_votes = 2;
      for (const auto& v : votes) if (v.second > best_votes) { best = v.first; best_votes = v.second; }
      int n_major = 0;  // enclosed pieces holding three points or more, none larger than kSplitPieceArea r^2
      for (const auto& v : votes) {
        if (v.second < 3) continue;
        if (!enclosed(v.first) || stats_.at<int>(v.first, cv::CC_STAT_AREA) > detail::kSplitPieceArea * r * r) {
          n_major = 0;
          break;
        }
        ++n_major;
      }
      if (best > 0 && n_major < 2) {
        l = best;
      } else {
        // the face split by the halo (the portable backend's note)
        int piece_votes = 0;
        if (pieces(piece_votes) >= 2 && piece_votes >= detail::kSplitFaceVotes) merge_pieces();
      }
      if (l == 0 || !enclosed(l)) {
        // no face yet: the points beyond the ring (detail::split_face_beyond_ring)
        vote(detail::kHaloWalkPx, detail::kRingPieceArea * r * r);
        int piece_votes = 0, border_votes = 0;
        const int n_pieces = pieces(piece_votes);
        float reach = 0.0f, area = 0.0f;
        for (const auto& vt : votes) {
          if (!enclosed(vt.first)) { border_votes = std::max(border_votes, vt.second); continue; }
          const int x0 = stats_.at<int>(vt.first, cv::CC_STAT_LEFT), y0 = stats_.at<int>(vt.first, cv::CC_STAT_TOP);
          const int x1 = x0 + stats_.at<int>(vt.first, cv::CC_STAT_WIDTH) - 1;
          const int y1 = y0 + stats_.at<int>(vt.first, cv::CC_STAT_HEIGHT) - 1;
          reach = std::max({reach, std::fabs(static_cast<float>(x0) - m.seed_x), std::fabs(static_cast<float>(x1) - m.seed_x),
                            std::fabs(static_cast<float>(y0) - m.seed_y), std::fabs(static_cast<float>(y1) - m.seed_y)});
          area += static_cast<float>(stats_.at<int>(vt.first, cv::CC_STAT_AREA));
        }
        if (detail::split_face_beyond_ring(n_pieces, piece_votes, border_votes, reach, area, r)) merge_pieces();
      }
    }
    const bool seed_enclosed = l > 0 && touches[static_cast<std::size_t>(l)] == 0;
    seed_enclosed_ = seed_enclosed;
    seed_area_ = l > 0 ? stats_.at<int>(l, cv::CC_STAT_AREA) : 0;
    if (l > 0) {
      const unsigned sides = touches[static_cast<std::size_t>(l)];
      const bool one_side = sides != 0 && (sides & (sides - 1)) == 0;
      const int side_len = (sides & 3) ? w : h;
      if (one_side && contact[static_cast<std::size_t>(l)] <= cfg_.cut_object_max_fraction * side_len &&
          stats_.at<int>(l, cv::CC_STAT_AREA) <= cfg_.cut_object_max_fraction * static_cast<float>(w) * h)
        touches[static_cast<std::size_t>(l)] = 0;
    }
    if (cfg_.shadow_rejection && l > 0) {
      // cast shadows (the portable backend's reject_shadows, region for region)
      int sx0 = w, sx1 = -1, sy0 = h, sy1 = -1;
      const int min_area = std::max(16, cfg_.min_region_px);
      auto candidate = [&](int lab) {
        return lab > 0 && lab != l && touches[static_cast<std::size_t>(lab)] == 0 &&
               stats_.at<int>(lab, cv::CC_STAT_AREA) >= min_area;
      };
      struct St { int lab, x0, x1, y0, y1, n; std::int32_t sum[3]; };
      std::vector<int> slot(static_cast<std::size_t>(n_bg), -1);
      std::vector<St> st;
      for (int y = 0; y < h; ++y) {
        const int* lr = labels_.ptr<int>(y);
        const std::uint8_t* p = img.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x) {
          const int lab = lr[x];
          if (lab == l) { sx0 = std::min(sx0, x); sx1 = std::max(sx1, x); sy0 = std::min(sy0, y); sy1 = std::max(sy1, y); continue; }
          if (!candidate(lab)) continue;
          int& k = slot[static_cast<std::size_t>(lab)];
          if (k == -1) {
            if (static_cast<int>(st.size()) >= PortableVision::kMaxRegionStats) { k = -2; continue; }
            k = static_cast<int>(st.size());
            st.push_back(St{lab, x, x, y, y, 0, {0, 0, 0}});
          }
          if (k < 0) continue;
          St& s = st[static_cast<std::size_t>(k)];
          s.x0 = std::min(s.x0, x); s.x1 = std::max(s.x1, x); s.y1 = y;
          s.sum[0] += p[3 * x]; s.sum[1] += p[3 * x + 1]; s.sum[2] += p[3 * x + 2];
          ++s.n;
        }
      }
      if (sx1 >= 0) {
        const int mid_y = (sy0 + sy1) / 2;
        auto ground_at = [&](int x, int y, float out[3]) {
          if (x < 1 || x >= w - 1 || y < 1 || y >= h - 1) return false;
          const int lab = labels_.at<int>(y, x);
          if (lab <= 0 || touches[static_cast<std::size_t>(lab)] == 0 || (touches[static_cast<std::size_t>(lab)] & 16))
            return false;
          float acc[3] = {0, 0, 0};
          for (int yy = y - 1; yy <= y + 1; ++yy) {
            const std::uint8_t* p = img.ptr<std::uint8_t>(yy);
            for (int xx = x - 1; xx <= x + 1; ++xx)
              for (int c = 0; c < 3; ++c) acc[c] += p[3 * xx + c];
          }
          for (int c = 0; c < 3; ++c) out[c] = acc[c] / 9.0f;
          return true;
        };
        for (const St& s : st) {
          const float inv = 1.0f / static_cast<float>(s.n);
          const float c[3] = {s.sum[0] * inv, s.sum[1] * inv, s.sum[2] * inv};
          if (detail::is_cast_shadow(cfg_, s.x0, s.x1, s.y0, s.y1, c, sx0, sx1, mid_y, ground_at))
            touches[static_cast<std::size_t>(s.lab)] = 16;
        }
      }
    }
    // the target's parts (the portable backend's grow_parts over the same runs)
    grouped_ = cfg_.part_grouping && l > 0 && touches[static_cast<std::size_t>(l)] == 0;
    parts_ = detail::PartsGrown{0, 0, 0};
    if (grouped_) {
      part_runs_.clear();
      for (int y = 0; y < h; ++y) {
        const int* lr = labels_.ptr<int>(y);
        for (int x = 0; x < w;) {
          if (lr[x] == 0) { ++x; continue; }
          int x1 = x;
          while (x1 + 1 < w && lr[x1 + 1] == lr[x]) ++x1;
          PortableVision::Run r{};
          r.x0 = static_cast<std::int16_t>(x);
          r.x1 = static_cast<std::int16_t>(x1);
          r.y = static_cast<std::int16_t>(y);
          r.parent = lr[x];
          part_runs_.push_back(r);
          x = x1 + 1;
        }
      }
      std::vector<std::int32_t> slots(static_cast<std::size_t>(n_bg), 0);
      parts_u_.resize(static_cast<std::size_t>(h));
      std::vector<detail::Span> tmp(static_cast<std::size_t>(h));
      hull_pts_.resize(8u * static_cast<std::size_t>(h + 2));
      std::vector<detail::PartStat> pst(PortableVision::kMaxParts);
      parts_ = detail::grow_parts(part_runs_.data(), static_cast<int>(part_runs_.size()), h, l,
                         [&](std::int32_t p) { return touches[static_cast<std::size_t>(p)] == 0 && p != l; },
                         [&](std::int32_t p) -> std::int32_t& { return slots[static_cast<std::size_t>(p)]; },
                         parts_u_.data(), tmp.data(), hull_pts_.data(), pst.data(), PortableVision::kMaxParts,
                         cfg_.part_min_solidity, detail::kPartAdjacencyPx);
    }
    // the face under the seed, row by row (not when it is an object cut by the border)
    have_face_ = seed_enclosed;
    if (have_face_) {
      face_x0_.assign(static_cast<std::size_t>(h), 32767);
      face_x1_.assign(static_cast<std::size_t>(h), -1);
      for (int y = 0; y < h; ++y) {
        const int* lr = labels_.ptr<int>(y);
        for (int x = 0; x < w; ++x) {
          if (lr[x] != l) continue;
          face_x0_[static_cast<std::size_t>(y)] = std::min<std::int16_t>(face_x0_[static_cast<std::size_t>(y)], static_cast<std::int16_t>(x));
          face_x1_[static_cast<std::size_t>(y)] = static_cast<std::int16_t>(x);
        }
      }
    }
  }
  fg_.create(h, w, CV_8U);
  for (int y = 0; y < h; ++y) {
    const int* l = labels_.ptr<int>(y);
    const std::uint8_t* ne = non_edge.ptr<std::uint8_t>(y);
    std::uint8_t* o = fg_.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) o[x] = (ne[x] && l[x] > 0 && touches[static_cast<std::size_t>(l[x])]) ? 0 : 1;
  }
  if (cfg_.open_radius_px > 0) cv::morphologyEx(fg_, fg_, cv::MORPH_OPEN, rect_kernel(cfg_.open_radius_px));

  // regions (8-connected) and the one under the seed
  auto pick = [&]() {
  cv::connectedComponentsWithStats(fg_, labels_, stats_, centroids_, 8, CV_32S);
  int label = 0;
  const int ix = static_cast<int>(std::lround(m.seed_x)), iy = static_cast<int>(std::lround(m.seed_y));
  if (ix >= 0 && ix < w && iy >= 0 && iy < h) label = labels_.at<int>(iy, ix);
  if (label == 0) {
    const float radius = cfg_.seed_search_radius * std::sqrt(static_cast<float>(w) * w + static_cast<float>(h) * h);
    float best = radius * radius;
    const int ya = std::max(0, static_cast<int>(std::floor(m.seed_y - radius)));
    const int yb = std::min(h - 1, static_cast<int>(std::ceil(m.seed_y + radius)));
    const int xa = std::max(0, static_cast<int>(std::floor(m.seed_x - radius)));
    const int xb = std::min(w - 1, static_cast<int>(std::ceil(m.seed_x + radius)));
    for (int y = ya; y <= yb; ++y) {
      const int* l = labels_.ptr<int>(y);
      const float dy = static_cast<float>(y) - m.seed_y;
      for (int x = xa; x <= xb; ++x) {
        if (l[x] == 0) continue;
        const float dx = static_cast<float>(x) - m.seed_x;
        const float d2 = dx * dx + dy * dy;
        if (d2 <= best) { best = d2; label = l[x]; }
      }
    }
  }
  return label;
  };
  int label = pick();
  if (label > 0 && grouped_) {
    // merged with another object or with texture (the portable backend's looks_merged)?
    bool border = false;
    const double solidity =
        spans_solidity(w, h, [&](int x, int y) { return labels_.at<int>(y, x) == label; }, hull_pts_, border);
    bool merged = false;
    if (solidity >= 0.0) {
      const long area = stats_.at<int>(label, cv::CC_STAT_AREA);
      int ax0 = w, ax1 = -1;  // the region's columns above the parts' band (only on a plain ground)
      for (int y = 0; plain_ground && y < std::min(h, parts_.y0 - detail::kPartBandPx); ++y) {
        const int* l = labels_.ptr<int>(y);
        for (int x = 0; x < w; ++x)
          if (l[x] == label) { ax0 = std::min(ax0, x); ax1 = std::max(ax1, x); }
      }
      merged = detail::merged_region(border && seed_enclosed_, solidity, area, seed_area_, parts_.union_area,
                                     parts_.foreign_area, static_cast<long>(w) * h) ||
               detail::overgrown_region(plain_ground, solidity, area,
                                        stats_.at<int>(label, cv::CC_STAT_LEFT), stats_.at<int>(label, cv::CC_STAT_TOP),
                                        stats_.at<int>(label, cv::CC_STAT_LEFT) +
                                            stats_.at<int>(label, cv::CC_STAT_WIDTH) - 1,
                                        ax0, ax1, parts_);
    }
    if (merged) {
      for (int y = 0; y < h; ++y) {
        int x0, x1;
        detail::band_span(parts_u_.data(), h, y, detail::kPartBandPx, x0, x1);
        std::uint8_t* row = fg_.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x)
          if (x1 < 0 || x < x0 || x > x1) row[x] = 0;
      }
      label = pick();
    }
  }
  if (label > 0 && cfg_.camera_height_m > 0.0f) {
    // the table in front of the target and another object above it (the portable backend's
    // cut_to_target_rows, core/src/ground.hpp)
    double row = 0.0, band = 0.0;
    detail::base_row_band(cam_.fy, cam_.cy, cfg_.camera_height_m, distance_m, row, band);
    const int y0 = stats_.at<int>(label, cv::CC_STAT_TOP), y1 = y0 + stats_.at<int>(label, cv::CC_STAT_HEIGHT) - 1;
    row_width_.assign(static_cast<std::size_t>(h), 0);
    for (int y = y0; y <= y1; ++y) {
      const int* l = labels_.ptr<int>(y);
      int n = 0;
      for (int x = 0; x < w; ++x) n += l[x] == label;
      row_width_[static_cast<std::size_t>(y)] = n;
    }
    auto width = [&](int y) { return row_width_[static_cast<std::size_t>(y)]; };
    const int iy = static_cast<int>(std::lround(m.seed_y));
    const int cut = detail::base_cut_row(width, y0, y1, iy, row, band);
    const int top = plain_ground ? detail::top_cut_row(width, y0, y1, iy) : -1;
    if (cut >= 0 || top >= 0) {
      auto clear = [&](int ya, int yb) {
        for (int y = ya; y <= yb; ++y) {
          const int* l = labels_.ptr<int>(y);
          std::uint8_t* o = fg_.ptr<std::uint8_t>(y);
          for (int x = 0; x < w; ++x)
            if (l[x] == label) o[x] = 0;
        }
      };
      if (cut >= 0) clear(cut, y1);
      if (top >= 0) clear(y0, top);
      label = pick();
    }
  }
  if (label == 0 && bar == nullptr) { m.reason = Reason::NoRegion; return m; }
  auto measure_label = [&](int label, Measurement m) -> Measurement {
  target_ = labels_ == label;
  const int area = stats_.at<int>(label, cv::CC_STAT_AREA);
  m.area_px = area;
  if (area < cfg_.min_region_px) { m.reason = Reason::RegionTooSmall; return m; }
  if (area > cfg_.max_region_fraction * static_cast<double>(w) * h) { m.reason = Reason::RegionTooLarge; return m; }
  const int bx = stats_.at<int>(label, cv::CC_STAT_LEFT), by = stats_.at<int>(label, cv::CC_STAT_TOP);
  const int bw = stats_.at<int>(label, cv::CC_STAT_WIDTH), bh = stats_.at<int>(label, cv::CC_STAT_HEIGHT);
  m.truncated = bx == 0 || by == 0 || bx + bw == w || by + bh == h;

  // principal axes from the second moments
  const cv::Moments mo = cv::moments(target_, true);
  double mx = 0, my = 0, ux = 1, uy = 0, vx = 0, vy = 1;
  auto set_axes = [&](double m00, double m10, double m01, double mu20, double mu11, double mu02) {
    mx = m10 / m00;
    my = m01 / m00;
    double theta = 0.5 * std::atan2(2.0 * (mu11 / m00), mu20 / m00 - mu02 / m00);  // long-axis angle
    if (detail::near_isotropic(mu20 / m00, mu02 / m00, mu11 / m00)) {
      theta = detail::min_area_direction(theta, mx, my, [&](auto&& fn) {
        for (int y = 0; y < target_.rows; ++y) {
          const std::uint8_t* row = target_.ptr<std::uint8_t>(y);
          for (int x = 0; x < target_.cols; ++x) {
            if (!row[x]) continue;
            const bool left = x == 0 || !row[x - 1], right = x == target_.cols - 1 || !row[x + 1];
            if (left || right) fn(static_cast<double>(x), static_cast<double>(y));
          }
        }
      });
    }
    ux = std::cos(theta);
    uy = std::sin(theta);
    if (ux < 0 || (ux == 0 && uy < 0)) { ux = -ux; uy = -uy; }
    vx = -uy;
    vy = ux;
  };
  set_axes(mo.m00, mo.m10, mo.m01, mo.mu20, mo.mu11, mo.mu02);

  // extents: outer boundary (contour points) and inner boundary (non-edge pixels of the region)
  // extremes of projections over a point set, each corrected by 1/(k+1) px where k counts the
  // distinct projections within one pixel of it (see the portable backend)
  auto corrected = [](const std::vector<double>& t, double lo_lim, double hi_lim) {
    double lo = 1e30, hi = -1e30;
    for (double x : t) if (x >= lo_lim && x < hi_lim) { lo = std::min(lo, x); hi = std::max(hi, x); }
    if (hi < lo) return -1.0;
    auto count = [&](double ext, bool upper) {
      std::vector<double> seen;
      for (double x : t) {
        if (!(x >= lo_lim && x < hi_lim)) continue;
        const double d = upper ? ext - x : x - ext;
        if (d < 0.0 || d > 1.0 || seen.size() >= 32) continue;
        bool dup = false;
        for (double y : seen) if (std::fabs(y - x) < 1e-3) { dup = true; break; }
        if (!dup) seen.push_back(x);
      }
      return 1.0 / (static_cast<double>(seen.size()) + 1.0);
    };
    return (hi + count(hi, true)) - (lo - count(lo, false));
  };
  auto boundary = [&](const cv::Mat& mask, std::vector<double>& tu, std::vector<double>& tv) {
    // row ends of the mask, as the portable backend's run endpoints
    tu.clear(); tv.clear();
    for (int y = 0; y < mask.rows; ++y) {
      const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < mask.cols; ++x) {
        if (!row[x]) continue;
        const bool left = x == 0 || !row[x - 1], right = x == mask.cols - 1 || !row[x + 1];
        if (!left && !right) continue;
        tu.push_back((x - mx) * ux + (y - my) * uy);
        tv.push_back((x - mx) * vx + (y - my) * vy);
      }
    }
    return !tu.empty();
  };
  auto extents = [&](const cv::Mat& mask, double& lu, double& lv) -> bool {
    std::vector<double> tu, tv;
    if (!boundary(mask, tu, tv)) return false;
    lu = corrected(tu, -1e30, 1e30);
    lv = corrected(tv, -1e30, 1e30);
    return true;
  };
  double olu = 0, olv = 0, ilu = 0, ilv = 0;
  double rulo = -1e30, ruhi = 1e30, rvlo = -1e30, rvhi = 1e30;  // robust ranges (final axes)
  for (int pass = 0; pass < 2; ++pass) {
  extents(target_, olu, olv);
  if (cfg_.extent_profile_fraction > 0.0f) {
    // robust outer extents: profiles of the region's runs along each axis, binned exactly as
    // the portable backend does (a run spreads its pixels evenly over the bins it spans)
    std::vector<cv::Point> pts;
    cv::findNonZero(target_, pts);
    std::vector<cv::Vec3i> runs;  // x0, x1, y
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* row = target_.ptr<std::uint8_t>(y);
      for (int x = 0; x < w;) {
        if (!row[x]) { ++x; continue; }
        int x1 = x;
        while (x1 + 1 < w && row[x1 + 1]) ++x1;
        runs.emplace_back(x, x1, y);
        x = x1 + 1;
      }
    }
    double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
    for (const cv::Vec3i& r : runs)
      for (int x : {r[0], r[1]}) {
        const double pu = (x - mx) * ux + (r[2] - my) * uy, pv = (x - mx) * vx + (r[2] - my) * vy;
        u0 = std::min(u0, pu); u1 = std::max(u1, pu); v0 = std::min(v0, pv); v1 = std::max(v1, pv);
      }
    const int max_bins = static_cast<int>(std::sqrt(static_cast<double>(w) * w + static_cast<double>(h) * h)) + 8 - 2;
    const int nbu = std::min(max_bins, static_cast<int>(u1 - u0) + 1);
    const int nbv = std::min(max_bins, static_cast<int>(v1 - v0) + 1);
    std::vector<float> hu(static_cast<std::size_t>(nbu) + 2, 0.f), hv(static_cast<std::size_t>(nbv) + 2, 0.f);
    auto spread = [](std::vector<float>& d, int nb, double a, double b, float len) {
      if (a > b) std::swap(a, b);
      int ba = static_cast<int>(a), bb = static_cast<int>(b);
      ba = ba < 0 ? 0 : (ba > nb ? nb : ba);
      bb = bb < 0 ? 0 : (bb > nb ? nb : bb);
      const float dens = len / static_cast<float>(bb - ba + 1);
      d[static_cast<std::size_t>(ba)] += dens;
      d[static_cast<std::size_t>(bb) + 1] -= dens;
    };
    for (const cv::Vec3i& r : runs) {
      const double a0 = (r[0] - mx) * ux + (r[2] - my) * uy, b0 = (r[0] - mx) * vx + (r[2] - my) * vy;
      const double a1 = (r[1] - mx) * ux + (r[2] - my) * uy, b1 = (r[1] - mx) * vx + (r[2] - my) * vy;
      const float len = static_cast<float>(r[1] - r[0] + 1);
      spread(hu, nbu, a0 - u0, a1 - u0, len);
      spread(hv, nbv, b0 - v0, b1 - v0, len);
    }
    auto range = [&](std::vector<float>& d, int nb, double base, double& lo_t, double& hi_t, bool short_axis) {
      int lo, hi;
      profile_range(d.data(), nb, cfg_.extent_profile_fraction, short_axis, lo, hi);
      lo_t = base + lo;
      hi_t = base + hi + 1.0;
    };
    double ulo, uhi, vlo, vhi;
    range(hu, nbu, u0, ulo, uhi, false);
    range(hv, nbv, v0, vlo, vhi, true);
    std::vector<double> tu, tv;
    boundary(target_, tu, tv);
    const double a = corrected(tu, ulo, uhi), b = corrected(tv, vlo, vhi);
    if (a > 0) olu = a;
    if (b > 0) olv = b;
    rulo = ulo; ruhi = uhi; rvlo = vlo; rvhi = vhi;
    if (pass == 0) {
      // second pass: axes from the moments of the region clipped to the robust ranges
      double n0 = 0, s10 = 0, s01 = 0, s20 = 0, s11 = 0, s02 = 0;
      for (const cv::Point& p : pts) {
        const double pu = (p.x - mx) * ux + (p.y - my) * uy, pv = (p.x - mx) * vx + (p.y - my) * vy;
        if (pu < ulo || pu > uhi || pv < vlo || pv > vhi) continue;
        n0 += 1; s10 += p.x; s01 += p.y; s20 += double(p.x) * p.x; s11 += double(p.x) * p.y; s02 += double(p.y) * p.y;
      }
      if (n0 >= cfg_.min_region_px) {
        const double cx0 = s10 / n0, cy0 = s01 / n0;
        set_axes(n0, s10, s01, s20 - n0 * cx0 * cx0, s11 - n0 * cx0 * cy0, s02 - n0 * cy0 * cy0);
        continue;
      }
    }
  }
  break;
  }
  // inner boundary: first and last non-edge pixel of each row of the region
  cv::Mat inner = cv::Mat::zeros(target_.size(), CV_8U);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* t = target_.ptr<std::uint8_t>(y);
    const std::uint8_t* e = edges_.ptr<std::uint8_t>(y);
    std::uint8_t* o = inner.ptr<std::uint8_t>(y);
    for (int x = 0; x < w;) {
      if (!t[x]) { ++x; continue; }
      int x1 = x;
      while (x1 + 1 < w && t[x1 + 1]) ++x1;  // a run [x, x1] of the region
      int a = x, b = x1;
      while (a <= x1 && e[a]) ++a;
      while (b >= a && e[b]) --b;
      if (a <= b) { o[a] = 1; o[b] = 1; }
      x = x1 + 1;
    }
  }
  bool have_inner = false;
  if (cv::countNonZero(inner) > 0) {
    std::vector<double> tu, tv;
    boundary(inner, tu, tv);
    ilu = corrected(tu, rulo, ruhi);
    ilv = corrected(tv, rvlo, rvhi);
    have_inner = ilu > 0 && ilv > 0;
  }
  double long_px = olu, short_px = olv;
  double band_u = 0.0, band_v = 0.0;
  if (cfg_.subpixel_extents && have_inner) {
    band_u = edge_band(olu, ilu, olv, ilv);
    long_px = olu - 0.5 * band_u;
    band_v = edge_band(olv, ilv, olu, ilu);
    short_px = olv - 0.5 * band_v;
  }
  if (cfg_.slice_widths && have_inner && long_px >= detail::kSliceMinElongation * short_px) {
    // an elongated target: its thickness edge to edge, else slice by slice (the portable backend's)
    const bool cols = std::fabs(ux) >= std::fabs(uy);
    const int n = cols ? w : h, len = cols ? h : w;
    std::vector<float> lo(static_cast<std::size_t>(n), 1e30f), hi(static_cast<std::size_t>(n), -1e30f),
        widths(static_cast<std::size_t>(n));
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* t = target_.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        if (!t[x]) continue;
        const int i = cols ? x : y;
        const float j = static_cast<float>(cols ? y : x);
        lo[i] = std::min(lo[i], j);
        hi[i] = std::max(hi[i], j);
      }
    }
    const auto t2 = static_cast<std::int32_t>(static_cast<double>(m.edge_threshold) * m.edge_threshold);
    const double pk = detail::peak_thickness(lo.data(), hi.data(), n, len, std::atan2(uy, ux), t2, [&](int line, int j) {
      return cols ? detail::grad2_at(f, line, j) : detail::grad2_at(f, j, line);
    }, widths.data());
    double s = pk;
    if (!(pk > 0.0)) {
      double u0 = 1e30;
      for (int y = 0; y < h; ++y) {
        const std::uint8_t* t = target_.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x)
          if (t[x]) u0 = std::min(u0, (x - mx) * ux + (y - my) * uy);
      }
      const int nb = static_cast<int>(std::sqrt(static_cast<double>(w) * w + static_cast<double>(h) * h)) + 8;
      std::vector<float> buf(4u * static_cast<std::size_t>(nb));
      detail::SliceWidths sw(buf.data(), nb, u0 - 0.5);
      for (int y = 0; y < h; ++y) {
        const std::uint8_t* t = target_.ptr<std::uint8_t>(y);
        const std::uint8_t* e = edges_.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x)
          if (t[x]) sw.offer((x - mx) * ux + (y - my) * uy, (x - mx) * vx + (y - my) * vy, e[x] == 0);
      }
      s = sw.thickness();
    }
    if (s > 0.0) short_px = s;
  }
  if (cfg_.face_refinement) {
    const double l = have_face_ ? face_long_extent(face_x0_.data(), face_x1_.data(), h, mx, my, ux, uy, long_px, short_px, band_u)
                                : long_px;
    double s = have_face_ ? face_short_extent(face_x0_.data(), face_x1_.data(), h, mx, my, ux, uy, long_px, short_px, band_v)
                          : short_px;
    if (s == short_px && grouped_) {  // the union of the face's parts (the portable backend's)
      std::vector<std::int16_t> x0(static_cast<std::size_t>(h)), x1(static_cast<std::size_t>(h));
      for (int y = 0; y < h; ++y) { x0[static_cast<std::size_t>(y)] = parts_u_[static_cast<std::size_t>(y)].x0; x1[static_cast<std::size_t>(y)] = parts_u_[static_cast<std::size_t>(y)].x1; }
      s = face_short_extent(x0.data(), x1.data(), h, mx, my, ux, uy, long_px, short_px, band_v);
    }
    short_px = s;
    long_px = l;
  }
  if (short_px > long_px) {  // nearly round and measured the other way: S <= L by definition
    std::swap(short_px, long_px);
    const double tx = ux, ty = uy;
    ux = vx; uy = vy; vx = -tx; vy = -ty;
    if (ux < 0 || (ux == 0 && uy < 0)) { ux = -ux; uy = -uy; vx = -vx; vy = -vy; }
  }
  m.found = true;
  m.reason = Reason::None;
  m.centroid_x = static_cast<float>(mx);
  m.centroid_y = static_cast<float>(my);
  m.long_px = static_cast<float>(long_px);
  m.short_px = static_cast<float>(short_px);
  double angle = std::atan2(uy, ux);
  if (angle <= -kPi / 2) angle += kPi;
  if (angle > kPi / 2) angle -= kPi;
  m.angle_rad = static_cast<float>(angle);
  // a ranger's range: the depth of the target's centroid at it
  const float range_depth_m =
      cfg_.ranger_parallax
          ? range_to_depth(cam_, cfg_.ranger_x_m, cfg_.ranger_y_m, cfg_.ranger_z_m, distance_m, m.centroid_x, m.centroid_y)
          : distance_m;
  // the base on the table overrules a distance far beyond its depth
  const int base_row =
      detail::base_row_of([&](int y) { return cv::countNonZero(target_.row(y)); }, by, by + bh - 1);
  const float depth_m = checked_depth(cam_, cfg_, range_depth_m, base_row, m.truncated, m.distance_from_image);
  const int lowest = std::min(by + bh - 1, base_row + detail::kBaseArcRows);  // not a strip of the table below
  m.distance_m = depth_m;
  m.long_m = extent_to_metres(cam_, m.long_px, static_cast<float>(ux), static_cast<float>(uy), depth_m);
  m.short_m = extent_to_metres(cam_, m.short_px, static_cast<float>(vx), static_cast<float>(vy), depth_m);
  // the outline probe of the depth model, from the mask
  OutlineProbe pr{};
  pr.centre_x = m.centroid_x;
  pr.half_width = 0.5f * m.short_px;
  const float xs[3] = {pr.centre_x, pr.centre_x - 0.7f * pr.half_width, pr.centre_x + 0.7f * pr.half_width};
  float* outs[3] = {&pr.bottom_centre_y, &pr.bottom_left_y, &pr.bottom_right_y};
  for (int k = 0; k < 3; ++k) {
    const int xk = static_cast<int>(std::lround(xs[k]));
    *outs[k] = -1.0f;
    if (xk < 0 || xk >= w) continue;
    for (int y = lowest; y >= 0; --y)
      if (target_.at<std::uint8_t>(y, xk)) { *outs[k] = static_cast<float>(y); break; }
  }
  pr.top_y = by;
  pr.bottom_y = lowest;
  auto width_at = [&](int y) {
    int lo = w, hi = -1;
    const std::uint8_t* row = target_.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) if (row[x]) { lo = std::min(lo, x); hi = std::max(hi, x); }
    return hi >= lo ? static_cast<float>(hi - lo + 1) : 0.0f;
  };
  pr.width_low = width_at(pr.top_y + (85 * (pr.bottom_y - pr.top_y)) / 100);
  pr.width_mid = middle_width(pr.top_y, pr.bottom_y, width_at);
  m.depth_factor = round_object_factor(cam_, cfg_, depth_m, m.short_m, m.angle_rad, m.truncated, pr);
  m.short_m *= m.depth_factor;
  have_target_ = true;
  return m;
  };
  if (bar != nullptr) {
    // the portable backend's measure_bar: the bar's pixels are the target's region
    bar->copyTo(fg_);
    have_face_ = grouped_ = seed_enclosed_ = false;
    label = pick();
    if (label == 0) { m.reason = Reason::NoRegion; return m; }
    return measure_label(label, m);
  }
  const Measurement res = measure_label(label, m);
  if (!(res.found && spot.found && !have_face_ && cfg_.part_grouping)) return res;
  // a faceless spot on a region far from convex: the thin part under the spot (core/src/thin.hpp)
  bool border = false;
  const double solidity =
      spans_solidity(w, h, [&](int x, int y) { return target_.at<std::uint8_t>(y, x) != 0; }, hull_pts_, border);
  if (!(solidity >= 0.0 && solidity < detail::kMergedSolidity)) return res;
  const cv::Mat region = (target_ != 0) / 255;
  const double chord = detail::chord_thickness(m.seed_x, m.seed_y, [&](int x, int y) {
    return x >= 0 && x < w && y >= 0 && y < h && region.at<std::uint8_t>(y, x) != 0;
  });
  if (!detail::thin_chord_ok(chord, w, h)) return res;
  cv::Mat core;
  cv::morphologyEx(region, core, cv::MORPH_OPEN, rect_kernel(detail::thin_part_radius(chord)));
  cv::dilate(core, core, rect_kernel(detail::kThinJunctionPx));
  if (cv::countNonZero(core & region) == 0) return res;
  fg_ = region & (core == 0) / 255;
  const bool was_grouped = grouped_;
  grouped_ = false;  // the parts union holds the core
  const int label2 = pick();
  if (label2 > 0) {
    const Measurement m2 = measure_label(label2, m);
    if (m2.found && detail::thin_part_accepted(chord, m2.short_px, m2.long_px, res.long_px)) return m2;
  }
  grouped_ = was_grouped;
  fg_ = region.clone();
  const int again = pick();
  if (again == 0) { have_target_ = false; Measurement none = m; none.reason = Reason::TooComplex; return none; }
  return measure_label(again, m);
  };
  auto region = [&]() -> Measurement {
  const Measurement first = attempt(threshold, m);
  // the portable backend's retry at the threshold of the face around the spot
  if (spot.found && (!first.found ? (first.reason == Reason::NoRegion || first.reason == Reason::RegionTooSmall)
                                  : is_spot_only(spot, first.long_px))) {
    float face = -1.0f;
    if (cfg_.edge_noise_factor > 0.0f) {
      std::vector<float> samples;
      for_each_local_sample(spot, w, h, [&](int x, int y) { samples.push_back(mag2_.at<float>(y, x)); });
      if (samples.size() >= 16) {
        std::nth_element(samples.begin(), samples.begin() + samples.size() / 4, samples.end());
        face = std::sqrt(samples[samples.size() / 4]);
      }
    }
    float t_prev = threshold;
    bool retried = false;
    for (int k = 0; k < PortableVision::kMaxRetries; ++k) {
      const float t2 = retry_threshold(cfg_, t_prev, face);
      if (!(t2 > 0.0f)) break;
      retried = true;
      Measurement m2 = first;
      m2.found = false;
      m2.reason = Reason::None;
      m2 = attempt(t2, m2);
      if (m2.found && !is_spot_only(spot, m2.long_px)) {
        if (retry_leaked(spot, first, m2, threshold > cfg_.edge_threshold_min)) break;
        return m2;
      }
      t_prev = t2;
    }
    if (retried) {
      if (first.found) return attempt(threshold, m);
      have_target_ = false;
    }
    return first;
  }
  // the portable backend's attempt when texture raised the threshold and the target reaches the
  // frame border
  Measurement kept = first;
  if (spot.found && first.found && first.truncated && threshold > cfg_.edge_threshold_min) {
    Measurement m2 = first;
    m2.found = false;
    m2.reason = Reason::None;
    m2 = attempt(PortableVision::kLeakRetry * threshold, m2);
    if (m2.found && !m2.truncated && m2.area_px < first.area_px && !is_spot_core(spot, m2.long_px)) return m2;
    kept = attempt(threshold, m);
  }
  // the portable backend's attempt when the spot has no face and its region looks like more than
  // one object, or a face too small to be the base of its region
  const bool small_face = have_face_ && detail::face_too_small(seed_area_, kept.area_px);
  if (!spot.found || !kept.found || (have_face_ && !small_face) || !have_target_) return kept;
  if (!detail::looks_several(kept.area_px, kept.short_px, kept.long_px)) return kept;
  Measurement m2 = kept;
  m2.found = false;
  m2.reason = Reason::None;
  m2 = attempt(PortableVision::kFacelessRetry * threshold, m2);
  if (faceless_retry_kept(spot, kept, m2, have_face_, small_face)) return m2;
  return attempt(threshold, m);
  };
  const Measurement res = region();
  if (!(spot.found && cfg_.bar_tracking && cfg_.camera_height_m > 0.0f)) return res;
  // the portable backend's measure_bar (core/src/bar.hpp)
  const int tmax = static_cast<int>(cam_.fy * detail::kBarMaxThickM / distance_m) + 2;
  if (!detail::bar_sought(res.found, res.truncated, res.short_px, res.long_px, tmax)) return res;
  double row = 0.0, band = 0.0;
  detail::base_row_band(cam_.fy, cam_.cy, cfg_.camera_height_m, distance_m, row, band);
  bar_buf_.resize(static_cast<std::size_t>(h) + 3u * static_cast<std::size_t>(w));
  float* top = bar_buf_.data() + h;
  float* bot = top + w;
  detail::Bar b;
  detail::find_bar(w, h, spot.x, spot.y, laser_spot_radius(spot), threshold, cfg_.edge_threshold_min, tmax, row,
                   band, [&](int x, int y) { return detail::grad_y_at(f, x, y); }, bar_buf_.data(), top, bot, bot + w,
                   b);
  if (!detail::bar_replaces(b, res.found, res.truncated, res.short_px, res.long_px, threshold <= cfg_.edge_threshold_min))
    return res;
  cv::Mat bar = cv::Mat::zeros(h, w, CV_8U);
  detail::bar_rows(b, top, bot, w, h, [&](int x, int y0, int y1) {
    for (int y = y0; y <= y1; ++y) bar.at<std::uint8_t>(y, x) = 1;
  });
  const Measurement mb = attempt(threshold, m, &bar);
  if (mb.found) return mb;
  return region();
}

bool OpenCvVision::target_mask(std::uint8_t* out, int width, int height, std::ptrdiff_t stride) const noexcept {
  if (out == nullptr || target_.empty() || target_.cols != width || target_.rows != height) return false;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* s = target_.ptr<std::uint8_t>(y);
    for (int x = 0; x < width; ++x) out[y * stride + x] = (have_target_ && s[x]) ? 1 : 0;
  }
  return have_target_;
}

VisionEngine* make_opencv_vision(const CameraModel& cam, const VisionConfig& cfg) noexcept {
  if (cfg.validate() != Status::Ok) return nullptr;
  return new (std::nothrow) OpenCvVision(cam, cfg);
}

}  // namespace cvs
