// Vision: camera, configuration, the engine (portable or opencv backend), measure and estimate.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bind.hpp"
#include "cvs/distance.hpp"
#include "cvs/median.hpp"
#include "cvs/rules.hpp"
#include "cvs/vision.hpp"

namespace nb = nanobind;

namespace {

using Frame = nb::ndarray<const std::uint8_t, nb::shape<-1, -1, 3>, nb::device::cpu>;
using Mask = nb::ndarray<std::uint8_t, nb::shape<-1, -1>, nb::device::cpu>;

cvs::ImageView view_of(const Frame& a) {
  cvs::ImageView v;
  v.data = a.data();
  v.height = static_cast<int>(a.shape(0));
  v.width = static_cast<int>(a.shape(1));
  v.row_stride = static_cast<std::ptrdiff_t>(a.stride(0));  // uint8: element strides are bytes
  v.pixel_stride = static_cast<std::ptrdiff_t>(a.stride(1));
  v.channel_stride = static_cast<std::ptrdiff_t>(a.stride(2));
  return v;
}

constexpr int kMaxFrames = 256;

class Engine {
 public:
  Engine(const cvs::CameraModel& cam, const cvs::VisionConfig& cfg, const std::string& backend, int max_width,
         int max_height, int max_runs)
      : cam_(cam), cfg_(cfg) {
    if (cfg.validate() != cvs::Status::Ok) throw std::invalid_argument("invalid vision configuration");
    if (backend == "portable") {
      if (max_runs <= 0) max_runs = cvs::PortableVision::default_max_runs(max_width, max_height);
      const std::size_t need = cvs::PortableVision::required_bytes(max_width, max_height, max_runs);
      if (need == 0) throw std::invalid_argument("workspace size must be positive");
      arena_.resize(need);
      auto p = std::make_unique<cvs::PortableVision>();
      const cvs::Status s = p->init(cam, cfg, max_width, max_height, max_runs, arena_.data(), arena_.size());
      if (s != cvs::Status::Ok)
        throw std::invalid_argument(std::string("cannot set up the portable backend: ") + cvs::status_name(s));
      workspace_bytes_ = need;
      engine_ = std::move(p);
    } else if (backend == "opencv") {
#if defined(CVS_HAVE_OPENCV)
      engine_.reset(cvs::make_opencv_vision(cam, cfg));
      if (!engine_) throw std::invalid_argument("cannot set up the opencv backend");
#else
      throw std::invalid_argument("this build has no OpenCV backend (built with CVS_WITH_OPENCV=OFF)");
#endif
    } else {
      throw std::invalid_argument("backend must be 'portable' or 'opencv', got '" + backend + "'");
    }
    max_w_ = max_width;
    max_h_ = max_height;
  }

  cvs::Measurement measure(const Frame& frame, float distance_m, std::optional<std::pair<float, float>> aim) {
    const cvs::ImageView v = view_of(frame);
    check_size(v);
    cvs::AimPoint a{};
    const cvs::AimPoint* ap = nullptr;
    if (aim) { a = {aim->first, aim->second}; ap = &a; }
    nb::gil_scoped_release release;
    return engine_->measure(v, distance_m, ap);
  }

  std::pair<cvs::Decision, std::vector<cvs::Measurement>> estimate(const std::vector<Frame>& frames,
                                                                   const std::vector<float>& distances,
                                                                   std::optional<std::pair<float, float>> aim,
                                                                   const cvs::RuleTable& rules, int min_valid) {
    if (frames.size() != distances.size())
      throw std::invalid_argument("frames and distances differ in length");
    if (frames.empty()) throw std::invalid_argument("no frames given");
    if (frames.size() > static_cast<std::size_t>(kMaxFrames))
      throw std::invalid_argument("at most 256 frames per estimate");
    std::vector<cvs::ImageView> views;
    views.reserve(frames.size());
    for (const Frame& f : frames) {
      views.push_back(view_of(f));
      check_size(views.back());
    }
    std::vector<cvs::Measurement> ms(frames.size());
    cvs::Decision d;
    {
      nb::gil_scoped_release release;
      cvs::AimPoint a{};
      const cvs::AimPoint* ap = nullptr;
      if (aim) { a = {aim->first, aim->second}; ap = &a; }
      cvs::MedianFilter<kMaxFrames> median;
      // a frame whose reading is not the target's (an echo from behind it) is measured at the
      // distance the other frames agree on
      cvs::DistanceConsensus dc;
      if (cfg_.distance_consensus)
        dc = cvs::distance_consensus(distances.data(), static_cast<int>(distances.size()), cfg_.distance_min_m,
                                     cfg_.distance_max_m);
      for (std::size_t i = 0; i < views.size(); ++i) {
        const float di = distances[i];
        const bool in_range = di >= cfg_.distance_min_m && di <= cfg_.distance_max_m;
        const float d_use = (dc.ok && in_range && !cvs::agrees_with(dc, di)) ? dc.distance_m : di;
        ms[i] = engine_->measure(views[i], d_use, ap);
        median.offer(ms[i]);
      }
      d = median.decide(rules, min_valid);
    }
    return {d, ms};
  }

  bool target_mask(Mask out) const {
    return engine_->target_mask(out.data(), static_cast<int>(out.shape(1)), static_cast<int>(out.shape(0)),
                                static_cast<std::ptrdiff_t>(out.stride(0)));
  }

  std::string backend() const { return engine_->backend_name(); }
  std::size_t workspace_bytes() const { return workspace_bytes_; }
  int max_width() const { return max_w_; }
  int max_height() const { return max_h_; }

 private:
  void check_size(const cvs::ImageView& v) const {
    if (v.width < 8 || v.height < 8)
      throw std::invalid_argument("frame is " + std::to_string(v.width) + "x" + std::to_string(v.height) +
                                  ", expected at least 8x8 pixels");
    if (v.width > max_w_ || v.height > max_h_)
      throw std::invalid_argument("frame is " + std::to_string(v.width) + "x" + std::to_string(v.height) +
                                  ", larger than the workspace of " + std::to_string(max_w_) + "x" +
                                  std::to_string(max_h_));
  }
  cvs::CameraModel cam_;
  cvs::VisionConfig cfg_;
  std::vector<std::uint8_t> arena_;
  std::unique_ptr<cvs::VisionEngine> engine_;
  std::size_t workspace_bytes_ = 0;
  int max_w_ = 0, max_h_ = 0;
};

}  // namespace

void bind_vision(nb::module_& m) {
  nb::class_<cvs::CameraModel>(m, "CameraModel", "Pinhole intrinsics in pixels.")
      .def(nb::init<>())
      .def_rw("width", &cvs::CameraModel::width)
      .def_rw("height", &cvs::CameraModel::height)
      .def_rw("fx", &cvs::CameraModel::fx)
      .def_rw("fy", &cvs::CameraModel::fy)
      .def_rw("cx", &cvs::CameraModel::cx)
      .def_rw("cy", &cvs::CameraModel::cy);

  nb::class_<cvs::VisionConfig>(m, "VisionConfig", "Vision pipeline parameters (see vision_config.hpp).")
      .def(nb::init<>())
      .def_rw("edge_threshold_min", &cvs::VisionConfig::edge_threshold_min)
      .def_rw("edge_noise_factor", &cvs::VisionConfig::edge_noise_factor)
      .def_rw("close_radius_px", &cvs::VisionConfig::close_radius_px)
      .def_rw("open_radius_px", &cvs::VisionConfig::open_radius_px)
      .def_rw("min_region_px", &cvs::VisionConfig::min_region_px)
      .def_rw("max_region_fraction", &cvs::VisionConfig::max_region_fraction)
      .def_rw("seed_search_radius", &cvs::VisionConfig::seed_search_radius)
      .def_rw("cut_object_max_fraction", &cvs::VisionConfig::cut_object_max_fraction)
      .def_rw("extent_profile_fraction", &cvs::VisionConfig::extent_profile_fraction)
      .def_rw("shadow_rejection", &cvs::VisionConfig::shadow_rejection)
      .def_rw("face_refinement", &cvs::VisionConfig::face_refinement)
      .def_rw("slice_widths", &cvs::VisionConfig::slice_widths)
      .def_rw("bar_tracking", &cvs::VisionConfig::bar_tracking)
      .def_rw("part_grouping", &cvs::VisionConfig::part_grouping)
      .def_rw("part_min_solidity", &cvs::VisionConfig::part_min_solidity)
      .def_rw("distance_consensus", &cvs::VisionConfig::distance_consensus)
      .def_rw("shadow_min_ratio", &cvs::VisionConfig::shadow_min_ratio)
      .def_rw("shadow_max_ratio", &cvs::VisionConfig::shadow_max_ratio)
      .def_rw("shadow_chroma_tolerance", &cvs::VisionConfig::shadow_chroma_tolerance)
      .def_rw("laser_enabled", &cvs::VisionConfig::laser_enabled)
      .def_rw("laser_min_red", &cvs::VisionConfig::laser_min_red)
      .def_rw("laser_min_excess", &cvs::VisionConfig::laser_min_excess)
      .def_rw("laser_max_pixels", &cvs::VisionConfig::laser_max_pixels)
      .def_rw("laser_search_fraction", &cvs::VisionConfig::laser_search_fraction)
      .def_rw("subpixel_extents", &cvs::VisionConfig::subpixel_extents)
      .def_rw("round_depth_correction", &cvs::VisionConfig::round_depth_correction)
      .def_rw("round_sag_fraction", &cvs::VisionConfig::round_sag_fraction)
      .def_rw("distance_min_m", &cvs::VisionConfig::distance_min_m)
      .def_rw("distance_max_m", &cvs::VisionConfig::distance_max_m)
      .def_rw("ranger_parallax", &cvs::VisionConfig::ranger_parallax)
      .def_rw("ranger_x_m", &cvs::VisionConfig::ranger_x_m)
      .def_rw("ranger_y_m", &cvs::VisionConfig::ranger_y_m)
      .def_rw("ranger_z_m", &cvs::VisionConfig::ranger_z_m)
      .def_rw("camera_height_m", &cvs::VisionConfig::camera_height_m)
      .def_rw("base_check_ratio", &cvs::VisionConfig::base_check_ratio)
      .def("is_valid", [](const cvs::VisionConfig& c) { return c.validate() == cvs::Status::Ok; });

  nb::class_<cvs::Measurement>(m, "Measurement", "One frame's measurement (core struct).")
      .def_ro("found", &cvs::Measurement::found)
      .def_prop_ro("reason", [](const cvs::Measurement& x) { return cvs::reason_name(x.reason); })
      .def_ro("short_m", &cvs::Measurement::short_m)
      .def_ro("long_m", &cvs::Measurement::long_m)
      .def_ro("short_px", &cvs::Measurement::short_px)
      .def_ro("long_px", &cvs::Measurement::long_px)
      .def_ro("angle_rad", &cvs::Measurement::angle_rad)
      .def_ro("centroid_x", &cvs::Measurement::centroid_x)
      .def_ro("centroid_y", &cvs::Measurement::centroid_y)
      .def_ro("area_px", &cvs::Measurement::area_px)
      .def_ro("seed_x", &cvs::Measurement::seed_x)
      .def_ro("seed_y", &cvs::Measurement::seed_y)
      .def_prop_ro("seed_source",
                   [](const cvs::Measurement& x) {
                     switch (x.seed_source) {
                       case cvs::SeedSource::Laser: return "laser";
                       case cvs::SeedSource::Aim: return "aim";
                       default: return "centre";
                     }
                   })
      .def_ro("truncated", &cvs::Measurement::truncated)
      .def_ro("distance_m", &cvs::Measurement::distance_m)
      .def_ro("edge_threshold", &cvs::Measurement::edge_threshold)
      .def_ro("depth_factor", &cvs::Measurement::depth_factor)
      .def_ro("distance_from_image", &cvs::Measurement::distance_from_image);

  nb::class_<cvs::Decision>(m, "Decision", "Median decision over N frames (core struct).")
      .def_prop_ro("grasp", [](const cvs::Decision& d) { return static_cast<int>(d.grasp); })
      .def_ro("short_m", &cvs::Decision::short_m)
      .def_ro("long_m", &cvs::Decision::long_m)
      .def_ro("n_valid", &cvs::Decision::n_valid)
      .def_ro("n_frames", &cvs::Decision::n_frames);

  nb::class_<Engine>(m, "Engine", "A vision engine with its workspace, for frames up to max_width x max_height.")
      .def(nb::init<const cvs::CameraModel&, const cvs::VisionConfig&, const std::string&, int, int, int>(),
           nb::arg("camera"), nb::arg("config"), nb::arg("backend") = "portable", nb::arg("max_width"),
           nb::arg("max_height"), nb::arg("max_runs") = 0)
      .def("measure", &Engine::measure, nb::arg("frame"), nb::arg("distance_m"), nb::arg("aim") = nb::none(),
           "Measure one BGR frame (any strides, no copy). Releases the GIL.")
      .def("estimate", &Engine::estimate, nb::arg("frames"), nb::arg("distances"), nb::arg("aim").none(),
           nb::arg("rules"), nb::arg("min_valid"),
           "Measure N frames and take the median of the valid ones. Releases the GIL.")
      .def("target_mask", &Engine::target_mask, nb::arg("out"),
           "Write the last target region into `out` (H x W uint8); False when nothing was found.")
      .def_prop_ro("backend", &Engine::backend)
      .def_prop_ro("workspace_bytes", &Engine::workspace_bytes)
      .def_prop_ro("max_width", &Engine::max_width)
      .def_prop_ro("max_height", &Engine::max_height);

  m.def("required_bytes", &cvs::PortableVision::required_bytes, nb::arg("max_width"), nb::arg("max_height"),
        nb::arg("max_runs"), "Arena bytes the portable backend needs.");
  m.def("default_max_runs", &cvs::PortableVision::default_max_runs, nb::arg("max_width"), nb::arg("max_height"));
  m.def(
      "distance_consensus",
      [](const std::vector<float>& readings, float min_m, float max_m) {
        if (readings.size() > 256) throw std::invalid_argument("at most 256 readings");
        const cvs::DistanceConsensus c =
            cvs::distance_consensus(readings.data(), static_cast<int>(readings.size()), min_m, max_m);
        std::vector<bool> agree(readings.size());
        for (std::size_t i = 0; i < readings.size(); ++i) agree[i] = cvs::agrees_with(c, readings[i]);
        return std::make_tuple(c.ok, c.distance_m, c.n_agree, agree);
      },
      nb::arg("readings"), nb::arg("min_m"), nb::arg("max_m"),
      "The distance most readings agree on (cvs/distance.hpp): (ok, distance_m, n_agree, agrees[i]).");
  m.attr("MEDIAN_MIN_WHOLE") = cvs::MedianFilter<1>::kMinWhole;  // whole frames that outvote those at the border
  m.attr("has_opencv") =
#if defined(CVS_HAVE_OPENCV)
      true;
#else
      false;
#endif
}
