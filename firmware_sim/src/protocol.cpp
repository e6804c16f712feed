#include "protocol.hpp"

namespace cvsfw {

std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t n, std::uint16_t crc) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    crc = std::uint16_t(crc ^ (std::uint16_t(data[i]) << 8));
    for (int b = 0; b < 8; ++b) crc = (crc & 0x8000) ? std::uint16_t((crc << 1) ^ 0x1021) : std::uint16_t(crc << 1);
  }
  return crc;
}

std::size_t cobs_encode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) noexcept {
  if (cap == 0) return 0;
  std::size_t code_at = 0, o = 1;
  std::uint8_t code = 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (in[i] != 0) {
      if (o >= cap) return 0;
      out[o++] = in[i];
      ++code;
    }
    if (in[i] == 0 || code == 0xFF) {
      out[code_at] = code;
      code = 1;
      code_at = o;
      if (in[i] == 0 || i + 1 < n) {
        if (o >= cap) return 0;
        ++o;
      } else {
        return o;  // block of 254 ended exactly at the end of the input: no trailing code byte
      }
    }
  }
  out[code_at] = code;
  return o;
}

std::size_t cobs_decode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) noexcept {
  std::size_t i = 0, o = 0;
  while (i < n) {
    const std::uint8_t code = in[i++];
    if (code == 0) return kCobsError;
    const std::size_t run = std::size_t(code) - 1;
    if (run > n - i) return kCobsError;  // points past the end
    for (std::size_t k = 0; k < run; ++k) {
      if (in[i] == 0 || o >= cap) return kCobsError;
      out[o++] = in[i++];
    }
    if (code != 0xFF && i < n) {
      if (o >= cap) return kCobsError;
      out[o++] = 0;
    }
  }
  return o;
}

std::size_t encode_frame(std::uint8_t seq, std::uint8_t cmd, const std::uint8_t* payload, std::size_t len,
                         std::uint8_t* out, std::size_t cap, std::uint8_t version) noexcept {
  if (len > kMaxPayload) return 0;
  std::uint8_t body[kMaxBody];
  body[0] = version;
  body[1] = seq;
  body[2] = cmd;
  body[3] = std::uint8_t(len);
  for (std::size_t i = 0; i < len; ++i) body[kHeaderSize + i] = payload[i];
  const std::uint16_t crc = crc16_ccitt_false(body, kHeaderSize + len);
  body[kHeaderSize + len] = std::uint8_t(crc >> 8);
  body[kHeaderSize + len + 1] = std::uint8_t(crc);
  if (cap < 1) return 0;
  const std::size_t m = cobs_encode(body, kHeaderSize + len + kCrcSize, out, cap - 1);
  if (m == 0) return 0;
  out[m] = kDelimiter;
  return m + 1;
}

RxKind FrameParser::push(std::uint8_t byte) noexcept {
  if (byte != kDelimiter) {
    if (n_ < kMaxEncoded) enc_[n_++] = byte;
    else overflow_ = true;
    return RxKind::None;
  }
  const RxKind k = finish();
  n_ = 0;
  overflow_ = false;
  return k;
}

RxKind FrameParser::finish() noexcept {
  if (overflow_) return RxKind::Oversized;
  if (n_ == 0) return RxKind::None;
  const std::size_t m = cobs_decode(enc_, n_, body_, kMaxBody);
  if (m == kCobsError) return RxKind::CobsError;
  if (m < kMinBody) return RxKind::TooShort;
  frame_.version = body_[0];
  frame_.seq = body_[1];
  frame_.cmd = body_[2];
  frame_.len = body_[3];
  frame_.crc = std::uint16_t((body_[m - 2] << 8) | body_[m - 1]);
  frame_.payload = body_ + kHeaderSize;
  if (crc16_ccitt_false(body_, m - kCrcSize) != frame_.crc) return RxKind::BadCrc;
  if (frame_.version != kProtocolVersion) return RxKind::BadVersion;
  if (std::size_t(frame_.len) + kMinBody != m) return RxKind::BadLength;
  return RxKind::Frame;
}

const char* status_name(Status s) noexcept {
  switch (s) {
    case Status::Ok: return "OK";
    case Status::BadCrc: return "BAD_CRC";
    case Status::BadVersion: return "BAD_VERSION";
    case Status::UnknownCommand: return "UNKNOWN_COMMAND";
    case Status::BadLength: return "BAD_LENGTH";
    case Status::OutOfRange: return "OUT_OF_RANGE";
    case Status::FaultLatched: return "FAULT_LATCHED";
  }
  return "?";
}

const char* rx_kind_name(RxKind k) noexcept {
  switch (k) {
    case RxKind::None: return "none";
    case RxKind::Frame: return "frame";
    case RxKind::CobsError: return "cobs_error";
    case RxKind::TooShort: return "too_short";
    case RxKind::Oversized: return "oversized";
    case RxKind::BadCrc: return "bad_crc";
    case RxKind::BadVersion: return "bad_version";
    case RxKind::BadLength: return "bad_length";
  }
  return "?";
}

}  // namespace cvsfw
