// Low-level motion controller (one per motor), as on the CyberHand's LLMC boards:
// PID position control with a tendon-force limit, or tendon-force control (PI + feed-forward).
// Both integrators have anti-windup (conditional integration and clamping). Fixed-rate,
// allocation-free, noexcept.
#pragma once

#include <cstdint>

namespace cvsfw {

enum class Mode : std::uint8_t { Hold = 0, Position = 1, Force = 2, Safe = 3 };

struct LlmcGains {
  float kp = 0.10f;            // duty per % of position error
  float ki = 0.30f;            // duty per %·s
  float kd = 0.004f;           // duty per %/s (on the measurement)
  float i_limit = 0.2f;        // |integral term| bound
  float i_band_pct = 1.5f;     // integrate only this close to the target (anti-windup)
  float kpf = 0.040f;          // duty per N of force error
  float kif = 0.40f;           // duty per N·s
  float if_limit = 0.2f;
  float stall_vel_pct_s = 4.0f;  // force integrator runs only below this speed
  float vel_filter_hz = 60.0f; // first-order filter of the encoder derivative
  float pos_tolerance_pct = 1.5f;
  float force_tolerance_n = 4.2f;  // 3 % of 140 N
};

class Llmc {
 public:
  void init(const LlmcGains& g, float stall_force_n, float spring_open_n, float spring_closed_n,
            float pos_pct) noexcept;
  // Position mode: go to target_pct; the tendon force never exceeds cap_n.
  void command_position(float target_pct, float cap_n, Mode mode = Mode::Position) noexcept;
  // Force mode: flex until the tendon force equals target_n.
  void command_force(float target_n) noexcept;
  // Hold where the finger is now (stop), keeping the force cap.
  void hold(float pos_pct, Mode mode = Mode::Hold) noexcept;
  void set_cap(float cap_n) noexcept { cap_n_ = cap_n; }
  // One control period: measured position and tendon force in, duty cycle in [-1, 1] out.
  float update(float pos_pct, float force_n, float dt) noexcept;

  Mode mode() const noexcept { return mode_; }
  float target_pct() const noexcept { return target_pct_; }
  float target_force_n() const noexcept { return target_n_; }
  float cap_n() const noexcept { return cap_n_; }
  bool at_target() const noexcept { return at_target_; }
  bool moving() const noexcept { return vel_ > 2.0f || vel_ < -2.0f; }

 private:
  LlmcGains g_{};
  float stall_ = 180, spring0_ = 4, spring1_ = 14;
  Mode mode_ = Mode::Hold;
  float target_pct_ = 0, target_n_ = 0, cap_n_ = 140;
  float i_pos_ = 0, i_force_ = 0, last_pos_ = 0, vel_ = 0;
  bool at_target_ = false;
};

}  // namespace cvsfw
