// EMG: the two-channel MAV/threshold decoder, fed whole blocks of samples per call.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include "bind.hpp"
#include "cvs/emg.hpp"

namespace nb = nanobind;

namespace {

template <class T>
using Block = nb::ndarray<const T, nb::shape<-1, 2>, nb::device::cpu>;
using Codes = nb::ndarray<nb::numpy, std::uint8_t, nb::shape<-1>>;
using Mavs = nb::ndarray<nb::numpy, float, nb::shape<-1, 2>>;
using CodesOut = nb::ndarray<std::uint8_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>;

void check_status(cvs::Status s, const char* what) {
  if (s != cvs::Status::Ok) throw std::invalid_argument(std::string(what) + ": " + cvs::status_name(s));
}

class PyEmgDecoder {
 public:
  PyEmgDecoder(int window_samples, int hop_samples, float full_scale, float flexor_on, float flexor_off,
               float extensor_on, float extensor_off, int min_on_samples, int min_off_samples, float dc_alpha) {
    cvs::EmgConfig c;
    c.mav.window_samples = window_samples;
    c.mav.hop_samples = hop_samples;
    c.mav.full_scale = full_scale;
    c.dc_alpha = dc_alpha;
    const float on[2] = {flexor_on, extensor_on};
    const float off[2] = {flexor_off, extensor_off};
    const char* names[2] = {"flexor", "extensor"};
    if (c.mav.validate() != cvs::Status::Ok)
      throw std::invalid_argument("window_samples must be in [1, " + std::to_string(cvs::kMavMaxWindow) +
                                  "], hop_samples in [1, window_samples], full_scale positive; got window " +
                                  std::to_string(window_samples) + ", hop " + std::to_string(hop_samples));
    for (int i = 0; i < 2; ++i) {
      c.threshold[i].on = on[i];
      c.threshold[i].off = off[i];
      c.threshold[i].min_on_samples = min_on_samples;
      c.threshold[i].min_off_samples = min_off_samples;
      if (c.threshold[i].validate() != cvs::Status::Ok)
        throw std::invalid_argument(std::string(names[i]) + " threshold: need 0 < off <= on and durations >= 0, got on " +
                                    std::to_string(on[i]) + ", off " + std::to_string(off[i]));
    }
    if (!(dc_alpha >= 0.0f && dc_alpha < 1.0f))
      throw std::invalid_argument("dc_alpha must be in [0, 1), got " + std::to_string(dc_alpha));
    check_status(dec_.init(c), "EmgDecoder");
  }

  template <class T>
  std::pair<Codes, nb::object> process(const Block<T>& x, bool with_mav) {
    const std::size_t n = x.shape(0);
    auto* codes = new std::uint8_t[n > 0 ? n : 1];
    nb::capsule own_codes(codes, [](void* p) noexcept { delete[] static_cast<std::uint8_t*>(p); });
    float* mav = nullptr;
    nb::capsule own_mav;
    if (with_mav) {
      mav = new float[n > 0 ? 2 * n : 2];
      own_mav = nb::capsule(mav, [](void* p) noexcept { delete[] static_cast<float*>(p); });
    }
    const long bad = run(x, codes, mav);
    if (bad >= 0)
      throw std::invalid_argument("samples[" + std::to_string(bad) +
                                  "] is not finite (NaN or infinity); processed up to there");
    Codes c(codes, {n}, own_codes);
    nb::object m = nb::none();
    if (with_mav) m = nb::cast(Mavs(mav, {n, 2}, own_mav));
    return {c, m};
  }

  template <class T>
  void process_into(const Block<T>& x, CodesOut& out) {
    if (out.shape(0) != x.shape(0))
      throw std::invalid_argument("out must have one code per sample: " + std::to_string(x.shape(0)) +
                                  " samples, out has " + std::to_string(out.shape(0)));
    const long bad = run(x, out.data(), nullptr);
    if (bad >= 0) throw std::invalid_argument("samples[" + std::to_string(bad) + "] is not finite");
  }

  cvs::EmgDecoder dec_;

 private:
  // returns the index of the first non-finite sample, or -1
  template <class T>
  long run(const Block<T>& x, std::uint8_t* codes, float* mav) {
    const T* p = x.data();
    const long n = static_cast<long>(x.shape(0));
    const std::int64_t s0 = x.stride(0), s1 = x.stride(1);
    nb::gil_scoped_release release;
    for (long i = 0; i < n; ++i) {
      const T* row = p + i * s0;
      const cvs::Status s = dec_.push(static_cast<float>(row[0]), static_cast<float>(row[s1]), &codes[i]);
      if (s != cvs::Status::Ok) return i;
      if (mav) {
        mav[2 * i] = dec_.mav(cvs::EmgChannel::Flexor);
        mav[2 * i + 1] = dec_.mav(cvs::EmgChannel::Extensor);
      }
    }
    return -1;
  }
};

}  // namespace

void bind_emg(nb::module_& m) {
  m.attr("EMG_MAX_WINDOW") = cvs::kMavMaxWindow;
  m.attr("CODE_FLEXOR") = cvs::kCodeFlexor;
  m.attr("CODE_EXTENSOR") = cvs::kCodeExtensor;

  nb::class_<PyEmgDecoder>(m, "EmgDecoder",
                           "Two-channel MAV -> threshold -> 2-bit code (bit 0 flexor, bit 1 extensor).")
      .def(nb::init<int, int, float, float, float, float, float, int, int, float>(), nb::kw_only(),
           nb::arg("window_samples") = 200, nb::arg("hop_samples") = 1, nb::arg("full_scale") = 10.0f,
           nb::arg("flexor_on") = 0.10f, nb::arg("flexor_off") = 0.07f, nb::arg("extensor_on") = 0.10f,
           nb::arg("extensor_off") = 0.07f, nb::arg("min_on_samples") = 20, nb::arg("min_off_samples") = 100,
           nb::arg("dc_alpha") = 0.0f)
      .def("process", &PyEmgDecoder::process<float>, nb::arg("samples"), nb::arg("with_mav") = false,
           "samples: (n, 2) float32/float64, columns flexor, extensor, any strides (no copy). Returns "
           "(codes uint8 (n,), mav float32 (n, 2) or None).")
      .def("process", &PyEmgDecoder::process<double>, nb::arg("samples"), nb::arg("with_mav") = false)
      .def("process_into", &PyEmgDecoder::process_into<float>, nb::arg("samples"), nb::arg("out"),
           "Like process() but writes the codes into a preallocated uint8 array.")
      .def("process_into", &PyEmgDecoder::process_into<double>, nb::arg("samples"), nb::arg("out"))
      .def("reset", [](PyEmgDecoder& d) { d.dec_.reset(); })
      .def_prop_ro("code", [](const PyEmgDecoder& d) { return d.dec_.code(); })
      .def_prop_ro("samples", [](const PyEmgDecoder& d) { return d.dec_.samples(); })
      .def_prop_ro("mav", [](const PyEmgDecoder& d) {
        return std::make_pair(d.dec_.mav(cvs::EmgChannel::Flexor), d.dec_.mav(cvs::EmgChannel::Extensor));
      })
      .def_prop_ro("levels", [](PyEmgDecoder& d) {
        const auto& f = d.dec_.threshold(cvs::EmgChannel::Flexor).config();
        const auto& e = d.dec_.threshold(cvs::EmgChannel::Extensor).config();
        return std::make_pair(std::make_pair(f.on, f.off), std::make_pair(e.on, e.off));
      }, "((flexor_on, flexor_off), (extensor_on, extensor_off))")
      .def(
          "set_levels",
          [](PyEmgDecoder& d, int channel, float on, float off) {
            if (channel != 0 && channel != 1)
              throw std::invalid_argument("channel must be 0 (flexor) or 1 (extensor), got " +
                                          std::to_string(channel));
            if (d.dec_.threshold(static_cast<cvs::EmgChannel>(channel)).set_levels(on, off) != cvs::Status::Ok)
              throw std::invalid_argument("need 0 < off <= on, got on " + std::to_string(on) + ", off " +
                                          std::to_string(off));
          },
          nb::arg("channel"), nb::arg("on"), nb::arg("off"));
}
