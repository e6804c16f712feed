// The HLHC dispatcher in-process: every command, duplicates, watchdog, safety, allocation.
#include <doctest/doctest.h>

#include <atomic>
#include <ios>
#include <cmath>
#include <cstdlib>
#include <new>

#include "sim_util.hpp"

using namespace cvsfw;
using namespace simtest;

// Count heap allocations, to check that the firmware allocates nothing after start-up.
static std::atomic<long> g_allocs{0};
void* operator new(std::size_t n) {
  ++g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {
std::uint16_t u16_at(const Reply& r, std::size_t off) { return std::uint16_t(r.payload[off] | (r.payload[off + 1] << 8)); }
std::vector<std::uint8_t> both(std::initializer_list<double> pos, std::initializer_list<double> force) {
  auto v = u16s(0x3F, pos);
  auto f = u16s(0, force);
  v.insert(v.end(), f.begin() + 1, f.end());
  return v;
}
}  // namespace

TEST_CASE("every command is answered with its seq and an OK status") {
  Hlhc h;
  h.init(FirmwareConfig{});
  struct C { Cmd cmd; std::vector<std::uint8_t> p; std::size_t reply_len; };
  const std::vector<C> cmds = {
      {Cmd::Ping, {1, 2, 3}, 1 + 3},
      {Cmd::GetVersion, {}, 1 + 16},
      {Cmd::SetPositions, u16s(0x3F, {60, 60, 60, 60, 60, 60}), 1},
      {Cmd::SetForces, u16s(0x02, {0, 10, 0, 0, 0, 0}), 1},
      {Cmd::SetBoth, both({60, 60, 60, 60, 60, 60}, {30, 30, 30, 30, 30, 30}), 1},
      {Cmd::ReadPositions, {}, 1 + 12},
      {Cmd::ReadForces, {}, 1 + 12},
      {Cmd::ReadStatus, {}, 1 + 27},
      {Cmd::ReadAll, {}, 1 + 24},
      {Cmd::Stop, {}, 1},
      {Cmd::ClearFault, {}, 1 + 1},
      {Cmd::SetWatchdog, {0x2C, 0x01, 0xD0, 0x07}, 1},
      {Cmd::SetStream, {0, 0}, 1},
      {Cmd::SimSetObject, {}, 1},
  };
  std::uint8_t seq = 10;
  for (const auto& c : cmds) {
    INFO("cmd 0x" << std::hex << int(c.cmd));
    const Reply r = transact(h, seq, c.cmd, c.p);
    REQUIRE(r.ok);
    CHECK(r.frame.seq == seq);
    CHECK(r.frame.cmd == (std::uint8_t(c.cmd) | kReplyBit));
    CHECK(r.status() == 0);
    CHECK(r.payload.size() == c.reply_len);
    ++seq;
    run_s(h, 0.01);
  }
  CHECK(h.counters().applied == 8);
}

TEST_CASE("set positions moves the fingers; read positions reports them") {
  Hlhc h;
  h.init(FirmwareConfig{});
  REQUIRE(transact(h, 1, Cmd::SetPositions, u16s(0x3F, {20, 30, 40, 50, 60, 70})).status() == 0);
  run_s(h, 1.5);
  const Reply r = transact(h, 2, Cmd::ReadPositions);
  const double want[] = {20, 30, 40, 50, 60, 70};
  for (int i = 0; i < kMotors; ++i) CHECK(std::fabs(u16_at(r, 1 + 2 * i) / 100.0 - want[i]) < 1.0);
  const Reply s = transact(h, 3, Cmd::ReadStatus);
  CHECK((s.payload[1 + 1] & kFlagAtTarget) != 0);
  for (int i = 0; i < kMotors; ++i) CHECK(s.payload[1 + 2 + i] == std::uint8_t(Mode::Position));
}

TEST_CASE("a retried frame (same seq and CRC) is answered again but applied once") {
  Hlhc h;
  h.init(FirmwareConfig{});
  const auto f = frame_bytes(5, Cmd::SetPositions, u16s(0x3F, {50, 50, 50, 50, 50, 50}));
  feed(h, f);
  std::uint8_t a[256], b[256];
  const std::size_t na = h.tx_pop(a, sizeof a);
  feed(h, f);
  const std::size_t nb = h.tx_pop(b, sizeof b);
  CHECK(na == nb);
  CHECK(std::vector<std::uint8_t>(a, a + na) == std::vector<std::uint8_t>(b, b + nb));
  CHECK(h.counters().applied == 1);
  CHECK(h.counters().duplicates == 1);
  // Same seq, different content: a new command (e.g. the host restarted), executed.
  REQUIRE(transact(h, 5, Cmd::SetPositions, u16s(0x3F, {40, 40, 40, 40, 40, 40})).status() == 0);
  CHECK(h.counters().applied == 2);
}

TEST_CASE("the watchdog trips when the host falls silent, goes safe and latches") {
  Hlhc h;
  h.init(FirmwareConfig{});
  ObjectParams o;
  for (int i = 0; i < 5; ++i) o.contact_pct[i] = 40;
  o.stiffness_n_per_pct = 3;
  h.plant().set_object(o);
  REQUIRE(transact(h, 1, Cmd::SetWatchdog, {100, 0, 0xD0, 0x07}).status() == 0);  // 100 ms, 20 %
  REQUIRE(transact(h, 2, Cmd::SetForces, u16s(0x1F, {60, 60, 60, 60, 60, 0})).status() == 0);
  for (int k = 0; k < 10; ++k) {  // a live host: pings every 50 ms keep it alive for 0.5 s
    run_s(h, 0.05);
    REQUIRE(transact(h, std::uint8_t(3 + k), Cmd::Ping).status() == 0);
  }
  CHECK(h.fault() == Fault::None);
  CHECK(h.plant().true_force_n(1) > 80.0);  // 60 % of 140 N = 84 N
  run_s(h, 0.099);
  CHECK(h.fault() == Fault::None);
  run_s(h, 0.002);
  CHECK(h.fault() == Fault::Watchdog);
  for (int i = 0; i < kMotors; ++i) CHECK(h.llmc(i).mode() == Mode::Safe);
  run_s(h, 1.0);
  for (int i = 0; i < 5; ++i) CHECK(h.plant().true_force_n(i) < 28.0 + 4.2);  // capped at 20 %
  // Latched: motion is refused, status says why, nothing is applied.
  const auto applied = h.counters().applied;
  CHECK(transact(h, 20, Cmd::SetPositions, u16s(0x3F, {0, 0, 0, 0, 0, 0})).status() ==
        std::uint8_t(Status::FaultLatched));
  CHECK(h.counters().applied == applied);
  const Reply s = transact(h, 21, Cmd::ReadStatus);
  CHECK(s.payload[1] == std::uint8_t(Fault::Watchdog));
  CHECK((s.payload[2] & kFlagFault) != 0);
  run_s(h, 0.5);  // still latched after traffic resumes
  CHECK(h.fault() == Fault::Watchdog);
  const Reply c = transact(h, 22, Cmd::ClearFault);
  CHECK(c.payload[1] == std::uint8_t(Fault::Watchdog));
  CHECK(h.fault() == Fault::None);
  CHECK(transact(h, 23, Cmd::SetPositions, u16s(0x3F, {0, 0, 0, 0, 0, 0})).status() == 0);
}

TEST_CASE("stop holds the fingers where they are") {
  Hlhc h;
  h.init(FirmwareConfig{});
  REQUIRE(transact(h, 1, Cmd::SetPositions, u16s(0x3F, {90, 90, 90, 90, 90, 90})).status() == 0);
  run_s(h, 0.2);
  REQUIRE(transact(h, 2, Cmd::Stop).status() == 0);
  const float at_stop = h.plant().true_pos_pct(1);
  run_s(h, 1.0);
  CHECK(at_stop > 10.0f);
  CHECK(at_stop < 60.0f);
  CHECK(std::fabs(h.plant().true_pos_pct(1) - at_stop) < 3.0);
  CHECK(h.llmc(1).mode() == Mode::Hold);
}

TEST_CASE("streaming sends telemetry at the requested rate") {
  Hlhc h;
  h.init(FirmwareConfig{});
  REQUIRE(transact(h, 1, Cmd::SetStream, {50, 0}).status() == 0);
  std::vector<Reply> tel;
  for (int k = 0; k < 100; ++k) {
    run_s(h, 0.01);
    drain(h, &tel);
  }
  CHECK(tel.size() >= 49);
  CHECK(tel.size() <= 51);
  CHECK(tel.size() > 2);
  CHECK(std::uint8_t(tel[1].frame.seq - tel[0].frame.seq) == 1);
  CHECK(tel[0].payload.size() == 30);
  REQUIRE(transact(h, 2, Cmd::SetStream, {0, 0}).status() == 0);
  tel.clear();
  run_s(h, 0.2);
  drain(h, &tel);
  CHECK(tel.empty());
}

TEST_CASE("random byte streams never apply a command and never stop the firmware") {
  Hlhc h;
  h.init(FirmwareConfig{});
  Rng rng(1234);
  for (int k = 0; k < 200000; ++k) {
    h.on_byte(std::uint8_t(rng.next()));
    if (k % 64 == 0) { h.tick(); drain(h); }
  }
  CHECK(h.counters().applied == 0);
  CHECK(h.counters().rx_errors > 100);
  h.on_byte(0);  // the host's resynchronising delimiter
  const Reply r = transact(h, 9, Cmd::Ping, {7});
  REQUIRE(r.ok);
  CHECK(r.status() == 0);
}

TEST_CASE("the simulation is deterministic for a seed, and the seed matters") {
  auto run = [](std::uint64_t seed) {
    Hlhc h;
    FirmwareConfig cfg;
    cfg.seed = seed;
    h.init(cfg);
    ObjectParams o;
    for (int i = 0; i < 5; ++i) o.contact_pct[i] = 35;
    h.plant().set_object(o);
    transact(h, 1, Cmd::SetForces, u16s(0x1F, {40, 40, 40, 40, 40, 0}));
    run_s(h, 1.0);
    std::vector<float> s;
    for (int i = 0; i < kMotors; ++i) {
      s.push_back(h.plant().true_pos_pct(i));
      s.push_back(h.plant().tendon_force_n(i));
    }
    return s;
  };
  CHECK(run(5) == run(5));
  CHECK(run(5) != run(6));
}

TEST_CASE("after start-up the firmware never allocates") {
  Hlhc* h = new Hlhc;  // start-up (a real MCU: static storage)
  h->init(FirmwareConfig{});
  std::vector<std::vector<std::uint8_t>> frames = {
      frame_bytes(1, Cmd::SetStream, {100, 0}),
      frame_bytes(2, Cmd::SetBoth, both({10, 10, 10, 10, 10, 80}, {30, 30, 30, 30, 30, 30})),
      frame_bytes(3, Cmd::ReadStatus, {}),
      frame_bytes(4, Cmd::SetForces, u16s(0x1F, {50, 50, 50, 50, 50, 0})),
      frame_bytes(5, Cmd::SetWatchdog, {50, 0, 0, 0}),
  };
  std::uint8_t sink[Hlhc::kTxCapacity];
  const long before = g_allocs.load();
  for (int k = 0; k < 5000; ++k) {
    if (k % 500 == 0)
      for (auto b : frames[std::size_t(k / 500) % frames.size()]) h->on_byte(b);
    h->on_byte(std::uint8_t(k * 37));
    h->tick();
    h->tx_pop(sink, sizeof sink);
  }
  const long after = g_allocs.load();
  CHECK(after == before);
  delete h;
}
