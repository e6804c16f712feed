#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "cvs/median.hpp"
#include "cvs/rules.hpp"

using cvs::Grasp;

namespace {
cvs::RuleTable defaults() { return cvs::RuleTable::from(cvs::HandGeometry{}, cvs::RuleFractions{}); }
}  // namespace

TEST_CASE("the default rules map all 18 objects of Table 2 to their grasps") {
  FILE* f = std::fopen(CVS_TEST_DATA_DIR "/table2_objects.csv", "r");
  REQUIRE(f != nullptr);
  char line[256];
  REQUIRE(std::fgets(line, sizeof line, f) != nullptr);  // header
  int n = 0;
  const cvs::RuleTable t = defaults();
  REQUIRE(t.validate() == cvs::Status::Ok);
  while (std::fgets(line, sizeof line, f)) {
    char grasp[8], object[64];
    float s_cm = 0, l_cm = 0;
    int mass = 0;
    if (std::sscanf(line, "%7[^,],%63[^,],%f,%f,%d", grasp, object, &s_cm, &l_cm, &mass) != 5) continue;
    CAPTURE(object);
    CHECK(std::string(cvs::grasp_name(cvs::select_grasp(t, s_cm / 100.f, l_cm / 100.f))) == grasp);
    ++n;
  }
  std::fclose(f);
  CHECK(n == 18);
}

TEST_CASE("thresholds in metres follow from hand geometry and fractions") {
  const cvs::RuleTable t = defaults();
  CHECK(t.large_long_m == doctest::Approx(0.0801).epsilon(1e-4));
  CHECK(t.wide_short_m == doctest::Approx(0.05));
  CHECK(t.pinch_long_m == doctest::Approx(0.0425));
  CHECK(t.lateral_small_short_m == doctest::Approx(0.0175));
}

TEST_CASE("boundaries: a threshold belongs to the grasp above it") {
  const cvs::RuleTable t = defaults();
  CHECK(cvs::select_grasp(t, t.wide_short_m, 0.20f) == Grasp::PS);
  CHECK(cvs::select_grasp(t, std::nextafter(t.wide_short_m, 0.0f), 0.20f) == Grasp::LL);
  CHECK(cvs::select_grasp(t, 0.01f, t.large_long_m) == Grasp::LS);
  CHECK(cvs::select_grasp(t, 0.01f, std::nextafter(t.large_long_m, 0.0f)) == Grasp::TS);
}

TEST_CASE("invalid sizes select no grasp") {
  const cvs::RuleTable t = defaults();
  CHECK(cvs::select_grasp(t, NAN, 0.1f) == Grasp::None);
  CHECK(cvs::select_grasp(t, 0.02f, INFINITY) == Grasp::None);
  CHECK(cvs::select_grasp(t, -0.01f, 0.1f) == Grasp::None);
  CHECK(cvs::select_grasp(t, 0.0f, 0.1f) == Grasp::None);
}

TEST_CASE("unordered thresholds are rejected") {
  cvs::RuleFractions f;
  f.palmar_small_of_palmar = 0.95f;  // above palmar_medium: PM would be empty
  CHECK(cvs::RuleTable::from(cvs::HandGeometry{}, f).validate() == cvs::Status::InvalidArgument);
  cvs::RuleFractions g;
  g.lateral_medium_of_lateral = 1.2f;  // 0.06 m above the palm threshold of 0.05 m
  CHECK(cvs::RuleTable::from(cvs::HandGeometry{}, g).validate() == cvs::Status::InvalidArgument);
  cvs::HandGeometry h;
  h.palm_width_m = NAN;
  CHECK(cvs::RuleTable::from(h, cvs::RuleFractions{}).validate() == cvs::Status::InvalidArgument);
}

TEST_CASE("grasp names are the contract's") {
  const char* names[] = {"PL", "PM", "PS", "LL", "LM", "LS", "TM", "TS", "B"};
  for (int i = 0; i < cvs::kGraspCount; ++i) CHECK(std::strcmp(cvs::grasp_name(static_cast<Grasp>(i)), names[i]) == 0);
}

TEST_CASE("median filter skips frames where nothing was found") {
  const cvs::RuleTable t = defaults();
  cvs::MedianFilter<10> mf;
  cvs::Measurement m;
  for (int i = 0; i < 10; ++i) {
    m.found = (i % 3) != 0;  // frames 0, 3, 6, 9 invalid
    m.short_m = m.found ? 0.02f + 0.001f * i : 99.0f;
    m.long_m = m.found ? 0.12f : 99.0f;
    mf.offer(m);
  }
  const cvs::Decision d = mf.decide(t, 3);
  CHECK(d.n_frames == 10);
  CHECK(d.n_valid == 6);
  // valid short axes 0.021 0.022 0.024 0.025 0.027 0.028 -> median 0.0245
  CHECK(d.short_m == doctest::Approx(0.0245f));
  CHECK(d.long_m == doctest::Approx(0.12f));
  CHECK(d.grasp == Grasp::LM);
  CHECK(mf.decide(t, 7).grasp == Grasp::None);  // too few valid frames
}

TEST_CASE("median filter leaves out the frames at the border when enough are whole") {
  const cvs::RuleTable t = defaults();
  cvs::Measurement m;
  m.found = true;
  // a rubber 2 x 3 cm in three frames, the cloth it leaked into (16 x 58 cm, at the border) in seven
  auto offer = [&](cvs::MedianFilter<10>& mf, int whole) {
    for (int i = 0; i < 10; ++i) {
      m.truncated = i >= whole;
      m.short_m = m.truncated ? 0.16f : 0.02f;
      m.long_m = m.truncated ? 0.58f : 0.03f;
      mf.offer(m);
    }
  };
  cvs::MedianFilter<10> three;
  offer(three, 3);
  cvs::Decision d = three.decide(t);
  CHECK(d.n_valid == 10);
  CHECK(d.short_m == doctest::Approx(0.02f));
  CHECK(d.long_m == doctest::Approx(0.03f));
  CHECK(d.grasp == Grasp::B);
  // two whole frames do not outvote eight: the median of all ten
  cvs::MedianFilter<10> two;
  offer(two, 2);
  d = two.decide(t);
  CHECK(d.short_m == doctest::Approx(0.16f));
  CHECK(d.grasp == Grasp::PL);
  // every frame at the border (a tall bottle the frame cuts): all of them count
  cvs::MedianFilter<10> none;
  offer(none, 0);
  CHECK(none.decide(t).short_m == doctest::Approx(0.16f));
  // min_valid counts every valid frame, not only the whole ones
  CHECK(three.decide(t, 10).grasp == Grasp::B);
}

TEST_CASE("median filter is a ring: the oldest measurement leaves") {
  const cvs::RuleTable t = defaults();
  cvs::MedianFilter<3> mf;
  cvs::Measurement m;
  m.found = true;
  m.long_m = 0.2f;
  for (float s : {0.01f, 0.01f, 0.01f, 0.06f, 0.06f}) { m.short_m = s; mf.offer(m); }
  const cvs::Decision d = mf.decide(t);
  CHECK(d.n_frames == 3);
  CHECK(d.short_m == doctest::Approx(0.06f));
  CHECK(d.grasp == Grasp::PS);
  mf.reset();
  CHECK(mf.decide(t).n_valid == 0);
  CHECK(mf.decide(t).grasp == Grasp::None);
}
