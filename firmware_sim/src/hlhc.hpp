// High-level hand controller (HLHC): the firmware's main object. It owns the frame parser,
// the command dispatcher, the six LLMCs, the link watchdog, telemetry streaming, the reply
// cache that makes retried commands safe, and (in the simulator) the plant they drive.
// All state is fixed-size members: construct once at start-up, then nothing allocates.
#pragma once

#include <cstddef>
#include <cstdint>

#include "llmc.hpp"
#include "plant.hpp"
#include "protocol.hpp"

namespace cvsfw {

constexpr std::uint8_t kFwVersionMajor = 0, kFwVersionMinor = 1, kFwVersionPatch = 0;

struct FirmwareConfig {
  HandParams hand{};
  LlmcGains gains{};
  std::uint16_t control_hz = 1000;
  std::uint64_t seed = 1;
  float start_pct = 0.0f;          // power-up posture: springs hold the hand open
  std::uint16_t watchdog_ms = 0;   // 0 = disabled until the host enables it
  std::uint16_t safe_force = 2000; // force cap in the safe state, 0.01 % of full scale
};

struct Counters {
  std::uint16_t rx_ok = 0;       // CRC-valid frames
  std::uint16_t rx_errors = 0;   // COBS errors, short, oversized, bad CRC, bad version/length
  std::uint16_t crc_errors = 0;
  std::uint16_t applied = 0;     // state-changing commands executed
  std::uint16_t duplicates = 0;  // retried frames answered from the reply cache
  std::uint16_t tx_dropped = 0;  // telemetry frames dropped because the TX buffer was full
};

enum StatusFlags : std::uint8_t {
  kFlagFault = 1u << 0,
  kFlagWatchdog = 1u << 1,
  kFlagStreaming = 1u << 2,
  kFlagMoving = 1u << 3,
  kFlagAtTarget = 1u << 4,
};

class Hlhc {
 public:
  static constexpr std::size_t kTxCapacity = 1024;

  void init(const FirmwareConfig& cfg) noexcept;
  void on_byte(std::uint8_t b) noexcept;  // one received byte (UART RX)
  void tick() noexcept;                   // one control period: watchdog, LLMCs, plant, streaming
  std::size_t tx_size() const noexcept { return tx_n_; }
  std::size_t tx_pop(std::uint8_t* out, std::size_t max) noexcept;

  const Plant& plant() const noexcept { return plant_; }
  Plant& plant() noexcept { return plant_; }
  const Llmc& llmc(int i) const noexcept { return llmc_[i]; }
  const Counters& counters() const noexcept { return cnt_; }
  Fault fault() const noexcept { return fault_; }
  std::uint32_t ticks() const noexcept { return ticks_; }
  std::uint32_t uptime_ms() const noexcept;
  float dt() const noexcept { return dt_; }

 private:
  void dispatch(const RxFrame& f) noexcept;
  Status execute(const RxFrame& f, std::uint8_t* data, std::size_t* n) noexcept;
  void reply(std::uint8_t seq, std::uint8_t cmd, Status st, const std::uint8_t* data, std::size_t n,
             bool cache) noexcept;
  bool tx_push(const std::uint8_t* p, std::size_t n) noexcept;
  void trip(Fault f) noexcept;
  void send_telemetry() noexcept;
  std::uint16_t pos_u16(int i) const noexcept;
  std::uint16_t force_u16(int i) const noexcept;
  std::uint8_t flags() const noexcept;

  FirmwareConfig cfg_{};
  float dt_ = 0.001f;
  FrameParser parser_{};
  Plant plant_{};
  Llmc llmc_[kMotors]{};
  float duty_[kMotors] = {};
  Counters cnt_{};
  Fault fault_ = Fault::None;
  std::uint32_t ticks_ = 0;
  std::uint32_t last_rx_tick_ = 0;
  std::uint16_t watchdog_ms_ = 0;
  std::uint16_t safe_force_ = 2000;
  std::uint32_t overforce_ticks_ = 0;
  std::uint16_t stream_hz_ = 0;
  std::uint32_t stream_period_ = 0, stream_next_ = 0;
  std::uint8_t stream_seq_ = 0;
  // Reply cache: the last dispatched frame's seq and CRC and the reply sent for it.
  bool cache_valid_ = false;
  std::uint8_t cache_seq_ = 0;
  std::uint16_t cache_crc_ = 0;
  std::uint8_t cache_[kMaxWire] = {};
  std::size_t cache_n_ = 0;
  // TX ring buffer.
  std::uint8_t tx_[kTxCapacity] = {};
  std::size_t tx_head_ = 0, tx_n_ = 0;
};

}  // namespace cvsfw
