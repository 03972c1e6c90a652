#include "vimu/host/allan/noise_terms.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <complex>

#include "vimu/protocol/error_terms.hpp"

namespace vimu::host::allan {
namespace {

using protocol::AxisTerm;

const TermInfo kTerms[kTermKinds] = {
    {TermKind::Quantization,
     "quantization",
     protocol::axis_term(AxisTerm::QuantizationNoise).allan_letter,
     1,
     {"value", nullptr, nullptr},
     true},
    {TermKind::White, "white_noise", protocol::axis_term(AxisTerm::WhiteNoise).allan_letter, 1, {"value", nullptr, nullptr}, true},
    {TermKind::BiasInstability, "bias_instability", 'B', 1, {"value", nullptr, nullptr}, true},
    {TermKind::RandomWalk, "random_walk", protocol::axis_term(AxisTerm::BiasRandomWalk).allan_letter, 1, {"value", nullptr, nullptr}, true},
    {TermKind::RateRamp, "rate_ramp", 'R', 1, {"value", nullptr, nullptr}, true},
    // The device-profile terms' fields, as the profile table has them.
    {TermKind::GaussMarkov, protocol::profile_key(AxisTerm::GaussMarkov), 0, 2, protocol::axis_term(AxisTerm::GaussMarkov).field_names,
     true},
    {TermKind::Sinusoid, "sinusoid", 0, 2, protocol::axis_term(AxisTerm::Sinusoids).field_names, true},
    {TermKind::Oscillation, "oscillation", 0, 3, protocol::axis_term(AxisTerm::Oscillations).field_names, true},
    {TermKind::Rounding, "rounding", 0, 1, {"lsb", nullptr, nullptr}, false},
};
static_assert(sizeof(kTerms) / sizeof(kTerms[0]) == kTermKinds);

// 4 V(m) - V(2m) for AR(1) of unit variance, phi = exp(-x): closed form, or its series when
// m x is small (the series in x with exact polynomial moments). The closed form cancels twice (about 1/(m x)^2 of its rounding survives),
// so it runs in long double below m x = 1e-2: 1e-11 relative or better where the series stops (m x = 1e-4).
double ar1_second_difference(double m, double x) {
  const double a = m * x;
  if (a < 1e-4) {
    // sum_k (-x)^k / k! * sum_ij w_i w_j |i - j|^k, the moments being polynomials in m; the
    // first omitted term is (m x)^3 of the first.
    const double m2 = m * m, m4 = m2 * m2;
    return x * m * (4 * m2 + 2) / 3 - x * x * m4 + x * x * x * m * (21 * m4 - 5 * m2 - 1) / 45 - x * x * x * x * m4 * (2 * m2 - 1) / 12;
  }
  auto second_difference = [m, x](auto real) {
    using Real = decltype(real);
    const Real xl = x;
    auto v = [xl](Real n) {                     // variance of a sum of n unit-variance AR(1) samples
      const Real d = -std::expm1(-xl);          // 1 - phi
      const Real big_d = -std::expm1(-n * xl);  // 1 - phi^n
      return (n * d * (2 - d) - 2 * (1 - d) * big_d) / (d * d);
    };
    return static_cast<double>(4 * v(static_cast<Real>(m)) - v(2 * static_cast<Real>(m)));
  };
  // double where its rounding, amplified by about 1 / (m x)^2, stays below 1e-11.
  return a >= 1e-2 ? second_difference(0.0) : second_difference(0.0L);
}

// 4 V(m) - V(2m) for unit variance and autocovariance Re(z^|k|), z = phi e^(i w): V(n) =
// n + 2 Re sum_{k=1}^{n-1} (n - k) z^k = n + 2 Re[z (n (1 - z) - (1 - z^n)) / (1 - z)^2].
// The sums cancel by about 1 / |1 - z|^2: double while |1 - z| > 0.01 (1e-12 relative; a band
// above a six-hundredth of the rate), long double below.
template <typename Real>
Real turning_ar1_second_difference_in(Real m, Real phi, Real omega) {
  using Complex = std::complex<Real>;
  const Complex z = std::polar(phi, omega);
  const Complex zm = std::polar(std::exp(m * std::log(phi)), std::fmod(m * omega, 2 * static_cast<Real>(std::numbers::pi)));
  const Complex one_minus_z = Complex(1) - z;
  const Complex d = one_minus_z * one_minus_z;
  const Real d_norm = std::norm(d);
  auto v = [&](Real n, Complex zn) {  // Re(w / d) as Re(w conj(d)) / |d|^2 (no complex division)
    return n + 2 * std::real(z * (n * one_minus_z - (Complex(1) - zn)) * std::conj(d)) / d_norm;
  };
  return 4 * v(m, zm) - v(2 * m, zm * zm);
}
double turning_ar1_second_difference(double m, double phi, double omega) {
  if (std::norm(1.0 - std::polar(phi, omega)) > 1e-4) return turning_ar1_second_difference_in<double>(m, phi, omega);
  return static_cast<double>(turning_ar1_second_difference_in<long double>(m, phi, omega));
}

// 4 V(m) - V(2m) for a moving average over L samples of unit-variance white noise.
double moving_average_second_difference(double m, unsigned length) {
  auto v = [length](double n) {
    double total = n / length;  // r(0) = 1 / L
    for (unsigned h = 1; h < length && h < n; ++h) total += 2 * (n - h) * (length - h) / (static_cast<double>(length) * length);
    return total;
  };
  return 4 * v(m) - v(2 * m);
}

}  // namespace

const TermInfo& term_info(TermKind kind) { return kTerms[static_cast<std::size_t>(kind)]; }

const TermInfo* find_term(const std::string& name) {
  for (const TermInfo& info : kTerms) {
    if (name == info.name) return &info;
  }
  return nullptr;
}

double term_avar(const Term& term, std::uint64_t m_samples, double tau0_s, unsigned filter_samples) {
  const double m = static_cast<double>(m_samples);
  const double tau0 = tau0_s;
  const double tau = m * tau0;
  const double a = term.value[0], b = term.value[1];
  double avar = 0;
  switch (term.kind) {
    case TermKind::Quantization:
      avar = 3 * a * a / (tau * tau);
      break;
    case TermKind::White: {
      const unsigned length = std::max(1U, filter_samples);
      avar = a * a / tau0 * moving_average_second_difference(m, length) / (2 * m * m);
      break;
    }
    case TermKind::BiasInstability:
      avar = kFlickerAvarFactor * a * a;
      break;
    case TermKind::RandomWalk:
      avar = a * a * tau0 * (2 * m * m + 1) / (6 * m);
      break;
    case TermKind::RateRamp:
      avar = a * a * tau * tau / 2;
      break;
    case TermKind::GaussMarkov:
      if (b > 0) avar = a * a * ar1_second_difference(m, tau0 / b) / (2 * m * m);
      break;
    case TermKind::Sinusoid: {
      const double half_turn = std::numbers::pi * b * tau0;  // pi f tau0
      const double s = std::sin(half_turn * m), s0 = std::sin(half_turn);
      if (s0 != 0) avar = a * a * s * s * s * s / (m * m * s0 * s0);
      break;
    }
    case TermKind::Oscillation: {
      const double time = term.value[2];
      if (time <= 0) break;
      const double omega = 2 * std::numbers::pi * b * tau0;
      avar = omega == 0 ? a * a * ar1_second_difference(m, tau0 / time) / (2 * m * m)
                        : a * a * turning_ar1_second_difference(m, std::exp(-tau0 / time), omega) / (2 * m * m);
      break;
    }
    case TermKind::Rounding:
      avar = a * a / 12 / m;
      break;
  }
  return static_cast<double>(avar);
}

double Model::avar(std::uint64_t m, double tau0_s) const {
  double total = 0;
  for (const Term& term : terms) total += term_avar(term, m, tau0_s, filter_samples);
  return total;
}

std::string Model::describe() const {
  std::string out;
  std::array<int, kTermKinds> count{};
  for (const Term& term : terms) ++count[static_cast<std::size_t>(term.kind)];
  for (std::size_t k = 0; k < kTermKinds; ++k) {
    if (count[k] == 0) continue;
    if (!out.empty()) out += " + ";
    if (count[k] > 1) out += std::to_string(count[k]) + " x ";
    out += kTerms[k].name;
    if (static_cast<TermKind>(k) == TermKind::White && filter_samples > 1) out += " (filter " + std::to_string(filter_samples) + ")";
  }
  return out.empty() ? "none" : out;
}

}  // namespace vimu::host::allan
