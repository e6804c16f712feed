// Two-channel myoelectric interface of the paper: streaming MAV over a sliding window, per-channel
// thresholds with hysteresis and a minimum-duration debounce, and the 2-bit code that drives the
// state machine (bit 0 flexor, bit 1 extensor).
//
// Embedded rules: the caller owns every state struct; capacities are compile-time constants; the
// per-sample call is noexcept, allocates nothing and returns a Status. Time is the sample count.
#pragma once
#include <cstdint>

#include "cvs/status.hpp"

namespace cvs {

/// Channel order of every two-channel array (contract: bit i of the code is channel i).
enum class EmgChannel : std::uint8_t { Flexor = 0, Extensor = 1 };
constexpr int kEmgChannels = 2;
/// Bits of the 2-bit code.
constexpr std::uint8_t kCodeFlexor = 0x1;
constexpr std::uint8_t kCodeExtensor = 0x2;

/// Largest MAV window a Mav instance holds [samples] (1024 = 512 ms at 2 kHz).
constexpr int kMavMaxWindow = 1024;
/// Resolution of the integer running sum: |x| is clipped to full_scale and quantised to this
/// many steps (2^24), so that sum += q_in, sum -= q_out is exact and the MAV never drifts.
constexpr std::int32_t kMavQuantSteps = 1 << 24;

struct MavConfig {
  int window_samples = 200;   ///< 100 ms at 2 kHz (the paper)
  int hop_samples = 1;        ///< a new MAV value every hop samples (1 = every sample)
  float full_scale = 10.0f;   ///< |x| above this is clipped [input units, e.g. V]

  /// Ok when 1 <= window <= kMavMaxWindow, 1 <= hop <= window and full_scale is positive and finite.
  Status validate() const noexcept;
};

/// Streaming mean absolute value of one channel over the last `window_samples` samples.
///
/// O(1) per sample: a ring of quantised |x| and an exact 64-bit running sum. The MAV is
/// reported once the window is full and then every `hop_samples` samples; between reports
/// value() holds the last one. Quantisation error is at most full_scale / 2^25 per sample.
class Mav {
 public:
  /// Validates cfg and clears the state; on error the instance stays unusable (NotInitialised).
  Status init(const MavConfig& cfg) noexcept;
  void reset() noexcept;
  /// Push one sample; `*updated` (if given) is set when a new MAV value was produced.
  /// NaN or infinite samples are rejected (InvalidArgument) and leave the state unchanged.
  Status push(float x, bool* updated = nullptr) noexcept;
  float value() const noexcept { return value_; }
  bool ready() const noexcept { return count_ >= cfg_.window_samples; }
  const MavConfig& config() const noexcept { return cfg_; }
  /// The exact running sum of quantised |x| (for tests: it must equal the recomputed sum).
  std::int64_t raw_sum() const noexcept { return sum_; }
  std::int64_t recompute_sum() const noexcept;

 private:
  MavConfig cfg_{};
  float scale_ = 0.0f;      ///< quantisation steps per input unit
  std::int32_t ring_[kMavMaxWindow] = {};
  std::int64_t sum_ = 0;
  int head_ = 0;
  int count_ = 0;           ///< samples in the window (saturates at window_samples)
  int since_report_ = 0;
  float value_ = 0.0f;
  bool reported_ = false;
  bool ok_ = false;
};

/// Threshold of one channel: the bit turns on after the MAV has stayed at or above `on` for
/// `min_on_samples`, and off after it has stayed below `off` for `min_off_samples` (off <= on is
/// the hysteresis band). Durations count MAV updates x hop, i.e. input samples.
struct ThresholdConfig {
  float on = 0.10f;
  float off = 0.07f;
  int min_on_samples = 20;    ///< 10 ms at 2 kHz
  int min_off_samples = 100;  ///< 50 ms at 2 kHz

  /// Ok when 0 < off <= on (finite) and both durations are in [0, 1e7].
  Status validate() const noexcept;
};

class Threshold {
 public:
  Status init(const ThresholdConfig& cfg) noexcept;
  void reset() noexcept { active_ = false; run_ = 0; }
  /// Feed one MAV value that covers `elapsed_samples` input samples since the previous one.
  /// Returns the (debounced) state of the bit.
  bool update(float mav, int elapsed_samples) noexcept;
  bool active() const noexcept { return active_; }
  const ThresholdConfig& config() const noexcept { return cfg_; }
  /// Change the levels at run time (calibration); durations unchanged.
  Status set_levels(float on, float off) noexcept;

 private:
  ThresholdConfig cfg_{};
  bool active_ = false;
  int run_ = 0;  ///< samples the MAV has been on the other side of the relevant level
};

/// First-order DC blocker y[n] = x[n] - x[n-1] + alpha * y[n-1] (the amplifier chain's
/// high-pass): alpha = exp(-2 pi fc / fs), e.g. 0.9691 for 10 Hz at 2 kHz; alpha = 0 is a
/// pass-through. Raw EMG from a DC-coupled input has an offset that would bias the MAV.
class DcBlocker {
 public:
  void init(float alpha) noexcept { alpha_ = alpha; reset(); }
  void reset() noexcept { x1_ = 0.0f; y1_ = 0.0f; primed_ = false; }
  float apply(float x) noexcept {
    if (alpha_ == 0.0f) return x;
    if (!primed_) { primed_ = true; x1_ = x; y1_ = 0.0f; return 0.0f; }  // start from the first sample
    const float y = (x - x1_) + alpha_ * y1_;
    x1_ = x;
    y1_ = y;
    return y;
  }

 private:
  float alpha_ = 0.0f;
  float x1_ = 0.0f;
  float y1_ = 0.0f;
  bool primed_ = false;
};

struct EmgConfig {
  MavConfig mav{};
  ThresholdConfig threshold[kEmgChannels]{};
  float dc_alpha = 0.0f;  ///< DcBlocker pole in [0, 1); 0 = input already AC-coupled
  Status validate() const noexcept;
};

/// The paper's myoelectric control module for two channels: MAV -> thresholds -> 2-bit code.
class EmgDecoder {
 public:
  Status init(const EmgConfig& cfg) noexcept;
  void reset() noexcept;
  /// Push one sample pair; `*code` receives the 2-bit code valid after this sample.
  Status push(float flexor, float extensor, std::uint8_t* code) noexcept;
  /// Process a block: `flexor[i * stride_f]`, `extensor[i * stride_e]` for i < n. Writes n codes
  /// (and, if mav_out is given, 2n MAV values interleaved flexor, extensor). Stops at the first
  /// invalid sample and reports its index in `*n_done` (n when all were processed).
  Status process(const float* flexor, long stride_f, const float* extensor, long stride_e, long n,
                 std::uint8_t* codes, float* mav_out, long* n_done) noexcept;
  std::uint8_t code() const noexcept { return code_; }
  float mav(EmgChannel c) const noexcept { return mav_[static_cast<int>(c)].value(); }
  Threshold& threshold(EmgChannel c) noexcept { return thr_[static_cast<int>(c)]; }
  const EmgConfig& config() const noexcept { return cfg_; }
  std::int64_t samples() const noexcept { return samples_; }

 private:
  EmgConfig cfg_{};
  DcBlocker dc_[kEmgChannels];
  Mav mav_[kEmgChannels];
  Threshold thr_[kEmgChannels];
  std::uint8_t code_ = 0;
  std::int64_t samples_ = 0;
  bool ok_ = false;
};

}  // namespace cvs
