// A line writer without stdio: newlib's printf allocates (its stdout buffer and, for %f, the
// dtoa big-number workspace), which the firmware's trapping allocator forbids. Floats are
// written both in fixed decimal for people and as IEEE-754 bit patterns for exact comparison.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "cvs_fw/platform.hpp"

namespace cvs::fw {

class Line {
 public:
  Line& s(const char* str) noexcept {
    while (*str) put(*str++);
    return *this;
  }
  /// " key=" separator helper.
  Line& k(const char* key) noexcept { put(' '); s(key); put('='); return *this; }
  Line& i(std::int64_t v) noexcept {
    if (v < 0) { put('-'); return u(static_cast<std::uint64_t>(-(v + 1)) + 1u); }
    return u(static_cast<std::uint64_t>(v));
  }
  Line& u(std::uint64_t v) noexcept {
    char tmp[24];
    int n = 0;
    do { tmp[n++] = static_cast<char>('0' + v % 10u); v /= 10u; } while (v != 0);
    while (n > 0) put(tmp[--n]);
    return *this;
  }
  Line& hex32(std::uint32_t v) noexcept {
    static const char digits[] = "0123456789abcdef";
    s("0x");
    for (int sh = 28; sh >= 0; sh -= 4) put(digits[(v >> sh) & 0xFu]);
    return *this;
  }
  /// Fixed-point decimal with `decimals` digits (|v| < 1e12), then ':' and the float's bits.
  Line& f(float v, int decimals = 6) noexcept {
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    fixed(static_cast<double>(v), decimals);
    put(':');
    return hex32(bits);
  }
  Line& fixed(double v, int decimals) noexcept {
    if (v != v) return s("nan");
    if (v < 0) { put('-'); v = -v; }
    if (v >= 1e12) return s("inf");
    std::uint64_t scale = 1;
    for (int d = 0; d < decimals; ++d) scale *= 10u;
    const std::uint64_t q = static_cast<std::uint64_t>(v * static_cast<double>(scale) + 0.5);
    u(q / scale);
    if (decimals > 0) {
      put('.');
      std::uint64_t frac = q % scale;
      for (std::uint64_t div = scale / 10u; div > 0; div /= 10u) { put(static_cast<char>('0' + frac / div)); frac %= div; }
    }
    return *this;
  }
  /// Write the line (with '\n') to the console and start a new one.
  void end() noexcept {
    put('\n');
    flush();
  }
  ~Line() { if (n_ > 0) flush(); }

 private:
  void put(char c) noexcept {
    if (n_ == sizeof buf_) flush();
    buf_[n_++] = c;
  }
  void flush() noexcept {
    console_write(buf_, n_);
    n_ = 0;
  }
  char buf_[200];
  std::size_t n_ = 0;
};

}  // namespace cvs::fw
