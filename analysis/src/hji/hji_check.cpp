// The HJI checker (hji_check.h). Compiled with -frounding-math -fno-builtin-sqrt (Boost.Interval).
#include "hinfcon/analysis/hji/hji_check.h"

#include "terms_impl.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <queue>
#include <sstream>

#include "hinfcon/common/error.h"
#include "hinfcon/common/interrupt.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon::hji {

namespace {

Interval ival(double lo, double hi) { return Interval(lo, hi); }
double mag(const Interval& x) { return std::max(std::fabs(x.lower()), std::fabs(x.upper())); }

// θ in joint order from θ¹ and θ².
template <class T>
VecN<T> joint_vector(const HjiModel& md, const VecN<T>& th1, const VecN<T>& th2) {
  VecN<T> q(md.n);
  for (int k = 0; k < md.r(); ++k) q[md.independent[k]] = th1[k];
  for (int j = 0; j < md.m; ++j) q[md.dependent[j]] = th2[j];
  return q;
}

// Ψ, J1 = ∂Ψ/∂θ¹ and J2 = ∂Ψ/∂θ² on intervals.
void jac_iv(const HjiModel& md, const VecN<Interval>& a, const VecN<Interval>& b,
            VecN<Interval>& psi, MatMN<Interval>& J1, MatM<Interval>& J2) {
  MatMN<Interval> J;
  constraint_jacobian(md, joint_vector(md, a, b), psi, J);
  J1.resize(md.m, md.r());
  J2.resize(md.m, md.m);
  for (int j = 0; j < md.m; ++j) {
    for (int k = 0; k < md.r(); ++k) J1(j, k) = J(j, md.independent[k]);
    for (int l = 0; l < md.m; ++l) J2(j, l) = J(j, md.dependent[l]);
  }
}

VecN<Interval> point_iv(const VecN<double>& x) {
  VecN<Interval> y(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) y[i] = Interval(x[i]);
  return y;
}

// Krawczyk operator for the m constraints, θ¹ ∈ th1: if K(Y) ⊂ int Y, Ψ(θ¹, ·) = 0 has exactly
// one root in Y for every θ¹ ∈ th1, and it lies in K(Y); with C = mid(J2(mid θ¹, y))⁻¹,
// K(Y) = y − CΨ(θ¹, y) + (I − C J2(θ¹, Y))(Y − y). y is an approximate root at mid(th1).
bool enclose_theta2(const HjiModel& md, const VecN<Interval>& th1, const VecN<double>& y,
                    VecN<Interval>& Y) {
  const int m = md.m;
  VecN<double> th1m(th1.size());
  for (Eigen::Index k = 0; k < th1.size(); ++k) th1m[k] = boost::numeric::median(th1[k]);
  VecN<Interval> psi;
  MatMN<Interval> J1;
  MatM<Interval> J2;
  jac_iv(md, point_iv(th1m), point_iv(y), psi, J1, J2);
  MatC J2m(m, m);
  for (int j = 0; j < m; ++j)
    for (int l = 0; l < m; ++l) J2m(j, l) = boost::numeric::median(J2(j, l));
  const double det = m == 1 ? J2m(0, 0) : J2m.determinant();
  if (!(std::fabs(det) > 0.0)) return false;
  const MatC Cm = m == 1 ? MatC::Constant(1, 1, 1.0 / J2m(0, 0)) : MatC(J2m.inverse());
  VecN<Interval> p;
  MatMN<Interval> unused1;
  MatM<Interval> unused2;
  jac_iv(md, th1, point_iv(y), p, unused1, unused2);
  double pmag = 0.0, ymag = 0.0;
  for (int j = 0; j < m; ++j) {
    pmag = std::max(pmag, mag(p[j]));
    ymag = std::max(ymag, std::fabs(y[j]));
  }
  const double cmag = m == 1 ? 1.0 / std::fabs(J2m(0, 0)) : Cm.cwiseAbs().rowwise().sum().maxCoeff();
  double rho = 1e-12 * (1.0 + ymag) + 2.0 * pmag * cmag;
  for (int it = 0; it < 30; ++it) {
    VecN<Interval> Yb(m);
    for (int j = 0; j < m; ++j) Yb[j] = Interval(y[j]) + ival(-rho, rho);
    VecN<Interval> pb;
    jac_iv(md, th1, Yb, pb, J1, J2);
    bool inside = true;
    double spread = 0.0;
    VecN<Interval> K(m);
    for (int j = 0; j < m; ++j) {
      if (m == 1) {  // the planar arm's single constraint: one division
        const double j2m = J2m(0, 0);
        K[0] = Interval(y[0]) - p[0] / j2m + (Interval(1.0) - J2(0, 0) / j2m) * (Yb[0] - y[0]);
      } else {
        Interval k = Interval(y[j]);
        for (int l = 0; l < m; ++l) {
          k = k - Cm(j, l) * p[l];
          Interval a = Interval(j == l ? 1.0 : 0.0);
          for (int i = 0; i < m; ++i) a = a - Cm(j, i) * J2(i, l);
          k = k + a * (Yb[l] - y[l]);
        }
        K[j] = k;
      }
      if (!(K[j].lower() > Yb[j].lower() && K[j].upper() < Yb[j].upper())) inside = false;
      spread = std::max(spread, std::max(std::fabs(K[j].lower() - y[j]), std::fabs(K[j].upper() - y[j])));
    }
    if (inside) {
      Y = K;
      return true;
    }
    rho = 2.0 * std::max(rho, spread);
    if (!std::isfinite(rho) || rho > 1.0) return false;
  }
  return false;
}

// θ_d, θ̇_d, θ̈_d of one joint over [ta, tb]: hull of 17 grid values widened by the largest change between
// neighbouring grid points (the desired motion is smooth; this is the one enclosure that is not
// rigorous — it is exact when ta = tb).
void reference_enclosure(const HjiProblem& pr, double ta, double tb, int joint, Interval out[3]) {
  const int k = joint;
  const int n = ta == tb ? 1 : 17;
  double lo[3], hi[3], step[3] = {0, 0, 0}, prev[3] = {0, 0, 0};
  DesiredState d;
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? ta : ta + (tb - ta) * i / (n - 1);
    pr.setup.desired->evaluate(t, d);
    const double v[3] = {d.theta[k], d.theta_dot[k], d.theta_ddot[k]};
    for (int j = 0; j < 3; ++j) {
      if (i == 0) {
        lo[j] = hi[j] = v[j];
      } else {
        lo[j] = std::min(lo[j], v[j]);
        hi[j] = std::max(hi[j], v[j]);
        step[j] = std::max(step[j], std::fabs(v[j] - prev[j]));
      }
      prev[j] = v[j];
    }
  }
  for (int j = 0; j < 3; ++j) out[j] = ival(lo[j] - step[j], hi[j] + step[j]);
}

void offer_terms(const HjiProblem& pr, const HjiTerms<double>& h, const Eigen::VectorXd& s,
                 SampleSummary& out) {
  ++out.count;
  const Eigen::VectorXd o = h.v + 0.5 * h.Rinv * h.Lg2V;  // v + ½R⁻¹(L_{g2}V)ᵀ
  const double optimality = o.norm();
  const Eigen::MatrixXd Ri = h.Rinv;
  const Eigen::MatrixXd Q = q_matrix(pr, h.Omega1);
  if (!std::isfinite(h.hji) || !std::isfinite(h.closed) || !std::isfinite(optimality) ||
      !Q.allFinite() || !Ri.allFinite()) {
    if (out.non_finite++ == 0) out.first_non_finite = s;
    return;
  }
  out.hji.offer(h.hji, s);
  out.closed.offer(h.closed, s);
  out.optimality.offer(optimality, s);
  // The smallest eigenpair; fixed sizes for the planar arm (n = 2), whose samples are the bulk.
  double q_min = 0.0, R_min = 0.0;
  Eigen::VectorXd q_dir;
  if (Q.rows() == 4) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es{Eigen::Matrix4d(Q)};
    q_min = es.eigenvalues()[0];
    q_dir = es.eigenvectors().col(0);
    R_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Eigen::Matrix2d(Ri)).eigenvalues()[0];
  } else {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Q);
    q_min = es.eigenvalues()[0];
    q_dir = es.eigenvectors().col(0);
    R_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Ri).eigenvalues()[0];
  }
  const double before = out.q_neg.value;
  out.q_neg.offer(-q_min, s);
  if (out.q_neg.value != before) out.q_direction = q_dir;
  out.R_neg.offer(-R_min, s);
}

}  // namespace

double point_scale(const HjiTerms<double>& h) {
  return std::fabs(h.dVdt) + std::fabs(h.LfV) + std::fabs(h.dist) + std::fabs(h.ctrl_R) +
         std::fabs(h.ctrl_v) + std::fabs(h.q);
}

std::vector<std::string> Layout::names() const {
  std::vector<std::string> c = {"t"};
  for (int k = 0; k < r(); ++k) c.push_back("theta" + std::to_string(independent[k] + 1));
  for (int k = 0; k < r(); ++k) c.push_back("theta_dot" + std::to_string(independent[k] + 1));
  for (int i = 0; i < n; ++i) c.push_back("sigma" + std::to_string(i + 1));
  for (int i = 0; i < n; ++i) c.push_back("mu" + std::to_string(i + 1));
  for (int j = 0; j < m; ++j) c.push_back("lambda_err" + std::to_string(j + 1));
  for (int k = 0; k < p; ++k) c.push_back("phi1_hat" + std::to_string(k + 1));
  return c;
}

std::vector<std::string> Layout::units() const {
  std::vector<std::string> c = {"s"};
  for (int k = 0; k < r(); ++k) c.push_back("rad");
  for (int k = 0; k < r() + 2 * n; ++k) c.push_back("rad/s");
  for (int j = 0; j < m; ++j) c.push_back("N");
  for (int k = 0; k < p; ++k) c.push_back("SI");
  return c;
}

Layout layout_of(const HjiModel& md) {
  Layout l;
  l.n = md.n;
  l.m = md.m;
  l.p = md.p_law();
  l.independent = md.independent;
  return l;
}

std::vector<std::string> coord_names() { return Layout{}.names(); }
std::vector<std::string> coord_units() { return Layout{}.units(); }

Box default_box(const Scenario& sc, const HjiProblem& pr) {
  const Layout& L = pr.layout;
  Box b;
  b.layout = L;
  b.lower.resize(L.size());
  b.upper.resize(L.size());
  DesiredState d;
  pr.setup.desired->evaluate(0.0, d);
  auto set = [&](int i, double lo, double hi) {
    b.lower[i] = lo;
    b.upper[i] = hi;
  };
  set(0, 0.0, sc.numerics.T);
  for (int k = 0; k < L.r(); ++k) {
    const double th = d.theta[L.independent[k]];
    set(L.theta1(k), th - 0.2, th + 0.2);
    set(L.theta_dot1(k), -1.0, 1.0);
  }
  for (int i = 0; i < L.n; ++i) {
    set(L.sigma(i), -0.5, 0.5);
    set(L.mu(i), -0.2, 0.2);
  }
  for (int j = 0; j < L.m; ++j) set(L.lambda_err(j), 0.0, 0.0);
  for (int k = 0; k < L.p; ++k) set(L.phi1_hat(k), pr.phi1_lower[k], pr.phi1_upper[k]);
  return b;
}

namespace {
int coord_index(const Layout& layout, const std::string& name, const char* what) {
  const auto names = layout.names();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::string all;
  for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
  throw ConfigError(std::string(what) + ": unknown coordinate '" + name + "' (one of " + all + ")");
}
double number(const std::string& s, const std::string& item, const char* what) {
  try {
    size_t pos = 0;
    const double v = std::stod(s, &pos);
    if (pos == s.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw ConfigError(std::string(what) + ": '" + item + "': '" + s + "' is not a number");
}
std::vector<std::string> split(const std::string& s, char c) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, c))
    if (!item.empty()) out.push_back(item);
  return out;
}
}  // namespace

Box parse_box(const std::string& spec, const Box& base) {
  Box b = base;
  for (const std::string& item : split(spec, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw ConfigError("--box: '" + item + "': expected NAME=LO:HI or NAME=VALUE");
    const int i = coord_index(b.layout, item.substr(0, eq), "--box");
    const std::string r = item.substr(eq + 1);
    const auto colon = r.find(':');
    if (colon == std::string::npos) {
      b.lower[i] = b.upper[i] = number(r, item, "--box");
    } else {
      b.lower[i] = number(r.substr(0, colon), item, "--box");
      b.upper[i] = number(r.substr(colon + 1), item, "--box");
    }
    if (b.lower[i] > b.upper[i])
      throw ConfigError("--box: '" + item + "': the lower bound exceeds the upper bound");
    if (!std::isfinite(b.upper[i] - b.lower[i]))
      throw ConfigError("--box: '" + item + "': the width HI - LO overflows a double");
  }
  return b;
}

void state_on_manifold(const HjiProblem& pr, const Eigen::VectorXd& state, Vec& q, Vec& qd,
                       const Vec* q_guess) {
  const Partition& P = pr.setup.partition;
  const Layout& L = pr.layout;
  q = q_guess ? *q_guess : pr.setup.q0;
  for (int k = 0; k < L.r(); ++k) q[P.independent[k]] = state[L.theta1(k)];
  solve_dependent(*pr.setup.constraint, P, q);
  qd = Vec::Zero(L.n);
  for (int k = 0; k < L.r(); ++k) qd[P.independent[k]] = state[L.theta_dot1(k)];
  VecC psi;
  MatCN J;
  pr.setup.constraint->value_and_jacobian(q, psi, J);
  dependent_velocity(P, J, qd);  // (13)
}

HjiTerms<double> evaluate(const HjiProblem& pr, const Eigen::VectorXd& state, const Vec* q_guess) {
  const Layout& L = pr.layout;
  check_size("HJI state", L.size(), state.size());
  Vec q, qd;
  state_on_manifold(pr, state, q, qd, q_guess);
  DesiredState d;
  pr.setup.desired->evaluate(state[kT], d);
  const HjiModel& md = pr.model;
  HjiPoint<double> x;
  x.theta1.resize(L.r());
  x.theta_dot1.resize(L.r());
  x.qr1.resize(L.r());
  x.ar1.resize(L.r());
  for (int c = 0; c < L.r(); ++c) {
    const int k = md.independent[c];
    x.theta1[c] = q[k];
    x.theta_dot1[c] = state[L.theta_dot1(c)];
    x.qr1[c] = d.theta_dot[k] - md.Lambda * (q[k] - d.theta[k]);                      // (25)
    x.ar1[c] = d.theta_ddot[k] - md.Lambda * (state[L.theta_dot1(c)] - d.theta_dot[k]);  // NOTES (33)
  }
  x.theta2.resize(L.m);
  x.lambda_err.resize(L.m);
  for (int j = 0; j < L.m; ++j) {
    x.theta2[j] = q[md.dependent[j]];
    x.lambda_err[j] = state[L.lambda_err(j)];
  }
  x.sigma.resize(L.n);
  x.mu.resize(L.n);
  for (int i = 0; i < L.n; ++i) {
    x.sigma[i] = state[L.sigma(i)];
    x.mu[i] = state[L.mu(i)];
  }
  HjiTerms<double> h;
  hji_terms(md, *pr.law, x, h);
  return h;
}

namespace {

// Q of q(x) = xᵀQx (x = [σ; μ]) by polarization of the law's q ((88)/(102)) at Ω1.
template <class T>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> q_form(const HjiLaw& law, const MatPN<T>& W) {
  const int n = static_cast<int>(W.cols()), N = 2 * n;
  const auto q_of = [&](const Eigen::VectorXd& x) {
    VecN<T> s(n), m(n);
    for (int i = 0; i < n; ++i) {
      s[i] = T(x[i]);
      m[i] = T(x[n + i]);
    }
    Stabilizer<T> st;
    law_stabilizer(law, s, m, W, st);
    return st.q;
  };
  const auto e = [N](int i) { return Eigen::VectorXd::Unit(N, i); };
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> Q(N, N);
  for (int i = 0; i < N; ++i) Q(i, i) = q_of(e(i));
  for (int i = 0; i < N; ++i)
    for (int j = i + 1; j < N; ++j)
      Q(i, j) = Q(j, i) = 0.5 * (q_of(e(i) + e(j)) - Q(i, i) - Q(j, j));
  return Q;
}

}  // namespace

Eigen::MatrixXd q_matrix(const HjiProblem& pr, const Regressor& W) { return q_form(*pr.law, W); }

RunSamples check_run(const Scenario& sc, const HjiProblem& pr, double T) {
  if (pr.constraint_replaced)
    throw ConfigError("check hji: the run needs the scenario's own constraint (its desired motion "
                      "and start are on it); with --constraint add --no-run");
  ControllerRequest req;
  req.controller = pr.kind();
  req.allow_violation = true;  // the checker reports (91) itself
  SimOptions opt = pr.setup.options;
  opt.T = std::min(T, opt.T);
  Simulator sim(make_closed_loop(sc, pr.setup, req), opt);
  const Trajectory tr = sim.run(pr.setup.q0, pr.setup.qd0);
  RunSamples out;
  out.stopped_early = tr.stopped_early;
  out.stop_message = tr.stop_message;
  const Layout& L = pr.layout;
  const int ct = tr.column(Signal::kTime), cq = tr.column(Signal::kTheta),
            cqd = tr.column(Signal::kThetaDot), cs = tr.column(Signal::kSigma),
            cm = tr.column(Signal::kMu), cl = tr.column(Signal::kLambda),
            cld = tr.column(Signal::kLambdaDesired), cp = tr.column(Signal::kPhi1Hat),
            cv = tr.column(Signal::kV);
  for (const auto& row : tr.rows) {
    Eigen::VectorXd s(L.size());
    s[kT] = row[ct];
    for (int k = 0; k < L.r(); ++k) {
      s[L.theta1(k)] = row[cq + L.independent[k]];
      s[L.theta_dot1(k)] = row[cqd + L.independent[k]];
    }
    for (int i = 0; i < L.n; ++i) {
      s[L.sigma(i)] = row[cs + i];
      s[L.mu(i)] = row[cm + i];
    }
    for (int j = 0; j < L.m; ++j) s[L.lambda_err(j)] = row[cl + j] - row[cld + j];
    for (int j = 0; j < L.p; ++j) s[L.phi1_hat(j)] = row[cp + j];
    Vec q(L.n);
    for (int i = 0; i < L.n; ++i) q[i] = row[cq + i];
    const HjiTerms<double> h = evaluate(pr, s, &q);
    offer_terms(pr, h, s, out.summary);
    for (int i = 0; i < L.n; ++i)
      out.summary.v_mismatch = std::max(out.summary.v_mismatch, std::fabs(h.v[i] - row[cv + i]));
    out.t.push_back(s[kT]);
    out.hji.push_back(h.hji);
    out.closed.push_back(h.closed);
  }
  return out;
}

double halton(long index, int prime_position) {
  static const std::vector<int> primes = [] {  // the first kHaltonCoordinates primes
    std::vector<int> p;
    for (int c = 2; p.size() < static_cast<size_t>(kHaltonCoordinates); ++c) {
      bool prime = true;
      for (int d : p) prime = prime && c % d != 0;
      if (prime) p.push_back(c);
    }
    return p;
  }();
  if (prime_position < 0)
    throw ConfigError("check hji: Halton coordinate " + std::to_string(prime_position) +
                      " is negative");
  if (prime_position >= kHaltonCoordinates) {
    // Beyond the 80th prime (419) the first few hundred points of a radical inverse are n/p, a
    // straight line through the box shared by every such coordinate, so these coordinates are
    // hashed instead (SplitMix64 of the index and the coordinate: reproducible, uncorrelated).
    // The PUMA 560 on a plane has 92 (its 60 Φ̃1 among them).
    std::uint64_t z = static_cast<std::uint64_t>(index) * 0x9E3779B97F4A7C15ULL +
                      static_cast<std::uint64_t>(prime_position) * 0xD1B54A32D192ED03ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
  const int b = primes[prime_position];
  double f = 1.0, r = 0.0;
  for (long i = index; i > 0; i /= b) {
    f /= b;
    r += f * static_cast<double>(i % b);
  }
  return r;
}

SampleSummary check_samples(const HjiProblem& pr, const Box& box, long N) {
  SampleSummary out;
  const int size = pr.layout.size();
  check_size("HJI box coordinates", size, box.lower.size());
  Eigen::VectorXd s(size);
  for (long n = 1; n <= N; ++n) {
    if (n % 256 == 0) throw_if_interrupted();
    for (int i = 0; i < size; ++i)
      s[i] = box.lower[i] + (box.upper[i] - box.lower[i]) * halton(n, i);
    offer_terms(pr, evaluate(pr, s), s, out);
  }
  return out;
}

namespace {

struct BoxEval {
  bool ok = false;  // θ² enclosed
  double upper = 0.0;
  double scale = 0.0;  // upper bound of the sum of the terms' magnitudes over the box
  std::vector<double> imp;  // per box coordinate
  bool R_pd = false, q_pd = false;
  HjiTerms<Interval> natural;  // value parts of the Dual evaluation
};

// θ̇_r¹ (25) and θ̈_r¹ (NOTES (33)) of independent joint `joint` over t ∈ [ta, tb], θ¹ ∈ th1,
// θ̇¹ ∈ tdot1.
void reference_rates(const HjiProblem& pr, double ta, double tb, int joint, const Interval& th1,
                     const Interval& tdot1, Interval& qr1, Interval& ar1) {
  Interval ref[3];
  reference_enclosure(pr, ta, tb, joint, ref);
  const double L = pr.model.Lambda;
  qr1 = ref[1] - L * (th1 - ref[0]);    // (25)
  ar1 = ref[2] - L * (tdot1 - ref[1]);  // NOTES (33)
}

template <class T>
void size_point(const Layout& L, HjiPoint<T>& x) {
  x.theta1.resize(L.r());
  x.theta_dot1.resize(L.r());
  x.qr1.resize(L.r());
  x.ar1.resize(L.r());
  x.theta2.resize(L.m);
  x.lambda_err.resize(L.m);
  x.sigma.resize(L.n);
  x.mu.resize(L.n);
}

// The coordinates θ¹, θ̇¹, σ, μ, λ̃ of a point, in direction order.
template <class T>
std::vector<T*> coordinate_slots(const Layout& L, HjiPoint<T>& x) {
  std::vector<T*> out;
  for (int k = 0; k < L.r(); ++k) out.push_back(&x.theta1[k]);
  for (int k = 0; k < L.r(); ++k) out.push_back(&x.theta_dot1[k]);
  for (int i = 0; i < L.n; ++i) out.push_back(&x.sigma[i]);
  for (int i = 0; i < L.n; ++i) out.push_back(&x.mu[i]);
  for (int j = 0; j < L.m; ++j) out.push_back(&x.lambda_err[j]);
  return out;
}

// The box as a Dual over the layout's directions (θ² and dθ²/dθ¹ = −J2⁻¹J1 enclosed), its centre
// as point intervals, and the deviations B − c of the mean-value form. False when θ² is not
// enclosed.
template <class DI>
bool box_points(const HjiProblem& pr, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                HjiPoint<DI>& xb, HjiPoint<Interval>& xc, std::vector<Interval>& dev) {
  const HjiModel& md = pr.model;
  const Layout& L = pr.layout;
  const int r = L.r(), m = L.m, nc = 2 * r + 2 * L.n + m;
  const Eigen::VectorXd c = 0.5 * (lo + hi);
  Vec q, qd;
  state_on_manifold(pr, c, q, qd);
  VecN<Interval> th1(r), th1c(r);
  for (int k = 0; k < r; ++k) {
    th1[k] = ival(lo[L.theta1(k)], hi[L.theta1(k)]);
    th1c[k] = Interval(c[L.theta1(k)]);
  }
  VecN<double> y(m);
  for (int j = 0; j < m; ++j) y[j] = q[md.dependent[j]];
  VecN<Interval> Y, Yc, psi;
  if (!enclose_theta2(md, th1, y, Y)) return false;
  if (!enclose_theta2(md, th1c, y, Yc)) return false;
  MatMN<Interval> J1;
  MatM<Interval> J2;
  jac_iv(md, th1, Y, psi, J1, J2);
  size_point(L, xb);
  size_point(L, xc);
  std::vector<DI*> box = coordinate_slots(L, xb);
  std::vector<Interval*> centre = coordinate_slots(L, xc);
  dev.assign(L.dirs(), Interval(0.0));
  for (int k = 0; k < nc; ++k) {
    const int i = L.coord_of_dir(k);
    *box[k] = DI(ival(lo[i], hi[i]), k);
    *centre[k] = Interval(c[i]);
    dev[k] = ival((Interval(lo[i]) - c[i]).lower(), (Interval(hi[i]) - c[i]).upper());
  }
  MatMN<Interval> X;  // dθ²/dθ¹ = −J2⁻¹J1 over the box
  if (m == 1) {
    X.resize(1, r);
    for (int k = 0; k < r; ++k) X(0, k) = -J1(0, k) / J2(0, 0);
  } else {
    MatN<Interval> J2n(m, m);
    for (int i = 0; i < m; ++i)
      for (int l = 0; l < m; ++l) J2n(i, l) = J2(i, l);
    const MatN<Interval> J2i = detail::small_inverse(J2n);
    X.resize(m, r);
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < r; ++k) {
        Interval v(0.0);
        for (int l = 0; l < m; ++l) v = v - J2i(j, l) * J1(l, k);
        X(j, k) = v;
      }
  }
  for (int j = 0; j < m; ++j) {
    xb.theta2[j] = DI(Y[j]);
    for (int k = 0; k < r; ++k) xb.theta2[j].v[L.theta1(k) - 1] = X(j, k);
    xc.theta2[j] = Yc[j];
  }
  for (int k = 0; k < r; ++k) {
    const int joint = L.independent[k];
    Interval R1, R2;
    reference_rates(pr, lo[kT], hi[kT], joint, xb.theta1[k].a, xb.theta_dot1[k].a, R1, R2);
    reference_rates(pr, c[kT], c[kT], joint, xc.theta1[k], xc.theta_dot1[k], xc.qr1[k], xc.ar1[k]);
    xb.qr1[k] = DI(R1, nc + k);
    xb.ar1[k] = DI(R2, nc + r + k);
    dev[nc + k] = R1 - xc.qr1[k];
    dev[nc + r + k] = R2 - xc.ar1[k];
  }
  return true;
}

// Upper bound of (85)/(100) and of (93) over the box: the mean-value form
// H(B) ⊆ H(c) + ∇H(B)·(B − c) intersected with the natural extension. imp[i] is coordinate i's
// largest contribution to the width.
template <class DI>
double mean_value_upper(const Layout& L, const HjiTerms<DI>& hb, const HjiTerms<Interval>& hc,
                        const std::vector<Interval>& dev, std::vector<double>& imp) {
  double upper = -std::numeric_limits<double>::infinity();
  const std::pair<const DI*, const Interval*> parts[] = {{&hb.hji, &hc.hji},
                                                         {&hb.closed, &hc.closed}};
  const int nd = L.dirs();
  imp.assign(L.size(), 0.0);
  for (const auto& [box, centre] : parts) {
    Interval mv = *centre;
    for (int k = 0; k < nd; ++k) mv = mv + box->v[k] * dev[k];
    upper = std::max(upper, std::min(box->a.upper(), mv.upper()));
    for (int k = 0; k < nd; ++k) {
      const double w = mag(box->v[k]) * boost::numeric::width(dev[k]);
      const int i = L.coord_of_dir(k);
      imp[i] = std::max(imp[i], w);
    }
  }
  return upper;
}

// Every symmetric matrix in the interval matrix A is positive definite when the pivots of
// Gaussian elimination without pivoting have positive lower bounds (they enclose the point
// matrices' pivots, the ratios of their leading principal minors: Sylvester). For 2×2, a11 > 0
// and det > 0 as the planar arm's check always had.
bool interval_pd(const MatN<Interval>& A) {
  const int n = static_cast<int>(A.rows());
  if (n == 2)
    return A(0, 0).lower() > 0.0 && (A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0)).lower() > 0.0;
  MatN<Interval> W = A;
  for (int k = 0; k < n; ++k) {
    if (!(W(k, k).lower() > 0.0)) return false;
    for (int i = k + 1; i < n; ++i) {
      const Interval f = W(i, k) / W(k, k);
      for (int j = k + 1; j < n; ++j) W(i, j) = W(i, j) - f * W(k, j);
    }
  }
  return true;
}

// Side conditions over the box: R⁻¹ ≻ 0 (interval_pd), q ≻ 0 by Gershgorin on its Q.
template <class DI>
void side_conditions(const HjiLaw& law, const HjiTerms<DI>& hb, BoxEval& e) {
  const int n = static_cast<int>(hb.Rinv.rows());
  MatN<Interval> Ri(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Ri(i, j) = hb.Rinv(i, j).a;
  e.R_pd = interval_pd(Ri);
  MatPN<Interval> W(hb.Omega1.rows(), hb.Omega1.cols());
  for (Eigen::Index k = 0; k < W.rows(); ++k)
    for (Eigen::Index i = 0; i < W.cols(); ++i) W(k, i) = hb.Omega1(k, i).a;
  const auto Q = q_form(law, W);
  e.q_pd = true;
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    Interval rad(0.0);
    for (Eigen::Index j = 0; j < Q.cols(); ++j)
      if (j != i) rad = rad + Interval(mag(Q(i, j)));
    if (!((Q(i, i) - rad).lower() > 0.0)) e.q_pd = false;
  }
}

template <class DI>
BoxEval eval_box_as(const HjiProblem& pr, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  BoxEval e;
  HjiPoint<DI> xb;
  HjiPoint<Interval> xc;
  std::vector<Interval> dev;
  if (!box_points(pr, lo, hi, xb, xc, dev)) return e;
  HjiTerms<DI> hb;
  hji_terms(pr.model, *pr.law, xb, hb);
  HjiTerms<Interval> hc;
  hji_terms(pr.model, *pr.law, xc, hc);
  e.upper = mean_value_upper(pr.layout, hb, hc, dev, e.imp);
  if (hi[kT] == lo[kT]) e.imp[kT] = 0.0;
  e.scale = mag(hb.dVdt.a) + mag(hb.LfV.a) + mag(hb.dist.a) + mag(hb.ctrl_R.a) +
            mag(hb.ctrl_v.a) + mag(hb.q.a);
  e.ok = std::isfinite(e.upper);
  side_conditions(*pr.law, hb, e);
  const int n = pr.layout.n;
  e.natural.Rinv.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) e.natural.Rinv(i, j) = hb.Rinv(i, j).a;
  e.natural.hji = hb.hji.a;
  e.natural.closed = hb.closed.a;
  return e;
}

// The Dual of the planar arm's nine directions, or the wide one of any other arm.
BoxEval eval_box(const HjiProblem& pr, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  if (!pr.model.templated())
    throw ConfigError("check hji: --certify needs a constraint with templated Psi (built-in "
                      "line, circle, plane or sphere surfaces); '" +
                      pr.setup.constraint->name() + "' has point values only");
  check_size("HJI box coordinates", pr.layout.size(), lo.size());
  if (pr.layout.dirs() <= kDirs) return eval_box_as<DualI>(pr, lo, hi);
  return eval_box_as<DualIW>(pr, lo, hi);
}

struct Node {
  Eigen::VectorXd lo, hi;
  double fraction;
  bool operator<(const Node& o) const { return fraction < o.fraction; }
};

// A point where (85)/(100) or (93) exceeds the margin of CertifyOptions is a counterexample,
// recorded in out.
bool counterexample_at(const HjiProblem& pr, const Eigen::VectorXd& state,
                       const CertifyOptions& o, CertifySummary& out) {
  const HjiTerms<double> h = evaluate(pr, state);
  const double point_tol = o.tol + o.rel_tol * point_scale(h);
  if (!(h.hji > point_tol || h.closed > point_tol)) return false;
  out.counterexample = true;
  out.cex_state = state;
  out.cex_hji = h.hji;
  out.cex_closed = h.closed;
  out.termination = "counterexample";
  return true;
}

// The corners of the box over the coordinates that enter (85)/(100), the others at the centre:
// the first candidates for a counterexample. Every corner for up to 12 varying coordinates (the
// planar arm has at most 8), else 4096 corners whose bits come from a fixed linear congruential
// sequence (deterministic).
bool corner_counterexample(const HjiProblem& pr, const Box& box, const CertifyOptions& o,
                           CertifySummary& out) {
  std::vector<int> varying;
  const int last = pr.layout.phi1_hat(0);
  for (int i = 0; i < last; ++i)
    if (box.upper[i] > box.lower[i]) varying.push_back(i);
  const bool all = varying.size() <= 12;
  const long corners = all ? (1L << varying.size()) : 4096;
  unsigned long long state = 0x9E3779B97F4A7C15ULL;
  for (long c = 0; c < corners; ++c) {
    Eigen::VectorXd corner = box.centre();
    for (size_t j = 0; j < varying.size(); ++j) {
      bool up = (c >> j) & 1;
      if (!all) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        up = (state >> 63) & 1;
      }
      corner[varying[j]] = up ? box.upper[varying[j]] : box.lower[varying[j]];
    }
    if (counterexample_at(pr, corner, o, out)) return true;
  }
  return false;
}

// The coordinate that contributes most to the enclosure's width (the first θ¹ if θ² could not be
// enclosed), else the widest relative to the whole box W; −1 for a point. Φ̂1 never enters
// (85)/(100) and is never split.
int split_coordinate(const Layout& L, const Node& nd, const BoxEval& e, const Eigen::VectorXd& W) {
  int best = -1;
  double best_w = 0.0;
  const int last = L.phi1_hat(0);
  int theta = -1;  // the widest θ¹ coordinate, relative to W
  for (int k = 0; k < L.r(); ++k) {
    const int i = L.theta1(k);
    if (nd.hi[i] > nd.lo[i] &&
        (theta < 0 || (nd.hi[i] - nd.lo[i]) / W[i] > (nd.hi[theta] - nd.lo[theta]) / W[theta]))
      theta = i;
  }
  for (int i = 0; i < last; ++i) {
    if (!(nd.hi[i] > nd.lo[i])) continue;
    const double w = e.ok ? e.imp[i] : (i == theta ? 1.0 : 0.0);
    if (w > best_w || (best < 0 && !e.ok && i == theta)) {
      best = i;
      best_w = w;
    }
  }
  if (best >= 0) return best;
  for (int i = 0; i < last; ++i)
    if (nd.hi[i] > nd.lo[i] &&
        (best < 0 || (nd.hi[i] - nd.lo[i]) / W[i] > (nd.hi[best] - nd.lo[best]) / W[best]))
      best = i;
  return best;
}

}  // namespace

HjiTerms<Interval> enclose(const HjiProblem& pr, const Box& box, bool& ok) {
  BoxEval e = eval_box(pr, box.lower, box.upper);
  ok = e.ok;
  e.natural.hji = Interval(e.natural.hji.lower(), std::min(e.natural.hji.upper(), e.upper));
  return e.natural;
}

// Boxes are taken largest first, enclosed, proved, tested at their centre, or split.
CertifySummary certify(const HjiProblem& pr, const Box& box, const CertifyOptions& o) {
  if (!pr.model.templated())
    throw ConfigError("check hji: --certify needs a constraint with templated Psi (built-in "
                      "line, circle, plane or sphere surfaces); '" +
                      pr.setup.constraint->name() + "' has point values only");
  check_size("HJI box coordinates", pr.layout.size(), box.lower.size());
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&start]() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  CertifySummary out;
  out.termination = "proved";
  if (corner_counterexample(pr, box, o, out)) {
    out.seconds = elapsed();
    return out;
  }
  const Eigen::VectorXd W = box.upper - box.lower;
  std::priority_queue<Node> queue;
  queue.push(Node{box.lower, box.upper, 1.0});
  while (!queue.empty()) {
    throw_if_interrupted();
    if (out.boxes >= o.max_boxes) {
      out.termination = "box budget";
      break;
    }
    if (elapsed() > o.max_seconds) {
      out.termination = "time budget";
      break;
    }
    const Node nd = queue.top();
    queue.pop();
    ++out.boxes;
    const BoxEval e = eval_box(pr, nd.lo, nd.hi);
    if (e.ok && e.upper <= o.tol + o.rel_tol * e.scale) {
      ++out.proved_boxes;
      out.proved_fraction += nd.fraction;
      out.max_upper = std::max(out.max_upper, e.upper);
      if (!e.R_pd) ++out.R_pd_failed;
      if (!e.q_pd) ++out.q_pd_failed;
      continue;
    }
    if (counterexample_at(pr, 0.5 * (nd.lo + nd.hi), o, out)) break;
    const int best = split_coordinate(pr.layout, nd, e, W);
    if (best < 0) {
      ++out.unresolved_boxes;
      continue;
    }
    const double mid = 0.5 * (nd.lo[best] + nd.hi[best]);
    Node a = nd, b = nd;
    a.hi[best] = mid;
    b.lo[best] = mid;
    a.fraction = b.fraction = 0.5 * nd.fraction;
    queue.push(a);
    queue.push(b);
  }
  if (out.termination == "proved" && out.unresolved_boxes > 0) out.termination = "unresolved";
  out.seconds = elapsed();
  return out;
}

Condition91 condition91(const HjiProblem& pr) {
  Condition91 c;
  const auto* s = std::get_if<Hinf1Section>(&pr.model.section);
  if (!s) return c;
  c.applies = true;
  c.gamma1_sq = s->gamma[0] * s->gamma[0];
  c.bound = (1.0 + s->alpha) / 2.0;
  c.holds = s->condition91();  // (91)
  return c;
}

Slice parse_slice(const std::string& spec, const Box& box) {
  Slice s;
  int found = 0;
  for (const std::string& item : split(spec, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw ConfigError("--slice: '" + item + "': expected NAME=LO:HI or n=N");
    const std::string name = item.substr(0, eq), r = item.substr(eq + 1);
    if (name == "n") {
      const double n = number(r, item, "--slice");
      if (!(n >= 2 && n <= 401)) throw ConfigError("--slice: n must be in [2, 401], got " + r);
      s.nx = s.ny = static_cast<int>(n);
      continue;
    }
    const int i = coord_index(box.layout, name, "--slice");
    const auto colon = r.find(':');
    if (colon == std::string::npos)
      throw ConfigError("--slice: '" + item + "': expected NAME=LO:HI");
    const double a = number(r.substr(0, colon), item, "--slice");
    const double b = number(r.substr(colon + 1), item, "--slice");
    if (!(a < b)) throw ConfigError("--slice: '" + item + "': needs LO < HI");
    if (found == 0) {
      s.ix = i;
      s.x0 = a;
      s.x1 = b;
    } else if (found == 1) {
      s.iy = i;
      s.y0 = a;
      s.y1 = b;
    } else {
      throw ConfigError("--slice: give exactly two coordinates, got a third: '" + item + "'");
    }
    ++found;
  }
  if (found == 0) {  // default: σ1 × μ1 over the box (or ±0.5 and ±0.2 when it is flat there)
    const int is = box.layout.sigma(0), im = box.layout.mu(0);
    s.ix = is;
    s.iy = im;
    s.x0 = box.lower[is] < box.upper[is] ? box.lower[is] : -0.5;
    s.x1 = box.lower[is] < box.upper[is] ? box.upper[is] : 0.5;
    s.y0 = box.lower[im] < box.upper[im] ? box.lower[im] : -0.2;
    s.y1 = box.lower[im] < box.upper[im] ? box.upper[im] : 0.2;
    found = 2;
  }
  if (found != 2) throw ConfigError("--slice: give two coordinates, e.g. sigma1=-0.5:0.5,mu1=-0.2:0.2");
  if (s.ix == s.iy) throw ConfigError("--slice: the two coordinates must differ");
  return s;
}

void evaluate_slice(const HjiProblem& pr, const Box& box, Slice& s) {
  s.value.assign(static_cast<size_t>(s.nx) * s.ny, 0.0);
  Eigen::VectorXd st = box.centre();
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i) {
      st[s.ix] = s.x0 + (s.x1 - s.x0) * i / (s.nx - 1);
      st[s.iy] = s.y0 + (s.y1 - s.y0) * j / (s.ny - 1);
      s.value[static_cast<size_t>(j) * s.nx + i] = evaluate(pr, st).closed;
    }
}

}  // namespace hinfcon::hji
