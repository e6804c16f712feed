#include <doctest/doctest.h>

#include <vector>

#include "plant.hpp"
#include "protocol.hpp"

using namespace cvsfw;

TEST_CASE("COBS round-trips every length up to two blocks, and never emits a zero") {
  Rng rng(42);
  for (std::size_t n = 0; n <= 600; ++n) {
    std::vector<std::uint8_t> in(n);
    for (auto& b : in) b = std::uint8_t(rng.next() % 4 == 0 ? 0 : rng.next());
    if (n % 3 == 0) for (auto& b : in) b = std::uint8_t(1 + rng.next() % 255);  // long zero-free runs
    std::uint8_t enc[700], dec[700];
    const std::size_t m = cobs_encode(in.data(), n, enc, sizeof enc);
    REQUIRE(m >= n + 1);
    CHECK(m <= n + n / 254 + 1);
    for (std::size_t i = 0; i < m; ++i) REQUIRE(enc[i] != 0);
    const std::size_t k = cobs_decode(enc, m, dec, sizeof dec);
    REQUIRE(k == n);
    CHECK(std::vector<std::uint8_t>(dec, dec + k) == in);
  }
}

TEST_CASE("COBS encode and decode refuse outputs that do not fit") {
  const std::uint8_t in[4] = {1, 2, 3, 4};
  std::uint8_t out[4];
  CHECK(cobs_encode(in, 4, out, 4) == 0);  // needs 5
  const std::uint8_t enc[5] = {5, 1, 2, 3, 4};
  CHECK(cobs_decode(enc, 5, out, 3) == kCobsError);
  CHECK(cobs_decode(enc, 5, out, 4) == 4);
  const std::uint8_t zero_inside[3] = {3, 0, 1};
  CHECK(cobs_decode(zero_inside, 3, out, 4) == kCobsError);
  const std::uint8_t empty[1] = {1};
  CHECK(cobs_decode(empty, 1, out, 4) == 0);
}

TEST_CASE("encode_frame rejects payloads beyond the maximum and small buffers") {
  std::uint8_t payload[kMaxPayload + 1] = {};
  std::uint8_t out[kMaxWire];
  CHECK(encode_frame(1, 1, payload, kMaxPayload + 1, out, sizeof out) == 0);
  CHECK(encode_frame(1, 1, payload, kMaxPayload, out, sizeof out) > 0);
  CHECK(encode_frame(1, 1, payload, kMaxPayload, out, 10) == 0);
}

TEST_CASE("the parser resynchronises after any garbage and then parses the next frame") {
  Rng rng(7);
  std::uint8_t frame[kMaxWire];
  const std::uint8_t payload[3] = {9, 0, 9};
  const std::size_t n = encode_frame(0x42, 0x01, payload, 3, frame, sizeof frame);
  FrameParser p;
  for (int trial = 0; trial < 2000; ++trial) {
    const int len = int(rng.next() % 300);
    for (int i = 0; i < len; ++i) p.push(std::uint8_t(rng.next()));
    p.push(0);  // the delimiter ends whatever came before
    RxKind last = RxKind::None;
    for (std::size_t i = 0; i < n; ++i) last = p.push(frame[i]);
    REQUIRE(last == RxKind::Frame);
    CHECK(p.frame().seq == 0x42);
    CHECK(p.frame().len == 3);
  }
}

TEST_CASE("a frame longer than the maximum is reported once, as oversized") {
  FrameParser p;
  int oversized = 0, other = 0;
  for (int i = 0; i < 5000; ++i)
    if (p.push(0x11) != RxKind::None) ++other;
  const RxKind k = p.push(0);
  if (k == RxKind::Oversized) ++oversized;
  CHECK(oversized == 1);
  CHECK(other == 0);
}
