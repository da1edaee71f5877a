// The HJI checker (hji_check.h). Compiled with -frounding-math -fno-builtin-sqrt (Boost.Interval).
#include "hinfcon/analysis/hji/hji_check.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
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

// Ψ and J2 = ∂Ψ/∂θ² on intervals.
Interval psi_iv(const HjiModel& md, const Interval& a, const Interval& b) {
  Interval q[2], y[1];
  q[md.i1] = a;
  q[md.i2] = b;
  md.psi(static_cast<const Interval*>(q), y);
  return y[0];
}
void jac_iv(const HjiModel& md, const Interval& a, const Interval& b, Interval& J1, Interval& J2) {
  using D2 = Dual<Interval, 2>;
  D2 q[2], y[1];
  q[md.i1] = D2(a, md.i1);
  q[md.i2] = D2(b, md.i2);
  md.psi(static_cast<const D2*>(q), y);
  J1 = y[0].v[md.i1];
  J2 = y[0].v[md.i2];
}

// Krawczyk operator for the single constraint, θ¹ ∈ th1: if K(Y) ⊂ int Y, Ψ(θ¹, ·) = 0 has exactly
// one root in Y for every θ¹ ∈ th1, and it lies in K(Y). y is an approximate root at mid(th1).
bool enclose_theta2(const HjiModel& md, const Interval& th1, double y, Interval& Y) {
  Interval J1, J2;
  jac_iv(md, Interval(boost::numeric::median(th1)), Interval(y), J1, J2);
  const double j2m = boost::numeric::median(J2);
  if (!(std::fabs(j2m) > 0.0)) return false;
  const Interval p = psi_iv(md, th1, Interval(y));
  double rho = 1e-12 * (1.0 + std::fabs(y)) + 2.0 * mag(p) / std::fabs(j2m);
  for (int it = 0; it < 30; ++it) {
    const Interval Yb = Interval(y) + ival(-rho, rho);
    jac_iv(md, th1, Yb, J1, J2);
    const Interval K = Interval(y) - p / j2m + (Interval(1.0) - J2 / j2m) * (Yb - y);
    if (K.lower() > Yb.lower() && K.upper() < Yb.upper()) {
      Y = K;
      return true;
    }
    rho = 2.0 * std::max(rho, std::max(std::fabs(K.lower() - y), std::fabs(K.upper() - y)));
    if (!std::isfinite(rho) || rho > 1.0) return false;
  }
  return false;
}

// θ_d¹, θ̇_d¹, θ̈_d¹ over [ta, tb]: hull of 17 grid values widened by the largest change between
// neighbouring grid points (the desired motion is smooth; this is the one enclosure that is not
// rigorous — it is exact when ta = tb).
void reference_enclosure(const HjiProblem& pr, double ta, double tb, Interval out[3]) {
  const int k = pr.model.i1;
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
  const double o0 = h.v[0] + 0.5 * (h.Rinv[0] * h.Lg2V[0] + h.Rinv[1] * h.Lg2V[1]);
  const double o1 = h.v[1] + 0.5 * (h.Rinv[2] * h.Lg2V[0] + h.Rinv[3] * h.Lg2V[1]);
  const double optimality = std::hypot(o0, o1);
  Eigen::Matrix2d Ri;
  Ri << h.Rinv[0], h.Rinv[1], h.Rinv[2], h.Rinv[3];
  const Eigen::Matrix4d Q = q_matrix(pr, h.Omega1);
  if (!std::isfinite(h.hji) || !std::isfinite(h.closed) || !std::isfinite(optimality) ||
      !Q.allFinite() || !Ri.allFinite()) {
    if (out.non_finite++ == 0) out.first_non_finite = s;
    return;
  }
  out.hji.offer(h.hji, s);
  out.closed.offer(h.closed, s);
  out.optimality.offer(optimality, s);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(Q);
  const double before = out.q_neg.value;
  out.q_neg.offer(-es.eigenvalues()[0], s);
  if (out.q_neg.value != before) out.q_direction = es.eigenvectors().col(0);
  out.R_neg.offer(-Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Ri).eigenvalues()[0], s);
}

}  // namespace

double point_scale(const HjiTerms<double>& h) {
  return std::fabs(h.dVdt) + std::fabs(h.LfV) + std::fabs(h.dist) + std::fabs(h.ctrl_R) +
         std::fabs(h.ctrl_v) + std::fabs(h.q);
}

std::vector<std::string> coord_names() {
  std::vector<std::string> c = {"t",   "theta1", "theta_dot1", "sigma1",     "sigma2",
                                "mu1", "mu2",    "lambda_err1"};
  for (int k = 0; k < kP; ++k) c.push_back("phi1_hat" + std::to_string(k + 1));
  return c;
}

std::vector<std::string> coord_units() {
  std::vector<std::string> c = {"s", "rad", "rad/s", "rad/s", "rad/s", "rad/s", "rad/s", "N"};
  for (int k = 0; k < kP; ++k) c.push_back("SI");
  return c;
}

Box default_box(const Scenario& sc, const HjiProblem& pr) {
  Box b;
  b.lower.resize(kNumCoords);
  b.upper.resize(kNumCoords);
  DesiredState d;
  pr.setup.desired->evaluate(0.0, d);
  const double th = d.theta[pr.model.i1];
  const double lo[] = {0.0, th - 0.2, -1.0, -0.5, -0.5, -0.2, -0.2, 0.0};
  const double hi[] = {sc.numerics.T, th + 0.2, 1.0, 0.5, 0.5, 0.2, 0.2, 0.0};
  for (int i = 0; i < kPhi1Hat; ++i) {
    b.lower[i] = lo[i];
    b.upper[i] = hi[i];
  }
  for (int k = 0; k < kP; ++k) {
    b.lower[kPhi1Hat + k] = sc.controller.phi1_box.lower[k];
    b.upper[kPhi1Hat + k] = sc.controller.phi1_box.upper[k];
  }
  return b;
}

namespace {
int coord_index(const std::string& name, const char* what) {
  const auto names = coord_names();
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
    const int i = coord_index(item.substr(0, eq), "--box");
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
  q = q_guess ? *q_guess : pr.setup.q0;
  q[pr.model.i1] = state[kTheta1];
  solve_dependent(*pr.setup.constraint, P, q);
  qd = Vec::Zero(2);
  qd[pr.model.i1] = state[kThetaDot1];
  VecC psi;
  MatCN J;
  pr.setup.constraint->value_and_jacobian(q, psi, J);
  dependent_velocity(P, J, qd);  // (13)
}

HjiTerms<double> evaluate(const HjiProblem& pr, const Eigen::VectorXd& state, const Vec* q_guess) {
  check_size("HJI state", kNumCoords, state.size());
  Vec q, qd;
  state_on_manifold(pr, state, q, qd, q_guess);
  DesiredState d;
  pr.setup.desired->evaluate(state[kT], d);
  const int k = pr.model.i1;
  HjiPoint<double> x;
  x.theta1 = q[k];
  x.theta2 = q[pr.model.i2];
  x.theta_dot1 = state[kThetaDot1];
  for (int i = 0; i < 2; ++i) {
    x.sigma[i] = state[kSigma1 + i];
    x.mu[i] = state[kMu1 + i];
  }
  x.lambda_err = state[kLambdaErr];
  x.qr1 = d.theta_dot[k] - pr.model.Lambda * (q[k] - d.theta[k]);        // (25)
  x.ar1 = d.theta_ddot[k] - pr.model.Lambda * (state[kThetaDot1] - d.theta_dot[k]);  // NOTES (33)
  HjiTerms<double> h;
  hji_terms(pr.model, *pr.law, x, h);
  return h;
}

namespace {

// Q of q(x) = xᵀQx (x = [σ; μ]) by polarization of the law's q ((88)/(102)) at Ω1.
template <class T>
Eigen::Matrix<T, 4, 4> q_form(const HjiLaw& law, const T* W) {
  const auto q_of = [&](const Eigen::Vector4d& x) {
    const T s[2] = {T(x[0]), T(x[1])}, m[2] = {T(x[2]), T(x[3])};
    Stabilizer<T> st;
    law_stabilizer(law, s, m, W, st);
    return st.q;
  };
  Eigen::Matrix<T, 4, 4> Q;
  for (int i = 0; i < 4; ++i) Q(i, i) = q_of(Eigen::Vector4d::Unit(i));
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      Q(i, j) = Q(j, i) =
          0.5 * (q_of(Eigen::Vector4d::Unit(i) + Eigen::Vector4d::Unit(j)) - Q(i, i) - Q(j, j));
  return Q;
}

}  // namespace

Eigen::Matrix4d q_matrix(const HjiProblem& pr, const double* W) { return q_form(*pr.law, W); }

RunSamples check_run(const Scenario& sc, const HjiProblem& pr, double T) {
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
  const int k = pr.model.i1;
  const int ct = tr.column(Signal::kTime), cq = tr.column(Signal::kTheta),
            cqd = tr.column(Signal::kThetaDot), cs = tr.column(Signal::kSigma),
            cm = tr.column(Signal::kMu), cl = tr.column(Signal::kLambda),
            cld = tr.column(Signal::kLambdaDesired), cp = tr.column(Signal::kPhi1Hat),
            cv = tr.column(Signal::kV);
  for (const auto& row : tr.rows) {
    Eigen::VectorXd s(kNumCoords);
    s[kT] = row[ct];
    s[kTheta1] = row[cq + k];
    s[kThetaDot1] = row[cqd + k];
    for (int i = 0; i < 2; ++i) {
      s[kSigma1 + i] = row[cs + i];
      s[kMu1 + i] = row[cm + i];
    }
    s[kLambdaErr] = row[cl] - row[cld];
    for (int j = 0; j < kP; ++j) s[kPhi1Hat + j] = row[cp + j];
    Vec q(2);
    q << row[cq], row[cq + 1];
    const HjiTerms<double> h = evaluate(pr, s, &q);
    offer_terms(pr, h, s, out.summary);
    out.summary.v_mismatch = std::max(
        out.summary.v_mismatch,
        std::max(std::fabs(h.v[0] - row[cv]), std::fabs(h.v[1] - row[cv + 1])));
    out.t.push_back(s[kT]);
    out.hji.push_back(h.hji);
    out.closed.push_back(h.closed);
  }
  return out;
}

double halton(long index, int prime_position) {
  static const int primes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47};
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
  Eigen::VectorXd s(kNumCoords);
  for (long n = 1; n <= N; ++n) {
    if (n % 256 == 0) throw_if_interrupted();
    for (int i = 0; i < kNumCoords; ++i)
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
  double imp[kNumCoords] = {};
  bool R_pd = false, q_pd = false;
  HjiTerms<Interval> natural;  // value parts of the Dual evaluation
};

// The directions of the mean-value form that are box coordinates, in direction order; the last
// two directions, θ̇_r¹ and θ̈_r¹, are functions of t, θ¹ and θ̇¹.
constexpr int kCoordOfDir[kDirs - 2] = {kTheta1, kThetaDot1, kSigma1, kSigma2,
                                        kMu1,    kMu2,       kLambdaErr};

// θ̇_r¹ (25) and θ̈_r¹ (NOTES (33)) over t ∈ [ta, tb], θ¹ ∈ th1, θ̇¹ ∈ tdot1.
void reference_rates(const HjiProblem& pr, double ta, double tb, const Interval& th1,
                     const Interval& tdot1, Interval& qr1, Interval& ar1) {
  Interval ref[3];
  reference_enclosure(pr, ta, tb, ref);
  const double L = pr.model.Lambda;
  qr1 = ref[1] - L * (th1 - ref[0]);    // (25)
  ar1 = ref[2] - L * (tdot1 - ref[1]);  // NOTES (33)
}

// The box as a Dual over the kDirs directions (θ² and dθ²/dθ¹ enclosed), its centre as point
// intervals, and the deviations B − c of the mean-value form. False when θ² is not enclosed.
bool box_points(const HjiProblem& pr, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                HjiPoint<DualI>& xb, HjiPoint<Interval>& xc, Interval dev[kDirs]) {
  const HjiModel& md = pr.model;
  const Eigen::VectorXd c = 0.5 * (lo + hi);
  Vec q, qd;
  state_on_manifold(pr, c, q, qd);
  const Interval th1 = ival(lo[kTheta1], hi[kTheta1]);
  Interval Y, Yc, J1, J2;
  if (!enclose_theta2(md, th1, q[md.i2], Y)) return false;
  if (!enclose_theta2(md, Interval(c[kTheta1]), q[md.i2], Yc)) return false;
  jac_iv(md, th1, Y, J1, J2);
  DualI* box[kDirs - 2] = {&xb.theta1, &xb.theta_dot1, &xb.sigma[0],  &xb.sigma[1],
                           &xb.mu[0],  &xb.mu[1],      &xb.lambda_err};
  Interval* centre[kDirs - 2] = {&xc.theta1, &xc.theta_dot1, &xc.sigma[0],  &xc.sigma[1],
                                 &xc.mu[0],  &xc.mu[1],      &xc.lambda_err};
  for (int k = 0; k < kDirs - 2; ++k) {
    const int i = kCoordOfDir[k];
    *box[k] = DualI(ival(lo[i], hi[i]), k);
    *centre[k] = Interval(c[i]);
    dev[k] = ival((Interval(lo[i]) - c[i]).lower(), (Interval(hi[i]) - c[i]).upper());
  }
  xb.theta2 = DualI(Y);
  xb.theta2.v[0] = -J1 / J2;  // dθ²/dθ¹ over the box
  xc.theta2 = Yc;
  Interval R1, R2;
  reference_rates(pr, lo[kT], hi[kT], xb.theta1.a, xb.theta_dot1.a, R1, R2);
  reference_rates(pr, c[kT], c[kT], xc.theta1, xc.theta_dot1, xc.qr1, xc.ar1);
  xb.qr1 = DualI(R1, 7);
  xb.ar1 = DualI(R2, 8);
  dev[7] = R1 - xc.qr1;
  dev[8] = R2 - xc.ar1;
  return true;
}

// Upper bound of (85)/(100) and of (93) over the box: the mean-value form
// H(B) ⊆ H(c) + ∇H(B)·(B − c) intersected with the natural extension. imp[i] is coordinate i's
// largest contribution to the width.
double mean_value_upper(const HjiTerms<DualI>& hb, const HjiTerms<Interval>& hc,
                        const Interval dev[kDirs], double imp[kNumCoords]) {
  double upper = -std::numeric_limits<double>::infinity();
  const std::pair<const DualI*, const Interval*> parts[] = {{&hb.hji, &hc.hji},
                                                            {&hb.closed, &hc.closed}};
  for (const auto& [box, centre] : parts) {
    Interval mv = *centre;
    for (int k = 0; k < kDirs; ++k) mv = mv + box->v[k] * dev[k];
    upper = std::max(upper, std::min(box->a.upper(), mv.upper()));
    for (int k = 0; k < kDirs; ++k) {
      const double w = mag(box->v[k]) * boost::numeric::width(dev[k]);
      const int i = k < kDirs - 2 ? kCoordOfDir[k] : kT;
      imp[i] = std::max(imp[i], w);
    }
  }
  return upper;
}

// Side conditions over the box: R⁻¹ ≻ 0 by Sylvester, q ≻ 0 by Gershgorin on its Q.
void side_conditions(const HjiLaw& law, const HjiTerms<DualI>& hb, BoxEval& e) {
  const Interval r0 = hb.Rinv[0].a, r1 = hb.Rinv[1].a, r2 = hb.Rinv[2].a, r3 = hb.Rinv[3].a;
  e.R_pd = r0.lower() > 0.0 && (r0 * r3 - r1 * r2).lower() > 0.0;
  Interval W[2 * kP];
  for (int k = 0; k < 2 * kP; ++k) W[k] = hb.Omega1[k].a;
  const Eigen::Matrix<Interval, 4, 4> Q = q_form(law, static_cast<const Interval*>(W));
  e.q_pd = true;
  for (int i = 0; i < 4; ++i) {
    Interval rad(0.0);
    for (int j = 0; j < 4; ++j)
      if (j != i) rad = rad + Interval(mag(Q(i, j)));
    if (!((Q(i, i) - rad).lower() > 0.0)) e.q_pd = false;
  }
}

BoxEval eval_box(const HjiProblem& pr, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  BoxEval e;
  HjiPoint<DualI> xb;
  HjiPoint<Interval> xc;
  Interval dev[kDirs];
  if (!box_points(pr, lo, hi, xb, xc, dev)) return e;
  HjiTerms<DualI> hb;
  hji_terms(pr.model, *pr.law, xb, hb);
  HjiTerms<Interval> hc;
  hji_terms(pr.model, *pr.law, xc, hc);
  e.upper = mean_value_upper(hb, hc, dev, e.imp);
  if (hi[kT] == lo[kT]) e.imp[kT] = 0.0;
  e.scale = mag(hb.dVdt.a) + mag(hb.LfV.a) + mag(hb.dist.a) + mag(hb.ctrl_R.a) +
            mag(hb.ctrl_v.a) + mag(hb.q.a);
  e.ok = std::isfinite(e.upper);
  side_conditions(*pr.law, hb, e);
  for (int k = 0; k < 4; ++k) e.natural.Rinv[k] = hb.Rinv[k].a;
  e.natural.hji = hb.hji.a;
  e.natural.closed = hb.closed.a;
  return e;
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

// The corners of the box over the coordinates that enter (85)/(100) (at most 2⁸), the others at
// the centre: the first candidates for a counterexample.
bool corner_counterexample(const HjiProblem& pr, const Box& box, const CertifyOptions& o,
                           CertifySummary& out) {
  std::vector<int> varying;
  for (int i = 0; i < kPhi1Hat; ++i)
    if (box.upper[i] > box.lower[i]) varying.push_back(i);
  for (long mask = 0; mask < (1L << varying.size()); ++mask) {
    Eigen::VectorXd corner = box.centre();
    for (size_t j = 0; j < varying.size(); ++j)
      corner[varying[j]] = (mask >> j) & 1 ? box.upper[varying[j]] : box.lower[varying[j]];
    if (counterexample_at(pr, corner, o, out)) return true;
  }
  return false;
}

// The coordinate that contributes most to the enclosure's width (θ¹ if θ² could not be
// enclosed), else the widest relative to the whole box W; −1 for a point. Φ̂1 never enters
// (85)/(100) and is never split.
int split_coordinate(const Node& nd, const BoxEval& e, const Eigen::VectorXd& W) {
  int best = -1;
  double best_w = 0.0;
  for (int i = 0; i < kPhi1Hat; ++i) {
    if (!(nd.hi[i] > nd.lo[i])) continue;
    const double w = e.ok ? e.imp[i] : (i == kTheta1 ? 1.0 : 0.0);
    if (w > best_w || (best < 0 && !e.ok && i == kTheta1)) {
      best = i;
      best_w = w;
    }
  }
  if (best >= 0) return best;
  for (int i = 0; i < kPhi1Hat; ++i)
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
    const int best = split_coordinate(nd, e, W);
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
    const int i = coord_index(name, "--slice");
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
  if (found == 0) {  // default: σ1 × μ1 over the box (or ±0.5 when the box is flat there)
    s.ix = kSigma1;
    s.iy = kMu1;
    s.x0 = box.lower[kSigma1] < box.upper[kSigma1] ? box.lower[kSigma1] : -0.5;
    s.x1 = box.lower[kSigma1] < box.upper[kSigma1] ? box.upper[kSigma1] : 0.5;
    s.y0 = box.lower[kMu1] < box.upper[kMu1] ? box.lower[kMu1] : -0.2;
    s.y1 = box.lower[kMu1] < box.upper[kMu1] ? box.upper[kMu1] : 0.2;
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
