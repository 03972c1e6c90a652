#pragma once
// White noise N and quantization noise Q of one integer series while the sensor moves, from
// the mean squares of its 2nd and 3rd differences (Allan-free: no cluster longer than 4
// samples, so a smooth motion hardly enters).
//
// Why it works: the k-th difference of a polynomial of degree < k is zero, and a smooth
// motion is locally such a polynomial over k + 1 samples; per sample the noise gives
//   E[(D^k y)^2] = C(2k, k) a + C(2k+2, k+1) b,
// a the per-sample variance of the white noise, b the variance of the angle-domain white
// noise behind Q (rate-domain quantization noise is its first difference). With k = 2 and
// k = 3 (6a + 20b and 20a + 70b) both follow; N^2 = a tau0 and Q = sqrt(b) tau0 in SI.
//
// Assumptions (docs/allan.md, "White noise while moving"): the motion's own 3rd difference is
// small against the noise's (it is not for a spline-made trajectory whose acceleration has a
// kink at every knot, or for vibration above about rate / 10); the noise is white above about
// rate / 10. An output filter (a moving average, a decimation filter) takes noise out of the
// high frequencies these differences see: for an FIR filter h (unit gain at 0 Hz) N would
// come out low by sqrt(sum (D^3 h)^2 / 20), e.g. 0.35 for the mean of two samples. Such a
// filter shows as b < 0 (less high-frequency noise than white); when b is below 0 by more
// than 3.29 of its standard deviations (a 5e-4 false alarm for white noise), N is reported
// not identified (white_near_nyquist false).
//
// The interval is chi-squared with the smaller of two degrees of freedom (Satterthwaite):
// the closed form for white Gaussian noise with the differences' correlation, and one from
// batch means over batches of kBatchSamples (robust to non-Gaussian and coloured noise).
#include <cstdint>

#include "vimu/host/allan/noise_fit.hpp"

namespace vimu::host::motion {

inline constexpr std::uint64_t kBatchSamples = 1024;

struct DifferenceNoiseEstimate {
  allan::ParameterEstimate white;         // N, SI: y sqrt(s)
  allan::ParameterEstimate quantization;  // Q, SI: y s
  std::uint64_t terms = 0;                // third differences used
  double white_variance = 0;              // a, per-sample variance in integer units^2 (>= 0)
  double quantization_variance = 0;       // b, integer units^2 (>= 0; 0 unless Q is identified)
  // False when the differences show less noise near the Nyquist frequency than white noise
  // would (b significantly below 0: an output filter): then N is not identified from them,
  // since the white level at low frequencies, where a full fit sets N, is out of their reach.
  bool white_near_nyquist = true;
};

class DifferenceNoise {
 public:
  // `rounding_variance`: the variance the record's own rounding adds per sample (integer
  // units^2, lsb^2 / 12), reported by the fit as its own term, so taken out of a; 0: none.
  explicit DifferenceNoise(double rounding_variance = 0) : rounding_variance_(rounding_variance) {}

  void push(std::int64_t value) {
    if (history_ < 3) {
      x_[history_++] = value;
      return;
    }
    // x_[0..2] = y[k-3], y[k-2], y[k-1]; value = y[k].
    const double d2 = static_cast<double>(value - 2 * x_[2] + x_[1]);
    const double d3 = static_cast<double>(value - 3 * x_[2] + 3 * x_[1] - x_[0]);
    x_[0] = x_[1];
    x_[1] = x_[2];
    x_[2] = value;
    batch_d2_ += d2 * d2;
    batch_d3_ += d3 * d3;
    if (++batch_terms_ == kBatchSamples) close_batch();
  }
  // A gap: nothing is differenced across it.
  void restart() { history_ = 0; }

  std::uint64_t terms() const { return terms_ + batch_terms_; }
  // The estimate now; unidentified (with an upper bound when there is one) before 8 terms.
  DifferenceNoiseEstimate estimate(double tau0_s, double scale) const;
  // E[(D^3 y)^2] / 20: the per-sample white variance with the rounding in it (integer
  // units^2), the still detector's floor; 0 before any term.
  double raw_white_variance() const;

 private:
  void close_batch();

  double rounding_variance_;
  std::int64_t x_[3] = {0, 0, 0};
  unsigned history_ = 0;
  double batch_d2_ = 0, batch_d3_ = 0;
  std::uint64_t batch_terms_ = 0;
  // Totals over closed batches, and the batch means' first and second moments.
  double sum_d2_ = 0, sum_d3_ = 0;
  std::uint64_t terms_ = 0;
  std::uint64_t batches_ = 0;
  double sum_a_ = 0, sum_aa_ = 0;  // a from the 3rd difference alone, per batch
  double sum_b_ = 0, sum_bb_ = 0;  // b from the pair, per batch
  double sum_j_ = 0, sum_jj_ = 0;  // a from the pair, per batch
};

}  // namespace vimu::host::motion
