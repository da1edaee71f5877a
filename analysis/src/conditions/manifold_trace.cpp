#include "hinfcon/analysis/conditions/manifold_trace.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "detail.h"
#include "hinfcon/analysis/conditions/expression_constraint.h"
#include "hinfcon/common/error.h"

namespace hinfcon::conditions {

using detail::kTwoPi;

namespace {

// Newton tolerance on the step, relative to |θ|: a few ulps.
constexpr double kNewtonStep = 1e-14;
// A Newton step that no longer shrinks below this (relative) is round-off.
constexpr double kStagnation = 1e-11;
// Step acceptance: angle between consecutive tangents and corrector distance (≈ κh²/2).
constexpr double kMaxTurn = 0.2;        // rad
constexpr double kMaxCorrection = 0.1;  // × h
// Two trace points closer than this (rad) are the same point.
constexpr double kSamePoint = 1e-8;
// A point of the curve lies on a segment when the segment's Hermite interpolant passes within
// this fraction of the step (its error is O(h³) relative).
constexpr double kHermiteMiss = 1e-3;

struct Grad {
  double psi;
  Eigen::Vector2d g;  // ∇Ψ = Jᵀ
};

Grad evaluate(const Constraint& c, const Vec& q) {
  VecC psi;
  MatCN J;
  c.value_and_jacobian(q, psi, J);
  return {psi[0], Eigen::Vector2d(J(0, 0), J(0, 1))};
}

// The tangent J gives, J⊥ = (J2, −J1): J J⊥ = 0. Its direction flips through a bifurcation point.
Eigen::Vector2d raw_tangent(const Eigen::Vector2d& g) { return {g[1], -g[0]}; }

Vec vec2(const Eigen::Vector2d& v) {
  Vec out(2);
  out << v[0], v[1];
  return out;
}

// Newton on F(θ) = [Ψ(θ); tᵀ(θ − base) − h] from the predictor in q.
// Converged when the step is at a few ulps, or when it stops shrinking at a level set by
// round-off in Ψ over a small |∇Ψ| (near a bifurcation point).
bool correct(const Constraint& c, const Vec& base, const Vec& t, double h, Vec& q,
             int* iterations) {
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 1; it <= 12; ++it) {
    const Grad e = evaluate(c, q);
    const double f0 = e.psi, f1 = t.dot(q - base) - h;
    const double det = e.g[0] * t[1] - e.g[1] * t[0];
    if (!std::isfinite(f0) || !std::isfinite(det) || det == 0.0) return false;
    const double d0 = (f0 * t[1] - e.g[1] * f1) / det, d1 = (e.g[0] * f1 - t[0] * f0) / det;
    q[0] -= d0;
    q[1] -= d1;
    if (!q.allFinite()) return false;
    const double step = std::max(std::abs(d0), std::abs(d1));
    const double scale = 1.0 + q.lpNorm<Eigen::Infinity>();
    if (step <= kNewtonStep * scale || (step >= 0.5 * previous && step <= kStagnation * scale)) {
      if (iterations) *iterations = it;
      return true;
    }
    previous = step;
  }
  return false;
}

// Cubic Hermite interpolation of the segment at pseudo-arclength s from `from`: an O(h⁴)
// predictor, so that Newton stays on the segment's branch even near a bifurcation point.
Vec hermite(const TracePoint& from, const TracePoint& to, double s) {
  const double h = to.s - from.s, tau = h > 0.0 ? s / h : 0.0, l = (to.q - from.q).norm();
  const double t2 = tau * tau, t3 = t2 * tau;
  return (2 * t3 - 3 * t2 + 1) * from.q + (t3 - 2 * t2 + tau) * l * from.tangent +
         (-2 * t3 + 3 * t2) * to.q + (t3 - t2) * l * to.tangent;
}

// A zero of ∇Ψ (a bifurcation point of Ψ = 0) by Newton on ∇Ψ with the Hessian, whose columns
// are J̇ for θ̇ = e_k.
bool gradient_zero(const Constraint& c, Vec& q) {
  ConstraintEval e;
  Vec qd = Vec::Zero(2);
  for (int it = 0; it < 30; ++it) {
    Eigen::Matrix2d H;
    Eigen::Vector2d g;
    for (int k = 0; k < 2; ++k) {
      qd.setZero();
      qd[k] = 1.0;
      c.evaluate(q, qd, e);
      H.col(k) << e.J_dot(0, 0), e.J_dot(0, 1);
      g[k] = e.J(0, k);
    }
    const double det = H.determinant();
    if (!std::isfinite(det) || det == 0.0) return false;
    const Eigen::Vector2d d = H.inverse() * g;
    q[0] -= d[0];
    q[1] -= d[1];
    if (!q.allFinite()) return false;
    if (d.lpNorm<Eigen::Infinity>() <= kNewtonStep * (1.0 + q.lpNorm<Eigen::Infinity>()))
      return true;
  }
  return false;
}

double wrap_angle(double a) { return a - kTwoPi * std::round(a / kTwoPi); }

// a − b, with the periodic joints' components wrapped into [−π, π].
Vec difference(const std::vector<JointWindow>& w, const Vec& a, const Vec& b) {
  Vec d = a - b;
  for (int k = 0; k < d.size(); ++k)
    if (w[k].periodic) d[k] = wrap_angle(d[k]);
  return d;
}

// Brent's root finder (zeroin) for f on [a, b] with f(a) fb(b) ≤ 0.
template <class F>
double brent_root(const F& f, double a, double b, double fa, double fb, double tol) {
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  double c = a, fc = fa, d = b - a, e = d;
  for (int it = 0; it < 200; ++it) {
    if ((fb > 0.0) == (fc > 0.0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol1 = 2.0 * std::numeric_limits<double>::epsilon() * std::abs(b) + 0.5 * tol;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol1 || fb == 0.0) return b;
    if (std::abs(e) >= tol1 && std::abs(fa) > std::abs(fb)) {
      double p, q, r;
      const double s = fb / fa;
      if (a == c) {
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {
        q = fa / fc;
        r = fb / fc;
        p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol1 * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = m;
        e = m;
      }
    } else {
      d = m;
      e = m;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol1 ? d : (m > 0.0 ? tol1 : -tol1);
    fb = f(b);
  }
  return b;
}

struct Walk {
  std::vector<TracePoint> points;
  std::string end;
};

class Tracer {
 public:
  Tracer(const Constraint& c, const TraceOptions& o, ManifoldTrace& out)
      : c_(c), o_(o), out_(out) {}

  // Walks from `start` along `t0` until a boundary, closure (if allowed), stall or max_length.
  Walk walk(const Vec& start, const Vec& t0, bool allow_closure) {
    Walk w;
    TracePoint cur{start, t0, 0.0};
    w.points.push_back(cur);
    // Sign of J⊥·t along the walk: it changes only through a bifurcation point.
    bool along_raw = raw_tangent(evaluate(c_, start).g).dot(Eigen::Vector2d(t0[0], t0[1])) > 0.0;
    double h = 0.25 * o_.max_step;
    while (true) {
      if (cur.s >= o_.max_length) {
        w.end = "truncated";
        return w;
      }
      Vec q = cur.q + h * cur.tangent;
      int iterations = 0;
      bool ok = correct(c_, cur.q, cur.tangent, h, q, &iterations);
      Eigen::Vector2d tn = Eigen::Vector2d::Zero();
      double turn = 0.0;
      if (ok) {
        tn = raw_tangent(evaluate(c_, q).g);
        ok = tn.norm() > 0.0;
        if (ok) {
          tn.normalize();
          turn = tn[0] * cur.tangent[0] + tn[1] * cur.tangent[1];
          const double correction = (q - cur.q - h * cur.tangent).norm();
          ok = std::abs(turn) >= std::cos(kMaxTurn) && correction <= kMaxCorrection * h;
        }
      }
      if (!ok) {
        h *= 0.5;
        if (h < o_.min_step) {
          w.end = "stalled";
          return w;
        }
        continue;
      }
      if (turn < 0.0) tn = -tn;
      const TracePoint next{q, vec2(tn), cur.s + h};
      if ((turn > 0.0) != along_raw) {  // J⊥ flipped: a bifurcation point inside the step
        along_raw = turn > 0.0;
        record_branch_point(cur, next);
      }
      if (const auto b = boundary_crossing(cur, next)) {
        w.points.push_back(*b);
        w.end = "boundary";
        return w;
      }
      if (allow_closure && w.points.size() >= 2) {
        const Vec dA = difference(out_.windows, cur.q, start);
        const Vec dB = difference(out_.windows, q, start);
        if (t0.dot(dA) < 0.0 && t0.dot(dB) >= 0.0 && dB.norm() < 2.0 * h &&
            tn[0] * t0[0] + tn[1] * t0[1] > 0.5) {
          const Vec closing = q - dB;  // the start, shifted by whole turns next to q
          const double hc = cur.tangent.dot(closing - cur.q);
          Vec check = cur.q + hc * cur.tangent;  // lands on this strand of the curve
          if (hc > 0.0 && correct(c_, cur.q, cur.tangent, hc, check, nullptr) &&
              (check - closing).norm() < kSamePoint) {
            w.points.push_back({closing, t0, cur.s + hc});
            w.end = "closed";
            return w;
          }
        }
      }
      cur = next;
      w.points.push_back(cur);
      if (iterations <= 3) h = std::min(o_.max_step, 1.5 * h);
    }
  }

 private:
  // Between cur and next, J⊥·t changes sign; ∇Ψ = 0 at the crossing. Newton on ∇Ψ = 0 from
  // the secant estimate; at a degenerate point (singular Hessian) the estimate itself is kept.
  void record_branch_point(const TracePoint& cur, const TracePoint& next) {
    const Eigen::Vector2d t(cur.tangent[0], cur.tangent[1]);
    const double g0 = raw_tangent(evaluate(c_, cur.q).g).dot(t);
    const double g1 = raw_tangent(evaluate(c_, next.q).g).dot(t);
    const Vec estimate = hermite(cur, next, (next.s - cur.s) * g0 / (g0 - g1));
    Vec p = estimate;
    if (!gradient_zero(c_, p) || (p - estimate).norm() > next.s - cur.s) p = estimate;
    for (const CurvePoint& b : out_.branch_points)
      if (difference(out_.windows, p, b.q).norm() < kSamePoint) return;
    out_.branch_points.push_back({-1, 0.0, p});
  }

  // The last point of a step that leaves a bounded window: on the boundary.
  std::optional<TracePoint> boundary_crossing(const TracePoint& cur, const TracePoint& next) {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 2; ++k) {
      const JointWindow& w = out_.windows[k];
      const double x = next.q[k];
      if (w.periodic || (x >= w.lower && x <= w.upper)) continue;
      const double bound = x < w.lower ? w.lower : w.upper;
      const auto g = [k, bound](const Vec& y) { return y[k] - bound; };
      best = std::min(best, segment_root(c_, cur, next, g, cur.q[k] - bound, x - bound));
    }
    if (!std::isfinite(best)) return std::nullopt;
    const Vec p = point_on_segment(c_, cur, next, best);
    Vec t = vec2(raw_tangent(evaluate(c_, p).g).normalized());
    if (t.dot(cur.tangent) < 0.0) t = -t;
    return TracePoint{p, t, cur.s + best};
  }

  const Constraint& c_;
  const TraceOptions& o_;
  ManifoldTrace& out_;
};

// The pseudo-arclength of q on the component, or NaN if q is not on it. With `on_curve`, q is
// known to lie on Ψ = 0 and only the segment is sought: the one whose Hermite interpolant
// passes nearest (no Newton, which a bifurcation point would defeat).
double locate(const Constraint& c, const ManifoldTrace& trace, const TraceComponent& comp,
              const Vec& q, bool on_curve) {
  double best = std::numeric_limits<double>::infinity(), best_s = best;  // miss / h
  for (std::size_t i = 0; i + 1 < comp.points.size(); ++i) {
    const TracePoint &p = comp.points[i], &next = comp.points[i + 1];
    const double h = next.s - p.s;
    const Vec d = difference(trace.windows, q, p.q);
    if (d.norm() > 1.5 * h + kSamePoint) continue;
    const double s = p.tangent.dot(d);
    if (s < -kSamePoint || s > h + kSamePoint) continue;
    if (on_curve) {
      const double miss = (hermite(p, next, s) - (p.q + d)).norm() / h;
      if (miss < best) {
        best = miss;
        best_s = p.s + s;
      }
      continue;
    }
    Vec x = hermite(p, next, s);
    if (correct(c, p.q, p.tangent, s, x, nullptr) && (x - (p.q + d)).norm() < kSamePoint)
      return p.s + s;
  }
  return best < kHermiteMiss ? best_s : std::numeric_limits<double>::quiet_NaN();
}

// Seeds: roots of Ψ along lines of constant θ_k, k = 0, 1.
std::vector<Vec> find_seeds(const Constraint& c, const TraceOptions& o,
                            const std::vector<JointWindow>& windows, double& min_abs_psi,
                            Vec& at_min) {
  std::vector<Vec> seeds;
  min_abs_psi = std::numeric_limits<double>::infinity();
  at_min = Vec::Zero(2);
  for (int k = 0; k < 2; ++k) {
    const int j = 1 - k;
    const JointWindow& wk = windows[k];
    const JointWindow& wj = windows[j];
    for (int line = 0; line < o.seed_lines; ++line) {
      Vec q(2);
      q[k] = wk.lower + (line + 0.5) * (wk.upper - wk.lower) / o.seed_lines;
      const auto psi_at = [&c, &q, j](double u) {
        Vec x = q;
        x[j] = u;
        return evaluate(c, x).psi;
      };
      const int n = o.seed_samples;
      double u0 = wj.lower, f0 = psi_at(u0);
      for (int r = 1; r <= n; ++r) {
        const double u1 = wj.lower + r * (wj.upper - wj.lower) / n, f1 = psi_at(u1);
        if (std::isfinite(f0) && std::abs(f0) < min_abs_psi) {
          min_abs_psi = std::abs(f0);
          at_min = q;
          at_min[j] = u0;
        }
        if (std::isfinite(f0) && std::isfinite(f1) && (f0 == 0.0 || f0 * f1 < 0.0)) {
          Vec s = q;
          s[j] = brent_root(psi_at, u0, u1, f0, f1, 1e-15);
          if (raw_tangent(evaluate(c, s).g).norm() > 0.0) seeds.push_back(s);
        }
        u0 = u1;
        f0 = f1;
      }
    }
  }
  return seeds;
}

}  // namespace

double ManifoldTrace::length() const {
  double l = 0.0;
  for (const TraceComponent& c : components)
    if (!c.points.empty()) l += c.points.back().s;
  return l;
}

std::size_t ManifoldTrace::size() const {
  std::size_t n = 0;
  for (const TraceComponent& c : components) n += c.points.size();
  return n;
}

JointRange parse_region(const std::string& text, int dof) {
  const std::string what = "region " + detail::quoted(text);
  const std::size_t eq = text.find('='), colon = text.find(':');
  if (eq == std::string::npos || colon == std::string::npos || colon < eq)
    throw ConfigError(what + ": expected JOINT=LOWER:UPPER, e.g. q1=-pi:pi");
  std::string name = text.substr(0, eq);
  name.erase(std::remove_if(name.begin(), name.end(), [](char ch) { return ch == ' '; }),
             name.end());
  const std::string prefix = name.rfind("theta", 0) == 0 ? "theta" : "q";
  const std::string digits = name.substr(name.rfind(prefix, 0) == 0 ? prefix.size() : 0);
  char* end = nullptr;
  const long k = std::strtol(digits.c_str(), &end, 10);
  if (name.rfind(prefix, 0) != 0 || digits.empty() || *end != '\0' || k < 1 || k > dof)
    throw ConfigError(what + ": joint '" + name + "' is not one of q1..q" + std::to_string(dof) +
                      " (or theta1..theta" + std::to_string(dof) + ")");
  JointRange r;
  r.joint = static_cast<int>(k) - 1;
  r.lower = parse_angle(text.substr(eq + 1, colon - eq - 1), what + ": lower end");
  r.upper = parse_angle(text.substr(colon + 1), what + ": upper end");
  if (!(r.lower < r.upper))
    throw ConfigError(what + ": lower end " + std::to_string(r.lower) +
                      " must be below the upper end " + std::to_string(r.upper));
  if (r.upper - r.lower > kTwoPi * (1.0 + 1e-12))
    throw ConfigError(what + ": wider than a full turn (" + std::to_string(r.upper - r.lower) +
                      " rad > 2 pi); every configuration would appear twice");
  return r;
}

void TraceOptions::validate(int dof) const {
  if (region.joint < 0 || region.joint >= dof)
    throw ConfigError("trace: region joint must be 1.." + std::to_string(dof) + ", got " +
                      std::to_string(region.joint + 1));
  if (!(region.lower < region.upper) || region.upper - region.lower > kTwoPi * (1.0 + 1e-12))
    throw ConfigError("trace: region must satisfy lower < upper <= lower + 2 pi");
  if (!(max_step > 0.0)) throw ConfigError("trace: max_step must be positive");
  if (!(min_step > 0.0 && min_step < max_step))
    throw ConfigError("trace: min_step must lie in (0, max_step)");
  if (!(max_length > 0.0)) throw ConfigError("trace: max_length must be positive");
  if (seed_lines < 1) throw ConfigError("trace: seed_lines must be at least 1");
  if (seed_samples < 8) throw ConfigError("trace: seed_samples must be at least 8");
}

bool is_periodic(const Constraint& c, int joint) {
  VecC psi;
  MatCN J;
  for (int i = 0; i < 8; ++i) {
    Vec q(c.dof());
    for (int k = 0; k < q.size(); ++k) q[k] = 3.0 * std::sin(1.3 * (i + 1) + 0.7 * k);
    c.value_and_jacobian(q, psi, J);
    const double a = psi[0];
    q[joint] += kTwoPi;
    c.value_and_jacobian(q, psi, J);
    const double b = psi[0];
    if (std::isfinite(a) != std::isfinite(b)) return false;
    if (std::isfinite(a) && std::abs(a - b) > 1e-9 * (1.0 + std::abs(a))) return false;
  }
  return true;
}

ManifoldTrace trace_manifold(const Constraint& c, const TraceOptions& o) {
  if (c.dof() != 2 || c.num_constraints() != 1)
    throw ConfigError(
        "trace: the manifold is traced as a curve in the (q1, q2) plane, which "
        "needs n = 2 joints and m = 1 constraint; got n = " +
        std::to_string(c.dof()) + ", m = " + std::to_string(c.num_constraints()));
  o.validate(c.dof());
  ManifoldTrace out;
  out.windows.resize(2);
  for (int k = 0; k < 2; ++k) {
    JointWindow& w = out.windows[k];
    if (k == o.region.joint) {
      w.lower = o.region.lower;
      w.upper = o.region.upper;
    } else {
      w.lower = -kTwoPi / 2;
      w.upper = kTwoPi / 2;
    }
    w.periodic = w.upper - w.lower >= kTwoPi * (1.0 - 1e-12) && is_periodic(c, k);
    if (w.periodic) w.upper = w.lower + kTwoPi;
  }
  double min_abs_psi;
  Vec at_min;
  const std::vector<Vec> seeds = find_seeds(c, o, out.windows, min_abs_psi, at_min);
  out.seeds = static_cast<int>(seeds.size());
  if (seeds.empty()) {
    std::string where;
    for (int k = 0; k < 2; ++k)
      where += (k ? ", q" : "q") + std::to_string(k + 1) + " in [" +
               detail::g6(out.windows[k].lower) + ", " + detail::g6(out.windows[k].upper) + "]";
    throw ConfigError("constraint " + c.describe() + " is never satisfied in the region " + where +
                      ": Psi does not change sign there (min |Psi| = " + detail::g6(min_abs_psi) +
                      " at theta = (" + detail::g6(at_min[0]) + ", " + detail::g6(at_min[1]) +
                      "))");
  }
  Tracer tracer(c, o, out);
  for (const Vec& seed : seeds) {
    bool known = false;
    for (const TraceComponent& comp : out.components)
      known = known || std::isfinite(locate(c, out, comp, seed, false));
    if (known) continue;
    const Vec t0 = vec2(raw_tangent(evaluate(c, seed).g).normalized());
    Walk forward = tracer.walk(seed, t0, true);
    TraceComponent comp;
    if (forward.end == "closed") {
      comp.points = std::move(forward.points);
      comp.closed = true;
      comp.start_end = comp.finish_end = "closed";
    } else {
      Walk backward = tracer.walk(seed, -t0, false);
      for (auto it = backward.points.rbegin(); it != backward.points.rend(); ++it)
        comp.points.push_back({it->q, -it->tangent, 0.0});
      comp.points.insert(comp.points.end(), forward.points.begin() + 1, forward.points.end());
      comp.start_end = backward.end;
      comp.finish_end = forward.end;
      comp.truncated = backward.end == "truncated" || forward.end == "truncated";
    }
    // Pseudo-arclength measured from each point along its own tangent, so that
    // the point on the segment at s[i+1] − s[i] is points[i+1].
    comp.points.front().s = 0.0;
    for (std::size_t i = 0; i + 1 < comp.points.size(); ++i)
      comp.points[i + 1].s =
          comp.points[i].s + comp.points[i].tangent.dot(comp.points[i + 1].q - comp.points[i].q);
    out.components.push_back(std::move(comp));
  }
  for (CurvePoint& b : out.branch_points)
    for (std::size_t k = 0; k < out.components.size() && b.component < 0; ++k) {
      const double s = locate(c, out, out.components[k], b.q, true);
      if (std::isfinite(s)) {
        b.component = static_cast<int>(k);
        b.s = s;
      }
    }
  return out;
}

Vec point_on_segment(const Constraint& c, const TracePoint& from, const TracePoint& to, double s) {
  Vec q = hermite(from, to, s);
  if (!correct(c, from.q, from.tangent, s, q, nullptr))
    throw NumericalError(
        "manifold trace: Newton did not converge onto Psi = 0 at pseudo-arclength " +
            format_number(from.s + s) + " rad (no time axis)",
        std::numeric_limits<double>::quiet_NaN(), format_vector(from.q),
        "corrector [Psi; t.(q - q_i) - s] = 0");
  return q;
}

double segment_root(const Constraint& c, const TracePoint& from, const TracePoint& to,
                    const std::function<double(const Vec&)>& g, double g0, double g1) {
  const auto f = [&](double s) { return g(point_on_segment(c, from, to, s)); };
  return brent_root(f, 0.0, to.s - from.s, g0, g1, 1e-14);
}

double segment_minimum(const Constraint& c, const TracePoint& from, const TracePoint& to,
                       const std::function<double(const Vec&)>& f, double& value) {
  const auto at = [&](double s) { return f(point_on_segment(c, from, to, s)); };
  const double h = to.s - from.s;
  const auto tolerance = [h](double) { return 1e-12 * (1.0 + h); };
  double s = detail::golden_section_minimum(at, 0.0, h, tolerance, value);
  const double f0 = f(from.q), fh = f(to.q);
  if (f0 < value) {
    value = f0;
    s = 0.0;
  }
  if (fh < value) {
    value = fh;
    s = h;
  }
  return s;
}

Vec wrapped(const ManifoldTrace& trace, const Vec& q) {
  Vec w = q;
  for (int k = 0; k < q.size(); ++k) {
    const JointWindow& win = trace.windows[k];
    if (win.periodic)
      w[k] = win.lower + std::fmod(std::fmod(q[k] - win.lower, kTwoPi) + kTwoPi, kTwoPi);
  }
  return w;
}

std::optional<CurvePoint> bifurcation_on_segment(const ManifoldTrace& trace, int component,
                                                 const TracePoint& from, const TracePoint& to) {
  const double h = to.s - from.s;
  for (const CurvePoint& b : trace.branch_points) {
    const Vec d = difference(trace.windows, b.q, from.q);
    const double s = from.tangent.dot(d);
    if (s < -kSamePoint || s > h + kSamePoint || d.norm() > h + kSamePoint ||
        (hermite(from, to, s) - (from.q + d)).norm() > kHermiteMiss * h + kSamePoint)
      continue;
    return CurvePoint{component, from.s + s, from.q + d};
  }
  return std::nullopt;
}

}  // namespace hinfcon::conditions
