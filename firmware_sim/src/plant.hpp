// Physical model of a CyberHand-like hand: six DC motors driving five under-actuated fingers
// through tendons and Bowden cables, plus a thumb-rotation motor in the palm, and an object
// held in the hand. Units: position in % of tendon travel (0 = open, 100 = fully flexed),
// velocity in %/s, force in N. Every parameter is documented in docs/protocol.md §7.
#pragma once

#include <cstdint>

#include "protocol.hpp"

namespace cvsfw {

struct MotorParams {
  float stall_force_n = 180.0f;       // tendon force at stall and full duty
  float no_load_speed_pct_s = 160.0f; // tendon speed at full duty, no load: open -> closed in ~0.6 s
  float time_constant_s = 0.02f;      // mechanical time constant (sets the effective mass)
  float coulomb_n = 2.0f;             // Bowden cable friction
  float viscous_n_per_pct_s = 0.005f;
  float spring_open_n = 4.0f;         // joint torsion springs, referred to the tendon, at 0 %
  float spring_closed_n = 14.0f;      // ... and at 100 %
  float stop_stiffness_n_per_pct = 150.0f;  // mechanical end stops at 0 % and 100 %
  float max_force_n = 140.0f;         // 100 % of the force scale
  float force_noise_n = 0.15f;        // tendon force sensor noise (1 sigma)
  float encoder_resolution_pct = 0.01f;
};

struct HandParams {
  MotorParams flexor;  // motors 0..4
  MotorParams rotation;  // motor 5: thumb abduction, in the palm, slower, weaker spring
  HandParams() {
    rotation.no_load_speed_pct_s = 90.0f;
    rotation.stall_force_n = 120.0f;
    rotation.spring_open_n = 1.0f;
    rotation.spring_closed_n = 3.0f;
  }
};

// The object between the fingers. Finger i touches it when its position exceeds contact_pct[i]
// (a negative value: finger i misses it); beyond contact the contact force grows with
// stiffness. Once the thumb and at least one finger touch it for lift_delay_s, it is lifted,
// and it slips when friction * total contact force falls below its weight; after slipping for
// slip_to_drop_s it drops out of the hand.
struct ObjectParams {
  float contact_pct[kMotors] = {-1, -1, -1, -1, -1, -1};
  float stiffness_n_per_pct = 2.0f;
  float mass_kg = 0.1f;
  float friction = 0.8f;
  float lift_delay_s = 0.5f;
  float slip_to_drop_s = 0.2f;
};

enum ObjectFlags : std::uint8_t {
  kObjPresent = 1u << 0,
  kObjContact = 1u << 1,
  kObjLifted = 1u << 2,
  kObjSlipping = 1u << 3,
  kObjDropped = 1u << 4,
};

// Small deterministic PRNG (xorshift64*), Gaussian by Box-Muller-free sum of uniforms.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) noexcept : s_(seed ? seed : 0x9E3779B97F4A7C15ull) {}
  std::uint64_t next() noexcept {
    s_ ^= s_ >> 12; s_ ^= s_ << 25; s_ ^= s_ >> 27;
    return s_ * 2685821657736338717ull;
  }
  float uniform() noexcept { return float(next() >> 40) * (1.0f / 16777216.0f); }
  float gauss() noexcept {  // Irwin-Hall approximation, unit variance
    float s = 0; for (int i = 0; i < 12; ++i) s += uniform();
    return s - 6.0f;
  }
 private:
  std::uint64_t s_;
};

class Plant {
 public:
  void init(const HandParams& p, std::uint64_t seed, float start_pct) noexcept;
  void set_object(const ObjectParams& o) noexcept;
  void remove_object() noexcept;
  // Advance by dt with the motors' duty cycles u[i] in [-1, 1].
  void step(const float* duty, float dt) noexcept;

  // Sensors (with noise and quantisation), as the LLMCs see them.
  float encoder_pct(int i) const noexcept { return pos_meas_[i]; }
  float tendon_force_n(int i) const noexcept { return force_meas_[i]; }
  // True state, for tests and telemetry of the simulator itself.
  float true_pos_pct(int i) const noexcept { return x_[i]; }
  float true_force_n(int i) const noexcept { return f_[i]; }
  float contact_force_n(int i) const noexcept { return fc_[i]; }
  std::uint8_t contact_mask() const noexcept;
  std::uint8_t object_flags() const noexcept { return obj_flags_; }
  const MotorParams& motor(int i) const noexcept { return i == kMotors - 1 ? p_.rotation : p_.flexor; }
  const ObjectParams& object() const noexcept { return obj_; }

 private:
  float load_force(int i, float x, float* contact) const noexcept;
  HandParams p_{};
  ObjectParams obj_{};
  Rng rng_{1};
  float x_[kMotors] = {}, v_[kMotors] = {}, f_[kMotors] = {}, fc_[kMotors] = {};
  float pos_meas_[kMotors] = {}, force_meas_[kMotors] = {};
  std::uint8_t obj_flags_ = 0;
  float grasp_time_s_ = 0, slip_time_s_ = 0;
};

}  // namespace cvsfw
