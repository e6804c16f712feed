#include "cvs/emg.hpp"

#include <cmath>

namespace cvs {

namespace {
constexpr int kMaxDurationSamples = 10000000;
bool finite_positive(float x) noexcept { return std::isfinite(x) && x > 0.0f; }
}  // namespace

// ------------------------------------------------------------------------------------------
// Mav
// ------------------------------------------------------------------------------------------
Status MavConfig::validate() const noexcept {
  if (window_samples < 1 || window_samples > kMavMaxWindow) return Status::InvalidArgument;
  if (hop_samples < 1 || hop_samples > window_samples) return Status::InvalidArgument;
  if (!finite_positive(full_scale)) return Status::InvalidArgument;
  return Status::Ok;
}

Status Mav::init(const MavConfig& cfg) noexcept {
  ok_ = false;
  const Status s = cfg.validate();
  if (s != Status::Ok) return s;
  cfg_ = cfg;
  scale_ = static_cast<float>(kMavQuantSteps) / cfg.full_scale;
  reset();
  ok_ = true;
  return Status::Ok;
}

void Mav::reset() noexcept {
  for (int i = 0; i < kMavMaxWindow; ++i) ring_[i] = 0;
  sum_ = 0;
  head_ = 0;
  count_ = 0;
  since_report_ = 0;
  value_ = 0.0f;
  reported_ = false;
}

Status Mav::push(float x, bool* updated) noexcept {
  if (updated) *updated = false;
  if (!ok_) return Status::NotInitialised;
  if (!std::isfinite(x)) return Status::InvalidArgument;
  float a = std::fabs(x);
  if (a > cfg_.full_scale) a = cfg_.full_scale;
  // round to nearest step; a * scale_ <= 2^24 is exact enough in float and fits int32
  std::int32_t q = static_cast<std::int32_t>(a * scale_ + 0.5f);
  if (q > kMavQuantSteps) q = kMavQuantSteps;
  const int w = cfg_.window_samples;
  if (count_ == w) {
    sum_ -= ring_[head_];
  } else {
    ++count_;
  }
  ring_[head_] = q;
  sum_ += q;
  head_ = (head_ + 1 == w) ? 0 : head_ + 1;
  if (count_ < w) return Status::Ok;
  // the first value as soon as the window is full, then one every hop samples
  if (since_report_ == 0 && !reported_) {
    reported_ = true;
  } else if (++since_report_ >= cfg_.hop_samples) {
    since_report_ = 0;
  } else {
    return Status::Ok;
  }
  value_ = static_cast<float>(static_cast<double>(sum_) / (static_cast<double>(w) * scale_));
  if (updated) *updated = true;
  return Status::Ok;
}

std::int64_t Mav::recompute_sum() const noexcept {
  std::int64_t s = 0;
  for (int i = 0; i < count_; ++i) s += ring_[i];
  return s;
}

// ------------------------------------------------------------------------------------------
// Threshold
// ------------------------------------------------------------------------------------------
Status ThresholdConfig::validate() const noexcept {
  if (!finite_positive(on) || !finite_positive(off) || off > on) return Status::InvalidArgument;
  if (min_on_samples < 0 || min_on_samples > kMaxDurationSamples) return Status::InvalidArgument;
  if (min_off_samples < 0 || min_off_samples > kMaxDurationSamples) return Status::InvalidArgument;
  return Status::Ok;
}

Status Threshold::init(const ThresholdConfig& cfg) noexcept {
  const Status s = cfg.validate();
  if (s != Status::Ok) return s;
  cfg_ = cfg;
  reset();
  return Status::Ok;
}

Status Threshold::set_levels(float on, float off) noexcept {
  ThresholdConfig c = cfg_;
  c.on = on;
  c.off = off;
  const Status s = c.validate();
  if (s != Status::Ok) return s;
  cfg_ = c;
  run_ = 0;
  return Status::Ok;
}

bool Threshold::update(float mav, int elapsed_samples) noexcept {
  if (elapsed_samples < 1) elapsed_samples = 1;
  if (!active_) {
    if (mav >= cfg_.on) {
      run_ += elapsed_samples;
      if (run_ >= cfg_.min_on_samples) { active_ = true; run_ = 0; }
    } else {
      run_ = 0;
    }
  } else {
    if (mav < cfg_.off) {
      run_ += elapsed_samples;
      if (run_ >= cfg_.min_off_samples) { active_ = false; run_ = 0; }
    } else {
      run_ = 0;
    }
  }
  return active_;
}

// ------------------------------------------------------------------------------------------
// EmgDecoder
// ------------------------------------------------------------------------------------------
Status EmgConfig::validate() const noexcept {
  if (!(dc_alpha >= 0.0f && dc_alpha < 1.0f)) return Status::InvalidArgument;
  Status s = mav.validate();
  if (s != Status::Ok) return s;
  for (int c = 0; c < kEmgChannels; ++c) {
    s = threshold[c].validate();
    if (s != Status::Ok) return s;
  }
  return Status::Ok;
}

Status EmgDecoder::init(const EmgConfig& cfg) noexcept {
  ok_ = false;
  Status s = cfg.validate();
  if (s != Status::Ok) return s;
  cfg_ = cfg;
  for (int c = 0; c < kEmgChannels; ++c) {
    s = mav_[c].init(cfg.mav);
    if (s != Status::Ok) return s;
    s = thr_[c].init(cfg.threshold[c]);
    if (s != Status::Ok) return s;
    dc_[c].init(cfg.dc_alpha);
  }
  code_ = 0;
  samples_ = 0;
  ok_ = true;
  return Status::Ok;
}

void EmgDecoder::reset() noexcept {
  for (int c = 0; c < kEmgChannels; ++c) { dc_[c].reset(); mav_[c].reset(); thr_[c].reset(); }
  code_ = 0;
  samples_ = 0;
}

Status EmgDecoder::push(float flexor, float extensor, std::uint8_t* code) noexcept {
  if (!ok_) return Status::NotInitialised;
  if (!std::isfinite(flexor) || !std::isfinite(extensor)) return Status::InvalidArgument;
  const float x[kEmgChannels] = {flexor, extensor};
  std::uint8_t out = 0;
  for (int c = 0; c < kEmgChannels; ++c) {
    bool updated = false;
    mav_[c].push(dc_[c].apply(x[c]), &updated);  // cannot fail: initialised and finite
    bool on = thr_[c].active();
    if (updated) on = thr_[c].update(mav_[c].value(), cfg_.mav.hop_samples);
    if (on) out = static_cast<std::uint8_t>(out | (1u << c));
  }
  code_ = out;
  ++samples_;
  if (code) *code = out;
  return Status::Ok;
}

Status EmgDecoder::process(const float* flexor, long stride_f, const float* extensor, long stride_e,
                           long n, std::uint8_t* codes, float* mav_out, long* n_done) noexcept {
  if (n_done) *n_done = 0;
  if (!ok_) return Status::NotInitialised;
  if (n < 0 || (n > 0 && (!flexor || !extensor || !codes))) return Status::InvalidArgument;
  for (long i = 0; i < n; ++i) {
    const Status s = push(flexor[i * stride_f], extensor[i * stride_e], &codes[i]);
    if (s != Status::Ok) {
      if (n_done) *n_done = i;
      return s;
    }
    if (mav_out) {
      mav_out[2 * i] = mav_[0].value();
      mav_out[2 * i + 1] = mav_[1].value();
    }
  }
  if (n_done) *n_done = n;
  return Status::Ok;
}

}  // namespace cvs
