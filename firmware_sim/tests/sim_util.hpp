// Helpers for driving the HLHC in-process: send a command frame, collect its reply, run time.
#pragma once

#include <cstdint>
#include <vector>

#include "hlhc.hpp"
#include "protocol.hpp"

namespace simtest {

struct Reply {
  bool ok = false;  // a frame came back
  cvsfw::RxFrame frame{};
  std::vector<std::uint8_t> payload;
  std::uint8_t status() const { return payload.empty() ? 0xEE : payload[0]; }
};

inline std::vector<std::uint8_t> frame_bytes(std::uint8_t seq, cvsfw::Cmd cmd, const std::vector<std::uint8_t>& p) {
  std::uint8_t w[cvsfw::kMaxWire];
  const std::size_t n = cvsfw::encode_frame(seq, std::uint8_t(cmd), p.data(), p.size(), w, sizeof w);
  return std::vector<std::uint8_t>(w, w + n);
}

// Parse every frame currently in the HLHC's TX buffer; return the replies (not telemetry).
inline std::vector<Reply> drain(cvsfw::Hlhc& h, std::vector<Reply>* telemetry = nullptr) {
  std::vector<Reply> out;
  cvsfw::FrameParser p;
  std::uint8_t b[cvsfw::Hlhc::kTxCapacity];
  const std::size_t n = h.tx_pop(b, sizeof b);
  for (std::size_t i = 0; i < n; ++i) {
    if (p.push(b[i]) == cvsfw::RxKind::Frame) {
      Reply r;
      r.ok = true;
      r.frame = p.frame();
      r.payload.assign(p.frame().payload, p.frame().payload + p.frame().len);
      r.frame.payload = nullptr;
      if (r.frame.cmd == cvsfw::kTelemetry) { if (telemetry) telemetry->push_back(r); }
      else out.push_back(r);
    }
  }
  return out;
}

inline void feed(cvsfw::Hlhc& h, const std::vector<std::uint8_t>& bytes) {
  for (auto b : bytes) h.on_byte(b);
}

inline Reply transact(cvsfw::Hlhc& h, std::uint8_t seq, cvsfw::Cmd cmd, const std::vector<std::uint8_t>& p = {}) {
  feed(h, frame_bytes(seq, cmd, p));
  auto r = drain(h);
  return r.empty() ? Reply{} : r.back();
}

inline void run_s(cvsfw::Hlhc& h, double s) {
  const int n = int(s / double(h.dt()) + 0.5);
  for (int i = 0; i < n; ++i) h.tick();
}

inline std::vector<std::uint8_t> u16s(std::uint8_t mask, std::initializer_list<double> pct) {
  std::vector<std::uint8_t> v{mask};
  for (double x : pct) {
    const auto u = std::uint16_t(x * 100.0 + 0.5);
    v.push_back(std::uint8_t(u));
    v.push_back(std::uint8_t(u >> 8));
  }
  return v;
}

}  // namespace simtest
