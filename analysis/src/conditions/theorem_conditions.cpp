#include "hinfcon/analysis/conditions/theorem_conditions.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "detail.h"
#include "report_detail.h"
#include "hinfcon/common/error.h"

namespace hinfcon::conditions {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxFreeComponents = 16;

// Whether a and b are the same configuration (periodic joints modulo 2π).
bool same_point(const ManifoldTrace& t, const Vec& a, const Vec& b) {
  Vec d = a - b;
  for (int k = 0; k < d.size(); ++k)
    if (t.windows[k].periodic) d[k] = std::remainder(d[k], detail::kTwoPi);
  return d.norm() < 1e-8;
}

MatCN jacobian(const Constraint& c, const Vec& q) {
  VecC psi;
  MatCN J;
  c.value_and_jacobian(q, psi, J);
  return J;
}

// The minimum of f over the trace segments next to point i of a component, refined by
// golden-section search on each; `value`/`at` hold the sampled minimum on entry. On a segment
// through a bifurcation point, where Newton cannot follow the curve, that point is the candidate.
void refine_minimum(const Constraint& c, const ManifoldTrace& trace, int component, std::size_t i,
                    const std::function<double(const Vec&)>& f, double& value, CurvePoint& at) {
  const TraceComponent& comp = trace.components[component];
  for (std::size_t k : {i - 1, i}) {
    if (k >= comp.points.size() - 1) continue;  // also catches i − 1 for i = 0
    const TracePoint& from = comp.points[k];
    const TracePoint& to = comp.points[k + 1];
    if (const auto b = bifurcation_on_segment(trace, component, from, to)) {
      const double v = f(b->q);
      if (v < value) {
        value = v;
        at = *b;
      }
      continue;
    }
    double v;
    const double s = segment_minimum(c, from, to, f, v);
    if (v < value) {
      value = v;
      at = {component, from.s + s, point_on_segment(c, from, to, s)};
    }
  }
}

double min_lambda_over(const RobotModel& robot, const Vec& q, const std::vector<BoxVertex>& vs,
                       double alpha, double kappa, int* arg) {
  double best = kInf;
  for (std::size_t v = 0; v < vs.size(); ++v) {
    const double l = condition3_at(robot, q, vs[v].phi, alpha, kappa);
    if (l < best) {
      best = l;
      if (arg) *arg = static_cast<int>(v);
    }
  }
  return best;
}

std::vector<Branch> branches_of(const ConditionsReport& r, int component,
                                const std::vector<CurvePoint>& singular) {
  const TraceComponent& comp = r.trace.components[component];
  const int j = r.options.partition.independent[0];
  std::vector<CurvePoint> cuts;
  for (const CurvePoint& p : singular)
    if (p.component == component) cuts.push_back(p);
  std::sort(cuts.begin(), cuts.end(),
            [](const CurvePoint& a, const CurvePoint& b) { return a.s < b.s; });
  const double length = comp.points.back().s;
  const double shift = comp.closed ? comp.points.back().q[j] - comp.points.front().q[j] : 0.0;
  // A piece [a, b] of pseudo-arclength between singular ends (nullptr: an end of the component);
  // the last piece of a closed loop runs on through the loop's end (b > length).
  std::vector<Branch> out;
  const auto piece = [&](double a, double b, const CurvePoint* ea, const CurvePoint* eb,
                         const std::string& ka, const std::string& kb) {
    Branch br{component, a, b, kInf, -kInf, ka, kb};
    const auto include = [&br](double theta1) {
      br.theta1_lower = std::min(br.theta1_lower, theta1);
      br.theta1_upper = std::max(br.theta1_upper, theta1);
    };
    if (ea) include(ea->q[j]);  // the singular ends bound θ¹ exactly
    if (eb) include(eb->q[j] + (b > length ? shift : 0.0));
    for (const TracePoint& p : comp.points) {
      if (p.s >= a && p.s <= b) include(p.q[j]);
      if (b > length && p.s <= b - length) include(p.q[j] + shift);
    }
    out.push_back(br);
  };
  if (cuts.empty()) {
    piece(0.0, length, nullptr, nullptr, comp.start_end, comp.finish_end);
  } else if (comp.closed) {
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k)
      piece(cuts[k].s, cuts[k + 1].s, &cuts[k], &cuts[k + 1], "singular", "singular");
    piece(cuts.back().s, cuts.front().s + length, &cuts.back(), &cuts.front(), "singular",
          "singular");
  } else {
    piece(0.0, cuts.front().s, nullptr, &cuts.front(), comp.start_end, "singular");
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k)
      piece(cuts[k].s, cuts[k + 1].s, &cuts[k], &cuts[k + 1], "singular", "singular");
    piece(cuts.back().s, length, &cuts.back(), nullptr, "singular", comp.finish_end);
  }
  return out;
}

}  // namespace

void ConditionsOptions::validate(const RobotModel& robot, const Constraint& c) const {
  partition.validate(c.dof(), c.num_constraints());
  if (!(alpha > 0.0))
    throw ConfigError("conditions: alpha must be positive (35), got " + format_number(alpha));
  if (!(kappa > 0.0))
    throw ConfigError("conditions: kappa must be positive (29), got " + format_number(kappa));
  check_size("conditions: Phi1 box lower end", robot.num_params(), box_lower.size());
  check_size("conditions: Phi1 box upper end", robot.num_params(), box_upper.size());
  for (int k = 0; k < box_lower.size(); ++k)
    if (!(box_lower[k] <= box_upper[k]))
      throw ConfigError("conditions: Phi1 box component " + std::to_string(k + 1) + " (" +
                        robot.parameter_names()[k] + "): lower " + format_number(box_lower[k]) +
                        " above upper " + format_number(box_upper[k]));
  if (phi_true.size() > 0) check_size("conditions: true Phi1", robot.num_params(), phi_true.size());
  if (phi_hat0.size() > 0)
    check_size("conditions: Phi1_hat(0)", robot.num_params(), phi_hat0.size());
  if (!(singular_tol >= 0.0)) throw ConfigError("conditions: singular_tol must be >= 0");
  if (set == Condition3Set::kConsistent && robot.num_params() != 10 * robot.dof())
    throw ConfigError("conditions: condition 3 over the consistent set needs ten parameters per "
                      "link (" + std::to_string(10 * robot.dof()) + "), " + robot.name() +
                      " has " + std::to_string(robot.num_params()));
}

std::string name_of(Condition3Set s) { return s == Condition3Set::kBox ? "box" : "consistent"; }

std::vector<Partition> all_partitions(int n, int m) {
  std::vector<bool> pick(n, false);
  std::fill(pick.end() - m, pick.end(), true);
  std::vector<Partition> out;
  do {
    Partition P;
    for (int k = 0; k < n; ++k) (pick[k] ? P.dependent : P.independent).push_back(k);
    out.push_back(P);
  } while (std::next_permutation(pick.begin(), pick.end()));
  return out;
}

std::string partition_text(const Partition& P) {
  const auto list = [](const std::vector<int>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", q" : "q") + std::to_string(v[i] + 1);
    return s + "]";
  };
  return "theta1 = " + list(P.independent) + ", theta2 = " + list(P.dependent);
}

Condition2Point condition2_at(const MatCN& J, const Partition& P, double singular_tol) {
  MatCN J1;
  MatC J2;
  split_jacobian(P, J, J1, J2);
  Condition2Point out;
  out.det_J2 = J2.rows() == 1 ? J2(0, 0) : Eigen::PartialPivLU<MatC>(J2).determinant();
  out.margin = Eigen::JacobiSVD<MatC>(J2).singularValues().minCoeff();
  if (!(out.margin > singular_tol)) {
    out.norm_X = kInf;
    return out;
  }
  const MatCN X = Eigen::PartialPivLU<MatC>(J2).solve(J1);  // J2⁻¹J1 (13)
  out.norm_X = Eigen::JacobiSVD<MatCN>(X).singularValues()(0);
  return out;
}

double condition1_at(const MatCN& J, const Partition& P, double singular_tol) {
  MatCN J1;
  MatC J2;
  split_jacobian(P, J, J1, J2);
  if (!(Eigen::JacobiSVD<MatC>(J2).singularValues().minCoeff() > singular_tol))
    return std::numeric_limits<double>::quiet_NaN();
  const int n = static_cast<int>(J.cols()), r = static_cast<int>(P.independent.size());
  const MatCN X = -Eigen::PartialPivLU<MatC>(J2).solve(J1);
  Mat L = Mat::Zero(n, r);  // (15) in the original joint order
  for (int j = 0; j < r; ++j) L(P.independent[j], j) = 1.0;
  for (std::size_t i = 0; i < P.dependent.size(); ++i)
    L.row(P.dependent[i]) = X.row(static_cast<Eigen::Index>(i));
  const Mat LtL = L.transpose() * L;
  const Mat pinv = LtL.ldlt().solve(L.transpose());  // (LᵀL)⁻¹Lᵀ of (43)
  return Eigen::JacobiSVD<Mat>(pinv).singularValues()(0);
}

double condition3_at(const RobotModel& robot, const Vec& q, const ParamVec& phi, double alpha,
                     double kappa) {
  Mat M;
  robot.mass_matrix_for(phi, q, M);
  const int n = static_cast<int>(M.rows());
  const Mat A = (1.0 + alpha) * Mat::Identity(n, n) + kappa * M;
  return Eigen::SelfAdjointEigenSolver<Mat>(A, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

std::vector<BoxVertex> box_vertices(const ParamVec& lower, const ParamVec& upper) {
  check_size("box vertices: upper end", lower.size(), upper.size());
  std::vector<int> free;
  for (int k = 0; k < lower.size(); ++k)
    if (lower[k] < upper[k]) free.push_back(k);
  if (free.size() > kMaxFreeComponents)
    throw ConfigError("conditions: the Phi1 box has " + std::to_string(free.size()) +
                      " free components; enumerating its 2^" + std::to_string(free.size()) +
                      " vertices is limited to 2^" + std::to_string(kMaxFreeComponents));
  std::vector<BoxVertex> out;
  for (unsigned long bits = 0; bits < (1ul << free.size()); ++bits) {
    BoxVertex v{std::vector<bool>(lower.size(), false), lower};
    for (std::size_t i = 0; i < free.size(); ++i)
      if (bits & (1ul << i)) {
        v.upper[free[i]] = true;
        v.phi[free[i]] = upper[free[i]];
      }
    out.push_back(v);
  }
  return out;
}

std::string vertex_text(const BoxVertex& v) {
  std::string s = "[";
  for (std::size_t k = 0; k < v.upper.size(); ++k)
    s += (k ? ", " : "") + std::string(v.upper[k] ? "hi" : "lo");
  return s + "]";
}

namespace {

// Where a sampled extreme is attained: a point of a trace component.
struct SampleIndex {
  int component = -1;
  std::size_t index = 0;
};

// The sampled extremes of conditions 2 and 3, refined afterwards.
struct SampledExtremes {
  SampleIndex min_margin, max_norm, min_best, min_lambda;
};

// The report before sampling: options, trace, partitions and the extremes at their neutral values.
ConditionsReport start_report(const Constraint& c, ManifoldTrace trace, const ConditionsOptions& o,
                              const std::vector<BoxVertex>& vertices) {
  ConditionsReport r;
  r.trace = std::move(trace);
  r.options = o;
  Condition2Result& c2 = r.c2;
  Condition3Result& c3 = r.c3;
  c2.partition = o.partition;
  c2.partitions = all_partitions(c.dof(), c.num_constraints());
  c2.best_length.assign(c2.partitions.size(), 0.0);
  c2.min_abs_det_J2 = c2.min_margin = c2.min_best_margin = kInf;
  c2.max_norm_X = 0.0;
  for (const BoxVertex& v : vertices) c3.vertices.push_back({v, kInf, {}});
  c3.min_lambda = kInf;
  if (o.set == Condition3Set::kConsistent) c3.consistent.emplace();
  return r;
}

// Conditions 1-3 at the trace point `p` of component `comp_id`; each vertex's minimum of
// condition 3 over the trace is updated on the way.
PointConditions conditions_at_point(const RobotModel& robot, const Constraint& c,
                                    const ConditionsOptions& o,
                                    const std::vector<BoxVertex>& vertices, int comp_id,
                                    const TracePoint& p, ConditionsReport& r) {
  const Vec& q = p.q;
  const MatCN J = jacobian(c, q);
  PointConditions pc;
  pc.c2 = condition2_at(J, o.partition, o.singular_tol);
  pc.c1 = condition1_at(J, o.partition, o.singular_tol);
  for (std::size_t k = 0; k < r.c2.partitions.size(); ++k) {
    const double m = condition2_at(J, r.c2.partitions[k], o.singular_tol).margin;
    if (pc.best < 0 || m > pc.best_margin) {
      pc.best = static_cast<int>(k);
      pc.best_margin = m;
    }
  }
  pc.lambda = kInf;
  if (o.set == Condition3Set::kConsistent) {
    const ConsistentMinimum cm = condition3_over_consistent(robot, q, o.alpha, o.kappa);
    r.c3.consistent->add(q, cm);
    pc.lambda = cm.value;
  }
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    const double l = condition3_at(robot, q, vertices[v].phi, o.alpha, o.kappa);
    VertexResult& at_vertex = r.c3.vertices[v];
    if (l < at_vertex.min_lambda) {
      at_vertex.min_lambda = l;
      at_vertex.at = {comp_id, p.s, q};
    }
    if (l < pc.lambda) {
      pc.lambda = l;
      pc.vertex = static_cast<int>(v);
    }
  }
  return pc;
}

// Pointwise values at every trace point (r.points), and the sampled extremes with the index where
// each is attained.
SampledExtremes sample_conditions(const RobotModel& robot, const Constraint& c,
                                  const ConditionsOptions& o,
                                  const std::vector<BoxVertex>& vertices, ConditionsReport& r) {
  Condition2Result& c2 = r.c2;
  Condition3Result& c3 = r.c3;
  SampledExtremes x;
  r.points.resize(r.trace.components.size());
  for (std::size_t ci = 0; ci < r.trace.components.size(); ++ci) {
    const TraceComponent& comp = r.trace.components[ci];
    const int comp_id = static_cast<int>(ci);
    for (std::size_t i = 0; i < comp.points.size(); ++i) {
      const PointConditions pc = conditions_at_point(robot, c, o, vertices, comp_id, comp.points[i], r);
      if (std::isfinite(pc.c1)) {
        r.c1.max_norm = std::max(r.c1.max_norm, pc.c1);
        ++r.c1.evaluated;
      }
      c2.min_abs_det_J2 = std::min(c2.min_abs_det_J2, std::abs(pc.c2.det_J2));
      if (pc.c2.margin < c2.min_margin) {
        c2.min_margin = pc.c2.margin;
        x.min_margin = {comp_id, i};
      }
      if (pc.c2.norm_X > c2.max_norm_X || x.max_norm.component < 0) {
        c2.max_norm_X = pc.c2.norm_X;
        x.max_norm = {comp_id, i};
      }
      if (pc.best_margin < c2.min_best_margin) {
        c2.min_best_margin = pc.best_margin;
        x.min_best = {comp_id, i};
      }
      if (pc.lambda < c3.min_lambda) {
        c3.min_lambda = pc.lambda;
        c3.vertex = pc.vertex;
        x.min_lambda = {comp_id, i};
      }
      r.points[ci].push_back(pc);
    }
  }
  return x;
}

// Records every passage through a singular point of J2 in `crossings`, and each point once in
// c2.singular_points (a point the trace passes twice, a bifurcation point, is listed once).
class SingularPoints {
 public:
  explicit SingularPoints(ConditionsReport& r) : r_(r) {}
  void add(const CurvePoint& p) {
    crossings_.push_back(p);
    for (const CurvePoint& known : r_.c2.singular_points)
      if (same_point(r_.trace, known.q, p.q)) return;
    r_.c2.singular_points.push_back(p);
  }
  const std::vector<CurvePoint>& crossings() const { return crossings_; }

 private:
  ConditionsReport& r_;
  std::vector<CurvePoint> crossings_;
};

// The switch of the best partition from a.best to b.best on the segment from → to, and the
// lengths on either side of it.
void add_best_switch(const Constraint& c, const TracePoint& from, const TracePoint& to,
                     const PointConditions& a, const PointConditions& b, int comp_id,
                     const std::optional<CurvePoint>& bifurcation, Condition2Result& c2) {
  const double h = to.s - from.s;
  const Partition &Pa = c2.partitions[a.best], &Pb = c2.partitions[b.best];
  const auto g = [&](const Vec& q) {
    const MatCN J = jacobian(c, q);
    return condition2_at(J, Pa, 0.0).margin - condition2_at(J, Pb, 0.0).margin;
  };
  const double ga = a.best_margin - condition2_at(jacobian(c, from.q), Pb, 0.0).margin;
  const double gb = condition2_at(jacobian(c, to.q), Pa, 0.0).margin - b.best_margin;
  CurvePoint at;
  if (bifurcation) {
    at = *bifurcation;
  } else {
    const double s = ga * gb < 0.0 ? segment_root(c, from, to, g, ga, gb) : 0.5 * h;
    at = {comp_id, from.s + s, point_on_segment(c, from, to, s)};
  }
  const double s = at.s - from.s;
  c2.switches.push_back({at, a.best, b.best});
  c2.best_length[a.best] += s;
  c2.best_length[b.best] += h - s;
}

// The events on segment i of component comp_id: a singular point of J2 (sign change of det J2),
// a best-partition switch, and the singular and failing lengths.
void segment_events(const Constraint& c, const ConditionsOptions& o, int comp_id, std::size_t i,
                    ConditionsReport& r, SingularPoints& singular) {
  const TraceComponent& comp = r.trace.components[static_cast<std::size_t>(comp_id)];
  const std::vector<PointConditions>& pts = r.points[static_cast<std::size_t>(comp_id)];
  Condition2Result& c2 = r.c2;
  const TracePoint &from = comp.points[i], &to = comp.points[i + 1];
  const double h = to.s - from.s;
  const PointConditions &a = pts[i], &b = pts[i + 1];
  // At a bifurcation point J = 0: det J2 vanishes and every partition's margin ties there.
  const std::optional<CurvePoint> bifurcation = bifurcation_on_segment(r.trace, comp_id, from, to);
  if (a.c2.det_J2 == 0.0) {  // exactly at a sample: once per run of zeros
    if (i == 0 || pts[i - 1].c2.det_J2 != 0.0) singular.add({comp_id, from.s, from.q});
  } else if (a.c2.det_J2 * b.c2.det_J2 < 0.0) {
    if (bifurcation) {
      singular.add(*bifurcation);
    } else {
      const auto g = [&](const Vec& q) {
        return condition2_at(jacobian(c, q), o.partition, o.singular_tol).det_J2;
      };
      const double s = segment_root(c, from, to, g, a.c2.det_J2, b.c2.det_J2);
      singular.add({comp_id, from.s + s, point_on_segment(c, from, to, s)});
    }
  }
  if (a.c2.margin <= o.singular_tol && b.c2.margin <= o.singular_tol) c2.singular_length += h;
  if (a.best == b.best)
    c2.best_length[a.best] += h;
  else
    add_best_switch(c, from, to, a, b, comp_id, bifurcation, c2);
  if (a.lambda <= 0.0 && b.lambda <= 0.0) {
    r.c3.failing_length += h;
  } else if (a.lambda <= 0.0 || b.lambda <= 0.0) {
    r.c3.failing_length += h * std::max(-a.lambda, -b.lambda) / std::abs(a.lambda - b.lambda);
  }
}

// Events between consecutive points: singular points of J2, best partition switches, and
// lengths. Returns every passage through a singular point, for the branches.
std::vector<CurvePoint> trace_events(const Constraint& c, const ConditionsOptions& o,
                                     ConditionsReport& r) {
  SingularPoints singular(r);
  for (std::size_t ci = 0; ci < r.trace.components.size(); ++ci) {
    const TraceComponent& comp = r.trace.components[ci];
    const int comp_id = static_cast<int>(ci);
    for (std::size_t i = 0; i + 1 < comp.points.size(); ++i)
      segment_events(c, o, comp_id, i, r, singular);
    // The end of an open component is a point of its own (a closed one repeats its start).
    if (!comp.closed && r.points[ci].back().c2.det_J2 == 0.0)
      singular.add({comp_id, comp.points.back().s, comp.points.back().q});
  }
  return singular.crossings();
}

// Condition 2's sampled extremes refined along the trace (or set to 0 on a singular trace).
void refine_condition2(const Constraint& c, const ConditionsOptions& o, const SampledExtremes& x,
                       ConditionsReport& r) {
  Condition2Result& c2 = r.c2;
  c2.unbounded = !c2.singular_points.empty() || !std::isfinite(c2.max_norm_X);
  if (c2.singular_points.empty() && c2.min_margin > o.singular_tol) {
    const auto margin = [&](const Vec& q) {
      return condition2_at(jacobian(c, q), o.partition, o.singular_tol).margin;
    };
    refine_minimum(c, r.trace, x.min_margin.component, x.min_margin.index, margin, c2.min_margin,
                   c2.at_min);
    double neg = -c2.max_norm_X;
    const auto neg_norm = [&](const Vec& q) {
      return -condition2_at(jacobian(c, q), o.partition, o.singular_tol).norm_X;
    };
    refine_minimum(c, r.trace, x.max_norm.component, x.max_norm.index, neg_norm, neg, c2.at_max);
    c2.max_norm_X = -neg;
  } else {
    c2.min_margin = 0.0;
    c2.min_abs_det_J2 = 0.0;
    if (!c2.singular_points.empty()) c2.at_min = c2.singular_points.front();
  }
  const auto best_margin = [&](const Vec& q) {
    const MatCN J = jacobian(c, q);
    double best = 0.0;
    for (const Partition& P : c2.partitions) best = std::max(best, condition2_at(J, P, 0.0).margin);
    return best;
  };
  refine_minimum(c, r.trace, x.min_best.component, x.min_best.index, best_margin,
                 c2.min_best_margin, c2.at_min_best);
}

// Condition 3's sampled minimum refined along the trace for the worst vertex, and the minima
// for the true Φ1 and for Φ̂1(0).
void refine_condition3(const RobotModel& robot, const Constraint& c, const ConditionsOptions& o,
                       const std::vector<BoxVertex>& vertices, const SampledExtremes& x,
                       ConditionsReport& r) {
  Condition3Result& c3 = r.c3;
  if (c3.consistent) {
    // Over the consistent set the minimum is 1+α or unbounded below at every point
    // (consistent_condition3.h): nothing to refine between trace points.
    c3.holds = c3.consistent->holds;
  } else {
    const BoxVertex& worst = vertices[c3.vertex];
    const auto lambda = [&](const Vec& q) {
      return condition3_at(robot, q, worst.phi, o.alpha, o.kappa);
    };
    refine_minimum(c, r.trace, x.min_lambda.component, x.min_lambda.index, lambda, c3.min_lambda,
                   c3.at);
    if (c3.min_lambda < c3.vertices[c3.vertex].min_lambda) {
      c3.vertices[c3.vertex].min_lambda = c3.min_lambda;
      c3.vertices[c3.vertex].at = c3.at;
    }
    for (const VertexResult& v : c3.vertices) c3.failing_vertices += v.min_lambda <= 0.0;
    c3.holds = c3.min_lambda > 0.0;
  }
  std::vector<Vec> qs;
  for (const TraceComponent& comp : r.trace.components)
    for (const TracePoint& p : comp.points) qs.push_back(p.q);
  detail::set_reference_values(robot, qs, o, c3);
}

}  // namespace

ConditionsReport check_conditions(const RobotModel& robot, const Constraint& c, ManifoldTrace trace,
                                  const ConditionsOptions& o) {
  o.validate(robot, c);
  if (trace.components.empty()) throw ConfigError("conditions: the trace has no points");
  const std::vector<BoxVertex> vertices = o.set == Condition3Set::kBox
                                              ? box_vertices(o.box_lower, o.box_upper)
                                              : std::vector<BoxVertex>{};
  ConditionsReport r = start_report(c, std::move(trace), o, vertices);
  const SampledExtremes x = sample_conditions(robot, c, o, vertices, r);
  const std::vector<CurvePoint> crossings = trace_events(c, o, r);

  // Refine the sampled extremes along the trace.
  const auto at_index = [&](const SampleIndex& a) {
    const TracePoint& p = r.trace.components[a.component].points[a.index];
    return CurvePoint{a.component, p.s, p.q};
  };
  r.c2.at_min = at_index(x.min_margin);
  r.c2.at_max = at_index(x.max_norm);
  r.c2.at_min_best = at_index(x.min_best);
  r.c3.at = at_index(x.min_lambda);
  refine_condition2(c, o, x, r);
  refine_condition3(robot, c, o, vertices, x, r);

  r.c2.holds = r.c2.singular_points.empty() && r.c2.min_margin > o.singular_tol;
  for (std::size_t ci = 0; ci < r.trace.components.size(); ++ci) {
    const std::vector<Branch> b = branches_of(r, static_cast<int>(ci), crossings);
    r.c2.branches.insert(r.c2.branches.end(), b.begin(), b.end());
  }
  r.c1.holds = r.c1.max_norm <= 1.0 + 1e-12;
  r.c1.reason =
      "L = [I; X] with X = -J2^-1 J1 (15), so L^T L = I + X^T X >= I and "
      "||(L^T L)^-1 L^T|| = 1/sigma_min(L) <= 1 wherever J2 is invertible";
  return r;
}

PathResult check_desired_path(const RobotModel& robot, const Constraint& c,
                              const DesiredTrajectory& desired, double T,
                              const ConditionsOptions& o) {
  o.validate(robot, c);
  if (!(T > 0.0)) throw ConfigError("desired path: horizon T must be positive");
  const bool consistent = o.set == Condition3Set::kConsistent;
  const std::vector<BoxVertex> vertices =
      consistent ? std::vector<BoxVertex>{} : box_vertices(o.box_lower, o.box_upper);
  PathResult r;
  if (consistent) r.consistent.emplace();
  r.T = T;
  r.samples = detail::path_samples(T);
  const auto theta = [&](double t) { return detail::desired_theta(desired, t); };
  const auto margin = [&](double t) {
    return condition2_at(jacobian(c, theta(t)), o.partition, o.singular_tol).margin;
  };
  const auto neg_norm = [&](double t) {
    return -condition2_at(jacobian(c, theta(t)), o.partition, o.singular_tol).norm_X;
  };
  r.min_lambda = kInf;
  int i_lambda = 0;
  detail::PathSampling ps = detail::sample_path(c, desired, T, o, [&](int i, const Vec& q) {
    int v = -1;
    double l = kInf;
    if (consistent) {
      const ConsistentMinimum cm = condition3_over_consistent(robot, q, o.alpha, o.kappa);
      r.consistent->add(q, cm);
      l = cm.value;
    } else {
      l = min_lambda_over(robot, q, vertices, o.alpha, o.kappa, &v);
    }
    if (l < r.min_lambda) {
      r.min_lambda = l;
      i_lambda = i;
      r.vertex = v;
    }
  });
  const double dt = ps.dt;
  const int i_margin = ps.i_margin, i_norm = ps.i_norm;
  r.theta = std::move(ps.theta);
  r.max_abs_psi = ps.max_abs_psi;
  r.min_margin = ps.min_margin;
  r.max_norm_X = ps.max_norm_X;
  r.on_constraint = r.max_abs_psi <= 1e-8;
  const auto refine = [&](const auto& f, int i, double& value, double& t_at) {
    detail::refine_on_grid(f, i, dt, T, value, t_at);
  };
  refine(margin, i_margin, r.min_margin, r.t_min_margin);
  r.q_min_margin = theta(r.t_min_margin);
  if (std::isfinite(r.max_norm_X)) {
    double neg = -r.max_norm_X;
    refine(neg_norm, i_norm, neg, r.t_max_norm_X);
    r.max_norm_X = -neg;
  } else {
    r.t_max_norm_X = i_norm * dt;
  }
  if (consistent) {
    r.t_min_lambda = i_lambda * dt;  // 1+α or unbounded below at each t: nothing to refine
  } else {
    const BoxVertex& worst = vertices[r.vertex];
    const auto lambda_worst = [&](double t) {
      return condition3_at(robot, theta(t), worst.phi, o.alpha, o.kappa);
    };
    refine(lambda_worst, i_lambda, r.min_lambda, r.t_min_lambda);
  }
  r.good = r.on_constraint && r.min_margin > o.singular_tol && r.min_lambda > 0.0;
  return r;
}

ConditionsOptions conditions_options(const Scenario& sc, const ScenarioSetup& setup) {
  ConditionsOptions o;
  o.partition = setup.partition;
  o.alpha = sc.controller.alpha;
  o.kappa = sc.controller.kappa;
  o.box_lower = sc.controller.phi1_box.lower;
  o.box_upper = sc.controller.phi1_box.upper;
  if (sc.controller.phi1_projection == Phi1Projection::kConsistent) o.set = Condition3Set::kConsistent;
  o.phi_true = setup.robot->parameters();
  o.phi_hat0 = sc.controller.phi1_hat0;
  return o;
}

}  // namespace hinfcon::conditions
