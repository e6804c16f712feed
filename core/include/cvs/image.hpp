// Image view: a non-owning window onto 8-bit BGR pixels with arbitrary strides.
#pragma once
#include <cstddef>
#include <cstdint>

namespace cvs {

/// A non-owning view of an 8-bit, three-channel image in B, G, R order.
/// Strides are in bytes and may be any value (numpy views, ROIs, reversed channels).
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t row_stride = 0;      ///< bytes from one row to the next
  std::ptrdiff_t pixel_stride = 3;    ///< bytes from one pixel to the next
  std::ptrdiff_t channel_stride = 1;  ///< bytes from B to G (and G to R)

  /// A tightly packed BGR image (rows of 3*width bytes).
  static ImageView packed(const std::uint8_t* d, int w, int h) noexcept {
    return ImageView{d, w, h, static_cast<std::ptrdiff_t>(w) * 3, 3, 1};
  }
  /// True when pixels are B,G,R bytes back to back (a row is a contiguous 3*width run).
  bool pixels_packed() const noexcept { return pixel_stride == 3 && channel_stride == 1; }
  const std::uint8_t* row(int y) const noexcept { return data + static_cast<std::ptrdiff_t>(y) * row_stride; }
  const std::uint8_t* pixel(int x, int y) const noexcept {
    return row(y) + static_cast<std::ptrdiff_t>(x) * pixel_stride;
  }
  std::uint8_t b(int x, int y) const noexcept { return pixel(x, y)[0]; }
  std::uint8_t g(int x, int y) const noexcept { return pixel(x, y)[channel_stride]; }
  std::uint8_t r(int x, int y) const noexcept { return pixel(x, y)[2 * channel_stride]; }
};

}  // namespace cvs
