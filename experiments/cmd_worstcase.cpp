// hinfcon worst-case: search for the disturbance that maximises the ratio of output energy to
// disturbance energy, and hold its gain against the bound. Writes DIR/worst_disturbance.csv,
// DIR/worst_case.json and DIR/history.svg.
//
// The system under test is chosen by one of the system options: --linear FILE (a linear system,
// bound: its H∞ norm), or --scenario S --controller C (the closed loop driven through its
// exogenous channels, analysis/worstcase/closed_loop_response.h; bound: the integrated inequality
// (96)/(107), i.e. the common scale c on the γ's may not exceed 1).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "commands.h"
#include "common_options.h"
#include "hinfcon/analysis/gain/hinf_norm.h"
#include "hinfcon/analysis/gain/linear_system.h"
#include "hinfcon/analysis/worstcase/closed_loop_response.h"
#include "hinfcon/analysis/worstcase/linear_response.h"
#include "hinfcon/analysis/worstcase/report.h"
#include "hinfcon/analysis/worstcase/search.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"
#include "hinfcon/scenario/scenario_file.h"
#include <nlohmann/json.hpp>

namespace hinfcon::cli {

namespace {

using namespace hinfcon::worstcase;

struct WorstCaseArgs {
  std::string linear;
  std::string scenario, controller = "hinf2", actuator = "deadzone", channels = "torque";
  double T = 0.0;  // closed loop: horizon (default: the scenario's)
  std::string method;  // closed loop: the integrator (empty: the scenario's or the mode's default)
  double fd_step = 1e-4;
  std::string algorithm = "bobyqa";
  std::string local_algorithm = "bobyqa";
  std::string basis;  // "": peak for --linear, pwc for --scenario
  int K = 40;         // pwc, fourier; peak: kPeakTerms unless --K is given
  double horizon = 50.0;
  int first_harmonic = 0;
  long budget_evals = 0;
  double budget_seconds = 0.0;
  int threads = default_threads();
  std::uint64_t seed = 1;
  int starts = 4;
  double energy = 1.0;
  std::string out = "out/worst-case";
  CLI::Option* budget_evals_option = nullptr;
  CLI::Option* budget_seconds_option = nullptr;
  bool T_given = false, K_given = false, horizon_given = false;
};

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The system under test, its bound and the bound's name.
struct Subject {
  std::unique_ptr<DisturbedSystem> system;
  std::optional<double> bound;
  std::string bound_name;
  std::string reproduce;  // the options that select it, for the reproduction command
  const ClosedLoopResponse* closed_loop = nullptr;
};

std::vector<ExoChannel> parse_channels(const std::string& list) {
  std::vector<ExoChannel> out;
  size_t p = 0;
  while (p <= list.size()) {
    const size_t q = std::min(list.find(',', p), list.size());
    const std::string name = list.substr(p, q - p);
    p = q + 1;
    if (name == "torque") out.push_back(ExoChannel::kTorque);
    else if (name == "force") out.push_back(ExoChannel::kForce);
    else if (name == "velocity") out.push_back(ExoChannel::kVelocity);
    else
      throw ConfigError("--channels: unknown channel '" + name +
                        "' (known: torque, force, velocity, comma-separated)");
  }
  return out;
}

// `basis` without its channel count, which the system sets.
Subject make_system(const WorstCaseArgs& a, DisturbanceBasis basis) {
  if (!a.linear.empty() && !a.scenario.empty())
    throw ConfigError("worst-case: give either --linear FILE or --scenario S, not both");
  if (!a.scenario.empty()) {
    ClosedLoopSubject cl;
    cl.scenario = load_scenario(a.scenario);
    apply_method_option(a.method, cl.scenario);
    print_robot_warnings(cl.scenario);
    cl.controller = parse_kind<ControllerKind>(a.controller, "--controller");
    cl.actuator = parse_kind<ActuatorKind>(a.actuator, "--actuator");
    cl.channels = parse_channels(a.channels);
    cl.fd_step = a.fd_step;
    basis.horizon = a.T_given ? a.T : cl.scenario.numerics.T;
    Subject s;
    auto sys = std::make_unique<ClosedLoopResponse>(cl, basis);
    s.closed_loop = sys.get();
    s.system = std::move(sys);
    s.bound = 1.0;
    s.bound_name = std::string("integrated inequality ") +
                   s.closed_loop->design().inequality() +
                   ": gain = common scale c on the gammas, at most 1";
    s.reproduce = "--scenario " + shell_quoted(a.scenario) + " --controller " + a.controller +
                  " --actuator " + a.actuator + " --channels " + a.channels + " --T " +
                  format_number(basis.horizon) + " --fd-step " + format_number(a.fd_step) +
                  (a.method.empty() ? "" : " --method " + a.method);
    return s;
  }
  if (a.linear.empty())
    throw ConfigError(
        "worst-case: no system given: use --linear FILE (a linear system "
        "x' = A x + B w, z = C x + D w) or --scenario S --controller C (the closed loop)");
  const gain::LinearSystem sys = gain::read_linear_system(a.linear);
  basis.channels = sys.inputs();
  Subject s;
  const gain::HinfNorm norm = gain::hinf_norm(sys);
  s.bound = norm.norm;
  s.bound_name = "H-infinity norm (Hamiltonian bisection, rel. tol 1e-10)";
  if (a.basis.empty() || a.basis == "peak")  // Fourier around the bisection's peak frequency
    basis = peak_basis(sys, norm.peak_frequency, a.K_given ? a.K : kPeakTerms,
                       a.horizon_given ? a.horizon : 0.0);
  s.system = std::make_unique<LinearResponse>(sys, basis, a.linear);
  s.reproduce = "--linear " + shell_quoted(std::filesystem::absolute(a.linear).string());
  return s;
}

std::string reproduction_command(const WorstCaseArgs& a, const Subject& subject,
                                 const SearchOptions& o) {
  std::string c = "hinfcon worst-case " + subject.reproduce + " --algorithm " + a.algorithm;
  if (o.algorithm == Algorithm::kMlsl) c += " --local-algorithm " + a.local_algorithm;
  // the basis searched (a peak basis as the Fourier basis it was placed as)
  const DisturbanceBasis& b = subject.system->basis();
  c += std::string(" --basis ") + basis_kind_name(b.kind) + " --K " + std::to_string(b.terms);
  if (!subject.closed_loop) c += " --horizon " + format_number(b.horizon);
  if (b.first_harmonic != 0) c += " --first-harmonic " + std::to_string(b.first_harmonic);
  c += " --energy " + format_number(a.energy) + " --starts " + std::to_string(a.starts) + " --seed " +
       std::to_string(a.seed);
  if (o.budget_evaluations) c += " --budget-evals " + std::to_string(*o.budget_evaluations);
  if (o.budget_seconds) c += " --budget-seconds " + format_number(*o.budget_seconds);
  return c + " --out " + shell_quoted(a.out);
}

// The options of the other system, method or basis than the one chosen are refused.
void refuse_unused_options(const WorstCaseArgs& a, const CLI::App& cmd) {
  const bool closed = !a.scenario.empty();
  for (const char* o : {"--controller", "--actuator", "--channels", "--T", "--fd-step", "--method"})
    refuse_unused(cmd, o, closed, "with --scenario (the closed loop)");
  refuse_unused(cmd, "--horizon", !closed, "with --linear (the closed loop's horizon is --T)");
  refuse_unused(cmd, "--local-algorithm", a.algorithm == "mlsl", "with --algorithm mlsl");
  refuse_unused(cmd, "--first-harmonic", a.basis == "fourier",
                "with --basis fourier (--basis peak places the harmonics itself)");
  if (closed && a.basis == "peak")
    throw ConfigError("--basis peak: only used with --linear (it is placed at the H-infinity "
                      "norm's peak frequency); the closed loop takes pwc or fourier");
}

void run_worstcase(const WorstCaseArgs& a) {
  DisturbanceBasis basis;
  // pwc or fourier as given; peak (the --linear default) is placed by make_system
  basis.kind = parse_basis_kind(a.basis == "fourier" ? "fourier" : "pwc");
  basis.terms = a.K;
  basis.horizon = a.horizon;
  basis.first_harmonic = a.first_harmonic;
  SearchOptions o;
  o.algorithm = parse_algorithm(a.algorithm);
  o.local_algorithm = parse_algorithm(a.local_algorithm);
  o.starts = a.starts;
  if (a.budget_evals_option->count() > 0) o.budget_evaluations = a.budget_evals;
  if (a.budget_seconds_option->count() > 0) o.budget_seconds = a.budget_seconds;
  o.threads = a.threads;
  o.seed = a.seed;
  o.energy = a.energy;
  o.progress = true;
  const Subject subject = make_system(a, basis);
  o.validate(*subject.system);
  OutputDir out(a.out, "worst-case");

  const SearchSummary s = search_worst_case(*subject.system, o);
  const ReportContext context{subject.system->describe(),
                              subject.system->basis(),
                              o,
                              a.threads,
                              subject.bound,
                              subject.bound_name,
                              1e-9,
                              reproduction_command(a, subject, o)};
  write_file_atomic(out.file("worst_disturbance.csv"),
                    disturbance_csv(subject.system->basis(), s.coefficients));
  std::string json = worst_case_json(s, context);
  std::string gain_command;
  if (subject.closed_loop) {
    const ClosedLoopResponse& cl = *subject.closed_loop;
    gain_command = "hinfcon gain --scenario " + shell_quoted(a.scenario) + " --controller " +
                   a.controller + " --actuator " + a.actuator + " --T " +
                   format_number(cl.basis().horizon) + " --disturbance " +
                   shell_quoted(cl.disturbance(s.coefficients).spec()) + " --out " +
                   shell_quoted(a.out + "/reproduce");
    nlohmann::json j = nlohmann::json::parse(json);
    j["closed_loop"] = {{"simulations", cl.runs()},
                        {"failed_runs", cl.failed_runs()},
                        {"first_failure", cl.first_failure()},
                        {"simulations_per_second", s.time_s > 0 ? cl.runs() / s.time_s : 0.0},
                        {"worst_disturbance", cl.disturbance(s.coefficients).spec()},
                        {"reproduce_worst_case", gain_command}};
    json = j.dump(2) + "\n";
  }
  write_file_atomic(out.file("worst_case.json"), json);
  write_history_figure(out.file("history.svg"), s, context);
  out.commit();
  std::printf("%s\n", s.brief_report().c_str());
  if (subject.closed_loop) {
    const ClosedLoopResponse& cl = *subject.closed_loop;
    std::printf("closed-loop simulations: %ld (%ld stopped early, counted as ratio 0) in %.3g s: "
                "%.3g runs/s on %d threads\n",
                cl.runs(), cl.failed_runs(), s.time_s, s.time_s > 0 ? cl.runs() / s.time_s : 0.0,
                a.threads);
    if (cl.failed_runs() > 0)
      std::printf("first run that stopped early: %s\n", cl.first_failure().c_str());
  }
  if (subject.bound) {
    std::printf("bound %.10g (%s): gain/bound = %.10g, %s\n", *subject.bound,
                subject.bound_name.c_str(), s.gain() / *subject.bound,
                bound_exceeded(s, context) ? "EXCEEDED" : "not exceeded");
    if (bound_exceeded(s, context)) {
      std::printf("reproduce the search: %s\n", context.command.c_str());
      if (!gain_command.empty()) std::printf("reproduce the worst case: %s\n", gain_command.c_str());
    }
  }
  std::printf("wrote %s/worst_disturbance.csv, worst_case.json, history.svg\n", a.out.c_str());
}

}  // namespace

void register_worstcase(CLI::App& app) {
  auto args = std::make_shared<WorstCaseArgs>();
  CLI::App* cmd = app.add_subcommand(
      "worst-case",
      "Search for the disturbance w (energy-normalised, piecewise-constant or Fourier) that "
      "maximises the output-to-disturbance energy ratio, and compare its gain with the bound: "
      "a linear system's H-infinity norm (--linear), or for the closed loop of a scenario "
      "(--scenario), driven through its exogenous channels, the integrated inequality "
      "(96)/(107). "
      "Writes DIR/worst_disturbance.csv, DIR/worst_case.json and DIR/history.svg.");
  cmd->add_option("--linear", args->linear,
                  "System under test: a linear system file (TOML: A, B, C, optional D and P); "
                  "the bound is its H-infinity norm")
      ->group("System");
  add_scenario_option(*cmd, args->scenario)->group("System");
  add_hinf_controller_option(*cmd, args->controller)
      ->check(CLI::IsMember({"hinf1", "hinf2"}))
      ->group("System");
  add_actuator_option(*cmd, args->actuator)->group("System");
  cmd->add_option("--channels", args->channels,
                  "Closed loop: exogenous channels the disturbance enters, comma-separated: "
                  "torque (N m), force (N), velocity (rad/s); one basis channel per component")
      ->capture_default_str()
      ->group("System");
  add_horizon_option(*cmd, args->T)->group("System");
  add_method_option(*cmd, args->method)->group("System");
  cmd->add_option("--fd-step", args->fd_step,
                  "Closed loop, mma/slsqp: central-difference step relative to the disturbance's "
                  "norm (2 simulations per coefficient per gradient)")
      ->capture_default_str()
      ->check(in_range(ValueRange{0.0, 0.5, true}))
      ->group("System");
  cmd->add_option("--algorithm", args->algorithm, "NLopt method: " + known_algorithms())
      ->capture_default_str();
  cmd->add_option("--local-algorithm", args->local_algorithm,
                  "Local method inside mlsl (bobyqa, cobyla, nelder-mead, mma, slsqp)")
      ->capture_default_str();
  cmd->add_option("--basis", args->basis,
                  "Disturbance basis per channel: pwc | fourier | peak. peak (the default with "
                  "--linear): Fourier harmonics around the frequency w_p of the H-infinity "
                  "norm's peak (from the Hamiltonian bisection), on the horizon T = max(50/d, "
                  "20 periods of w_p), d the distance from j w_p to the nearest pole of A (the "
                  "peak's width), with K = 16 terms (about 8 harmonics centred on w_p); --K and "
                  "--horizon replace the 16 and the placed T; a norm reached only as w -> inf "
                  "falls back to pwc (K = 40, T = 50 s). The reproduction command names the "
                  "Fourier basis placed. Default with --scenario: pwc")
      ->check(CLI::IsMember({"pwc", "fourier", "peak"}));
  cmd->add_option("--K", args->K, "Basis terms per channel (--basis peak: 16)")
      ->capture_default_str()
      ->check(in_range(ValueRange{1.0, 10000.0, false, "", true}));
  cmd->add_option("--horizon", args->horizon,
                  "Linear system: horizon T in s (many times its slowest time constant; "
                  "--basis peak: placed from the poles unless given)")
      ->capture_default_str()
      ->check(in_range(limits::kHorizon));
  cmd->add_option("--first-harmonic", args->first_harmonic,
                  "Fourier basis: first harmonic h of 2 pi/T (0 starts with the constant), to "
                  "place the K terms around a frequency of interest")
      ->capture_default_str()
      ->check(in_range(ValueRange{0.0, 1e7, false, "", true}));  // a peak basis' h0 can be large
  args->budget_evals_option =
      cmd->add_option("--budget-evals", args->budget_evals, "Evaluations, over all starts")
          ->check(in_range(limits::kEvaluations));
  args->budget_seconds_option = cmd->add_option("--budget-seconds", args->budget_seconds,
                                                "Wall-clock budget in s (not reproducible)");
  cmd->add_option("--threads", args->threads, "Worker threads (the result does not depend on it)")
      ->capture_default_str()
      ->check(in_range(limits::kThreads));
  cmd->add_option("--seed", args->seed, "Seed of the per-start seeds")
      ->capture_default_str()
      ->check(in_range(limits::kSeed));
  cmd->add_option("--starts", args->starts, "Independent starts")
      ->capture_default_str()
      ->check(in_range(limits::kStarts));
  cmd->add_option("--energy", args->energy,
                  "Disturbance energy: integral of |w|^2 (a linear system's ratio does not depend "
                  "on it)")
      ->capture_default_str();
  add_out_option(*cmd, args->out);
  cmd->callback([args, cmd]() {
    refuse_unused_options(*args, *cmd);
    args->T_given = cmd->count("--T") > 0;
    args->K_given = cmd->count("--K") > 0;
    args->horizon_given = cmd->count("--horizon") > 0;
    run_worstcase(*args);
  });
}

}  // namespace hinfcon::cli
