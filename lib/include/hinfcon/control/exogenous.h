#pragma once
// Exogenous disturbance channels of the closed loop (issue 7): time functions w_i(t) added to the
// plant or to the controller's measurements, switchable from a scenario's [disturbance] table or
// from the command line (--disturbance SPEC).
//
// How each channel enters (paper/NOTES.md closed loop M σ̇ + C σ = (1+α) f̃ + Ω1ᵀΦ̃1 + v + (τ − τ_d)):
//   torque    w_τ ∈ Rⁿ, N m: additive actuator torque, τ = N(u) + w_τ. It is part of d (69),
//             d = τ − τ_d − Ω2ᵀ(Φ2 − Φ̂2), and is weighed by the d channel's γ (γ3 in (96), γ2 in
//             (107)).
//   force     w_λ ∈ Rᵐ, N: error of the force sensor, which measures the multiplier (the contact
//             force): the controller sees f̃_c = Jᵀ(λ + w_λ − λ_d) in (28), (29), (33), (72). Since
//             the plant feels the true f̃ = f̃_c − Jᵀw_λ, the closed loop becomes
//             M σ̇ + C σ = (1+α) f̃_c + Ω1ᵀΦ̃1 + v + (τ − τ_d) − Jᵀw_λ, μ̇ = −κμ − κ f̃_c, i.e. the
//             virtual system (82)/(98) with f̃ := f̃_c (weighed by γ1 in (96); in (107) the f̃ term
//             vanishes because f̃_c still lies in the range of Jᵀ, (16)) and −Jᵀw_λ added to d.
//   velocity  w_v ∈ Rⁿ, rad/s: error of the joint-velocity measurement, θ̇_m = θ̇ + w_v, used by
//             the controller wherever it reads θ̇ (s (27), θ̈_r¹ (33), L̇, Ω1 (36)). The paper has no
//             γ for it. Decision: the storage and the output stay those of the true state
//             x = [σ; μ] (σ from the true θ̇), and the error's effect on the plant is written as an
//             equivalent torque added to d, d_v = (Ω1cᵀ − Ω1ᵀ)Φ1 + (v_c − v(x)) (regressor with the
//             measured minus the true velocities, times the true Φ1, and the stabilizer's error),
//             weighed by the d channel's γ. What no γ covers is the adaptation cross-power
//             π_v = Φ̃2ᵀΩ2(σ_c − σ) (+ Φ̃1ᵀΩ1c(σ − σ_c) when the storage holds Φ̃1), which the
//             adaptation laws (76), (77) inject because they run on the measured σ_c; it is
//             integrated as its own term and the inequality checked is (96)/(107) plus ∫π_v.
// So with every channel on, (96)/(107) holds with f̃ := f̃_c and d := d_inv + w_τ − Jᵀw_λ + d_v,
// up to + ∫π_v, and the energy balance stays an identity (controller.h).
//
// A channel component is a sum of terms; the piecewise-constant ones (step, pulse, pwc) are read
// at the integration segment's start (Measurement::input_time) and report their jumps as
// breakpoints, so the integrator restarts there instead of stepping over them.
#include <string>
#include <vector>

#include "hinfcon/common/kinds.h"

namespace hinfcon {

enum class ExoChannel { kTorque = 0, kForce = 1, kVelocity = 2 };
constexpr int kNumExoChannels = 3;
HINFCON_DEFINE_KINDS(ExoChannel, "channel", 3, {ExoChannel::kTorque, "torque"},
                     {ExoChannel::kForce, "force"}, {ExoChannel::kVelocity, "velocity"});
// "torque", "force", "velocity".
inline const char* exo_channel_name(ExoChannel c) { return name_of(c); }

// The time functions a term can be (below).
enum class SignalKind { kConst, kSine, kStep, kPulse, kPwc, kFourier };
HINFCON_DEFINE_KINDS(SignalKind, "disturbance kind", 6, {SignalKind::kConst, "const"},
                     {SignalKind::kSine, "sine"}, {SignalKind::kStep, "step"},
                     {SignalKind::kPulse, "pulse"}, {SignalKind::kPwc, "pwc"},
                     {SignalKind::kFourier, "fourier"});

// One term of a signal. Arguments (SI units; frequencies in Hz, phases in rad):
//   const(a)                      a
//   sine(a, f[, phase])           a sin(2π f t + phase)
//   step(a, t0)                   a for t ≥ t0
//   pulse(a, t0, t1)              a for t0 ≤ t < t1
//   pwc(t0, t1, v1, …, vK)        v_k on the k-th of K equal intervals of [t0, t1), 0 outside
//   fourier(t0, t1, h0, c1, …, cK) Σ c_k φ_k(t − t0) on [t0, t1], with φ_k the orthonormal basis of
//                                 L²(0, P), P = t1 − t0, of the worst-case search from harmonic h0
//                                 on (h0 = 0: 1/√P first), then √(2/P) cos(2π h t/P), √(2/P) sin(…)
struct DisturbanceTerm {
  ExoChannel channel = ExoChannel::kTorque;
  int component = 0;  // 0-based joint (torque, velocity) or constraint (force) index
  SignalKind kind = SignalKind::kConst;
  std::vector<double> args;

  // Throws ConfigError "<where>: …" for a bad kind, argument count or value.
  void validate(const std::string& where) const;
  double value(double t, double input_time) const;
  // A fourier term's value at t (value() of kFourier), by the angle-addition recurrence.
  double fourier_value(double t) const;
  // Times where the term jumps.
  std::vector<double> jumps() const;
  // "torque1:sine(0.5,1,0)"
  std::string spec() const;
};

struct DisturbanceSpec {
  std::vector<DisturbanceTerm> terms;
  bool empty() const { return terms.empty(); }
  // "none" or the terms joined by ';' — the grammar parse_disturbance_spec reads.
  std::string spec() const;
};

// SPEC := none | TERM (';' TERM)*,  TERM := CHANNEL INDEX ':' KIND '(' NUM (',' NUM)* ')',
// INDEX 1-based, e.g. "torque1:sine(0.5,1);force1:step(2,5)". Throws ConfigError naming the term.
DisturbanceSpec parse_disturbance_spec(const std::string& spec);

// The exogenous input a controller takes: time → w per channel.
class ExogenousInput {
 public:
  virtual ~ExogenousInput() = default;
  // Components of each channel (torque n, force m, velocity n) and whether it is on.
  virtual int size(ExoChannel c) const = 0;
  virtual bool active(ExoChannel c) const = 0;
  // w_c(t) into w[0 .. size(c)); piecewise-constant parts read at input_time (≤ t, same segment).
  virtual void value(ExoChannel c, double t, double input_time, double* w) const = 0;
  // Sorted jump times in (0, T).
  virtual std::vector<double> breakpoints(double T) const = 0;
  virtual std::string describe() const = 0;
};

// An ExogenousInput from a DisturbanceSpec for n joints and m constraints. Throws ConfigError
// when a term's component is out of range.
class SpecExogenousInput final : public ExogenousInput {
 public:
  SpecExogenousInput(DisturbanceSpec spec, int n, int m);
  int size(ExoChannel c) const override { return sizes_[static_cast<int>(c)]; }
  bool active(ExoChannel c) const override { return active_[static_cast<int>(c)]; }
  void value(ExoChannel c, double t, double input_time, double* w) const override;
  std::vector<double> breakpoints(double T) const override;
  std::string describe() const override { return spec_.spec(); }
  const DisturbanceSpec& spec() const { return spec_; }

 private:
  DisturbanceSpec spec_;
  int sizes_[kNumExoChannels];
  bool active_[kNumExoChannels];
};

}  // namespace hinfcon
