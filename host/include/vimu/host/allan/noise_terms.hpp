#pragma once
// The noise terms the extended fit knows, as one table (a new term is one entry here and its
// Allan variance in noise_terms.cpp), with each term's Allan variance at cluster size m
// samples of period tau0, exact for the sampled process wherever a closed form exists:
//
//   quantization   Q            3 Q^2 / tau^2 (angle quantization, IEEE Std 952)
//   white          N            discrete white of variance N^2 / tau0 through the sensor's
//                               output filter (a moving average over L samples)
//   bias_instability B          (2 ln 2 / pi) B^2 (flicker floor, the IEEE read-off)
//   random_walk    K            K^2 tau0 (2 m^2 + 1) / (6 m) (steps of variance K^2 tau0; K^2 tau / 3)
//   rate_ramp      R            R^2 tau^2 / 2
//   gauss_markov   sigma, T     AR(1), phi = exp(-tau0 / T), stationary sigma (allan-facts)
//   sinusoid       A, f         A^2 sin^4(pi f tau) / (m^2 sin^2(pi f tau0)) (IEEE 952, sampled)
//   oscillation    sigma, f, T  narrow-band noise: autocovariance sigma^2 phi^|k| cos(2 pi f k tau0),
//                               phi = exp(-tau0 / T) (a Gauss-Markov process turning at f; the
//                               AR(1) sums with the complex ratio phi e^(i 2 pi f tau0))
//   rounding       lsb          the record's own rounding to its LSB, white of variance lsb^2 / 12
//                               (known from the data, never fitted)
// For the stationary terms AVAR(m) = (4 V(m) - V(2m)) / (2 m^2), V(n) the variance of a sum
// of n samples. Units: y is the measured quantity (rad/s, m/s^2): Q in y s, N in y sqrt(s),
// B in y, K in y / sqrt(s), R in y / s, sigma and A in y, T in s, f in Hz, lsb in y.
#include <array>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

namespace vimu::host::allan {

enum class TermKind : std::uint8_t {
  Quantization,
  White,
  BiasInstability,
  RandomWalk,
  RateRamp,
  GaussMarkov,
  Sinusoid,
  Oscillation,
  Rounding
};
inline constexpr std::size_t kTermKinds = 9;
inline constexpr std::size_t kMaxTermParameters = 3;
// The flicker floor's AVAR per B^2: 2 ln 2 / pi.
inline constexpr double kFlickerAvarFactor = 2.0 * std::numbers::ln2 / std::numbers::pi;

struct TermInfo {
  TermKind kind;
  const char* name;
  char letter;                                                  // IEEE Std 952's letter (Q N B K R), 0 for none
  std::uint8_t parameters;                                      // 1 to kMaxTermParameters
  std::array<const char*, kMaxTermParameters> parameter_names;  // as written in reports and profiles
  bool fitted;                                                  // false: known from the data (rounding)
};
const TermInfo& term_info(TermKind kind);
const TermInfo* find_term(const std::string& name);

struct Term {
  TermKind kind = TermKind::White;
  std::array<double, kMaxTermParameters> value{};  // the parameters, SI
};

// One term's Allan variance (y^2) at cluster size m; `filter_samples` is the output
// filter's length (it shapes the white term only).
double term_avar(const Term& term, std::uint64_t m, double tau0_s, unsigned filter_samples = 1);

struct Model {
  std::vector<Term> terms;
  unsigned filter_samples = 1;  // the sensor's output moving average over this many samples
  double avar(std::uint64_t m, double tau0_s) const;
  std::string describe() const;  // e.g. "N(L=3) + Q + K + 2 GM + sinusoid"
};

}  // namespace vimu::host::allan
