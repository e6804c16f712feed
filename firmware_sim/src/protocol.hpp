// Wire protocol of the hand link (docs/protocol.md): constants, CRC-16, COBS and frames.
//
// A frame on the wire is COBS(body) followed by one 0x00 delimiter, where
//   body = version u8 | seq u8 | cmd u8 | len u8 | payload[len] | crc16 (high byte first)
// and the CRC is CRC-16/CCITT-FALSE over version..payload. Multi-byte payload fields are
// little-endian. Everything here works on caller-owned fixed-size buffers; nothing allocates.
#pragma once

#include <cstddef>
#include <cstdint>

namespace cvsfw {

constexpr std::uint8_t kProtocolVersion = 1;
constexpr std::size_t kMaxPayload = 64;
constexpr std::size_t kHeaderSize = 4;
constexpr std::size_t kCrcSize = 2;
constexpr std::size_t kMinBody = kHeaderSize + kCrcSize;                   // 6
constexpr std::size_t kMaxBody = kHeaderSize + kMaxPayload + kCrcSize;     // 70
constexpr std::size_t kMaxEncoded = kMaxBody + (kMaxBody + 253) / 254;     // 71: COBS overhead
constexpr std::size_t kMaxWire = kMaxEncoded + 1;                          // 72 with the delimiter
constexpr std::uint8_t kDelimiter = 0x00;

constexpr int kMotors = 6;  // 0 thumb flexion, 1 index, 2 middle, 3 ring, 4 little, 5 thumb rotation
constexpr std::uint16_t kFullScale = 10000;  // 100.00 % in 0.01 % units

enum class Cmd : std::uint8_t {
  Ping = 0x01,
  GetVersion = 0x02,
  SetPositions = 0x10,
  SetForces = 0x11,
  SetBoth = 0x12,
  ReadPositions = 0x20,
  ReadForces = 0x21,
  ReadStatus = 0x22,
  ReadAll = 0x23,
  Stop = 0x30,
  ClearFault = 0x31,
  SetWatchdog = 0x40,
  SetStream = 0x41,
  SimSetObject = 0x70,  // simulator extension: place / remove the object in the hand
};
constexpr std::uint8_t kReplyBit = 0x80;   // reply cmd = request cmd | 0x80
constexpr std::uint8_t kTelemetry = 0xE0;  // unsolicited stream frame, seq = stream counter
constexpr std::uint8_t kNak = 0xFF;        // reply to a frame whose CRC failed

enum class Status : std::uint8_t {
  Ok = 0x00,
  BadCrc = 0x01,
  BadVersion = 0x02,
  UnknownCommand = 0x03,
  BadLength = 0x04,
  OutOfRange = 0x05,
  FaultLatched = 0x06,
};

enum class Fault : std::uint8_t { None = 0, Watchdog = 1, OverForce = 2 };

// CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, xorout 0; check("123456789") = 0x29B1.
std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0xFFFF) noexcept;

// COBS. cobs_encode returns the output size (always >= 1), or 0 if it would not fit in cap;
// cobs_decode returns the output size (possibly 0), or kCobsError when the input is not valid
// COBS or the output would not fit.
constexpr std::size_t kCobsError = ~std::size_t(0);
std::size_t cobs_encode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) noexcept;
std::size_t cobs_decode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) noexcept;

// Encode one frame with its trailing delimiter into out (>= kMaxWire bytes recommended).
// Returns the wire size, or 0 if the payload is longer than kMaxPayload or out is too small.
std::size_t encode_frame(std::uint8_t seq, std::uint8_t cmd, const std::uint8_t* payload, std::size_t len,
                         std::uint8_t* out, std::size_t cap, std::uint8_t version = kProtocolVersion) noexcept;

// What the byte-at-a-time parser saw when a delimiter closed a frame.
enum class RxKind : std::uint8_t {
  None,        // byte consumed, no frame completed (or an empty frame between two delimiters)
  Frame,       // a CRC-valid frame of this protocol version whose length field matches
  CobsError,   // not valid COBS (a code byte points past the end)
  TooShort,    // decoded body shorter than header + CRC
  Oversized,   // more than kMaxEncoded bytes before a delimiter: discarded up to the next one
  BadCrc,      // CRC mismatch: seq/cmd are the (untrusted) bytes as received
  BadVersion,  // CRC valid, version != kProtocolVersion
  BadLength,   // CRC valid, length field does not match the body size
};

struct RxFrame {
  std::uint8_t version = 0;
  std::uint8_t seq = 0;
  std::uint8_t cmd = 0;
  std::uint8_t len = 0;
  std::uint16_t crc = 0;
  const std::uint8_t* payload = nullptr;  // valid until the next push()
};

// Byte-at-a-time frame parser. It never allocates, never reads past its buffers, and
// resynchronises on every delimiter: whatever happened before a 0x00, the next frame starts fresh.
class FrameParser {
 public:
  RxKind push(std::uint8_t byte) noexcept;
  const RxFrame& frame() const noexcept { return frame_; }
  void reset() noexcept { n_ = 0; overflow_ = false; }

 private:
  RxKind finish() noexcept;
  std::uint8_t enc_[kMaxEncoded] = {};
  std::uint8_t body_[kMaxBody] = {};
  std::size_t n_ = 0;
  bool overflow_ = false;
  RxFrame frame_{};
};

// Little-endian helpers.
inline void put_u16(std::uint8_t* p, std::uint16_t v) noexcept { p[0] = std::uint8_t(v); p[1] = std::uint8_t(v >> 8); }
inline void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = std::uint8_t(v >> (8 * i));
}
inline std::uint16_t get_u16(const std::uint8_t* p) noexcept { return std::uint16_t(p[0] | (p[1] << 8)); }

const char* status_name(Status s) noexcept;
const char* rx_kind_name(RxKind k) noexcept;

}  // namespace cvsfw
