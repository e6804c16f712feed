#include "plant.hpp"

#include <cmath>

namespace cvsfw {

namespace {
constexpr float kGravity = 9.81f;
constexpr int kSubsteps = 4;  // 4 x 0.25 ms per 1 ms control period: stable with the stiff end stops
}  // namespace

void Plant::init(const HandParams& p, std::uint64_t seed, float start_pct) noexcept {
  p_ = p;
  rng_ = Rng(seed);
  for (int i = 0; i < kMotors; ++i) {
    x_[i] = start_pct;
    v_[i] = 0;
    f_[i] = load_force(i, x_[i], &fc_[i]);
    pos_meas_[i] = x_[i];
    force_meas_[i] = f_[i];
  }
  remove_object();
}

void Plant::set_object(const ObjectParams& o) noexcept {
  obj_ = o;
  obj_flags_ = kObjPresent;
  grasp_time_s_ = slip_time_s_ = 0;
}

void Plant::remove_object() noexcept {
  obj_ = ObjectParams{};
  obj_flags_ = 0;
  grasp_time_s_ = slip_time_s_ = 0;
}

// Force the tendon must carry to hold the finger at x (springs, object, end stops); the part
// due to the object is returned in *contact. The open end stop unloads the tendon.
float Plant::load_force(int i, float x, float* contact) const noexcept {
  const MotorParams& m = motor(i);
  float f = m.spring_open_n + (m.spring_closed_n - m.spring_open_n) * (x / 100.0f);
  float c = 0;
  const bool present = (obj_flags_ & kObjPresent) && !(obj_flags_ & kObjDropped);
  if (present && obj_.contact_pct[i] >= 0 && x > obj_.contact_pct[i])
    c = obj_.stiffness_n_per_pct * (x - obj_.contact_pct[i]);
  f += c;
  if (x > 100.0f) f += m.stop_stiffness_n_per_pct * (x - 100.0f);
  if (x < 0.0f) f -= m.stop_stiffness_n_per_pct * (-x);
  *contact = c;
  return f;
}

void Plant::step(const float* duty, float dt) noexcept {
  const float h = dt / kSubsteps;
  for (int i = 0; i < kMotors; ++i) {
    const MotorParams& m = motor(i);
    const float mass = m.time_constant_s * m.stall_force_n / m.no_load_speed_pct_s;  // N s^2 / %
    float u = duty[i];
    if (!(u >= -1.0f)) u = -1.0f;  // also catches NaN
    if (u > 1.0f) u = 1.0f;
    for (int s = 0; s < kSubsteps; ++s) {
      float c;
      const float load = load_force(i, x_[i], &c);
      const float drive = m.stall_force_n * u - (m.stall_force_n / m.no_load_speed_pct_s) * v_[i];
      float net = drive - load - m.viscous_n_per_pct_s * v_[i];
      // Coulomb friction with stiction: a finger at rest stays at rest until net force exceeds it.
      if (std::fabs(v_[i]) < 1e-3f && std::fabs(net) <= m.coulomb_n) {
        v_[i] = 0;
        continue;
      }
      net -= (v_[i] > 0 ? m.coulomb_n : (v_[i] < 0 ? -m.coulomb_n : (net > 0 ? m.coulomb_n : -m.coulomb_n)));
      const float v_new = v_[i] + h * net / mass;
      // Friction may stop the motion but never reverse it within a substep.
      v_[i] = (v_[i] != 0 && (v_new > 0) != (v_[i] > 0)) ? 0.0f : v_new;
      x_[i] += h * v_[i];
    }
    float c;
    const float load = load_force(i, x_[i], &c);
    f_[i] = load > 0 ? load : 0;  // a tendon only pulls
    fc_[i] = c;
    // Sensors: quantised encoder, noisy force sensor.
    const float q = m.encoder_resolution_pct;
    pos_meas_[i] = std::floor(x_[i] / q + 0.5f) * q;
    const float fm = f_[i] + m.force_noise_n * rng_.gauss();
    force_meas_[i] = fm > 0 ? fm : 0;
  }

  // Object: lifting and slip.
  if ((obj_flags_ & kObjPresent) && !(obj_flags_ & kObjDropped)) {
    const std::uint8_t cm = contact_mask();
    const bool thumb = cm & 1u;
    const bool finger = cm & 0x1Eu;
    if (cm) obj_flags_ |= kObjContact; else obj_flags_ &= std::uint8_t(~kObjContact);
    if (thumb && finger) {
      grasp_time_s_ += dt;
      if (grasp_time_s_ >= obj_.lift_delay_s) obj_flags_ |= kObjLifted;
    } else if (!(obj_flags_ & kObjLifted)) {
      grasp_time_s_ = 0;
    }
    if (obj_flags_ & kObjLifted) {
      float normal = 0;
      for (int i = 0; i < kMotors - 1; ++i) normal += fc_[i];
      const bool held = thumb && finger && obj_.friction * normal >= obj_.mass_kg * kGravity;
      if (held) {
        obj_flags_ &= std::uint8_t(~kObjSlipping);
        slip_time_s_ = 0;
      } else {
        obj_flags_ |= kObjSlipping;
        slip_time_s_ += dt;
        if (slip_time_s_ >= obj_.slip_to_drop_s) {
          obj_flags_ = std::uint8_t((obj_flags_ | kObjDropped) & ~(kObjContact | kObjSlipping | kObjLifted));
        }
      }
    }
  }
}

std::uint8_t Plant::contact_mask() const noexcept {
  std::uint8_t m = 0;
  for (int i = 0; i < kMotors; ++i)
    if (fc_[i] > 0) m = std::uint8_t(m | (1u << i));
  return m;
}

}  // namespace cvsfw
