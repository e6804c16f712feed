// libFuzzer target: arbitrary byte streams into the frame parser and the whole HLHC dispatcher.
// Invariants checked: no crash / UB (ASan+UBSan), the parser's frames are always CRC-valid and
// within bounds, every reply the firmware emits is itself a valid frame, and COBS round-trips.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "hlhc.hpp"
#include "protocol.hpp"

using namespace cvsfw;

namespace {
Hlhc g_hlhc;

void check(bool ok) {
  if (!ok) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // 1. The bare parser.
  FrameParser p;
  for (std::size_t i = 0; i < size; ++i) {
    const RxKind k = p.push(data[i]);
    if (k == RxKind::Frame) {
      const RxFrame& f = p.frame();
      check(f.version == kProtocolVersion);
      check(f.len <= kMaxPayload);
      std::uint8_t body[kMaxBody];
      body[0] = f.version; body[1] = f.seq; body[2] = f.cmd; body[3] = f.len;
      for (std::size_t j = 0; j < f.len; ++j) body[4 + j] = f.payload[j];
      check(crc16_ccitt_false(body, 4 + f.len) == f.crc);
    }
  }
  // 2. COBS round trip of the input as a payload.
  std::uint8_t enc[2 * 4096 + 16], dec[4096];
  if (size <= sizeof dec) {
    const std::size_t m = cobs_encode(data, size, enc, sizeof enc);
    check(m > 0);
    for (std::size_t i = 0; i < m; ++i) check(enc[i] != 0);
    check(cobs_decode(enc, m, dec, sizeof dec) == size);
    for (std::size_t i = 0; i < size; ++i) check(dec[i] == data[i]);
  }
  // 3. The dispatcher: fresh firmware, feed, run a few control ticks, parse all replies.
  g_hlhc.init(FirmwareConfig{});
  for (std::size_t i = 0; i < size; ++i) {
    g_hlhc.on_byte(data[i]);
    if (i % 16 == 0) g_hlhc.tick();
  }
  std::uint8_t out[Hlhc::kTxCapacity];
  const std::size_t n = g_hlhc.tx_pop(out, sizeof out);
  FrameParser rp;
  for (std::size_t i = 0; i < n; ++i) {
    const RxKind k = rp.push(out[i]);
    check(k == RxKind::None || k == RxKind::Frame);
  }
  check(n == 0 || out[n - 1] == 0);
  return 0;
}
