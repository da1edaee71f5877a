#include "hinfcon/analysis/worstcase/disturbance_basis.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "hinfcon/common/error.h"

namespace hinfcon::worstcase {

BasisKind parse_basis_kind(const std::string& name) {
  if (name == "pwc") return BasisKind::kPiecewiseConstant;
  if (name == "fourier") return BasisKind::kFourier;
  throw ConfigError("disturbance basis: unknown kind '" + name + "' (known: pwc, fourier)");
}

const char* basis_kind_name(BasisKind kind) {
  return kind == BasisKind::kPiecewiseConstant ? "pwc" : "fourier";
}

void DisturbanceBasis::validate() const {
  const std::string what = "disturbance basis: ";
  if (channels < 1)
    throw ConfigError(what + "channels: expected at least 1, got " + std::to_string(channels));
  if (terms < 1)
    throw ConfigError(what + "K: expected at least 1 term per channel, got " +
                      std::to_string(terms));
  if (!(horizon > 0.0) || !std::isfinite(horizon))
    throw ConfigError(what + "horizon: expected a positive finite time, got " +
                      std::to_string(horizon));
  if (first_harmonic < 0)
    throw ConfigError(what + "first harmonic: expected at least 0, got " +
                      std::to_string(first_harmonic));
  if (kind == BasisKind::kPiecewiseConstant && first_harmonic != 0)
    throw ConfigError(what + "first harmonic: applies to the fourier basis only, got " +
                      std::to_string(first_harmonic) + " with pwc");
}

double DisturbanceBasis::fundamental() const { return 2.0 * kPi / horizon; }

void DisturbanceBasis::fourier_term(int k, int& harmonic, int& kind) const {
  // With h₀ = 0 the constant takes slot 0 and harmonic h ≥ 1 slots 2h − 1 (cos), 2h (sin).
  const int slot = first_harmonic == 0 ? k : k + 2 * first_harmonic - 1;
  harmonic = (slot + 1) / 2;
  kind = slot == 0 ? 0 : (slot % 2 == 1 ? 1 : 2);
}

double DisturbanceBasis::term(int k, double t) const {
  if (kind == BasisKind::kPiecewiseConstant) {
    const double dt = interval();
    const int i = std::min(terms - 1, static_cast<int>(std::floor(t / dt)));
    return i == k && t >= 0.0 && t <= horizon ? 1.0 / std::sqrt(dt) : 0.0;
  }
  int h, type;
  fourier_term(k, h, type);
  if (type == 0) return 1.0 / std::sqrt(horizon);
  const double phase = h * fundamental() * t;
  return std::sqrt(2.0 / horizon) * (type == 1 ? std::cos(phase) : std::sin(phase));
}

void DisturbanceBasis::evaluate(const Eigen::VectorXd& c, double t,
                                Eigen::Ref<Eigen::VectorXd> w) const {
  check_size("disturbance coefficients", size(), c.size());
  check_size("disturbance w", channels, w.size());
  w.setZero();
  if (kind == BasisKind::kPiecewiseConstant) {
    if (t < 0.0 || t > horizon) return;
    const int k = std::min(terms - 1, static_cast<int>(std::floor(t / interval())));
    const double scale = term(k, t);
    for (int ch = 0; ch < channels; ++ch) w[ch] = c[ch * terms + k] * scale;
    return;
  }
  for (int k = 0; k < terms; ++k) {
    const double phi = term(k, t);
    for (int ch = 0; ch < channels; ++ch) w[ch] += c[ch * terms + k] * phi;
  }
}

}  // namespace hinfcon::worstcase
