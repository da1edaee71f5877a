#pragma once
// What the traced (report.cpp, theorem_conditions.cpp) and the sampled (sampled_conditions.cpp)
// condition checks share (not installed): the sampling of the desired path, their JSON head, the
// consistent set's report and condition 3 at the reference values.
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "detail.h"
#include "hinfcon/analysis/conditions/consistent_condition3.h"
#include "hinfcon/analysis/conditions/report.h"
#include "hinfcon/analysis/conditions/theorem_conditions.h"

namespace hinfcon::conditions::detail {

inline nlohmann::json vec_json(const Eigen::Ref<const Eigen::VectorXd>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) a.push_back(v[k]);
  return a;
}

// Non-finite numbers become null in JSON.
inline nlohmann::json number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

inline nlohmann::json partition_json(const Partition& P) {
  nlohmann::json ind = nlohmann::json::array(), dep = nlohmann::json::array();
  for (int k : P.independent) ind.push_back(k + 1);
  for (int k : P.dependent) dep.push_back(k + 1);
  return {{"theta1", ind}, {"theta2", dep}};
}

// The head of conditions.json: version, command, scenario, constraint and settings, with the set
// condition 3 was checked over.
inline nlohmann::json report_head(const ConditionsProvenance& from, const ConditionsOptions& o) {
  return {
      {"hinfcon_version", HINFCON_VERSION},
      {"command", from.command},
      {"scenario",
       {{"name", from.scenario}, {"source", from.scenario_source}, {"hash", from.scenario_hash}}},
      {"constraint",
       {{"source", from.constraint_source},
        {"description", from.constraint},
        {"psi", from.psi},
        {"jacobian", from.jacobian}}},
      {"settings",
       {{"partition", partition_json(o.partition)},
        {"alpha", o.alpha},
        {"kappa", o.kappa},
        {"condition3_set", name_of(o.set)},
        {"phi1_names", from.parameter_names},
        {"phi1_box_lower", vec_json(o.box_lower)},
        {"phi1_box_upper", vec_json(o.box_upper)},
        {"singular_tol", o.singular_tol}}}};
}

// The desired path θ_d(t) at path_samples(T) times k dt: θ_d, max |Ψ(θ_d)| and condition 2's
// extremes with the sample of each; at_sample(k, θ_d) is called at every sample (condition 3).
struct PathSampling {
  std::vector<Vec> theta;
  double dt = 0.0, max_abs_psi = 0.0;
  double min_margin = std::numeric_limits<double>::infinity(), max_norm_X = 0.0;
  int i_margin = 0, i_norm = 0;
};
template <class AtSample>
PathSampling sample_path(const Constraint& c, const DesiredTrajectory& desired, double T,
                         const ConditionsOptions& o, const AtSample& at_sample) {
  PathSampling r;
  const int samples = path_samples(T);
  r.dt = T / (samples - 1);
  VecC psi;
  MatCN J;
  for (int i = 0; i < samples; ++i) {
    const Vec q = desired_theta(desired, i * r.dt);
    r.theta.push_back(q);
    c.value_and_jacobian(q, psi, J);
    r.max_abs_psi = std::max(r.max_abs_psi, psi.lpNorm<Eigen::Infinity>());
    const Condition2Point p2 = condition2_at(J, o.partition, o.singular_tol);
    if (p2.margin < r.min_margin) {
      r.min_margin = p2.margin;
      r.i_margin = i;
    }
    if (p2.norm_X > r.max_norm_X || i == 0) {
      r.max_norm_X = p2.norm_X;
      r.i_norm = i;
    }
    at_sample(i, q);
  }
  return r;
}

inline std::string q_text(const Vec& q) {
  std::string s = "(";
  for (int k = 0; k < q.size(); ++k) s += (k ? ", " : "") + g6(q[k]);
  return s + ")";
}

// Condition 3 over the consistent set (consistent_condition3.h) in conditions.json.
inline nlohmann::json consistent_json(const ConsistentCondition3& c) {
  return {{"set", consistent_set_text()},
          {"check", consistent_check_text(c)},
          {"holds", c.holds},
          {"proven", c.proven},
          {"points", c.points},
          {"failing_points", c.failing},
          {"certified_points", c.certified},
          {"min_lambda", c.min_value},
          {"certified_lower_bound", number(c.min_lower_bound)},
          {"max_certificate_residual", number(c.max_certificate_residual)},
          {"min_rank_one_relative", number(c.min_rank_one)},
          {"rank_one_floor", kRankOneFloor},
          {"at", vec_json(c.at)},
          {"witness_phi1", c.witness ? vec_json(*c.witness) : nlohmann::json(nullptr)}};
}

// Its summary lines ("condition 3  ..."), without the final newline.
inline std::string consistent_summary(const ConsistentCondition3& c, const ConditionsOptions& o,
                                      const std::string& points, const std::string& indent) {
  std::string s = "condition 3  " + std::string(c.holds ? "holds" : "FAILS") +
                  " over the consistent set (every link's pseudo-inertia >= 0: the set the "
                  "law keeps Phi1^ in)," + indent;
  if (c.holds) {
    s += "min lambda_min((1+alpha)I + kappa M^) = " + g6(c.min_value) + " = 1 + alpha (at Phi1^ = 0)" +
         (c.proven ? ", certified lower bound " + g6(c.min_lower_bound) : ", no certified bound") +
         ", at " + std::to_string(c.points) + " " + points + ";" + indent;
  } else {
    s += std::to_string(c.failing) + " of " + std::to_string(c.points) + " " + points +
         " fail: at q = " + q_text(c.at) + " a consistent Phi1^ (a point mass) gives" + indent +
         "lambda_min((1+alpha)I + kappa M^) = " + g6(c.min_value) + " (witness_phi1 in the JSON);" +
         indent;
  }
  s += "check: " + consistent_check_text(c) + ";" + indent + "kinetic-energy form residual " +
       (std::isnan(c.max_certificate_residual) ? std::string("n/a") : g6(c.max_certificate_residual)) +
       " (certified at <= " + g6(kCertificateTol) + "), min rank-one value " + g6(c.min_rank_one) +
       " (negative below -" + g6(kRankOneFloor) + "); alpha = " + g6(o.alpha);
  return s;
}

// Condition 3 at the true Φ1 and at Φ̂1(0), minimised over configurations, and whether the box
// holds Φ1 (for the box set only: the argument of theorem_conditions.h needs it there), into the
// result's at_true, at_hat0 and box_holds_true.
template <class Result>
void set_reference_values(const RobotModel& robot, const std::vector<Vec>& qs,
                          const ConditionsOptions& o, Result& r) {
  const auto min_at = [&](const ParamVec& phi) {
    double v = std::numeric_limits<double>::infinity();
    for (const Vec& q : qs) v = std::min(v, condition3_at(robot, q, phi, o.alpha, o.kappa));
    return v;
  };
  if (o.phi_true.size() > 0) {
    r.at_true = min_at(o.phi_true);
    if (o.set == Condition3Set::kBox)
      r.box_holds_true = (o.phi_true.array() >= o.box_lower.array()).all() &&
                         (o.phi_true.array() <= o.box_upper.array()).all();
  }
  if (o.phi_hat0.size() > 0) r.at_hat0 = min_at(o.phi_hat0);
}

}  // namespace hinfcon::conditions::detail
