// cvs-firmware-sim: the hand's embedded controller (HLHC + six LLMCs) with a physical model of
// the hand, served over a pseudo-terminal, stdin/stdout or a loopback TCP port.
//
//   cvs-firmware-sim [--pty | --stdio | --tcp PORT] [--speed X] [--seed N] [--baud B]
//                    [--watchdog-ms MS] [--object CONTACT_PCT:MASS_G[:STIFFNESS[:FRICTION]]]
//                    [--duration S] [--die-with-parent]
//
// The first line on stdout (stderr with --stdio) says where it listens: "PTY /dev/pts/N",
// "TCP 127.0.0.1:PORT" or "STDIO". A UART at --baud is emulated: bytes move at baud/10 per
// second of simulated time in each direction (0 = unthrottled).
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

#include "hlhc.hpp"
#include "transport.hpp"

#ifdef __linux__
#include <sys/prctl.h>
#endif

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

const char* kUsage =
    "usage: cvs-firmware-sim [--pty | --stdio | --tcp PORT] [--speed X] [--seed N] [--baud B]\n"
    "                        [--watchdog-ms MS] [--object CONTACT_PCT:MASS_G[:STIFFNESS[:FRICTION]]]\n"
    "                        [--duration S] [--die-with-parent] [--param NAME=VALUE ...] [--list-params]\n";

// Every model parameter and controller gain that --param can set (docs/protocol.md, section 7).
struct ParamRef {
  const char* name;
  float* value;
  bool positive;  // must be > 0 (otherwise >= 0)
};

std::size_t param_table(cvsfw::FirmwareConfig& c, ParamRef* out) {
  std::size_t n = 0;
  auto add = [&](const char* name, float* v, bool pos) { out[n++] = ParamRef{name, v, pos}; };
  cvsfw::MotorParams* m[2] = {&c.hand.flexor, &c.hand.rotation};
  const char* prefix[2] = {"flexor.", "rotation."};
  static char names[2][11][48];
  const char* fields[11] = {"stall_force_n", "no_load_speed_pct_s", "time_constant_s", "coulomb_n",
                            "viscous_n_per_pct_s", "spring_open_n", "spring_closed_n", "stop_stiffness_n_per_pct",
                            "max_force_n", "force_noise_n", "encoder_resolution_pct"};
  for (int k = 0; k < 2; ++k) {
    float* v[11] = {&m[k]->stall_force_n, &m[k]->no_load_speed_pct_s, &m[k]->time_constant_s, &m[k]->coulomb_n,
                    &m[k]->viscous_n_per_pct_s, &m[k]->spring_open_n, &m[k]->spring_closed_n,
                    &m[k]->stop_stiffness_n_per_pct, &m[k]->max_force_n, &m[k]->force_noise_n,
                    &m[k]->encoder_resolution_pct};
    const bool pos[11] = {true, true, true, false, false, false, false, true, true, false, true};
    for (int f = 0; f < 11; ++f) {
      std::snprintf(names[k][f], sizeof names[k][f], "%s%s", prefix[k], fields[f]);
      add(names[k][f], v[f], pos[f]);
    }
  }
  cvsfw::LlmcGains& g = c.gains;
  add("llmc.kp", &g.kp, false);
  add("llmc.ki", &g.ki, false);
  add("llmc.kd", &g.kd, false);
  add("llmc.i_limit", &g.i_limit, false);
  add("llmc.i_band_pct", &g.i_band_pct, false);
  add("llmc.kpf", &g.kpf, false);
  add("llmc.kif", &g.kif, false);
  add("llmc.if_limit", &g.if_limit, false);
  add("llmc.stall_vel_pct_s", &g.stall_vel_pct_s, false);
  add("llmc.vel_filter_hz", &g.vel_filter_hz, true);
  add("llmc.pos_tolerance_pct", &g.pos_tolerance_pct, true);
  add("llmc.force_tolerance_n", &g.force_tolerance_n, true);
  return n;
}

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "cvs-firmware-sim: error: %s\n%s", msg.c_str(), kUsage);
  std::exit(2);
}

double parse_num(const char* opt, const char* s, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !(v >= lo && v <= hi))
    usage_error(std::string(opt) + " expects a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "], got '" + s + "'");
  return v;
}

long long now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (long long)t.tv_sec * 1000000000LL + t.tv_nsec;
}

// The emulated UART: a fixed-size byte FIFO in which every byte carries the (wall-clock) time at
// which its last bit has gone over the wire. Bytes follow each other at 10 bits / baud, so a
// frame takes as long as it would on a real serial line in either direction.
struct UartFifo {
  static constexpr std::size_t kCap = 4096;
  std::uint8_t b[kCap];
  long long due[kCap];
  std::size_t head = 0, n = 0;
  long long last_due = 0;
  std::size_t space() const { return kCap - n; }
  void push(std::uint8_t v, long long now, long long byte_ns) {
    last_due = (last_due > now ? last_due : now) + byte_ns;
    const std::size_t i = (head + n) % kCap;
    b[i] = v;
    due[i] = last_due;
    ++n;
  }
  bool ready(long long now) const { return n > 0 && due[head] <= now; }
  std::uint8_t pop() {
    const std::uint8_t v = b[head];
    head = (head + 1) % kCap;
    --n;
    return v;
  }
};

UartFifo g_rx, g_tx;  // static storage: nothing on the heap after start-up
cvsfw::Hlhc g_hlhc;

}  // namespace

int main(int argc, char** argv) {
  using cvsfw::Transport;
  Transport::Kind kind = Transport::Kind::Pty;
  int tcp_port = 0;
  double speed = 1.0, baud = 115200.0, duration_s = 0.0;
  cvsfw::FirmwareConfig cfg;
  bool die_with_parent = false;
  bool have_object = false;
  cvsfw::ObjectParams obj;
  ParamRef params[40];
  const std::size_t n_params = param_table(cfg, params);

  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](void) -> const char* {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--pty") kind = Transport::Kind::Pty;
    else if (a == "--stdio") kind = Transport::Kind::Stdio;
    else if (a == "--tcp") { kind = Transport::Kind::Tcp; tcp_port = int(parse_num("--tcp", value(), 0, 65535)); }
    else if (a == "--speed") speed = parse_num("--speed", value(), 0.01, 1000);
    else if (a == "--seed") cfg.seed = std::uint64_t(parse_num("--seed", value(), 0, 9007199254740992.0));
    else if (a == "--baud") baud = parse_num("--baud", value(), 0, 10000000);
    else if (a == "--watchdog-ms") cfg.watchdog_ms = std::uint16_t(parse_num("--watchdog-ms", value(), 0, 60000));
    else if (a == "--duration") duration_s = parse_num("--duration", value(), 0, 1e7);
    else if (a == "--die-with-parent") die_with_parent = true;
    else if (a == "--list-params") {
      for (std::size_t k = 0; k < n_params; ++k) std::printf("%-36s %g\n", params[k].name, double(*params[k].value));
      return 0;
    } else if (a == "--param") {
      const std::string kv = value();
      const std::size_t eq = kv.find('=');
      const std::string name = kv.substr(0, eq);
      std::size_t k = 0;
      while (k < n_params && name != params[k].name) ++k;
      if (eq == std::string::npos || k == n_params)
        usage_error("--param expects NAME=VALUE with a NAME from --list-params, got '" + kv + "'");
      const double v = parse_num("--param", kv.c_str() + eq + 1, 0, 1e6);
      if (params[k].positive && !(v > 0)) usage_error(std::string(params[k].name) + " must be > 0");
      *params[k].value = float(v);
    }
    else if (a == "--object") {
      const std::string spec = value();
      double f[4] = {0, 0, 2.0, 0.8};
      int k = 0;
      std::size_t start = 0;
      while (k < 4) {
        const std::size_t colon = spec.find(':', start);
        const std::string part = spec.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
        const double hi[4] = {100, 65535, 655, 2.55};
        const double lo[4] = {0, 0, 0.01, 0.01};
        f[k] = parse_num("--object", part.c_str(), lo[k], hi[k]);
        ++k;
        if (colon == std::string::npos) break;
        start = colon + 1;
      }
      if (k < 2) usage_error("--object expects CONTACT_PCT:MASS_G[:STIFFNESS_N_PER_PCT[:FRICTION]]");
      for (int m = 0; m < cvsfw::kMotors - 1; ++m) obj.contact_pct[m] = float(f[0]);
      obj.mass_kg = float(f[1] / 1000.0);
      obj.stiffness_n_per_pct = float(f[2]);
      obj.friction = float(f[3]);
      have_object = true;
    } else if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else {
      usage_error("unknown option '" + a + "'");
    }
  }
  if (cfg.watchdog_ms != 0 && cfg.watchdog_ms < 10) usage_error("--watchdog-ms must be 0 or >= 10");

#ifdef __linux__
  if (die_with_parent) prctl(PR_SET_PDEATHSIG, SIGTERM);
#else
  (void)die_with_parent;
#endif
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);

  g_hlhc.init(cfg);
  if (have_object) g_hlhc.plant().set_object(obj);

  Transport t;
  std::string err;
  if (!t.open(kind, tcp_port, &err)) {
    std::fprintf(stderr, "cvs-firmware-sim: error: %s\n", err.c_str());
    return 1;
  }
  std::FILE* announce = kind == Transport::Kind::Stdio ? stderr : stdout;
  std::fprintf(announce, "%s\n", t.announce().c_str());
  std::fflush(announce);

  const double dt_sim = double(g_hlhc.dt());
  const long long period_ns = (long long)(dt_sim * 1e9 / speed);
  const long long byte_ns = baud > 0 ? (long long)(10.0 / baud * 1e9 / speed) : 0;
  const std::uint64_t max_ticks = duration_s > 0 ? std::uint64_t(duration_s / dt_sim + 0.5) : 0;
  const std::size_t tx_fifo_bytes = byte_ns > 0 ? 64 : UartFifo::kCap;
  std::uint8_t buf[512];
  long long next = now_ns() + period_ns;
  std::uint64_t ticks = 0;

  while (!g_stop) {
    long long wake = next;
    if (g_tx.n > 0 && g_tx.due[g_tx.head] < wake) wake = g_tx.due[g_tx.head];
    t.wait(wake - now_ns());
    long long now = now_ns();
    // Receive: bytes that did not fit in the UART FIFO are lost, as on a real UART overrun.
    for (;;) {
      const std::size_t n = t.read(buf, sizeof buf);
      if (n == 0) break;
      for (std::size_t i = 0; i < n && g_rx.space() > 0; ++i) g_rx.push(buf[i], now, byte_ns);
    }
    // Woken far too late (the process was not scheduled, or the machine is overloaded): the
    // simulated clock pauses instead of jumping, so that the firmware never sees a silent link
    // (and trips its watchdog) merely because the simulator itself did not run.
    if (now - next > 20 * period_ns && now - next > 5000000LL) next = now;
    while (now >= next && !g_stop) {
      // Scheduled time of this tick: byte timing is judged against it, not against when the
      // process happened to wake up, so a late wake-up does not change what the firmware sees.
      const long long tick_at = next;
      next += period_ns;
      // The firmware's main loop: take the bytes that have arrived, then one control period.
      while (g_rx.ready(tick_at)) g_hlhc.on_byte(g_rx.pop());
      g_hlhc.tick();
      // The UART's transmit FIFO holds 64 bytes (as an MCU's UART FIFO / DMA chunk would); the
      // firmware's TX ring behind it decides what waits and what is dropped.
      std::uint8_t out[256];
      while (g_hlhc.tx_size() > 0 && g_tx.n < tx_fifo_bytes) {
        std::size_t want = tx_fifo_bytes - g_tx.n;
        if (want > sizeof out) want = sizeof out;
        const std::size_t m = g_hlhc.tx_pop(out, want);
        for (std::size_t i = 0; i < m; ++i) g_tx.push(out[i], tick_at, byte_ns);
      }
      ++ticks;
      if (max_ticks && ticks >= max_ticks) g_stop = 1;
    }
    // Transmit the bytes whose wire time has passed.
    now = now_ns();
    while (g_tx.ready(now)) {
      std::size_t m = 0;
      while (m < sizeof buf && g_tx.ready(now)) buf[m++] = g_tx.pop();
      std::size_t off = 0;
      while (off < m) {
        const std::size_t w = t.write(buf + off, m - off);
        if (w == 0) break;
        off += w;
      }
      if (off < m) {  // the reader is not keeping up: put the rest back at the head, try later
        for (std::size_t i = m; i > off; --i) {
          g_tx.head = (g_tx.head + UartFifo::kCap - 1) % UartFifo::kCap;
          g_tx.b[g_tx.head] = buf[i - 1];
          g_tx.due[g_tx.head] = now;
          ++g_tx.n;
        }
        break;
      }
    }
    if (t.eof() && g_rx.n == 0 && g_tx.n == 0 && g_hlhc.tx_size() == 0) break;
  }
  t.close();
  return 0;
}
