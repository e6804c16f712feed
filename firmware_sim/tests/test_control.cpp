// Closed-loop behaviour of the LLMCs on the hand model, in simulated time.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>

#include "sim_util.hpp"

using namespace cvsfw;
using namespace simtest;

namespace {
// Time (s) until every motor is within tol of its target, -1 if not within limit_s.
double settle_time(Hlhc& h, const double* target, double tol, double limit_s) {
  const int n = int(limit_s / h.dt());
  for (int k = 0; k < n; ++k) {
    h.tick();
    bool all = true;
    for (int i = 0; i < kMotors; ++i) all = all && std::fabs(h.plant().true_pos_pct(i) - target[i]) <= tol;
    if (all) return (k + 1) * double(h.dt());
  }
  return -1;
}
}  // namespace

TEST_CASE("position control: a preshape from neutral reaches its targets within tolerance and time") {
  Hlhc h;
  FirmwareConfig cfg;
  cfg.start_pct = 60.0f;
  h.init(cfg);
  const double target[kMotors] = {15, 10, 10, 10, 10, 85};
  auto r = transact(h, 1, Cmd::SetBoth, [] {
    auto v = u16s(0x3F, {15, 10, 10, 10, 10, 85});
    auto f = u16s(0, {30, 30, 30, 30, 30, 40});
    v.insert(v.end(), f.begin() + 1, f.end());
    return v;
  }());
  REQUIRE(r.ok);
  CHECK(r.status() == 0);
  const double t = settle_time(h, target, 2.0, 2.0);
  INFO("settle time " << t);
  CHECK(t > 0.15);  // a real motor cannot jump
  CHECK(t < 1.2);
  // ... and settles there: after another second every motor is within 0.5 %.
  run_s(h, 1.0);
  for (int i = 0; i < kMotors; ++i) CHECK(std::fabs(h.plant().true_pos_pct(i) - target[i]) < 0.5);
  for (int i = 0; i < kMotors; ++i) CHECK(h.llmc(i).at_target());
}

TEST_CASE("position control: a large step overshoots by less than 1 %") {
  Hlhc h;
  h.init(FirmwareConfig{});
  REQUIRE(transact(h, 1, Cmd::SetPositions, u16s(0x3F, {90, 90, 90, 90, 90, 90})).status() == 0);
  double peak = 0;
  for (int k = 0; k < 2000; ++k) {
    h.tick();
    for (int i = 0; i < kMotors; ++i) peak = std::fmax(peak, h.plant().true_pos_pct(i));
  }
  CHECK(peak < 91.0);
  CHECK(peak > 89.0);
}

TEST_CASE("position control: anti-windup keeps a blocked finger from overshooting when released") {
  Hlhc h;
  FirmwareConfig cfg;
  h.init(cfg);
  // An object blocks the index at 30 % with a low force cap; the target is 80 %.
  ObjectParams o;
  o.contact_pct[1] = 30;
  o.stiffness_n_per_pct = 5;
  h.plant().set_object(o);
  auto v = u16s(0x02, {0, 80, 0, 0, 0, 0});
  auto f = u16s(0, {20, 20, 20, 20, 20, 20});
  v.insert(v.end(), f.begin() + 1, f.end());
  REQUIRE(transact(h, 1, Cmd::SetBoth, v).status() == 0);
  run_s(h, 2.0);
  CHECK(h.plant().true_force_n(1) < 28.0 + 4.2);  // capped at 20 % of 140 N
  CHECK(h.plant().true_pos_pct(1) < 35.0);
  // The object goes away: the finger goes to 80 % without a windup overshoot.
  h.plant().remove_object();
  double peak = 0;
  for (int k = 0; k < 2000; ++k) {
    h.tick();
    peak = std::fmax(peak, h.plant().true_pos_pct(1));
  }
  CHECK(peak < 82.0);
  CHECK(std::fabs(h.plant().true_pos_pct(1) - 80.0) < 1.0);
}

TEST_CASE("force control holds the commanded tendon force on an object") {
  Hlhc h;
  FirmwareConfig cfg;
  h.init(cfg);
  ObjectParams o;
  for (int i = 0; i < 5; ++i) o.contact_pct[i] = 40;
  o.stiffness_n_per_pct = 3;
  o.mass_kg = 0.3f;
  h.plant().set_object(o);
  auto v = u16s(0x1F, {40, 40, 40, 40, 40, 0});  // 40 % of 140 N = 56 N
  REQUIRE(transact(h, 1, Cmd::SetForces, v).status() == 0);
  run_s(h, 1.0);
  for (int k = 0; k < 1000; ++k) {
    h.tick();
    if (k % 100 == 0)
      for (int i = 0; i < 5; ++i) CHECK(std::fabs(h.plant().true_force_n(i) - 56.0) < 2.5);
  }
  for (int i = 0; i < 5; ++i) {
    CHECK(h.plant().true_pos_pct(i) > 40.0);  // stopped by the object, not at the end stop
    CHECK(h.plant().true_pos_pct(i) < 70.0);
  }
  CHECK((h.plant().object_flags() & kObjLifted) != 0);
  CHECK((h.plant().object_flags() & kObjDropped) == 0);
}

TEST_CASE("the object slips and drops when the grasp force is too low for its mass") {
  Hlhc h;
  h.init(FirmwareConfig{});
  ObjectParams o;
  o.contact_pct[0] = 40;
  o.contact_pct[1] = 40;
  o.mass_kg = 2.0f;  // 19.6 N weight
  o.friction = 0.5f;
  h.plant().set_object(o);
  // 12 % of 140 N per finger, of which ~9 N go into the springs: far too little to hold 2 kg.
  REQUIRE(transact(h, 1, Cmd::SetForces, u16s(0x03, {12, 12, 0, 0, 0, 0})).status() == 0);
  run_s(h, 2.0);
  CHECK((h.plant().object_flags() & kObjDropped) != 0);
  // After the drop the fingers close freely: far beyond the contact position.
  CHECK(h.plant().true_pos_pct(1) > 60.0);
}
