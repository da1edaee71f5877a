#include "hinfcon/analysis/inspect/inspect.h"

#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "hinfcon/common/error.h"

namespace hinfcon::inspect {

namespace {

void check_state(const char* what, const Vec& v, int n) {
  if (v.size() != n)
    throw ConfigError(std::string("inspect: ") + what + ": expected " + std::to_string(n) +
                      " values (one per joint), got " + std::to_string(v.size()));
  for (Eigen::Index k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k]))
      throw ConfigError(std::string("inspect: ") + what + ": entry " + std::to_string(k + 1) +
                        " is not finite");
}

// Ṁ along θ̇ by central differences (header: the step's truncation error is ~h²).
Eigen::MatrixXd mass_matrix_rate(const RobotModel& robot, const Vec& q, const Vec& qd, double rel) {
  const double h = rel / std::max(1.0, qd.norm());  // a displacement of at most rel rad
  Mat Mp, Mm;
  robot.mass_matrix(q + h * qd, Mp);
  robot.mass_matrix(q - h * qd, Mm);
  return (Mp - Mm) / (2.0 * h);
}

ConstraintView view_constraint(const Constraint& c, const Vec& q, const Vec& qd) {
  ConstraintView v;
  v.description = c.describe();
  ConstraintEval e;
  c.evaluate(q, qd, e);
  v.psi = e.psi;
  v.J = e.J;
  v.partition = best_partition(e.J);
  MatCN J1;
  MatC J2;
  split_jacobian(v.partition, e.J, J1, J2);
  v.J2_singular_values = Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(J2)).singularValues();
  Mat L, L_dot;
  lagrangian_basis(v.partition, e, L, L_dot);
  v.L = L;
  v.JL_norm = (e.J * L).norm();
  return v;
}

}  // namespace

InspectReport inspect(const RobotModel& robot, const Constraint* constraint, const Vec& q,
                      const Vec& qd, const InspectOptions& o) {
  const int n = robot.dof();
  check_state("--q", q, n);
  check_state("--qd", qd, n);
  check_mass_matrix(robot, q, "inspect: --q");
  InspectReport r;
  r.robot = robot.name();
  r.warnings = robot.warnings();
  r.dof = n;
  r.num_params = robot.num_params();
  r.q = q;
  r.qd = qd;
  Mat M, C;
  Vec G;
  robot.mass_matrix(q, M);
  robot.coriolis(q, qd, C);
  robot.gravity(q, G);
  r.M = M;
  r.C = C;
  r.G = G;
  r.M_eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.M).eigenvalues();
  std::mt19937_64 gen(o.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec a(n), b(n);
  for (int k = 0; k < n; ++k) {
    a[k] = u(gen);
    b[k] = u(gen);
  }
  r.a = a;
  r.b = b;
  Regressor Omega1;
  robot.regressor(q, qd, a, b, Omega1);
  r.Omega1 = Omega1;
  r.phi1 = robot.parameters();
  r.parameter_names = robot.parameter_names();
  const Eigen::VectorXd Ma = r.M * a, Cb = r.C * b;
  const double scale = Ma.norm() + Cb.norm() + r.G.norm();
  r.regressor_residual =
      (r.Omega1.transpose() * r.phi1 - (Ma + Cb + r.G)).norm() / std::max(scale, 1e-300);
  const Eigen::MatrixXd Mdot = mass_matrix_rate(robot, q, qd, o.fd_step);
  const Eigen::MatrixXd N = Mdot - 2.0 * r.C;
  r.skew_residual = (N + N.transpose()).norm() / std::max(Mdot.norm() + 2.0 * r.C.norm(), 1e-300);
  r.base = compute_base_parameters(robot);
  if (constraint) r.constraint = view_constraint(*constraint, q, qd);
  return r;
}

namespace {

std::string matrix_text(const Eigen::MatrixXd& m) {
  std::ostringstream os;
  os << std::setprecision(6);
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    os << "   ";
    for (Eigen::Index j = 0; j < m.cols(); ++j) os << " " << std::setw(13) << m(i, j);
    os << "\n";
  }
  return os.str();
}

std::string vector_text(const Eigen::VectorXd& v) { return matrix_text(v.transpose()); }

nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json vector_json(const Eigen::VectorXd& v) {
  return nlohmann::json(std::vector<double>(v.data(), v.data() + v.size()));
}

std::string one_based(const std::vector<int>& idx) {
  std::string s;
  for (int i : idx) s += (s.empty() ? "" : ", ") + std::to_string(i + 1);
  return "[" + s + "]";
}

}  // namespace

std::string inspect_text(const InspectReport& r) {
  std::ostringstream os;
  os << std::setprecision(3);
  os << "robot " << r.robot << ": n = " << r.dof << " joints, p = " << r.num_params
     << " parameters\n";
  for (const std::string& w : r.warnings) os << "warning: " << w << "\n";
  os << "theta (rad)\n" << vector_text(r.q) << "theta_dot (rad/s)\n" << vector_text(r.qd);
  os << "M(theta) (kg m^2), eigenvalues " << r.M_eigenvalues.transpose()
     << " (positive definite: inspect refuses a q where it is not)\n"
     << matrix_text(r.M);
  os << "C(theta, theta_dot) (kg m^2/s)\n" << matrix_text(r.C);
  os << "G(theta) (N m)\n" << vector_text(r.G);
  os << "regressor Omega1(theta, theta_dot, a, b) of (8), p x n, at random a, b\n"
     << matrix_text(r.Omega1);
  os << "check Omega1' Phi1 = M a + C b + G: relative residual " << r.regressor_residual << "\n";
  os << "check M_dot - 2C skew-symmetric (M_dot by central differences): relative residual "
     << r.skew_residual << "\n";
  os << "Phi1:";
  for (int k = 0; k < r.num_params; ++k) os << " " << r.parameter_names[k] << " = " << r.phi1[k];
  os << "\nbase parameters: " << r.base.summary() << "\n";
  for (const std::string& name : r.base.names) os << "    " << name << "\n";
  if (r.constraint) {
    const ConstraintView& c = *r.constraint;
    os << "constraint " << c.description << "\n  Psi(theta) = " << c.psi.transpose() << "\n";
    os << "  J(theta)\n" << matrix_text(c.J);
    os << "  partition: independent " << one_based(c.partition.independent) << ", dependent "
       << one_based(c.partition.dependent) << "; singular values of J2: "
       << c.J2_singular_values.transpose() << "\n";
    os << "  L of (15), n x (n - m)\n" << matrix_text(c.L);
    os << "  check J L = 0: ||J L|| = " << c.JL_norm << "\n";
  }
  return os.str();
}

std::string inspect_json(const InspectReport& r) {
  nlohmann::json j;
  j["robot"] = r.robot;
  j["dof"] = r.dof;
  j["warnings"] = r.warnings;
  j["theta"] = vector_json(r.q);
  j["theta_dot"] = vector_json(r.qd);
  j["M"] = matrix_json(r.M);
  j["M_eigenvalues"] = vector_json(r.M_eigenvalues);
  j["C"] = matrix_json(r.C);
  j["G"] = vector_json(r.G);
  j["regressor"] = {{"a", vector_json(r.a)}, {"b", vector_json(r.b)},
                    {"Omega1", matrix_json(r.Omega1)}, {"relative_residual", r.regressor_residual}};
  j["skew_symmetry_relative_residual"] = r.skew_residual;
  j["phi1"] = {{"names", r.parameter_names}, {"values", vector_json(r.phi1)}};
  j["base_parameters"] = {{"rank", r.base.rank}, {"names", r.base.names},
                          {"independent", r.base.independent}};
  if (r.constraint) {
    const ConstraintView& c = *r.constraint;
    j["constraint"] = {{"description", c.description},
                       {"psi", vector_json(c.psi)},
                       {"J", matrix_json(c.J)},
                       {"independent", c.partition.independent},
                       {"dependent", c.partition.dependent},
                       {"J2_singular_values", vector_json(c.J2_singular_values)},
                       {"L", matrix_json(c.L)},
                       {"JL_norm", c.JL_norm}};
  }
  return j.dump(2) + "\n";
}

}  // namespace hinfcon::inspect
