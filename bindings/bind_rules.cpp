// Rules: the rule table and grasp selection.
#include <nanobind/nanobind.h>

#include <stdexcept>

#include "bind.hpp"
#include "cvs/rules.hpp"

namespace nb = nanobind;

void bind_rules(nb::module_& m) {
  nb::class_<cvs::RuleTable>(m, "RuleTable", "Rule thresholds in metres (see docs/rules.md).")
      .def(
          "__init__",
          [](cvs::RuleTable* t, float palm_width_m, float max_aperture_palmar_m, float max_aperture_lateral_m,
             float max_aperture_pad_m, float large_of_palm, float wide_of_palmar, float palmar_small_of_palmar,
             float palmar_medium_of_palmar, float lateral_small_of_lateral, float lateral_medium_of_lateral,
             float pinch_of_pad, float tripod_small_of_pad) {
            const cvs::HandGeometry h{palm_width_m, max_aperture_palmar_m, max_aperture_lateral_m,
                                      max_aperture_pad_m};
            const cvs::RuleFractions f{large_of_palm,           wide_of_palmar,           palmar_small_of_palmar,
                                       palmar_medium_of_palmar, lateral_small_of_lateral, lateral_medium_of_lateral,
                                       pinch_of_pad,            tripod_small_of_pad};
            const cvs::RuleTable table = cvs::RuleTable::from(h, f);
            if (table.validate() != cvs::Status::Ok)
              throw std::invalid_argument("rule thresholds are not positive or not ordered (see docs/rules.md)");
            new (t) cvs::RuleTable(table);
          },
          nb::kw_only(), nb::arg("palm_width_m"), nb::arg("max_aperture_palmar_m"), nb::arg("max_aperture_lateral_m"),
          nb::arg("max_aperture_pad_m"), nb::arg("large_of_palm"), nb::arg("wide_of_palmar"),
          nb::arg("palmar_small_of_palmar"), nb::arg("palmar_medium_of_palmar"), nb::arg("lateral_small_of_lateral"),
          nb::arg("lateral_medium_of_lateral"), nb::arg("pinch_of_pad"), nb::arg("tripod_small_of_pad"))
      .def_ro("large_long_m", &cvs::RuleTable::large_long_m)
      .def_ro("pinch_long_m", &cvs::RuleTable::pinch_long_m)
      .def_ro("tripod_small_short_m", &cvs::RuleTable::tripod_small_short_m)
      .def_ro("wide_short_m", &cvs::RuleTable::wide_short_m)
      .def_ro("palmar_small_short_m", &cvs::RuleTable::palmar_small_short_m)
      .def_ro("palmar_medium_short_m", &cvs::RuleTable::palmar_medium_short_m)
      .def_ro("lateral_small_short_m", &cvs::RuleTable::lateral_small_short_m)
      .def_ro("lateral_medium_short_m", &cvs::RuleTable::lateral_medium_short_m);

  m.def(
      "select_grasp",
      [](const cvs::RuleTable& t, float short_m, float long_m) {
        return static_cast<int>(cvs::select_grasp(t, short_m, long_m));
      },
      nb::arg("table"), nb::arg("short_m"), nb::arg("long_m"),
      "Index of the selected grasp in (PL, PM, PS, LL, LM, LS, TM, TS, B); 9 for none.");
  m.def("grasp_name", [](int i) { return cvs::grasp_name(static_cast<cvs::Grasp>(i)); }, nb::arg("index"));
}
