// hinfcon gain: empirical L² gains of one closed-loop run per disturbance channel against the
// integrated inequality (96)/(107) (analysis/gain/closed_loop_gain.h); with --sweep, the gain
// plot over a γ or a controller gain. Writes DIR/gain.json and DIR/gain.csv, or DIR/sweep.csv and
// DIR/gain_plot.svg/.png.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "common_options.h"
#include "hinfcon/analysis/figure.h"
#include "hinfcon/analysis/gain/closed_loop_gain.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "progress.h"

namespace hinfcon::cli {

namespace {

struct GainArgs {
  std::string scenario = "planar2-wall";
  std::string controller = "hinf2";
  std::string actuator = "deadzone";
  std::string disturbance;
  bool disturbance_given = false;
  std::string sweep;
  double T = 0.0;
  bool T_given = false;
  bool no_reference = false;
  std::string method;  // empty: the scenario's numerics.method or the mode's default
  std::string out = "out/gain";
};

std::string num(double x) { return format_number(x); }

struct Sweep {
  std::string name;
  std::vector<double> values;
};

// NAME=a:b:n, n ≥ 2 values from a to b, equally spaced.
Sweep parse_sweep(const std::string& s) {
  const std::string usage = "--sweep: expected NAME=a:b:n (e.g. gamma2=0.5:3:6), got '" + s + "'";
  const size_t eq = s.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError(usage);
  Sweep sw;
  sw.name = s.substr(0, eq);
  const std::string r = s.substr(eq + 1);
  const size_t c1 = r.find(':'), c2 = r.find(':', c1 == std::string::npos ? 0 : c1 + 1);
  if (c1 == std::string::npos || c2 == std::string::npos) throw ConfigError(usage);
  char* e = nullptr;
  const std::string sa = r.substr(0, c1), sb = r.substr(c1 + 1, c2 - c1 - 1), sn = r.substr(c2 + 1);
  const double a = std::strtod(sa.c_str(), &e);
  if (sa.empty() || *e || !std::isfinite(a))
    throw ConfigError(usage + ": '" + sa + "' is not a finite number");
  const double b = std::strtod(sb.c_str(), &e);
  if (sb.empty() || *e || !std::isfinite(b))
    throw ConfigError(usage + ": '" + sb + "' is not a finite number");
  const double n = std::strtod(sn.c_str(), &e);
  if (sn.empty() || *e) throw ConfigError(usage + ": n must be a whole number");
  check_range("--sweep: n", limits::kSweepPoints, n);
  for (long k = 0; k < n; ++k) sw.values.push_back(a + (b - a) * k / (n - 1));
  return sw;
}

std::string sweep_names() { return "gamma1, gamma2, gamma3 (hinf1 only), K_R, kappa, alpha, Lambda"; }

// Sets the swept value in the scenario's controller settings.
void apply(const std::string& controller, const std::string& name, double x, ControllerSpec& c) {
  if (!(x > 0.0))
    throw ConfigError("--sweep " + name + ": values must be positive, got " + num(x));
  if (name.size() == 6 && name.compare(0, 5, "gamma") == 0 && name[5] >= '1' && name[5] <= '3') {
    const int i = name[5] - '1';
    Eigen::VectorXd& g = parse_kind<ControllerKind>(controller, "--controller") ==
                                 ControllerKind::kHinf1
                             ? c.gamma_hinf1
                             : c.gamma_hinf2;
    if (i >= g.size())
      throw ConfigError("--sweep " + name + ": " + controller + " has " +
                        std::to_string(g.size()) + " gammas");
    g[i] = x;
  } else if (name == "K_R") {
    c.K_R = x * Eigen::MatrixXd::Identity(c.K_R.rows(), c.K_R.cols());
  } else if (name == "kappa") {
    c.kappa = x;
  } else if (name == "alpha") {
    c.alpha = x;
  } else if (name == "Lambda") {
    c.Lambda = x;
  } else {
    throw ConfigError("--sweep: unknown name '" + name + "' (known: " + sweep_names() + ")");
  }
}

Trajectory run_once(const Scenario& sc, const ScenarioSetup& setup, const GainArgs& a,
                    const DisturbanceSpec& dist, std::shared_ptr<const Law>* law = nullptr) {
  const ClosedLoopSpec loop = make_closed_loop(
      sc, setup, ControllerRequest{a.controller, a.actuator, false, make_exogenous(dist, setup)});
  if (law) *law = loop.law;
  Simulator sim(loop, setup.options);
  return sim.run(setup.q0, setup.qd0);
}

gain::ClosedLoopGain one_point(const Scenario& sc, const GainArgs& a, const DisturbanceSpec& dist) {
  ScenarioSetup setup = build_setup(sc);
  if (a.T_given) {
    setup.options.T = a.T;
    const std::string samples = samples_problem(a.T, setup.options.output_rate);
    if (!samples.empty()) throw ConfigError("--T: " + samples);
  }
  setup.options.root_count_every = 0;
  std::shared_ptr<const Law> law;
  const Trajectory traj = run_once(sc, setup, a, dist, &law);
  if (!law->adaptive())
    throw ConfigError("--controller: " + law->name() +
                      " prescribes no L2 gain; the gain analysis needs hinf1 (96) or hinf2 (107)");
  Trajectory ref;
  const bool with_ref = !a.no_reference && !dist.empty();
  if (with_ref) ref = run_once(sc, setup, a, DisturbanceSpec{});
  return gain::evaluate_gain(traj, law->adaptive()->design(), dist, with_ref ? &ref : nullptr);
}

nlohmann::json to_json(const gain::ClosedLoopGain& g) {
  nlohmann::json j;
  j["controller"] = g.controller;
  j["inequality"] = g.inequality;
  j["T"] = g.T;
  j["output_integral"] = g.output_integral;
  j["storage_change"] = g.storage_change;
  j["output_energy"] = g.output_energy;
  j["cross_power"] = g.cross_power;
  j["weighted_disturbance_energy"] = g.weighted_energy;
  j["common_scale"] = g.scale;
  j["inequality_holds"] = g.holds;
  j["max_dissipation_residual"] = g.max_residual;
  for (const auto& c : g.channels)
    j["channels"].push_back({{"name", c.name}, {"energy", c.energy}, {"gamma", c.gamma},
                             {"gain", c.gain}, {"gain_alone", c.gain_alone}});
  j["exogenous"] = nlohmann::json::array();
  for (const auto& e : g.exogenous) {
    nlohmann::json x{{"name", e.name}, {"feeds", e.feeds}, {"gamma", e.gamma},
                     {"energy", e.energy}};
    x["incremental_gain"] = e.incremental_gain ? nlohmann::json(*e.incremental_gain) : nullptr;
    j["exogenous"].push_back(x);
  }
  return j;
}

std::string channels_csv(const gain::ClosedLoopGain& g) {
  std::string s = "channel,kind,energy,gamma,gain,gain_alone\n";
  for (const auto& c : g.channels)
    s += c.name + ",inequality," + num(c.energy) + "," + num(c.gamma) + "," + num(c.gain) + "," +
         num(c.gain_alone) + "\n";
  for (const auto& e : g.exogenous)
    s += e.name + ",exogenous," + num(e.energy) + "," + num(e.gamma) + "," +
         (e.incremental_gain ? num(*e.incremental_gain) : std::string("nan")) + ",nan\n";
  return s;
}

void print(const gain::ClosedLoopGain& g) {
  std::printf("%s %s over T = %g s: output energy Y = int(q + v'Rv) %.6g + V3(T) - V3(0) %.6g = "
              "%.6g%s\n",
              g.controller.c_str(), g.inequality.c_str(), g.T, g.output_integral,
              g.storage_change, g.output_energy,
              g.cross_power != 0.0 ? (", cross-power Pi = " + num(g.cross_power)).c_str() : "");
  for (const auto& c : g.channels)
    std::printf("  %-9s int|w|^2 = %-12.6g gamma = %-6g empirical gain = %-10.6g (alone %.6g)\n",
                c.name.c_str(), c.energy, c.gamma, c.gain, c.gain_alone);
  for (const auto& e : g.exogenous) {
    std::printf("  exogenous %-8s int|w|^2 = %-12.6g feeds %s, gamma %g", e.name.c_str(),
                e.energy, e.feeds.c_str(), e.gamma);
    if (e.incremental_gain) std::printf(", incremental gain %.6g", *e.incremental_gain);
    std::printf("\n");
  }
  std::printf("  weighted disturbance energy %.6g; common scale c = %.6g: the inequality %s\n",
              g.weighted_energy, g.scale, g.holds ? "holds" : "is VIOLATED");
}

void gain_plot(const std::string& path, const Sweep& sw, const std::vector<gain::ClosedLoopGain>& pts) {
  std::string script =
      "set title " + figure::quoted("Empirical L2 gains against the prescribed gamma (sweep of " +
                                    sw.name + ", " + pts.front().controller + " " +
                                    pts.front().inequality + ")") +
      "\nset xlabel " +
      figure::quoted("prescribed gamma_i (J^{1/2} per (int |w_i|^2 dt)^{1/2}; w: N m for d, N "
                     "for f, parameter units for Phi1)") +
      "\nset ylabel " + figure::quoted("empirical gain (same units)") +
      "\nset key left top\nset grid\nset xrange [0:*]\nset yrange [0:*]\nplot x with lines dt 2 "
      "lc rgb 'black' title 'bound: gain = gamma'";
  std::string data;
  const size_t nc = pts.front().channels.size();
  for (size_t i = 0; i < nc; ++i) {
    script += ", '-' using 1:2 with linespoints title " +
              figure::quoted(pts.front().channels[i].name + ": empirical gain g_i") +
              " noenhanced";
    for (const auto& p : pts) data += num(p.channels[i].gamma) + " " + num(p.channels[i].gain) + "\n";
    data += "e\n";
  }
  // the d channel with all output charged to it, sqrt((Y - Pi)/W_d)
  script += ", '-' using 1:2 with linespoints dt 3 title " +
            figure::quoted(pts.front().channels.back().name + ": all output charged to it") +
            " noenhanced";
  for (const auto& p : pts)
    data += num(p.channels.back().gamma) + " " + num(p.channels.back().gain_alone) + "\n";
  data += "e\n";
  for (size_t i = 0; i < pts.front().exogenous.size(); ++i) {
    if (!pts.front().exogenous[i].incremental_gain) continue;
    script += ", '-' using 1:2 with linespoints title " +
              figure::quoted("exogenous " + pts.front().exogenous[i].name + ": incremental gain") +
              " noenhanced";
    for (const auto& p : pts)
      data += num(p.exogenous[i].gamma) + " " + num(p.exogenous[i].incremental_gain.value_or(0)) +
              "\n";
    data += "e\n";
  }
  figure::render(path, figure::terminal_for(path, 900, 600), script + "\n" + data);
}

// One row of sweep.csv per channel of the point at x.
std::string sweep_rows(double x, const gain::ClosedLoopGain& g) {
  std::string csv;
  for (const auto& c : g.channels)
    csv += num(x) + "," + c.name + ",inequality," + num(c.energy) + "," + num(c.gamma) + "," +
           num(c.gain) + "," + num(c.gain_alone) + "," + num(g.scale) + "," +
           (g.holds ? "1" : "0") + "\n";
  for (const auto& e : g.exogenous)
    csv += num(x) + "," + e.name + ",exogenous," + num(e.energy) + "," + num(e.gamma) + "," +
           (e.incremental_gain ? num(*e.incremental_gain) : std::string("nan")) + ",nan," +
           num(g.scale) + "," + (g.holds ? "1" : "0") + "\n";
  return csv;
}

void run_one(const Scenario& sc, const GainArgs& a, const DisturbanceSpec& dist, OutputDir& out) {
  const gain::ClosedLoopGain g = one_point(sc, a, dist);
  nlohmann::json j = to_json(g);
  j["scenario"] = sc.name;
  j["scenario_hash"] = sc.hash();
  j["actuator"] = a.actuator;
  j["disturbance"] = dist.spec();
  write_file_atomic(out.file("gain.json"), j.dump(2) + "\n");
  write_file_atomic(out.file("gain.csv"), channels_csv(g));
  out.commit();
  print(g);
  std::printf("wrote %s/gain.json, gain.csv\n", a.out.c_str());
}

void run_sweep(const Scenario& sc, const GainArgs& a, const DisturbanceSpec& dist, OutputDir& out) {
  const Sweep sw = parse_sweep(a.sweep);
  std::vector<gain::ClosedLoopGain> pts;
  std::string csv = sw.name + ",channel,kind,energy,gamma,gain,gain_alone,common_scale,holds\n";
  Progress progress("hinfcon gain --sweep", static_cast<double>(sw.values.size()), "points");
  for (double x : sw.values) {
    Scenario s = sc;
    apply(a.controller, sw.name, x, s.controller);
    pts.push_back(one_point(s, a, dist));
    const auto& g = pts.back();
    csv += sweep_rows(x, g);
    std::printf("%s = %-8g common scale c = %-10.6g %s\n", sw.name.c_str(), x, g.scale,
                g.holds ? "holds" : "VIOLATED");
    std::fflush(stdout);
    progress.update(static_cast<double>(pts.size()));
  }
  write_file_atomic(out.file("sweep.csv"), csv);
  gain_plot(out.file("gain_plot.svg"), sw, pts);
  gain_plot(out.file("gain_plot.png"), sw, pts);
  out.commit();
  std::printf("wrote %s/sweep.csv, gain_plot.svg, gain_plot.png\n", a.out.c_str());
}

void run_gain(const GainArgs& a) {
  Scenario sc = load_scenario(a.scenario);
  apply_method_option(a.method, sc);
  print_robot_warnings(sc);
  // refuses controllers without a γ
  gain::inequality_channels(
      *make_design(sc.controller, parse_kind<ControllerKind>(a.controller, "--controller")));
  const DisturbanceSpec dist =
      a.disturbance_given ? parse_disturbance_spec(a.disturbance) : sc.disturbance;
  if (!a.sweep.empty()) {
    const Sweep sw = parse_sweep(a.sweep);  // refused before any work
    Scenario s = sc;
    for (double x : sw.values) apply(a.controller, sw.name, x, s.controller);
  }
  OutputDir out(a.out, "gain");
  if (a.sweep.empty())
    run_one(sc, a, dist, out);
  else
    run_sweep(sc, a, dist, out);
}

}  // namespace

void register_gain(CLI::App& app) {
  auto args = std::make_shared<GainArgs>();
  CLI::App* cmd = app.add_subcommand(
      "gain",
      "Empirical L2 gains of one closed-loop run per disturbance channel against the integrated "
      "inequality (96) (hinf1) or (107) (hinf2): per channel the energy int |w_i|^2, the output "
      "energy int(q + v'Rv) + V3(T) - V3(0), the empirical gain, the prescribed gamma_i and the "
      "smallest common scale c on the gammas for which the inequality holds on this run (c <= 1: "
      "it holds). Writes DIR/gain.json and DIR/gain.csv; with --sweep, DIR/sweep.csv and the "
      "gain plot DIR/gain_plot.svg/.png.");
  add_scenario_option(*cmd, args->scenario);
  add_hinf_controller_option(*cmd, args->controller)->check(CLI::IsMember({"hinf1", "hinf2"}));
  add_actuator_option(*cmd, args->actuator)->check(CLI::IsMember(actuator_names()));
  add_disturbance_option(*cmd, args->disturbance);
  cmd->add_option("--sweep", args->sweep,
                  "NAME=a:b:n: repeat for n values from a to b of NAME (" + sweep_names() +
                      "; gammas in the design's own numbering, K_R as a multiple of I) and draw "
                      "the gain plot");
  add_horizon_option(*cmd, args->T);
  add_method_option(*cmd, args->method);
  cmd->add_flag("--no-reference", args->no_reference,
                "Skip the reference run without exogenous input (no incremental gain)");
  add_out_option(*cmd, args->out);
  cmd->callback([args, cmd]() {
    args->T_given = cmd->count("--T") > 0;
    args->disturbance_given = cmd->count("--disturbance") > 0;
    run_gain(*args);
  });
}

}  // namespace hinfcon::cli
