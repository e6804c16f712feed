#include "cvs/measurement.hpp"
#include "cvs/rules.hpp"
#include "cvs/status.hpp"

namespace cvs {

const char* status_name(Status s) noexcept {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::InvalidArgument: return "invalid argument";
    case Status::FrameTooLarge: return "frame too large for the workspace";
    case Status::InvalidFrame: return "invalid frame";
    case Status::InvalidDistance: return "invalid distance";
    case Status::NoMemory: return "arena too small";
    case Status::NotInitialised: return "not initialised";
  }
  return "unknown status";
}

const char* reason_name(Reason r) noexcept {
  switch (r) {
    case Reason::None: return "none";
    case Reason::NoRegion: return "no_region";
    case Reason::RegionTooSmall: return "region_too_small";
    case Reason::RegionTooLarge: return "region_too_large";
    case Reason::TooComplex: return "too_complex";
    case Reason::InvalidDistance: return "invalid_distance";
    case Reason::InvalidFrame: return "invalid_frame";
    case Reason::FrameTooLarge: return "frame_too_large";
    case Reason::NotInitialised: return "not_initialised";
  }
  return "unknown";
}

const char* grasp_name(Grasp g) noexcept {
  static const char* const names[] = {"PL", "PM", "PS", "LL", "LM", "LS", "TM", "TS", "B", "None"};
  const unsigned i = static_cast<unsigned>(g);
  return i <= static_cast<unsigned>(Grasp::None) ? names[i] : "None";
}

}  // namespace cvs
