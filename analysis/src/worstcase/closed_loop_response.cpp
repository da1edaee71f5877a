#include "hinfcon/analysis/worstcase/closed_loop_response.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <thread>
#include <vector>

#include "hinfcon/analysis/gain/closed_loop_gain.h"
#include "hinfcon/common/error.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon::worstcase {

namespace {

int channel_size(const ScenarioSetup& s, ExoChannel c) {
  return c == ExoChannel::kForce ? s.constraint->num_constraints() : s.robot->dof();
}

// The exogenous input of a workspace: a SpecExogenousInput that is replaced before each run. The
// closed loop holds it for the workspace's lifetime; between runs only the disturbance changes,
// never the channels it is on (every component of the chosen channels has a term whatever c), so
// the sizes and active channels the closed loop checked and declared at construction stay right.
class SwitchableInput final : public ExogenousInput {
 public:
  SwitchableInput(DisturbanceSpec spec, int n, int m) : n_(n), m_(m) { set(std::move(spec)); }
  void set(DisturbanceSpec spec) {
    current_ = std::make_unique<SpecExogenousInput>(std::move(spec), n_, m_);
  }
  int size(ExoChannel c) const override { return current_->size(c); }
  bool active(ExoChannel c) const override { return current_->active(c); }
  void value(ExoChannel c, double t, double input_time, double* w) const override {
    current_->value(c, t, input_time, w);
  }
  std::vector<double> breakpoints(double T) const override { return current_->breakpoints(T); }
  std::string describe() const override { return current_->describe(); }

 private:
  int n_, m_;
  std::unique_ptr<SpecExogenousInput> current_;
};

}  // namespace

class ClosedLoopResponse::Workspace {
 public:
  explicit Workspace(const ClosedLoopResponse& s)
      : input_(std::make_shared<SwitchableInput>(
            s.disturbance(Eigen::VectorXd::Zero(s.basis().size())), s.setup_.robot->dof(),
            s.setup_.constraint->num_constraints())),
        loop_(make_closed_loop(s.subject_.scenario, s.setup_,
                               ControllerRequest{s.subject_.controller, s.subject_.actuator,
                                                 false, input_})),
        sim_(loop_, s.setup_.options) {}
  Trajectory run(const DisturbanceSpec& spec, const ScenarioSetup& setup) {
    input_->set(spec);
    return sim_.run(setup.q0, setup.qd0);
  }

 private:
  std::shared_ptr<SwitchableInput> input_;
  ClosedLoopSpec loop_;
  Simulator sim_;
};

DisturbanceBasis ClosedLoopResponse::with_channels(const ClosedLoopSubject& s,
                                                   DisturbanceBasis b) {
  const ScenarioSetup setup = build_setup(s.scenario);
  b.channels = 0;
  for (ExoChannel c : s.channels) b.channels += channel_size(setup, c);
  return b;
}

ClosedLoopResponse::ClosedLoopResponse(ClosedLoopSubject subject, const DisturbanceBasis& basis)
    : DisturbedSystem(with_channels(subject, basis)), subject_(std::move(subject)),
      setup_(build_setup(subject_.scenario)) {
  law_ = make_closed_loop(subject_.scenario, setup_,
                          ControllerRequest{subject_.controller, subject_.actuator})
             .law;
  if (!law_->adaptive())
    throw ConfigError("worst-case: --controller: " + law_->name() + " prescribes no L2 gain");
  gain::inequality_channels(design());
  if (subject_.channels.empty()) throw ConfigError("worst-case: --channels: give at least one");
  for (size_t i = 0; i < subject_.channels.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (subject_.channels[i] == subject_.channels[j])
        throw ConfigError(std::string("worst-case: --channels: '") +
                          exo_channel_name(subject_.channels[i]) + "' given twice");
  if (!(subject_.fd_step > 0.0))
    throw ConfigError("worst-case: --fd-step: expected a positive step");
  setup_.options.T = this->basis().horizon;
  setup_.options.root_count_every = 0;
  setup_.options.output_rate = 10.0;  // D(t) sampled at 10 Hz; Y and W are taken at T
  for (ExoChannel c : subject_.channels)
    for (int k = 0; k < channel_size(setup_, c); ++k) components_.emplace_back(c, k);
  if (subject_.objective == Objective::kIncrementalGain) {
    if (subject_.channels.size() != 1)
      throw ConfigError("worst-case: an incremental gain is searched on one channel at a time, got " +
                        std::to_string(subject_.channels.size()));
    Simulator sim(make_closed_loop(subject_.scenario, setup_,
                                   ControllerRequest{subject_.controller, subject_.actuator}),
                  setup_.options);
    reference_ = sim.run(setup_.q0, setup_.qd0);
    if (reference_.stopped_early)
      throw ConfigError("worst-case: the run without disturbance stops (" +
                        reference_.stop_message + "): no incremental gain");
  }
}

// max(0, (Y − Π) − Y_ref)/(γ_w² ∫‖w‖²) over the run's existing horizon, Y_ref from the undisturbed
// run's samples up to the same time (both record on the same grid).
double ClosedLoopResponse::incremental_ratio(const Trajectory& traj,
                                             const DisturbanceSpec& spec) const {
  const gain::ClosedLoopGain g =
      gain::evaluate_gain(traj, design(), spec, nullptr, gain::Horizon::kExisting);
  Trajectory ref = reference_;
  const double t_last = traj.rows.back()[0];
  while (ref.rows.size() > 2 && ref.rows.back()[0] > t_last + 1e-12) ref.rows.pop_back();
  const gain::ClosedLoopGain r =
      gain::evaluate_gain(ref, design(), DisturbanceSpec{}, nullptr, gain::Horizon::kExisting);
  const gain::ExogenousChannel& w = g.exogenous.at(0);
  if (!(w.energy > 0.0)) return 0.0;
  const double extra = (g.output_energy - g.cross_power) - (r.output_energy - r.cross_power);
  return std::max(0.0, extra) / (w.gamma * w.gamma * w.energy);
}

DisturbanceSpec ClosedLoopResponse::disturbance(const Eigen::VectorXd& c) const {
  const DisturbanceBasis& b = basis();
  check_size("disturbance coefficients", b.size(), c.size());
  DisturbanceSpec spec;
  for (int ch = 0; ch < b.channels; ++ch) {
    DisturbanceTerm t;
    t.channel = components_[ch].first;
    t.component = components_[ch].second;
    if (b.kind == BasisKind::kPiecewiseConstant) {
      t.kind = SignalKind::kPwc;  // φ_k = 1/√Δ on the k-th interval (disturbance_basis.h)
      t.args = {0.0, b.horizon};
      for (int k = 0; k < b.terms; ++k) t.args.push_back(c[ch * b.terms + k] / std::sqrt(b.interval()));
    } else {
      t.kind = SignalKind::kFourier;
      t.args = {0.0, b.horizon, static_cast<double>(b.first_harmonic)};
      for (int k = 0; k < b.terms; ++k) t.args.push_back(c[ch * b.terms + k]);
    }
    spec.terms.push_back(std::move(t));
  }
  return spec;
}

const Design& ClosedLoopResponse::design() const { return law_->adaptive()->design(); }

double ClosedLoopResponse::ratio(const Eigen::VectorXd& c) const {
  ++runs_;
  const DisturbanceSpec spec = disturbance(c);
  const ClosedLoopSpec loop =
      make_closed_loop(subject_.scenario, setup_,
                       ControllerRequest{subject_.controller, subject_.actuator, false,
                                         make_exogenous(spec, setup_)});
  Simulator sim(loop, setup_.options);
  return score(sim.run(setup_.q0, setup_.qd0), spec);
}

std::shared_ptr<ClosedLoopResponse::Workspace> ClosedLoopResponse::make_workspace() const {
  return std::make_shared<Workspace>(*this);
}

double ClosedLoopResponse::ratio(const Eigen::VectorXd& c, Workspace& ws) const {
  ++runs_;
  const DisturbanceSpec spec = disturbance(c);
  return score(ws.run(spec, setup_), spec);
}

double ClosedLoopResponse::score(const Trajectory& traj, const DisturbanceSpec& spec) const {
  if (traj.stopped_early) {
    ++failed_;
    record_stop(traj, spec);
    if (traj.rows.size() < 2) return 0.0;  // no horizon to score on (header)
  }
  if (subject_.objective == Objective::kIncrementalGain) return incremental_ratio(traj, spec);
  const gain::ClosedLoopGain g =
      gain::evaluate_gain(traj, design(), spec, nullptr, gain::Horizon::kExisting);
  return g.scale * g.scale;
}

void ClosedLoopResponse::record_stop(const Trajectory& traj, const DisturbanceSpec& spec) const {
  const std::lock_guard<std::mutex> lock(failure_mutex_);
  if (first_failure_.empty()) first_failure_ = traj.stop_message + " [" + spec.spec() + "]";
  const StopInfo& st = traj.stop;
  const bool certified = st.certified && (is_fold(st.kind) || st.kind == StopKind::kNoSolutionAtStart);
  if (!certified)
    ++tally_.other;
  else if (st.kind == StopKind::kNoSolutionAtStart)
    ++tally_.no_solution;
  else
    ++tally_.folds;
  if (traj.rows.size() >= 2) ++tally_.scored_truncated;
  if (!certified) return;
  const std::string text = spec.spec();
  if (!tally_.found || traj.stop_time < tally_.time ||
      (traj.stop_time == tally_.time && text < tally_.disturbance)) {
    tally_.found = true;
    tally_.kind = st.kind;
    tally_.time = traj.stop_time;
    tally_.disturbance = text;
  }
}

StopTally ClosedLoopResponse::stops() const {
  const std::lock_guard<std::mutex> lock(failure_mutex_);
  return tally_;
}

std::string ClosedLoopResponse::first_failure() const {
  const std::lock_guard<std::mutex> lock(failure_mutex_);
  return first_failure_;
}

struct ClosedLoopResponse::Evaluator final : ResponseEvaluator {
  Evaluator(const ClosedLoopResponse& s, int threads) : ResponseEvaluator(s.basis().size()), sys(s) {
    for (int t = 0; t < threads; ++t) workspaces.push_back(s.make_workspace());
  }
  const ClosedLoopResponse& sys;
  std::vector<std::shared_ptr<Workspace>> workspaces;  // one per thread of an evaluation
  double total(const Eigen::VectorXd& c, Workspace& ws) { return c.squaredNorm() * sys.ratio(c, ws); }
  Response DoEvaluate(const Eigen::VectorXd& c, Eigen::VectorXd* gradient) override {
    Response r;
    r.output_energy = total(c, *workspaces[0]);
    if (gradient) {
      // central differences of ‖c‖² ρ(c), h relative to the radius √‖c‖² (header); simulation
      // 2j is c + h e_j, 2j + 1 is c − h e_j, thread t takes t, t + threads, …
      const double h = sys.subject().fd_step * std::max(std::sqrt(c.squaredNorm()), 1e-12);
      const int runs = 2 * static_cast<int>(c.size());
      std::vector<double> f(runs);
      const int threads = std::min(static_cast<int>(workspaces.size()), runs);
      std::vector<std::exception_ptr> errors(threads);
      const auto work = [&](int t) {
        try {
          Eigen::VectorXd cp = c;
          for (int k = t; k < runs; k += threads) {
            const Eigen::Index j = k / 2;
            cp[j] = k % 2 == 0 ? c[j] + h : c[j] - h;
            f[k] = total(cp, *workspaces[t]);
            cp[j] = c[j];
          }
        } catch (...) {
          errors[t] = std::current_exception();
        }
      };
      std::vector<std::thread> pool;
      for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
      work(0);
      for (std::thread& t : pool) t.join();
      for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
      for (Eigen::Index j = 0; j < c.size(); ++j)
        (*gradient)[j] = (f[2 * j] - f[2 * j + 1]) / (2.0 * h);
    }
    return r;
  }
};

std::unique_ptr<ResponseEvaluator> ClosedLoopResponse::DoMakeEvaluator() const {
  return std::make_unique<Evaluator>(*this, 1);
}

std::unique_ptr<ResponseEvaluator> ClosedLoopResponse::DoMakeParallelEvaluator(int threads) const {
  return std::make_unique<Evaluator>(*this, threads);
}

std::string ClosedLoopResponse::DoDescribe() const {
  std::string ch;
  for (ExoChannel c : subject_.channels) ch += (ch.empty() ? "" : ",") + std::string(exo_channel_name(c));
  return "closed loop: scenario " + subject_.scenario.name + " (" + subject_.scenario.hash() +
         "), controller " + name_of(subject_.controller) + ", actuator " +
         name_of(subject_.actuator) + ", channels " + ch + ", T = " +
         std::to_string(basis().horizon) +
         " s; ratio = " +
         (subject_.objective == Objective::kIncrementalGain
              ? std::string("(incremental gain of the channel / its gamma)^2")
              : "(output energy - Pi) / weighted disturbance energy of " + design().inequality());
}

}  // namespace hinfcon::worstcase
