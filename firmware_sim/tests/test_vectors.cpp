// The firmware end against the shared protocol vectors (tests/data/hand_protocol_vectors.json),
// which the Python host codec is checked against too.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "hlhc.hpp"
#include "json_mini.hpp"
#include "protocol.hpp"

using namespace cvsfw;
using jsonmini::hex;

namespace {
const jsonmini::Value& vectors() {
  static const jsonmini::Value v = jsonmini::load(std::string(CVS_TEST_DATA_DIR) + "/hand_protocol_vectors.json");
  return v;
}

std::vector<std::string> parse_events(const std::vector<std::uint8_t>& wire) {
  FrameParser p;
  std::vector<std::string> ev;
  for (auto b : wire) {
    const RxKind k = p.push(b);
    if (k != RxKind::None) ev.push_back(rx_kind_name(k));
  }
  return ev;
}
}  // namespace

TEST_CASE("vectors: CRC-16/CCITT-FALSE catalogue values") {
  const auto& crc = vectors()["crc"];
  CHECK(crc["name"].s == "CRC-16/CCITT-FALSE");
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  CHECK(crc16_ccitt_false(check, sizeof check) == 0x29B1);
  CHECK(crc["check"].as_int() == 0x29B1);
  for (const auto& c : crc["cases"].a) {
    const std::string& s = c["data_ascii"].s;
    INFO(s);
    CHECK(crc16_ccitt_false(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()) == c["crc"].as_int());
  }
}

TEST_CASE("vectors: COBS encodes and decodes the published examples") {
  for (const auto& c : vectors()["cobs"].a) {
    const auto dec = hex(c["decoded"].s), enc = hex(c["encoded"].s);
    INFO(c["decoded"].s);
    std::uint8_t out[600];
    const std::size_t n = cobs_encode(dec.data(), dec.size(), out, sizeof out);
    REQUIRE(n == enc.size());
    CHECK(std::vector<std::uint8_t>(out, out + n) == enc);
    const std::size_t m = cobs_decode(enc.data(), enc.size(), out, sizeof out);
    CHECK(std::vector<std::uint8_t>(out, out + m) == dec);
  }
}

TEST_CASE("vectors: valid frames encode to the same bytes and parse to the same fields") {
  for (const auto& f : vectors()["valid_frames"].a) {
    INFO(f["description"].s);
    const auto payload = hex(f["payload"].s), wire = hex(f["wire"].s);
    std::uint8_t out[kMaxWire];
    const std::size_t n = encode_frame(std::uint8_t(f["seq"].as_int()), std::uint8_t(f["cmd"].as_int()),
                                       payload.data(), payload.size(), out, sizeof out);
    CHECK(std::vector<std::uint8_t>(out, out + n) == wire);
    FrameParser p;
    RxKind last = RxKind::None;
    for (auto b : wire) last = p.push(b);
    REQUIRE(last == RxKind::Frame);
    CHECK(p.frame().seq == f["seq"].as_int());
    CHECK(p.frame().cmd == f["cmd"].as_int());
    CHECK(std::vector<std::uint8_t>(p.frame().payload, p.frame().payload + p.frame().len) == payload);
  }
}

TEST_CASE("vectors: invalid frames are classified as the vectors say") {
  for (const auto& f : vectors()["invalid_frames"].a) {
    INFO(f["description"].s);
    const auto ev = parse_events(hex(f["wire"].s));
    REQUIRE(ev.size() == 1);
    CHECK(ev[0] == f["error"].s);
  }
}

TEST_CASE("vectors: byte streams yield the listed events in order") {
  for (const auto& s : vectors()["streams"].a) {
    INFO(s["description"].s);
    std::vector<std::string> want;
    for (const auto& e : s["events"].a) want.push_back(e.s);
    CHECK(parse_events(hex(s["wire"].s)) == want);
  }
}

TEST_CASE("vectors: the HLHC answers each request byte for byte") {
  for (const auto& e : vectors()["exchanges"].a) {
    INFO(e["description"].s);
    Hlhc h;
    h.init(FirmwareConfig{});
    for (auto b : hex(e["request"].s)) h.on_byte(b);
    std::uint8_t out[Hlhc::kTxCapacity];
    const std::size_t n = h.tx_pop(out, sizeof out);
    CHECK(std::vector<std::uint8_t>(out, out + n) == hex(e["reply"].s));
    CHECK(h.counters().applied == 0);  // none of these requests may change anything
  }
}
