#include "hinfcon/reports/claims.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "hinfcon/common/error.h"

namespace hinfcon::reports {

namespace {

Claim make(const ClaimText& t, Verdict v, std::string measured, std::string reason) {
  return Claim{t.claim,          t.reference, t.experiment, std::move(measured),
               v,                std::move(reason), t.kind};
}

}  // namespace

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

Series series_of(const Trajectory& tr, Signal signal, int k) {
  Series s;
  const int c = tr.column(signal, k);
  const int ct = tr.column(Signal::kTime);
  for (const auto& r : tr.rows) {
    s.t.push_back(r[ct]);
    s.y.push_back(r[c]);
  }
  return s;
}

Series stacked_norm(const Trajectory& tr, const std::vector<Signal>& signals) {
  std::vector<int> cols;
  for (Signal sig : signals)
    for (int i = 0; i < tr.columns.size(sig); ++i) cols.push_back(tr.column(sig, i));
  if (cols.empty()) {
    std::string all;
    for (Signal sig : signals)
      all += (all.empty() ? "" : ", ") + std::string(signal_info(sig).name) + "1";
    throw ConfigError("trajectory has no column " + all);
  }
  Series s;
  for (const auto& r : tr.rows) {
    double sum = 0.0;
    for (int c : cols) sum += r[c] * r[c];
    s.t.push_back(r[0]);
    s.y.push_back(std::sqrt(sum));
  }
  return s;
}

Series norm_of(const Trajectory& tr, Signal s) { return stacked_norm(tr, {s}); }

double rms_from(const Series& s, double t_from) {
  double sum = 0.0;
  long n = 0;
  for (std::size_t k = 0; k < s.t.size(); ++k)
    if (s.t[k] >= t_from) {
      sum += s.y[k] * s.y[k];
      ++n;
    }
  if (n == 0) throw ConfigError("no sample at or after t = " + fmt(t_from) + " s");
  return std::sqrt(sum / static_cast<double>(n));
}

double max_abs_from(const Series& s, double t_from) {
  double m = 0.0;
  bool any = false;
  for (std::size_t k = 0; k < s.t.size(); ++k)
    if (s.t[k] >= t_from) {
      m = std::max(m, std::abs(s.y[k]));
      any = true;
    }
  if (!any) throw ConfigError("no sample at or after t = " + fmt(t_from) + " s");
  return m;
}

Extremum maximum(const Series& s) {
  Extremum e{-std::numeric_limits<double>::infinity(), 0.0};
  for (std::size_t k = 0; k < s.t.size(); ++k)
    if (s.y[k] > e.value) e = Extremum{s.y[k], s.t[k]};
  return e;
}

LogLogFit fit_loglog(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size())
    throw ConfigError("log-log fit: expected as many y as x, got " + std::to_string(y.size()) +
                      " and " + std::to_string(x.size()));
  if (x.size() < 2)
    throw ConfigError("log-log fit: expected at least 2 points, got " + std::to_string(x.size()));
  const std::size_t n = x.size();
  std::vector<double> lx(n), ly(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (!(x[k] > 0.0) || !(y[k] > 0.0))
      throw ConfigError("log-log fit: point " + std::to_string(k + 1) + " is not positive (" +
                        fmt(x[k]) + ", " + fmt(y[k]) + ")");
    lx[k] = std::log10(x[k]);
    ly[k] = std::log10(y[k]);
  }
  double mx = 0.0, my = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    mx += lx[k] / n;
    my += ly[k] / n;
  }
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    sxx += (lx[k] - mx) * (lx[k] - mx);
    sxy += (lx[k] - mx) * (ly[k] - my);
  }
  if (!(sxx > 0.0)) throw ConfigError("log-log fit: every x is the same");
  LogLogFit f;
  f.points = static_cast<int>(n);
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  if (n > 2) {
    double rss = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double e = ly[k] - f.intercept - f.slope * lx[k];
      rss += e * e;
    }
    f.slope_se = std::sqrt(rss / static_cast<double>(n - 2) / sxx);
  }
  return f;
}

Envelope window_envelope(const Series& s, double t_from, double window) {
  if (!(window > 0.0)) throw ConfigError("envelope: window must be positive, got " + fmt(window));
  Envelope e;
  if (s.t.empty()) return e;
  const double t_end = s.t.back();
  for (double a = t_from; a + window <= t_end + 1e-9 * window; a += window) {
    double m = -1.0;
    for (std::size_t k = 0; k < s.t.size(); ++k)
      if (s.t[k] >= a && s.t[k] <= a + window) m = std::max(m, std::abs(s.y[k]));
    if (m >= 0.0) {
      e.t.push_back(a + 0.5 * window);
      e.y.push_back(m);
    }
  }
  return e;
}

Claim decay_claim(const ClaimText& text, const Series& s, double t_from, double window) {
  const Envelope e = window_envelope(s, t_from, window);
  if (e.t.size() < 3)
    throw ConfigError("decay: expected at least 3 windows of " + fmt(window) + " s after t = " +
                      fmt(t_from) + " s, got " + std::to_string(e.t.size()));
  for (double v : e.y)
    if (!(v > 0.0))
      return make(text, Verdict::kHolds, "envelope reached 0 by t = " + fmt(e.t.back()) + " s",
                  "the signal vanished exactly");
  const LogLogFit f = fit_loglog(e.t, e.y);
  const double ratio = e.y.back() / e.y.front();
  const std::string measured = "envelope ∝ t^(" + fmt(f.slope) + " ± " + fmt(f.slope_se) +
                               ") on [" + fmt(t_from) + ", " + fmt(e.t.back() + 0.5 * window) +
                               "] s: " + fmt(e.y.front()) + " → " + fmt(e.y.back());
  const bool trend = f.slope + 2.0 * f.slope_se < 0.0;
  const bool drop = ratio <= 0.8;
  const bool ok = trend && drop;
  std::string reason;
  if (ok)
    reason = "decreasing (slope + 2 SE < 0) and " + fmt(100.0 * (1.0 - ratio)) +
             " % lower at the end; asymptotic convergence cannot be shown on a finite horizon";
  else if (!trend)
    reason = "no significant decrease of the envelope (slope + 2 SE >= 0)";
  else
    reason = "the envelope fell only " + fmt(100.0 * (1.0 - ratio)) + " % (< 20 %)";
  return make(text, ok ? Verdict::kHolds : Verdict::kFails, measured, reason);
}

Claim dissipation_claim(const ClaimText& text, const std::vector<CheckedRun>& runs) {
  if (runs.empty()) throw ConfigError("dissipation: no run to check");
  bool ok = true;
  double worst_d = -std::numeric_limits<double>::infinity(), worst_margin = 0.0;
  std::string worst, failing;
  for (const CheckedRun& r : runs) {
    const Extremum d = maximum(series_of(*r.traj, Signal::kDissipationResidual));
    const double e = r.traj->max_abs(Signal::kEnergyBalance);
    const double tol = std::max(10.0 * e, 1e-10);
    if (d.value > tol) {
      ok = false;
      failing += (failing.empty() ? "" : "; ") + r.label + ": max D = " + fmt(d.value) +
                 " at t = " + fmt(d.t) + " s > " + fmt(tol);
    }
    if (d.value > worst_d) {
      worst_d = d.value;
      worst_margin = tol;
      worst = r.label;
    }
  }
  const std::string measured = "max D = " + fmt(worst_d) + " (" + worst + ") over " +
                               std::to_string(runs.size()) + " run" +
                               (runs.size() == 1 ? "" : "s");
  if (ok)
    return make(text, Verdict::kHolds, measured,
                "max D ≤ max(10 max|E|, 1e-10) on every run (worst margin " + fmt(worst_margin) +
                    ")");
  return make(text, Verdict::kFails, measured, "D > 0 beyond the integration error: " + failing);
}

Claim energy_balance_claim(const ClaimText& text, const std::vector<CheckedRun>& runs, double rtol,
                           const CheckedRun& loose, const CheckedRun& tight, double tighten) {
  if (runs.empty()) throw ConfigError("energy balance: no run to check");
  bool ok = true;
  double worst = 0.0;
  std::string worst_label, failing;
  for (const CheckedRun& r : runs) {
    const double e = r.traj->max_abs(Signal::kEnergyBalance);
    const double s = r.traj->max_abs(Signal::kStorage);
    const double bound = 100.0 * rtol * std::max(1.0, s);
    if (e > bound) {
      ok = false;
      failing += (failing.empty() ? "" : "; ") + r.label + ": " + fmt(e) + " > " + fmt(bound);
    }
    if (e >= worst) {
      worst = e;
      worst_label = r.label;
    }
  }
  const double e_loose = loose.traj->max_abs(Signal::kEnergyBalance);
  const double e_tight = tight.traj->max_abs(Signal::kEnergyBalance);
  const double drop = e_tight > 0.0 ? e_loose / e_tight : std::numeric_limits<double>::infinity();
  const bool converges = drop >= std::sqrt(tighten);
  const std::string measured = "max|E| = " + fmt(worst) + " (" + worst_label + "); " +
                               loose.label + ": " + fmt(e_loose) + " → " + fmt(e_tight) +
                               " with tolerances / " + fmt(tighten);
  if (ok && converges)
    return make(text, Verdict::kHolds, measured,
                "max|E| ≤ 100 rtol max(1, max S) on every run, and it fell " + fmt(drop) +
                    "x (≥ √" + fmt(tighten) + ") with tighter tolerances: integration error");
  std::string why;
  if (!ok) why = "above the integration-error bound: " + failing;
  if (!converges)
    why += std::string(why.empty() ? "" : "; ") + "fell only " + fmt(drop) + "x (< √" +
           fmt(tighten) + ") with tighter tolerances: not integration error";
  return make(text, Verdict::kFails, measured, why);
}

Claim bound_claim(const ClaimText& text, const std::string& what, double value, Bound sense,
                  double bound, const std::string& unit, const std::string& why) {
  const bool at_most = sense == Bound::kAtMost;
  const std::string u = unit.empty() ? "" : " " + unit;
  if (!std::isfinite(value))
    return make(text, Verdict::kInconclusive, what + " = " + fmt(value) + u,
                "no finite evidence (" + what + " is " + fmt(value) +
                    "): the bound can be neither confirmed nor refuted");
  const bool ok = at_most ? value <= bound : value > bound;
  const std::string rel = ok ? (at_most ? "<=" : ">") : (at_most ? ">" : "<=");
  return make(text, ok ? Verdict::kHolds : Verdict::kFails,
              what + " = " + fmt(value) + u + " " + rel + " " + fmt(bound) + u,
              std::string(ok ? "within" : "violates") + " the bound " + (at_most ? "<= " : "> ") +
                  fmt(bound) + u + (why.empty() ? "" : ": " + why));
}

Claim existence_claim(const ClaimText& text, const std::vector<CheckedRun>& runs) {
  if (runs.empty()) throw ConfigError("existence: no run to check");
  const CheckedRun* first = nullptr;
  std::string last_ok;
  for (const CheckedRun& r : runs) {
    if (r.traj->stopped_early) {
      if (!first) first = &r;
    } else if (!first) {
      last_ok = r.label;
    }
  }
  if (!first)
    return make(text, Verdict::kHolds,
                "no stop in " + std::to_string(runs.size()) + " run" + (runs.size() == 1 ? "" : "s"),
                "every run went through its horizon");
  const StopInfo& st = first->traj->stop;
  const std::string measured =
      first->label + ": " + std::string(name_of(st.kind)) + " at t = " + fmt(st.time) + " s" +
      (st.certified ? " (certified)" : "") +
      (last_ok.empty() ? std::string() : "; runs through up to " + last_ok);
  const bool decisive = (is_fold(st.kind) || st.kind == StopKind::kNoSolutionAtStart) && st.certified;
  if (!decisive)
    return make(text, Verdict::kInconclusive, measured,
                "a run stopped, but not at a fold certified by the interval enclosures: " +
                    (st.evidence.empty() ? st.reason : st.evidence));
  return make(text, Verdict::kFails, measured,
              "the loop lost its physical root (certified): no continuous-time solution");
}

Claim residual_region_claim(const ClaimText& text, const std::vector<TailBalance>& points,
                            const std::string& description) {
  if (points.empty())
    return make(text, Verdict::kInconclusive, "no run reached its horizon" + description,
                "no tail to check");
  std::string violated, transient;
  double worst_share = 0.0;  // lhs / (release + dterm)
  int stationary = 0;
  for (const TailBalance& p : points) {
    const double slack = kQuadratureTol * (p.lhs + std::abs(p.release) + p.dterm);
    if (!(p.lhs <= p.release + p.dterm + slack))
      violated += (violated.empty() ? "" : "; ") + p.label + ": " + fmt(p.lhs) + " > " +
                  fmt(p.release) + " + " + fmt(p.dterm);
    if (std::abs(p.release) <= kStationaryRatio * p.dterm)
      ++stationary;
    else
      transient += (transient.empty() ? "" : "; ") + p.label + ": released " + fmt(p.release) +
                   " J vs d term " + fmt(p.dterm) + " J";
    if (p.release + p.dterm > 0.0) worst_share = std::max(worst_share, p.lhs / (p.release + p.dterm));
  }
  const std::string measured = "tail [" + fmt(points.front().t0) + ", " + fmt(points.front().t1) +
                               "] s: largest int(l) / (release + int(delta)) = " + fmt(worst_share) +
                               "; stationary " + std::to_string(stationary) + " of " +
                               std::to_string(points.size()) + description;
  if (!violated.empty())
    return make(text, Verdict::kFails, measured,
                "the integrated inequality is violated beyond the quadrature tolerance: " + violated);
  if (stationary == static_cast<int>(points.size()))
    return make(text, Verdict::kHolds, measured,
                "the integrated inequality holds on every tail, and every tail is stationary "
                "(|release| <= " + fmt(kStationaryRatio) + " d term): the mean-square residual "
                "lies in the region the d term bounds");
  return make(text, Verdict::kInconclusive, measured,
              "still transient: the inequality holds, but the storage released on the tail is "
              "not small against the d term (" + transient + "), so the tail is not yet the "
              "residual region");
}

Claim compensation_claim(const ClaimText& text, const std::string& what,
                         const std::vector<double>& ratios) {
  if (ratios.empty()) throw ConfigError("compensation: no case to compare");
  const double n = static_cast<double>(ratios.size());
  double mean = 0.0, lo = ratios.front(), hi = ratios.front();
  for (double r : ratios) {
    mean += r / n;
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  double var = 0.0;
  for (double r : ratios) var += (r - mean) * (r - mean) / std::max(1.0, n - 1.0);
  const double se = std::sqrt(var / n);
  const std::string measured = what + " with/without the inverse over " +
                               std::to_string(ratios.size()) + " case" +
                               (ratios.size() == 1 ? "" : "s") + ": mean ratio " + fmt(mean) +
                               " (range " + fmt(lo) + " to " + fmt(hi) + ", SE " + fmt(se) + ")";
  if (!std::isfinite(mean))
    return make(text, Verdict::kInconclusive, measured, "a ratio is not finite");
  if (mean >= 1.0) return make(text, Verdict::kFails, measured, "mean ratio >= 1: no improvement");
  if (ratios.size() < 2)
    return make(text, Verdict::kInconclusive, measured, "one case: no spread to judge a margin by");
  if (hi < 1.0 && mean + 2.0 * se < 1.0)
    return make(text, Verdict::kHolds, measured,
                "every ratio < 1 and mean + 2 SE < 1: an improvement beyond the cases' spread");
  return make(text, Verdict::kInconclusive, measured,
              "mean < 1 but some case does not improve or the margin is within 2 SE");
}

Claim boolean_claim(const ClaimText& text, bool holds, const std::string& measured,
                    const std::string& reason) {
  return make(text, holds ? Verdict::kHolds : Verdict::kFails, measured, reason);
}

Claim inconclusive(const ClaimText& text, const std::string& measured, const std::string& reason) {
  return make(text, Verdict::kInconclusive, measured, reason);
}

Claim not_applicable(const ClaimText& text, const std::string& reason) {
  return make(text, Verdict::kNotApplicable, "—", reason);
}

}  // namespace hinfcon::reports
