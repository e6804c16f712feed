// Status codes of the core: every per-frame or per-sample call returns one, nothing throws.
#pragma once
#include <cstdint>

namespace cvs {

enum class Status : std::uint8_t {
  Ok = 0,
  InvalidArgument,   ///< a parameter is outside its documented range
  FrameTooLarge,     ///< the frame does not fit the workspace it was given
  InvalidFrame,      ///< null data or a non-positive size
  InvalidDistance,   ///< NaN, non-positive or outside the configured sensor range
  NoMemory,          ///< the arena handed to init() is smaller than required_bytes()
  NotInitialised,    ///< init() was not called or failed
};

const char* status_name(Status s) noexcept;

}  // namespace cvs
