// hinfcon worst-case: search for the disturbance that maximises the ratio of output energy to
// disturbance energy, and hold its gain against the bound. Writes DIR/worst_disturbance.csv,
// DIR/worst_case.json and DIR/history.svg.
//
// The system under test is chosen by one of the system options; today that is --linear FILE (a
// linear system, bound: its H∞ norm). A closed-loop path adds its options to the same group and
// its branch to make_system().
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "commands.h"
#include "hinfcon/analysis/gain/hinf_norm.h"
#include "hinfcon/analysis/gain/linear_system.h"
#include "hinfcon/analysis/worstcase/linear_response.h"
#include "hinfcon/analysis/worstcase/report.h"
#include "hinfcon/analysis/worstcase/search.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"

namespace hinfcon::cli {

namespace {

using namespace hinfcon::worstcase;

struct WorstCaseArgs {
  std::string linear;
  std::string algorithm = "bobyqa";
  std::string local_algorithm = "bobyqa";
  std::string basis = "pwc";
  int K = 40;
  double horizon = 50.0;
  int first_harmonic = 0;
  long budget_evals = 0;
  double budget_seconds = 0.0;
  int threads = std::max(1u, std::thread::hardware_concurrency());
  std::uint64_t seed = 1;
  int starts = 4;
  double energy = 1.0;
  std::string out = "out/worst-case";
  CLI::Option* budget_evals_option = nullptr;
  CLI::Option* budget_seconds_option = nullptr;
};

std::string num(double x) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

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
};

// `basis` without its channel count, which the system sets.
Subject make_system(const WorstCaseArgs& a, DisturbanceBasis basis) {
  if (a.linear.empty())
    throw ConfigError(
        "worst-case: no system given: use --linear FILE (a linear system "
        "x' = A x + B w, z = C x + D w)");
  const gain::LinearSystem sys = gain::read_linear_system(a.linear);
  basis.channels = sys.inputs();
  Subject s;
  s.bound = gain::hinf_norm(sys).norm;
  s.bound_name = "H-infinity norm (Hamiltonian bisection, rel. tol 1e-10)";
  s.system = std::make_unique<LinearResponse>(sys, basis, a.linear);
  s.reproduce = "--linear " + shell_quoted(std::filesystem::absolute(a.linear).string());
  return s;
}

std::string reproduction_command(const WorstCaseArgs& a, const Subject& subject,
                                 const SearchOptions& o) {
  std::string c = "hinfcon worst-case " + subject.reproduce + " --algorithm " + a.algorithm;
  if (o.algorithm == Algorithm::kMlsl) c += " --local-algorithm " + a.local_algorithm;
  c += " --basis " + a.basis + " --K " + std::to_string(a.K) + " --horizon " + num(a.horizon);
  if (a.first_harmonic != 0) c += " --first-harmonic " + std::to_string(a.first_harmonic);
  c += " --energy " + num(a.energy) + " --starts " + std::to_string(a.starts) + " --seed " +
       std::to_string(a.seed);
  if (o.budget_evaluations) c += " --budget-evals " + std::to_string(*o.budget_evaluations);
  if (o.budget_seconds) c += " --budget-seconds " + num(*o.budget_seconds);
  return c + " --out " + shell_quoted(a.out);
}

void run_worstcase(const WorstCaseArgs& a) {
  DisturbanceBasis basis;
  basis.kind = parse_basis_kind(a.basis);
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
  ensure_directory(a.out);

  const SearchSummary s = search_worst_case(*subject.system, o);
  const ReportContext context{subject.system->describe(),
                              subject.system->basis(),
                              o,
                              a.threads,
                              subject.bound,
                              subject.bound_name,
                              1e-9,
                              reproduction_command(a, subject, o)};
  write_file_atomic(a.out + "/worst_disturbance.csv",
                    disturbance_csv(subject.system->basis(), s.coefficients));
  write_file_atomic(a.out + "/worst_case.json", worst_case_json(s, context));
  write_history_figure(a.out + "/history.svg", s, context);
  std::printf("%s\n", s.brief_report().c_str());
  if (subject.bound) {
    std::printf("bound %.10g (%s): gain/bound = %.10g, %s\n", *subject.bound,
                subject.bound_name.c_str(), s.gain() / *subject.bound,
                bound_exceeded(s, context) ? "EXCEEDED" : "not exceeded");
    if (bound_exceeded(s, context)) std::printf("reproduce: %s\n", context.command.c_str());
  }
  std::printf("wrote %s/worst_disturbance.csv, worst_case.json, history.svg\n", a.out.c_str());
}

}  // namespace

void register_worstcase(CLI::App& app) {
  auto args = std::make_shared<WorstCaseArgs>();
  CLI::App* cmd = app.add_subcommand(
      "worst-case",
      "Search for the disturbance w (energy-normalised, piecewise-constant or Fourier) that "
      "maximises the output-to-disturbance energy ratio, and compare its gain with the bound. "
      "Writes DIR/worst_disturbance.csv, DIR/worst_case.json and DIR/history.svg.");
  cmd->add_option("--linear", args->linear,
                  "System under test: a linear system file (TOML: A, B, C, optional D and P); "
                  "the bound is its H-infinity norm")
      ->group("System");
  cmd->add_option("--algorithm", args->algorithm, "NLopt method: " + known_algorithms())
      ->capture_default_str();
  cmd->add_option("--local-algorithm", args->local_algorithm,
                  "Local method inside mlsl (bobyqa, cobyla, nelder-mead, mma, slsqp)")
      ->capture_default_str();
  cmd->add_option("--basis", args->basis, "Disturbance basis per channel: pwc | fourier")
      ->capture_default_str()
      ->check(CLI::IsMember({"pwc", "fourier"}));
  cmd->add_option("--K", args->K, "Basis terms per channel")->capture_default_str();
  cmd->add_option("--horizon", args->horizon,
                  "Horizon T in s (for a linear system, many times its slowest time constant)")
      ->capture_default_str();
  cmd->add_option("--first-harmonic", args->first_harmonic,
                  "Fourier basis: first harmonic h of 2 pi/T (0 starts with the constant), to "
                  "place the K terms around a frequency of interest")
      ->capture_default_str();
  args->budget_evals_option =
      cmd->add_option("--budget-evals", args->budget_evals, "Evaluations, over all starts");
  args->budget_seconds_option = cmd->add_option("--budget-seconds", args->budget_seconds,
                                                "Wall-clock budget in s (not reproducible)");
  cmd->add_option("--threads", args->threads, "Worker threads (the result does not depend on it)")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of the per-start seeds")->capture_default_str();
  cmd->add_option("--starts", args->starts, "Independent starts")->capture_default_str();
  cmd->add_option("--energy", args->energy,
                  "Disturbance energy: integral of |w|^2 (a linear system's ratio does not depend "
                  "on it)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Output directory (created if missing)")
      ->capture_default_str();
  cmd->callback([args]() { run_worstcase(*args); });
}

}  // namespace hinfcon::cli
