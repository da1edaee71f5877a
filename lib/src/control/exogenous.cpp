#include "hinfcon/control/exogenous.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {

std::string num(double x) { return format_number(x); }

}  // namespace

void DisturbanceTerm::validate(const std::string& where) const {
  const size_t na = args.size();
  auto need = [&](size_t lo, size_t hi, const char* form) {
    if (na < lo || na > hi)
      throw ConfigError(where + ": " + name_of(kind) + " takes " + form + ", got " + std::to_string(na) +
                        " arguments");
  };
  for (double a : args)
    if (!std::isfinite(a)) throw ConfigError(where + ": arguments must be finite numbers");
  if (component < 0) throw ConfigError(where + ": component index must be at least 1");
  switch (kind) {
    case SignalKind::kConst: need(1, 1, "(amplitude)"); break;
    case SignalKind::kSine: need(2, 3, "(amplitude, frequency in Hz[, phase in rad])"); break;
    case SignalKind::kStep: need(2, 2, "(amplitude, time)"); break;
    case SignalKind::kPulse:
      need(3, 3, "(amplitude, start, end)");
      if (!(args[2] > args[1])) throw ConfigError(where + ": pulse needs end > start");
      break;
    case SignalKind::kPwc:
      need(3, static_cast<size_t>(-1), "(start, end, v1, ..., vK) with K >= 1");
      if (!(args[1] > args[0])) throw ConfigError(where + ": pwc needs end > start");
      break;
    case SignalKind::kFourier:
      need(4, static_cast<size_t>(-1), "(start, end, first harmonic, c1, ..., cK) with K >= 1");
      if (!(args[1] > args[0])) throw ConfigError(where + ": fourier needs end > start");
      if (!(args[2] >= 0.0) || args[2] != std::floor(args[2]))
        throw ConfigError(where + ": fourier: the first harmonic must be a whole number >= 0, got " +
                          num(args[2]));
      break;
  }
}

double DisturbanceTerm::value(double t, double input_time) const {
  const std::vector<double>& a = args;
  if (kind == SignalKind::kConst) return a[0];
  if (kind == SignalKind::kSine)
    return a[0] * std::sin(2.0 * kPi * a[1] * t + (a.size() > 2 ? a[2] : 0.0));
  // Piecewise-constant terms: the value of the piece the integration segment started in.
  const double tp = input_time;
  if (kind == SignalKind::kStep) return tp >= a[1] ? a[0] : 0.0;
  if (kind == SignalKind::kPulse) return tp >= a[1] && tp < a[2] ? a[0] : 0.0;
  if (kind == SignalKind::kPwc) {
    const int K = static_cast<int>(a.size()) - 2;
    if (tp < a[0] || tp >= a[1]) return 0.0;
    const double P = a[1] - a[0];
    int k = std::min(K - 1, static_cast<int>(std::floor((tp - a[0]) / P * K)));
    // the piece edges are the breakpoints a0 + P k/K exactly (jumps()), whatever the rounding
    if (k + 1 < K && tp >= a[0] + P * (k + 1) / K) ++k;
    if (k > 0 && tp < a[0] + P * k / K) --k;
    return a[2 + k];
  }
  if (kind == SignalKind::kFourier) return fourier_value(t);
  return 0.0;
}

// Σ c_k φ_k(t − t0) of a fourier term. The harmonics h0, h0 + 1, … of one evaluation share the
// angle θ = 2π (t − t0)/P: cos(h θ), sin(h θ) follow from those of h − 1 by the angle-addition
// formulas (one complex multiplication by e^{iθ}) instead of a cos or sin per term, which the
// worst-case search over a Fourier basis paid at every right-hand side. The recurrence's
// rounding grows about one ulp per harmonic, so every kReseed-th harmonic is evaluated directly
// again: |error| ≤ kReseed · 2ε Σ|c_k| √(2/P) beyond the direct formula's own rounding
// (tests/control/test_exogenous.cpp).
double DisturbanceTerm::fourier_value(double t) const {
  constexpr int kReseed = 64;
  const std::vector<double>& a = args;
  if (t < a[0] || t > a[1]) return 0.0;
  const double P = a[1] - a[0], s = t - a[0];
  const int h0 = static_cast<int>(a[2]), K = static_cast<int>(a.size()) - 3;
  const double amp = std::sqrt(2.0 / P), theta = 2.0 * kPi * s / P;
  const double C = std::cos(theta), S = std::sin(theta);
  double w = 0.0, ch = 0.0, sh = 0.0;
  int have = -1;  // the harmonic whose cos, sin are in ch, sh
  for (int k = 0; k < K; ++k) {
    // the slot numbering of worstcase::DisturbanceBasis::fourier_term
    const int slot = h0 == 0 ? k : k + 2 * h0 - 1;
    const int h = (slot + 1) / 2;
    if (slot == 0) {
      w += a[3 + k] / std::sqrt(P);
      continue;
    }
    if (have != h) {
      if (have >= 0 && h == have + 1 && (h - h0) % kReseed != 0) {
        const double c1 = ch * C - sh * S;  // e^{i h θ} = e^{i (h − 1) θ} e^{i θ}
        sh = sh * C + ch * S;
        ch = c1;
      } else {
        const double ph = 2.0 * kPi * h * s / P;  // the direct formula's argument
        ch = std::cos(ph);
        sh = std::sin(ph);
      }
      have = h;
    }
    w += a[3 + k] * amp * (slot % 2 == 1 ? ch : sh);
  }
  return w;
}

std::vector<double> DisturbanceTerm::jumps() const {
  if (kind == SignalKind::kStep) return {args[1]};
  if (kind == SignalKind::kPulse) return {args[1], args[2]};
  std::vector<double> j;
  if (kind == SignalKind::kPwc) {
    const int K = static_cast<int>(args.size()) - 2;
    for (int k = 0; k <= K; ++k) j.push_back(args[0] + (args[1] - args[0]) * k / K);
  }
  if (kind == SignalKind::kFourier) j = {args[0], args[1]};
  return j;
}

std::string DisturbanceTerm::spec() const {
  std::string s = std::string(exo_channel_name(channel)) + std::to_string(component + 1) + ":" +
                  name_of(kind) + "(";
  for (size_t i = 0; i < args.size(); ++i) s += (i ? "," : "") + num(args[i]);
  return s + ")";
}

std::string DisturbanceSpec::spec() const {
  if (terms.empty()) return "none";
  std::string s;
  for (const auto& t : terms) s += (s.empty() ? "" : ";") + t.spec();
  return s;
}

DisturbanceSpec parse_disturbance_spec(const std::string& text) {
  DisturbanceSpec out;
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  const std::string all = trim(text);
  if (all == "none" || all.empty()) return out;
  size_t pos = 0;
  while (pos <= all.size()) {
    const size_t end = std::min(all.find(';', pos), all.size());
    const std::string item = trim(all.substr(pos, end - pos));
    pos = end + 1;
    if (item.empty()) continue;
    const std::string where = "--disturbance: term '" + item + "'";
    const size_t colon = item.find(':'), open = item.find('('), close = item.rfind(')');
    if (colon == std::string::npos || open == std::string::npos || close != item.size() - 1 ||
        open < colon)
      throw ConfigError(where + ": expected CHANNEL INDEX:KIND(ARGS), e.g. torque1:sine(0.5,1)");
    const std::string head = trim(item.substr(0, colon));
    DisturbanceTerm term;
    bool found = false;
    for (int c = 0; c < kNumExoChannels && !found; ++c) {
      const std::string name = exo_channel_name(static_cast<ExoChannel>(c));
      if (head.compare(0, name.size(), name) == 0) {
        const std::string idx = head.substr(name.size());
        char* e = nullptr;
        const long i = std::strtol(idx.c_str(), &e, 10);
        if (idx.empty() || *e != '\0' || i < 1)
          throw ConfigError(where + ": expected a 1-based component index after '" + name + "'");
        term.channel = static_cast<ExoChannel>(c);
        term.component = static_cast<int>(i - 1);
        found = true;
      }
    }
    if (!found)
      throw ConfigError(where + ": unknown channel '" + head +
                        "' (known: torque, force, velocity, each followed by its index)");
    term.kind = parse_kind<SignalKind>(trim(item.substr(colon + 1, open - colon - 1)), where);
    const std::string list = item.substr(open + 1, close - open - 1);
    size_t p = 0;
    while (p <= list.size()) {
      const size_t q = std::min(list.find(',', p), list.size());
      const std::string a = trim(list.substr(p, q - p));
      p = q + 1;
      if (a.empty() && q == list.size() && term.args.empty()) break;
      char* e = nullptr;
      const double v = std::strtod(a.c_str(), &e);
      if (a.empty() || *e != '\0')
        throw ConfigError(where + ": '" + a + "' is not a number");
      term.args.push_back(v);
    }
    term.validate(where);
    out.terms.push_back(std::move(term));
  }
  return out;
}

SpecExogenousInput::SpecExogenousInput(DisturbanceSpec spec, int n, int m)
    : spec_(std::move(spec)), sizes_{n, m, n}, active_{false, false, false} {
  for (const auto& t : spec_.terms) {
    const int c = static_cast<int>(t.channel);
    t.validate("disturbance " + t.spec());
    if (t.component >= sizes_[c])
      throw ConfigError("disturbance " + t.spec() + ": the " + exo_channel_name(t.channel) +
                        " channel has " + std::to_string(sizes_[c]) + " components");
    active_[c] = true;
  }
}

void SpecExogenousInput::value(ExoChannel c, double t, double input_time, double* w) const {
  const int ci = static_cast<int>(c);
  for (int i = 0; i < sizes_[ci]; ++i) w[i] = 0.0;
  for (const auto& term : spec_.terms)
    if (term.channel == c) w[term.component] += term.value(t, input_time);
}

std::vector<double> SpecExogenousInput::breakpoints(double T) const {
  std::vector<double> b;
  for (const auto& term : spec_.terms)
    for (double j : term.jumps())
      if (j > 0.0 && j < T) b.push_back(j);
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

}  // namespace hinfcon
