#include "hlhc.hpp"

namespace cvsfw {

namespace {
constexpr std::size_t kPingMax = 16;
constexpr std::uint16_t kMissing = 0xFFFF;

bool is_motion(Cmd c) noexcept { return c == Cmd::SetPositions || c == Cmd::SetForces || c == Cmd::SetBoth; }
}  // namespace

void Hlhc::init(const FirmwareConfig& cfg) noexcept {
  cfg_ = cfg;
  if (cfg_.control_hz < 100) cfg_.control_hz = 100;
  dt_ = 1.0f / float(cfg_.control_hz);
  parser_.reset();
  plant_.init(cfg_.hand, cfg_.seed, cfg_.start_pct);
  for (int i = 0; i < kMotors; ++i) {
    const MotorParams& m = plant_.motor(i);
    llmc_[i].init(cfg_.gains, m.stall_force_n, m.spring_open_n, m.spring_closed_n, cfg_.start_pct);
    llmc_[i].set_cap(m.max_force_n);
    duty_[i] = 0;
  }
  cnt_ = Counters{};
  fault_ = Fault::None;
  ticks_ = last_rx_tick_ = 0;
  watchdog_ms_ = cfg_.watchdog_ms;
  safe_force_ = cfg_.safe_force;
  overforce_ticks_ = 0;
  stream_hz_ = 0;
  stream_period_ = stream_next_ = 0;
  stream_seq_ = 0;
  cache_valid_ = false;
  cache_n_ = 0;
  tx_head_ = tx_n_ = 0;
}

std::uint32_t Hlhc::uptime_ms() const noexcept {
  return std::uint32_t((std::uint64_t(ticks_) * 1000u) / cfg_.control_hz);
}

bool Hlhc::tx_push(const std::uint8_t* p, std::size_t n) noexcept {
  if (n > kTxCapacity - tx_n_) return false;
  for (std::size_t i = 0; i < n; ++i) tx_[(tx_head_ + tx_n_ + i) % kTxCapacity] = p[i];
  tx_n_ += n;
  return true;
}

std::size_t Hlhc::tx_pop(std::uint8_t* out, std::size_t max) noexcept {
  std::size_t n = max < tx_n_ ? max : tx_n_;
  for (std::size_t i = 0; i < n; ++i) out[i] = tx_[(tx_head_ + i) % kTxCapacity];
  tx_head_ = (tx_head_ + n) % kTxCapacity;
  tx_n_ -= n;
  return n;
}

void Hlhc::reply(std::uint8_t seq, std::uint8_t cmd, Status st, const std::uint8_t* data, std::size_t n,
                 bool cache) noexcept {
  std::uint8_t payload[kMaxPayload];
  payload[0] = std::uint8_t(st);
  if (n > kMaxPayload - 1) n = kMaxPayload - 1;
  for (std::size_t i = 0; i < n; ++i) payload[1 + i] = data[i];
  std::uint8_t wire[kMaxWire];
  const std::size_t m = encode_frame(seq, cmd, payload, n + 1, wire, sizeof wire);
  if (m == 0) return;
  if (cache) {
    for (std::size_t i = 0; i < m; ++i) cache_[i] = wire[i];
    cache_n_ = m;
  }
  tx_push(wire, m);  // a reply that does not fit is lost; the host times out and retries
}

void Hlhc::on_byte(std::uint8_t b) noexcept {
  const RxKind k = parser_.push(b);
  if (k == RxKind::None) return;
  const RxFrame& f = parser_.frame();
  switch (k) {
    case RxKind::Frame:
      ++cnt_.rx_ok;
      last_rx_tick_ = ticks_;
      dispatch(f);
      return;
    case RxKind::BadCrc: {
      ++cnt_.rx_errors;
      ++cnt_.crc_errors;
      const std::uint8_t d[1] = {f.cmd};
      reply(f.seq, kNak, Status::BadCrc, d, 1, false);
      return;
    }
    case RxKind::BadVersion: {
      ++cnt_.rx_errors;
      last_rx_tick_ = ticks_;
      const std::uint8_t d[1] = {kProtocolVersion};
      reply(f.seq, std::uint8_t(f.cmd | kReplyBit), Status::BadVersion, d, 1, false);
      return;
    }
    case RxKind::BadLength:
      ++cnt_.rx_errors;
      last_rx_tick_ = ticks_;
      reply(f.seq, std::uint8_t(f.cmd | kReplyBit), Status::BadLength, nullptr, 0, false);
      return;
    default:  // COBS error, too short, oversized: nothing in it can be trusted, not even seq
      ++cnt_.rx_errors;
      return;
  }
}

void Hlhc::dispatch(const RxFrame& f) noexcept {
  if (cache_valid_ && f.seq == cache_seq_ && f.crc == cache_crc_) {
    // The same frame again: the host did not get our reply and retried. Answer, do not re-apply.
    ++cnt_.duplicates;
    tx_push(cache_, cache_n_);
    return;
  }
  std::uint8_t data[kMaxPayload - 1];
  std::size_t n = 0;
  const Status st = execute(f, data, &n);
  cache_valid_ = true;
  cache_seq_ = f.seq;
  cache_crc_ = f.crc;
  reply(f.seq, std::uint8_t(f.cmd | kReplyBit), st, data, st == Status::Ok ? n : 0, true);
}

Status Hlhc::execute(const RxFrame& f, std::uint8_t* d, std::size_t* n) noexcept {
  const std::uint8_t* p = f.payload;
  const std::size_t len = f.len;
  const Cmd cmd = Cmd(f.cmd);
  auto need = [&](std::size_t want) { return len == want; };
  auto to_n = [&](int i, std::uint16_t v) { return plant_.motor(i).max_force_n * float(v) / float(kFullScale); };

  if (fault_ != Fault::None && is_motion(cmd)) return Status::FaultLatched;

  switch (cmd) {
    case Cmd::Ping:
      if (len > kPingMax) return Status::BadLength;
      for (std::size_t i = 0; i < len; ++i) d[i] = p[i];
      *n = len;
      return Status::Ok;

    case Cmd::GetVersion: {
      if (!need(0)) return Status::BadLength;
      d[0] = kProtocolVersion;
      d[1] = kFwVersionMajor;
      d[2] = kFwVersionMinor;
      d[3] = kFwVersionPatch;
      d[4] = kMotors;
      put_u16(d + 5, cfg_.control_hz);
      d[7] = std::uint8_t(kMaxPayload);
      const char name[8] = {'C', 'V', 'S', '-', 'S', 'I', 'M', 0};
      for (int i = 0; i < 8; ++i) d[8 + i] = std::uint8_t(name[i]);
      *n = 16;
      return Status::Ok;
    }

    case Cmd::SetPositions:
    case Cmd::SetForces:
    case Cmd::SetBoth: {
      const std::size_t want = cmd == Cmd::SetBoth ? 1 + 4 * kMotors : 1 + 2 * kMotors;
      if (!need(want)) return Status::BadLength;
      const std::uint8_t mask = p[0];
      if (mask == 0 || mask > 0x3F) return Status::OutOfRange;
      for (std::size_t i = 1; i < want; i += 2)
        if (get_u16(p + i) > kFullScale) return Status::OutOfRange;
      for (int i = 0; i < kMotors; ++i) {
        if (!(mask & (1u << i))) continue;
        const std::uint16_t a = get_u16(p + 1 + 2 * i);
        if (cmd == Cmd::SetPositions) {
          llmc_[i].command_position(float(a) / 100.0f, llmc_[i].cap_n());
        } else if (cmd == Cmd::SetForces) {
          llmc_[i].command_force(to_n(i, a));
        } else {
          const std::uint16_t fc = get_u16(p + 1 + 2 * kMotors + 2 * i);
          llmc_[i].command_position(float(a) / 100.0f, to_n(i, fc));
        }
      }
      ++cnt_.applied;
      return Status::Ok;
    }

    case Cmd::ReadPositions:
      if (!need(0)) return Status::BadLength;
      for (int i = 0; i < kMotors; ++i) put_u16(d + 2 * i, pos_u16(i));
      *n = 2 * kMotors;
      return Status::Ok;

    case Cmd::ReadForces:
      if (!need(0)) return Status::BadLength;
      for (int i = 0; i < kMotors; ++i) put_u16(d + 2 * i, force_u16(i));
      *n = 2 * kMotors;
      return Status::Ok;

    case Cmd::ReadAll:
      if (!need(0)) return Status::BadLength;
      for (int i = 0; i < kMotors; ++i) {
        put_u16(d + 2 * i, pos_u16(i));
        put_u16(d + 2 * kMotors + 2 * i, force_u16(i));
      }
      *n = 4 * kMotors;
      return Status::Ok;

    case Cmd::ReadStatus: {
      if (!need(0)) return Status::BadLength;
      d[0] = std::uint8_t(fault_);
      d[1] = flags();
      std::uint8_t at = 0;
      for (int i = 0; i < kMotors; ++i) {
        d[2 + i] = std::uint8_t(llmc_[i].mode());
        if (llmc_[i].at_target()) at = std::uint8_t(at | (1u << i));
      }
      d[8] = at;
      d[9] = plant_.contact_mask();
      d[10] = plant_.object_flags();
      put_u32(d + 11, uptime_ms());
      put_u16(d + 15, watchdog_ms_);
      put_u16(d + 17, cnt_.applied);
      put_u16(d + 19, cnt_.rx_ok);
      put_u16(d + 21, cnt_.rx_errors);
      put_u16(d + 23, cnt_.duplicates);
      put_u16(d + 25, safe_force_);
      *n = 27;
      return Status::Ok;
    }

    case Cmd::Stop:
      if (!need(0)) return Status::BadLength;
      for (int i = 0; i < kMotors; ++i)
        if (llmc_[i].mode() != Mode::Safe) llmc_[i].hold(plant_.encoder_pct(i));
      ++cnt_.applied;
      return Status::Ok;

    case Cmd::ClearFault:
      if (!need(0)) return Status::BadLength;
      d[0] = std::uint8_t(fault_);
      *n = 1;
      if (fault_ != Fault::None) {
        fault_ = Fault::None;
        overforce_ticks_ = 0;
        for (int i = 0; i < kMotors; ++i) llmc_[i].hold(plant_.encoder_pct(i));
        last_rx_tick_ = ticks_;
      }
      ++cnt_.applied;
      return Status::Ok;

    case Cmd::SetWatchdog: {
      if (!need(4)) return Status::BadLength;
      const std::uint16_t ms = get_u16(p), sf = get_u16(p + 2);
      if ((ms != 0 && ms < 10) || ms > 60000 || sf > kFullScale) return Status::OutOfRange;
      watchdog_ms_ = ms;
      safe_force_ = sf;
      last_rx_tick_ = ticks_;
      ++cnt_.applied;
      return Status::Ok;
    }

    case Cmd::SetStream: {
      if (!need(2)) return Status::BadLength;
      const std::uint16_t hz = get_u16(p);
      if (hz > 200 || hz > cfg_.control_hz) return Status::OutOfRange;
      stream_hz_ = hz;
      stream_period_ = hz ? (cfg_.control_hz + hz / 2) / hz : 0;
      stream_next_ = ticks_ + 1;
      ++cnt_.applied;
      return Status::Ok;
    }

    case Cmd::SimSetObject: {
      if (len == 0) {
        plant_.remove_object();
        ++cnt_.applied;
        return Status::Ok;
      }
      if (!need(2 * kMotors + 7)) return Status::BadLength;
      ObjectParams o;
      for (int i = 0; i < kMotors; ++i) {
        const std::uint16_t c = get_u16(p + 2 * i);
        if (c != kMissing && c > kFullScale) return Status::OutOfRange;
        o.contact_pct[i] = c == kMissing ? -1.0f : float(c) / 100.0f;
      }
      const std::uint8_t* q = p + 2 * kMotors;
      const std::uint16_t k = get_u16(q), mass_g = get_u16(q + 2), lift_ms = get_u16(q + 5);
      const std::uint8_t mu = q[4];
      if (k == 0 || mu == 0) return Status::OutOfRange;
      o.stiffness_n_per_pct = float(k) / 100.0f;
      o.mass_kg = float(mass_g) / 1000.0f;
      o.friction = float(mu) / 100.0f;
      o.lift_delay_s = float(lift_ms) / 1000.0f;
      plant_.set_object(o);
      ++cnt_.applied;
      return Status::Ok;
    }
  }
  return Status::UnknownCommand;
}

void Hlhc::trip(Fault f) noexcept {
  fault_ = f;
  for (int i = 0; i < kMotors; ++i) {
    const float cap = plant_.motor(i).max_force_n * float(safe_force_) / float(kFullScale);
    llmc_[i].hold(plant_.encoder_pct(i), Mode::Safe);
    llmc_[i].set_cap(llmc_[i].cap_n() < cap ? llmc_[i].cap_n() : cap);
  }
}

void Hlhc::tick() noexcept {
  ++ticks_;
  if (fault_ == Fault::None && watchdog_ms_ != 0 &&
      std::uint64_t(ticks_ - last_rx_tick_) * 1000u >= std::uint64_t(watchdog_ms_) * cfg_.control_hz)
    trip(Fault::Watchdog);

  bool over = false;
  for (int i = 0; i < kMotors; ++i) {
    duty_[i] = llmc_[i].update(plant_.encoder_pct(i), plant_.tendon_force_n(i), dt_);
    if (plant_.tendon_force_n(i) > 1.15f * plant_.motor(i).max_force_n) over = true;
  }
  overforce_ticks_ = over ? overforce_ticks_ + 1 : 0;
  if (fault_ == Fault::None && overforce_ticks_ * 1000u >= 50u * cfg_.control_hz) trip(Fault::OverForce);

  plant_.step(duty_, dt_);

  if (stream_hz_ && ticks_ >= stream_next_) {
    stream_next_ = ticks_ + stream_period_;
    send_telemetry();
  }
}

void Hlhc::send_telemetry() noexcept {
  std::uint8_t d[6 + 4 * kMotors];
  put_u32(d, uptime_ms());
  d[4] = flags();
  d[5] = std::uint8_t(fault_);
  for (int i = 0; i < kMotors; ++i) {
    put_u16(d + 6 + 2 * i, pos_u16(i));
    put_u16(d + 6 + 2 * kMotors + 2 * i, force_u16(i));
  }
  std::uint8_t wire[kMaxWire];
  const std::size_t m = encode_frame(stream_seq_++, kTelemetry, d, sizeof d, wire, sizeof wire);
  // Telemetry leaves room for one reply in the TX ring: a full link drops telemetry, not replies.
  if (m == 0 || kTxCapacity - tx_n_ < m + kMaxWire || !tx_push(wire, m)) ++cnt_.tx_dropped;
}

std::uint16_t Hlhc::pos_u16(int i) const noexcept {
  float v = plant_.encoder_pct(i) * 100.0f + 0.5f;
  if (v < 0) v = 0;
  if (v > float(kFullScale)) v = float(kFullScale);
  return std::uint16_t(v);
}

std::uint16_t Hlhc::force_u16(int i) const noexcept {
  float v = plant_.tendon_force_n(i) / plant_.motor(i).max_force_n * float(kFullScale) + 0.5f;
  if (v < 0) v = 0;
  if (v > 65535.0f) v = 65535.0f;
  return std::uint16_t(v);
}

std::uint8_t Hlhc::flags() const noexcept {
  std::uint8_t f = 0;
  bool moving = false, at = true;
  for (int i = 0; i < kMotors; ++i) {
    moving = moving || llmc_[i].moving();
    at = at && llmc_[i].at_target();
  }
  if (fault_ != Fault::None) f |= kFlagFault;
  if (watchdog_ms_) f |= kFlagWatchdog;
  if (stream_hz_) f |= kFlagStreaming;
  if (moving) f |= kFlagMoving;
  if (at) f |= kFlagAtTarget;
  return f;
}

}  // namespace cvsfw
