// hinfcon check hji: the HJI inequality (85)/(100) of the H-infinity laws (92)/(105), assembled
// from its parts (vector fields of (82)/(98), V0 (40) by automatic differentiation through M(θ),
// R and q of the design) and evaluated along a run, at Halton points of a box of states and,
// with --certify, proved over the box by interval branch-and-bound. Writes DIR/hji.json and the
// heat map DIR/hji-slice.svg / .png.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "common_options.h"
#include "hinfcon/analysis/conditions/expression_constraint.h"
#include "hinfcon/analysis/hji/hji_check.h"
#include "hinfcon/analysis/hji/report.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"

namespace hinfcon::cli {

namespace {

struct HjiArgs {
  std::string scenario = "planar2-wall";
  std::string controller = "hinf2";
  std::string constraint;  // empty: the scenario's
  long samples = 2000;
  std::string box;
  bool certify = false;
  std::string budget;
  double tol = 1e-9;
  double rel_tol = 1e-3;
  std::string slice;
  double run_horizon = 0.0;  // used when --run-horizon was given
  bool run_horizon_given = false;
  bool no_run = false;
  std::string out = "out/check-hji";
};

void parse_budget(const std::string& spec, hji::CertifyOptions& o) {
  std::string rest = spec;
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const std::string item = rest.substr(0, comma);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    double v = 0.0;
    try {
      v = std::stod(item.substr(eq == std::string::npos ? item.size() : eq + 1));
    } catch (const std::exception&) {
      throw ConfigError("--budget: '" + item + "': expected boxes=N or seconds=S");
    }
    if (eq == std::string::npos || !(v > 0.0) || !(v <= 1e12))
      throw ConfigError("--budget: '" + item +
                        "': expected boxes=N or seconds=S with a value in (0, 1e12]");
    if (key == "boxes")
      o.max_boxes = static_cast<long>(v);
    else if (key == "seconds")
      o.max_seconds = v;
    else
      throw ConfigError("--budget: unknown key '" + key + "' (boxes or seconds)");
  }
}

std::string command_line(const HjiArgs& a) {
  return "hinfcon check hji --scenario '" + a.scenario + "' --controller " + a.controller +
         (a.constraint.empty() ? "" : " --constraint '" + a.constraint + "'") +
         " --samples " + std::to_string(a.samples) +
         (a.box.empty() ? "" : " --box '" + a.box + "'") + (a.certify ? " --certify" : "") +
         (a.budget.empty() ? "" : " --budget '" + a.budget + "'") +
         (a.slice.empty() ? "" : " --slice '" + a.slice + "'") + " --out '" + a.out + "'";
}

// The report's settings from the options, every one checked before any work.
hji::HjiReport settings(const HjiArgs& a, const Scenario& sc, const hji::HjiProblem& pr) {
  using namespace hinfcon::hji;
  if (a.samples == 0 && a.no_run && !a.certify)
    throw ConfigError("--samples 0 with --no-run and no --certify: no state would be checked");
  if (!a.constraint.empty() && !a.no_run)
    throw ConfigError("--constraint: the run needs the scenario's own constraint (its desired "
                      "motion and start lie on it); add --no-run");
  if (a.certify && !pr.model.templated())
    throw ConfigError("--certify: the constraint '" + pr.setup.constraint->describe() +
                      "' has no templated Psi (an expression): point values only, leave out "
                      "--certify");
  HjiReport r;
  r.command = command_line(a);
  r.scenario = sc.name;
  r.scenario_source = sc.source;
  r.scenario_hash = sc.hash();
  r.controller = a.controller;
  r.law = pr.law->name();
  r.section = section_number(pr.model.section);
  r.tol = a.tol;
  r.box = parse_box(a.box, default_box(sc, pr));
  r.slice = parse_slice(a.slice, r.box);
  parse_budget(a.budget, r.certify_options);
  r.certify_options.tol = a.tol;
  r.certify_options.rel_tol = a.rel_tol;
  return r;
}

void run_hji(const HjiArgs& a) {
  using namespace hinfcon::hji;
  const Scenario sc = load_scenario(a.scenario);
  const ScenarioSetup setup = build_setup(sc);
  print_robot_warnings(*setup.robot);
  std::shared_ptr<const Constraint> constraint;
  if (!a.constraint.empty())
    constraint = conditions::make_expression_constraint(a.constraint, *setup.robot);
  const HjiProblem pr = make_problem(
      sc, setup, parse_kind<ControllerKind>(a.controller, "--controller"), constraint);
  HjiReport r = settings(a, sc, pr);
  OutputDir out(a.out, "check-hji");
  r.c91 = condition91(pr);
  if (!a.no_run) {
    r.run_horizon = a.run_horizon_given ? a.run_horizon : sc.numerics.T;
    r.run = check_run(sc, pr, r.run_horizon);
  }
  r.samples = check_samples(pr, r.box, a.samples);
  if (a.certify) r.certified = certify(pr, r.box, r.certify_options);
  evaluate_slice(pr, r.box, r.slice);
  decide(r);
  write_file_atomic(out.file("hji.json"), hji_json(r));
  write_slice_figure(r, out.file("hji-slice.svg"));
  write_slice_figure(r, out.file("hji-slice.png"));
  out.commit();
  std::printf("%swrote %s/hji.json, %s/hji-slice.svg and %s/hji-slice.png\n",
              hji_summary(r).c_str(), a.out.c_str(), a.out.c_str(), a.out.c_str());
  if (r.verdict == "invalid")  // exit 3: the evidence is not a number, whatever the input was
    throw InvalidVerdict("check hji: verdict invalid (" + a.out + "/hji.json): " +
                         r.invalid.front());
}

}  // namespace

void register_check_hji(CLI::App& app) {
  CLI::App* check = app.get_subcommand("check");
  auto args = std::make_shared<HjiArgs>();
  CLI::App* cmd = check->add_subcommand(
      "hji",
      "Check the HJI inequality (85) (hinf1, Section VI) or (100) (hinf2, Section VII) with "
      "V = V0 (40), built from the virtual system's vector fields (82)/(98), the gradient of V0 "
      "by automatic differentiation through M(theta), and R, q, v of the implemented law. Two "
      "residuals are reported: the HJI left-hand side with R, and the same with the implemented "
      "v in place of the minimiser (L_g2V v + v'Rv), which catches a wrong v. Evaluated along a "
      "simulated run, at Halton points of a box of states (theta2, theta_dot2 put on the "
      "constraint), and with --certify proved over the box by interval branch-and-bound. "
      "Side conditions: (91), q(x) > 0, R > 0. Writes DIR/hji.json and DIR/hji-slice.svg/.png; "
      "exit status 0 for the verdicts pass, fail and inconclusive (read it from the output), 3 for "
      "invalid (no state checked, or residuals that are not finite).");
  add_scenario_option(*cmd, args->scenario);
  cmd->add_option("--constraint", args->constraint,
                  "Check on this constraint instead of the scenario's: Psi as expressions in the "
                  "joint angles q1..qn and the tool point's x, y (planar2) or x, y, z (serial "
                  "chains), m > 1 separated by ';', as for check conditions, e.g. "
                  "'x - 1.5; y - 0.3'. The partition is the best-conditioned J2 at the scenario's "
                  "start put on it. Point values only (the samples and the slice): needs --no-run "
                  "(the scenario's motion is on its own constraint) and no --certify");
  // Checked by the HJI problem, whose message names the command.
  add_hinf_controller_option(*cmd, args->controller);
  cmd->add_option("--samples", args->samples, "Number of Halton points in the box")
      ->capture_default_str()
      ->check(in_range(ValueRange{0.0, 1e8, false, "", true}));
  cmd->add_option("--box", args->box,
                  "Box of states over the coordinates t [s], theta1 [rad], theta_dot1 [rad/s], "
                  "sigma1, sigma2, mu1, mu2 [rad/s], lambda_err1 [N], phi1_hat1..5 for planar2; "
                  "in general thetaJ and theta_dotJ for each independent joint J, sigma1..n, "
                  "mu1..n, lambda_err1..m, phi1_hat1..p (the law's parameters), as "
                  "NAME=LO:HI or NAME=VALUE separated by commas; unnamed coordinates keep the "
                  "default (t in [0, T], thetaJ = theta_dJ(0) +- 0.2, theta_dotJ in [-1, 1], "
                  "sigma in [-0.5, 0.5], mu in [-0.2, 0.2], lambda_err = 0, phi1_hat the "
                  "projection box)");
  cmd->add_flag("--certify", args->certify,
                "Prove the inequalities over the box with interval arithmetic and branch-and-bound "
                "(until every box is proved, a counterexample is found, or the budget runs out)");
  cmd->add_option("--budget", args->budget,
                  "Certification budget, e.g. boxes=20000,seconds=30 (the defaults)");
  cmd->add_option("--tol", args->tol,
                  "Residuals above tol (W) fail; a certified box is proved when its upper bound is "
                  "<= tol + rel-tol x the terms' magnitude (the HJI of hinf2 is 0 identically, so "
                  "an exact <= 0 cannot be proved by intervals)")
      ->capture_default_str()
      ->check(in_range(ValueRange{0.0, 1e300}));
  cmd->add_option("--rel-tol", args->rel_tol,
                  "Certification margin relative to the sum of the terms' magnitudes over a box "
                  "(added to --tol)")
      ->capture_default_str()
      ->check(in_range(ValueRange{0.0, 1e300}));
  cmd->add_option("--slice", args->slice,
                  "Heat-map slice: two coordinates with ranges and an optional grid size, e.g. "
                  "sigma1=-0.5:0.5,mu1=-0.2:0.2,n=41 (others at the box centre)");
  cmd->add_option("--run-horizon", args->run_horizon,
                  "Horizon of the simulated run in s (default: the scenario's T)")
      ->check(in_range(limits::kHorizon));
  cmd->add_flag("--no-run", args->no_run, "Skip the simulated run");
  add_out_option(*cmd, args->out);
  cmd->callback([args, cmd]() {
    refuse_unused(*cmd, "--run-horizon", !args->no_run, "without --no-run");
    refuse_unused(*cmd, "--budget", args->certify, "with --certify");
    refuse_unused(*cmd, "--rel-tol", args->certify, "with --certify");
    args->run_horizon_given = cmd->count("--run-horizon") > 0;
    run_hji(*args);
  });
}

}  // namespace hinfcon::cli
