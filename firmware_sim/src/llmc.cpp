#include "llmc.hpp"

namespace cvsfw {

namespace {
float clamp(float v, float lo, float hi) noexcept { return v < lo ? lo : (v > hi ? hi : v); }
}  // namespace

void Llmc::init(const LlmcGains& g, float stall_force_n, float spring_open_n, float spring_closed_n,
                float pos_pct) noexcept {
  g_ = g;
  stall_ = stall_force_n;
  spring0_ = spring_open_n;
  spring1_ = spring_closed_n;
  last_pos_ = pos_pct;
  vel_ = 0;
  hold(pos_pct);
}

void Llmc::command_position(float target_pct, float cap_n, Mode mode) noexcept {
  if (mode_ == Mode::Force) i_pos_ = 0;  // start position control without a stale integral
  mode_ = mode;
  target_pct_ = clamp(target_pct, 0.0f, 100.0f);
  cap_n_ = cap_n;
  at_target_ = false;
}

void Llmc::command_force(float target_n) noexcept {
  if (mode_ != Mode::Force) i_force_ = 0;
  mode_ = Mode::Force;
  target_n_ = target_n;
  at_target_ = false;
}

void Llmc::hold(float pos_pct, Mode mode) noexcept {
  // Leaving force control keeps the grip: the cap is at least the force that was commanded.
  if (mode_ == Mode::Force && target_n_ > cap_n_) cap_n_ = target_n_;
  mode_ = mode;
  target_pct_ = clamp(pos_pct, 0.0f, 100.0f);
  i_force_ = 0;
  at_target_ = false;
}

float Llmc::update(float pos, float force, float dt) noexcept {
  // Filtered derivative of the encoder.
  const float raw_vel = (pos - last_pos_) / dt;
  last_pos_ = pos;
  const float a = (g_.vel_filter_hz * dt) / (1.0f + g_.vel_filter_hz * dt);
  vel_ += a * (raw_vel - vel_);

  if (mode_ == Mode::Force) {
    const float e = target_n_ - force;
    const float ff = target_n_ / stall_;
    const float u_unsat = ff + g_.kpf * e + i_force_;
    const float u = clamp(u_unsat, -1.0f, 1.0f);
    // Conditional integration: only while the finger is stalled on something (in free space the
    // force error says nothing about the steady state) and not saturated towards the error.
    const bool stalled = vel_ < g_.stall_vel_pct_s && vel_ > -g_.stall_vel_pct_s;
    if (stalled && !((u_unsat > 1.0f && e > 0) || (u_unsat < -1.0f && e < 0)))
      i_force_ = clamp(i_force_ + g_.kif * e * dt, -g_.if_limit, g_.if_limit);
    at_target_ = (e < g_.force_tolerance_n && e > -g_.force_tolerance_n);
    return u;
  }

  // Position modes (Position, Hold, Safe): PID with spring feed-forward, limited by the force cap.
  const float e = target_pct_ - pos;
  const float ff = (spring0_ + (spring1_ - spring0_) * target_pct_ / 100.0f) / stall_;
  const float u_pid_unsat = ff + g_.kp * e + i_pos_ - g_.kd * vel_;
  const float u_pid = clamp(u_pid_unsat, -1.0f, 1.0f);
  // The force limiter: the duty that would bring the tendon force to the cap.
  const float u_cap = clamp(cap_n_ / stall_ + g_.kpf * (cap_n_ - force), -1.0f, 1.0f);
  const bool limited = u_cap < u_pid;
  const float u = limited ? u_cap : u_pid;
  const bool saturated = (u_pid_unsat > 1.0f && e > 0) || (u_pid_unsat < -1.0f && e < 0);
  const bool near = e < g_.i_band_pct && e > -g_.i_band_pct;
  if (!limited && !saturated && near) i_pos_ = clamp(i_pos_ + g_.ki * e * dt, -g_.i_limit, g_.i_limit);
  else if (limited && i_pos_ > 0) i_pos_ *= 0.99f;  // bleed the integral while force-limited
  // A finger stopped by the force cap (on an object) counts as arrived.
  at_target_ = (e < g_.pos_tolerance_pct && e > -g_.pos_tolerance_pct) ||
               (limited && force > cap_n_ - g_.force_tolerance_n);
  return u;
}

}  // namespace cvsfw
