// Theorem 1's condition 3 over the physically consistent set (consistent_condition3.h) and along a
// run (the condition3 column of the laws), each against an independent value: the closed form
// 1 + α at Φ̂1 = 0, dense random sampling of the set (never below the certified bound), the
// chain's true M(θ), a model whose M is not the links' kinetic energy (the check must fail, with a
// witness verified by condition3_at), and the column against the kinetic-energy form at every
// recorded sample.
#define BOOST_TEST_MODULE consistent_condition3
#include <Eigen/Eigenvalues>
#include <memory>
#include <random>

#include "conditions/conditions_tests.h"
#include "hinfcon/actuator/projection.h"
#include "hinfcon/analysis/conditions/consistent_condition3.h"
#include "hinfcon/analysis/conditions/manifold_trace.h"
#include "hinfcon/analysis/conditions/sampled_conditions.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/robot/builtin_robots.h"
#include "hinfcon/sim/simulator.h"

namespace {

// The kinetic-energy form and the regressor's basis are sums of at most 7 × 10 O(1) products:
// they agree to a few roundings; 1e-12 relative leaves a wide margin (and is below
// kCertificateTol, so a pass here means the certificate is granted).
constexpr double kBasisTol = 1e-12;

Vec random_q(int n) {
  Vec q(n);
  for (int k = 0; k < n; ++k) q[k] = uniform(-kPi, kPi);
  return q;
}

double lowest(const Mat& A) {
  return Eigen::SelfAdjointEigenSolver<Mat>(A, Eigen::EigenvaluesOnly).eigenvalues()[0];
}

double max_abs(const std::vector<Mat>& b) {
  double s = 0.0;
  for (const Mat& M : b) s = std::max(s, M.cwiseAbs().maxCoeff());
  return s;
}

// A random point of the consistent set: every link's pseudo-inertia A Aᵀ (rank 1 to 4) times a
// scale 10^[−6, 2], mapped to its ten parameters.
ParamVec random_consistent(int links, std::mt19937_64& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), decade(-6.0, 2.0);
  std::uniform_int_distribution<int> rank(1, 4);
  ParamVec phi(10 * links);
  for (int i = 0; i < links; ++i) {
    Eigen::Matrix<double, 4, Eigen::Dynamic> A(4, rank(gen));
    for (Eigen::Index a = 0; a < A.size(); ++a) A.data()[a] = u(gen);
    const Eigen::Matrix4d J = std::pow(10.0, decade(gen)) * A * A.transpose();
    phi.segment<10>(10 * i) = parameters_of_pseudo_inertia(J);
  }
  return phi;
}

// A model whose M(θ; Φ) is not the links' kinetic energy: the planar three-link chain with the
// regressor row of link 2's I_zz negated (so a consistent Φ̂ with a large I_zz of link 2 makes M̂
// indefinite). Not a serial chain, so the check has no certificate for it.
class FlippedInertia final : public RobotModel {
 public:
  explicit FlippedInertia(std::shared_ptr<const RobotModel> chain)
      : RobotModel(chain->dof(), chain->task_dim(), chain->parameters(), chain->parameter_names()),
        chain_(std::move(chain)) {}
  std::string name() const override { return "flipped-inertia"; }
  static constexpr int kFlipped = 19;  // link 2's I_zz (0-based 10 + 9)

 protected:
  void DoMassMatrix(const Vec& q, Mat& M) const override { mass_matrix_for(parameters(), q, M); }
  void DoCoriolis(const Vec& q, const Vec& qd, Mat& C) const override { chain_->coriolis(q, qd, C); }
  void DoGravity(const Vec& q, Vec& G) const override { chain_->gravity(q, G); }
  void DoRegressor(const Vec& q, const Vec& qd, const Vec& a, const Vec& b,
                   Regressor& W) const override {
    chain_->regressor(q, qd, a, b, W);
    W.row(kFlipped) *= -1.0;
  }
  void DoKinematics(const Vec& q, const Vec& qd, TaskKinematics& out) const override {
    chain_->kinematics(q, qd, out);
  }

 private:
  std::shared_ptr<const RobotModel> chain_;
};

}  // namespace

BOOST_AUTO_TEST_CASE(kinetic_energy_form_is_the_chains_mass_matrix) {
  // The certificate's form against the regressor's parameter basis (8), and Σ Φ_k M_kᴷ against the
  // chain's own M(θ) (its composite-inertia code): three formulations, planar and spatial.
  for (const std::string name : {"planar3", "puma560"}) {
    const auto robot = make_builtin_robot(name);
    for (int trial = 0; trial < 10; ++trial) {
      const Vec q = random_q(robot->dof());
      const std::vector<Mat> basis = mass_parameter_basis(*robot, q);
      const std::vector<Mat> kinetic = kinetic_mass_basis(*robot, q);
      BOOST_REQUIRE(basis.size() == kinetic.size());
      const double scale = max_abs(basis);
      for (std::size_t k = 0; k < basis.size(); ++k)
        BOOST_TEST(matrices_near(basis[k], kinetic[k], kBasisTol * scale));
      Mat M, Mk = Mat::Zero(robot->dof(), robot->dof());
      robot->mass_matrix(q, M);
      for (std::size_t k = 0; k < kinetic.size(); ++k) Mk += robot->parameters()[k] * kinetic[k];
      BOOST_TEST(matrices_near(M, Mk, kBasisTol * M.cwiseAbs().maxCoeff()));
    }
  }
  const auto planar2 = std::make_shared<const Planar2Arm>(Planar2Params{});
  BOOST_TEST(config_error([&] { kinetic_mass_basis(*planar2, Vec::Zero(2)); })
                 .find("needs a serial chain") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(minimum_over_the_consistent_set_is_one_plus_alpha) {
  // Closed form: min over C of λ_min((1+α)I + κM̂) = 1+α (C a cone holding 0, M̂ ⪰ 0 on it).
  // The check gives it as value and certified bound; dense sampling of C (random pseudo-inertias
  // of rank 1-4 over eight decades) never goes below it, and comes within 1e-3 of it above.
  std::mt19937_64 gen(7);
  const double alpha = 1.0, kappa = 20.0;
  for (const std::string name : {"planar3", "puma560"}) {
    const auto robot = make_builtin_robot(name);
    const int n = robot->dof();
    for (int trial = 0; trial < 5; ++trial) {
      const Vec q = random_q(n);
      const ConsistentMinimum c = condition3_over_consistent(*robot, q, alpha, kappa);
      BOOST_TEST(c.value == 1.0 + alpha);
      BOOST_TEST(c.certified);
      BOOST_TEST(c.lower_bound == 1.0 + alpha);
      BOOST_TEST(c.certificate_residual <= kCertificateTol);
      BOOST_TEST(!c.witness.has_value());
      BOOST_TEST(c.rank_one_min >= -kRankOneFloor);
      // Φ̂ = 0 attains it: the upper bound that makes the minimum exact.
      BOOST_TEST(condition3_at(*robot, q, ParamVec::Zero(10 * n), alpha, kappa) == 1.0 + alpha);
      double sampled = std::numeric_limits<double>::infinity();
      for (int s = 0; s < 400; ++s) {
        const ParamVec phi = random_consistent(n, gen);
        BOOST_REQUIRE(pseudo_inertia_min_eigenvalues(phi, n).minCoeff() >= -kRoundoff);
        const double l = condition3_at(*robot, q, phi, alpha, kappa);
        // Not below the certified bound, to the rounding of λ_min of an O(κ 10²) matrix.
        BOOST_TEST(l >= c.lower_bound - 1e-10 * (1.0 + kappa * 100.0));
        sampled = std::min(sampled, l);
      }
      BOOST_TEST(sampled - (1.0 + alpha) < 1e-3);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_mass_matrix_that_is_not_kinetic_energy_fails) {
  // The flipped model: M̂ = M_chain(Φ̂) − 2 Φ̂_Izz2 M_Izz2 is indefinite for a consistent Φ̂ with a
  // large I_zz of link 2. The check must find a witness in C and fail, uncertified.
  const auto chain = make_builtin_robot("planar3");
  const FlippedInertia robot(chain);
  const double alpha = 1.0, kappa = 20.0;
  for (int trial = 0; trial < 5; ++trial) {
    const Vec q = random_q(3);
    const ConsistentMinimum c = condition3_over_consistent(robot, q, alpha, kappa);
    BOOST_TEST(!c.certified);
    BOOST_TEST(std::isnan(c.certificate_residual));
    BOOST_TEST(c.lower_bound == -std::numeric_limits<double>::infinity());
    BOOST_TEST(c.rank_one_min < -kRankOneFloor);
    BOOST_TEST(c.link == 1);  // only link 2's parameters are wrong
    BOOST_REQUIRE(c.witness.has_value());
    BOOST_TEST(c.value == -(1.0 + alpha));
    // The witness is consistent and gives the value claimed (condition3_at: M from the model's
    // own mass_matrix_for, not the check's basis).
    BOOST_TEST(pseudo_inertia_min_eigenvalues(*c.witness, 3).minCoeff() >= -kRoundoff);
    BOOST_TEST(std::abs(condition3_at(robot, q, *c.witness, alpha, kappa) + (1.0 + alpha)) <
               1e-9 * (1.0 + c.witness->cwiseAbs().maxCoeff() * kappa));
  }
  const ConsistentCondition3 over = consistent_condition3_over(robot, {random_q(3), random_q(3)}, alpha, kappa);
  BOOST_TEST(!over.holds);
  BOOST_TEST(!over.proven);
  BOOST_TEST(over.failing == 2);
  BOOST_TEST(consistent_check_text(over).find("sampled only") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(planar3_wall_is_checked_over_the_set_its_law_keeps) {
  // planar3-wall's laws keep Φ̂1 consistent: the check uses that set (not the box, on which it
  // fails by −1093), says so, and finds 1 + α at every sample and along the desired path.
  const Scenario sc = load_scenario("planar3-wall");
  const ScenarioSetup setup = build_setup(sc);
  const ConditionsOptions o = conditions_options(sc, setup);
  BOOST_TEST(name_of(o.set) == "consistent");
  SampleOptions so;
  so.partition = o.partition;
  so.samples = 60;
  so.minimisations = 1;
  const SampledConditionsReport r = check_sampled_conditions(
      *setup.robot, *setup.constraint, sample_manifold(*setup.constraint, setup.q0, so), o, 1);
  BOOST_REQUIRE(r.consistent.has_value());
  BOOST_TEST(r.c3_holds);
  BOOST_TEST(r.c3_proven);
  BOOST_TEST(r.min_lambda == 1.0 + o.alpha);
  BOOST_TEST(r.consistent->points == static_cast<int>(r.manifold.samples.size()));
  const SampledPath path = check_sampled_path(*setup.robot, *setup.constraint, *setup.desired, 1.0, o);
  BOOST_REQUIRE(path.consistent.has_value());
  BOOST_TEST(path.min_lambda == 1.0 + o.alpha);
  BOOST_TEST(path.consistent->proven);
  ConditionsProvenance from;
  from.scenario = sc.name;
  const nlohmann::json j = nlohmann::json::parse(sampled_conditions_json(r, path, from));
  BOOST_TEST(j["settings"]["condition3_set"] == "consistent");
  BOOST_TEST(j["condition3"]["set"] == "consistent");
  BOOST_TEST(j["condition3"]["consistent"]["proven"] == true);
  BOOST_TEST(j["desired_path"]["condition3_consistent"]["min_lambda"] == 1.0 + o.alpha);
  const std::string text = sampled_conditions_summary(r, path, from);
  BOOST_TEST(text.find("holds over the consistent set") != std::string::npos);
  // The box scenario keeps its box check.
  const Scenario box = load_scenario("planar2-wall");
  BOOST_TEST(name_of(conditions_options(box, build_setup(box)).set) == "box");
}

BOOST_AUTO_TEST_CASE(condition3_column_along_a_run) {
  // The laws record λ_min((1+α)I + κM(θ; Φ̂1(t))) at every sample; recomputed here from the
  // recorded θ and Φ̂1 with the kinetic-energy form (not the law's regressor path). planar3-wall,
  // hinf2 on the dead-zone, 0.3 s.
  const Scenario sc = load_scenario("planar3-wall");
  ScenarioSetup s = build_setup(sc);
  s.options.T = 0.3;
  Simulator sim(make_closed_loop(sc, s, ControllerRequest{"hinf2", "deadzone", false}), s.options);
  const Trajectory traj = sim.run(s.q0, s.qd0);
  BOOST_REQUIRE(traj.has(Signal::kCondition3));
  BOOST_REQUIRE(traj.rows.size() > 10u);
  const int n = 3, p = 30;
  double moved = 0.0;
  for (const auto& row : traj.rows) {
    Vec q(n);
    ParamVec phi(p);
    for (int k = 0; k < n; ++k) q[k] = row[traj.column(Signal::kTheta, k)];
    for (int k = 0; k < p; ++k) phi[k] = row[traj.column(Signal::kPhi1Hat, k)];
    const std::vector<Mat> kinetic = kinetic_mass_basis(*s.robot, q);
    Mat M = Mat::Zero(n, n);
    for (int k = 0; k < p; ++k) M += phi[k] * kinetic[k];
    const double expected =
        lowest((1.0 + sc.controller.alpha) * Mat::Identity(n, n) + sc.controller.kappa * M);
    // Rounding of λ_min of an O(κ ‖M̂‖) = O(40) matrix.
    BOOST_TEST(std::abs(row[traj.column(Signal::kCondition3)] - expected) < 1e-12 * 100.0);
    moved = std::max(moved, (phi - sc.controller.phi1_hat0).cwiseAbs().maxCoeff());
  }
  BOOST_TEST(moved > 1e-6);  // Φ̂1 adapts: the column follows the estimate, not Φ̂1(0)
}

BOOST_AUTO_TEST_CASE(traced_manifold_of_a_two_link_chain) {
  // n = 2, m = 1: the traced check over the consistent set, on a two-link DH chain (l = 1 m, the
  // planar2 arm's links) with its tool on the wall x = 1.2 m: 1 + α at every trace point,
  // certified, and the report says which set it used.
  DhTable t;
  t.name = "two-link";
  t.gravity = Vec3::Zero();
  for (int i = 0; i < 2; ++i) {
    DhRow row;
    row.a = 1.0;
    row.link.mass = 1.0;
    row.link.com = Vec3(-0.5, 0.0, 0.0);
    row.link.inertia = Eigen::Vector3d(1e-4, 1.0 / 12, 1.0 / 12).asDiagonal();
    t.rows.push_back(row);
  }
  const auto robot = make_serial_chain(t);
  const auto wall = make_expression_constraint("x - 1.2", *robot);
  ConditionsOptions o;
  o.partition.independent = {0};
  o.partition.dependent = {1};
  o.set = Condition3Set::kConsistent;
  o.box_lower = o.box_upper = ParamVec::Zero(robot->num_params());
  const ConditionsReport r = check_conditions(*robot, *wall, trace_manifold(*wall, TraceOptions{}), o);
  BOOST_REQUIRE(r.c3.consistent.has_value());
  BOOST_TEST(r.c3.vertices.empty());
  BOOST_TEST(r.c3.holds);
  BOOST_TEST(r.c3.consistent->proven);
  BOOST_TEST(r.c3.min_lambda == 1.0 + o.alpha);
  BOOST_TEST(r.c3.consistent->points == static_cast<int>(r.trace.size()));
  ConditionsProvenance from;
  from.scenario = "two-link";
  const nlohmann::json j = nlohmann::json::parse(conditions_json(r, from));
  BOOST_TEST(j["settings"]["condition3_set"] == "consistent");
  BOOST_TEST(j["condition3"]["consistent"]["certified_lower_bound"] == 1.0 + o.alpha);
  const std::string text = conditions_summary(r, from);
  BOOST_TEST(text.find("condition 3 holds (certified) over the consistent set") != std::string::npos,
             text);
}
