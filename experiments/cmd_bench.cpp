// hinfcon bench: Google Benchmark, in-process, on the reference scenario (planar2-wall): ns per
// evaluation of the robot model and the constraint, and the wall time of full closed-loop runs
// with their solver counters. A new run to time is one row of kRuns below.
#include <benchmark/benchmark.h>
#include <sched.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "hinfcon/common/error.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/control/computed_torque.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

#ifndef HINFCON_BUILD_TYPE
#define HINFCON_BUILD_TYPE "unknown"
#endif
#ifndef HINFCON_SUNDIALS
#define HINFCON_SUNDIALS "unknown"
#endif

namespace hinfcon::cli {

namespace {

// The closed loop of one named run, built from the scenario. The setup may be adjusted (options,
// start) before the simulator is built from it.
using LawFactory = ClosedLoopSpec (*)(const Scenario&, ScenarioSetup&);

ClosedLoopSpec computed_torque(const Scenario& sc, ScenarioSetup& setup) {
  return make_closed_loop(sc, setup, ControllerRequest{"computed-torque", "ideal", false});
}

// Section VII on the dead-zone actuator (issue 5's reference run), continuous mode.
ClosedLoopSpec hinf2_deadzone(const Scenario& sc, ScenarioSetup& setup) {
  return make_closed_loop(sc, setup, ControllerRequest{"hinf2", "deadzone", false});
}

// The same without the loop-root counting at every 10th output sample (101 evaluations of τ and
// ∂τ/∂λ per scan plus the bisections of a hidden pair, a fixed cost on top of the integration).
ClosedLoopSpec hinf2_deadzone_no_root_count(const Scenario& sc, ScenarioSetup& setup) {
  setup.options.root_count_every = 0;
  return hinf2_deadzone(sc, setup);
}

// The reference run over other horizons (issue 17: the cost of a run grows linearly with T; the
// bench shows it for 2, 20 and 200 s through ms_per_sim_s, the wall time per simulated second).
ClosedLoopSpec hinf2_deadzone_T2(const Scenario& sc, ScenarioSetup& setup) {
  setup.options.T = 2.0;
  return hinf2_deadzone(sc, setup);
}
ClosedLoopSpec hinf2_deadzone_T200(const Scenario& sc, ScenarioSetup& setup) {
  setup.options.T = 200.0;
  return hinf2_deadzone(sc, setup);
}

// A full closed-loop run, timed as `hinfcon simulate` does it: Simulator built, then run(), over
// the scenario's own horizon and tolerances. Benchmark name: run/<scenario>/<name>.
struct RunCase {
  const char* scenario;  // built-in name or TOML path
  const char* name;      // controller (and actuator, mode) as the user would name it
  LawFactory make_law;
};

// One row per timed run.
const RunCase kRuns[] = {
    {"planar2-wall", "computed-torque", computed_torque},
    {"planar2-wall", "hinf2-deadzone", hinf2_deadzone},
    {"planar2-wall", "hinf2-deadzone-no-root-count", hinf2_deadzone_no_root_count},
    {"planar2-wall", "hinf2-deadzone-T2", hinf2_deadzone_T2},
    {"planar2-wall", "hinf2-deadzone-T200", hinf2_deadzone_T200},
};

constexpr const char* kModelScenario = "planar2-wall";

const char* const kHelpFooter =
    R"(What is measured (all on the planar two-link arm and the wall x = 1.2 of the
reference scenario planar2-wall, at its start configuration theta(0) with
theta_dot = (0.5, -0.3), a = (-0.7, 0.4), b = (0.2, 0.3)):
  model/M                  ns per M(theta)                        (RobotModel::mass_matrix)
  model/C                  ns per C(theta, theta_dot), Christoffel form
  model/G                  ns per G(theta)
  model/Omega1             ns per regressor Omega1(theta, theta_dot, a, b) of (8)
  model/kinematics         ns per end-effector p, Jp, Jp_dot
  constraint/evaluate      ns per Psi, J, J_dot (Constraint::evaluate)
  constraint/psi_J         ns per Psi, J only (what the Newton projection of theta2 calls)
  run/<scenario>/<law>     wall time of one full run (T = 20 s for planar2-wall unless the
                           name ends in -T<seconds>): Simulator
                           construction + Simulator::run, as `hinfcon simulate` does, without
                           writing files. Counters per run:
                             rhs_evals, steps     CVODES right-hand-side evaluations, steps
                             outputs              samples recorded (each one more solved instant)
                             loop_solves          force-loop solves (RHS evaluations + outputs)
                             loop_newton_iters    Newton iterations of those solves
                             loop_share           share of the integration wall time spent in
                                                  the loop solve (Simulator's own timer)
                             root_count_share     share spent counting loop roots at samples
                             integration_ms       the simulator's own in-process wall time
                             ns_per_rhs           integration wall time / rhs_evals (includes
                                                  CVODES and output recording)
                             T_s, ms_per_sim_s    the horizon, and integration_ms / T (flat in T
                                                  when the cost grows linearly: -T2, -T200 rows)
  instant/<scenario>/<law> ns per Simulator::solve_instant at the start state: the work of one
                           RHS evaluation without CVODES (theta2 by Newton, Psi/J/J_dot, L, M, C,
                           G, the force loop with the law's torque)
Any --benchmark_NAME=VALUE flag of Google Benchmark is passed through, for example
--benchmark_repetitions=5 --benchmark_report_aggregates_only=true. The machine (nproc, CPU
model), the build type and the load average are printed first: the figures are only
comparable on an otherwise idle machine.
Runs:)";

struct BenchArgs {
  std::string filter;
  std::string json;
  double min_time = 0.0;
};

// Input point of the model and constraint benchmarks.
struct ModelPoint {
  Vec q, qd, a, b;
};

void add(const std::string& name, std::function<void(benchmark::State&)> f) {
  benchmark::RegisterBenchmark(name.c_str(), std::move(f));
}

void register_model_benchmarks(const ScenarioSetup& setup) {
  const std::shared_ptr<const RobotModel> robot = setup.robot;
  const std::shared_ptr<const Constraint> constraint = setup.constraint;
  const auto x = std::make_shared<ModelPoint>();
  x->q = setup.q0;
  x->qd.resize(2);
  x->qd << 0.5, -0.3;
  x->a.resize(2);
  x->a << -0.7, 0.4;
  x->b.resize(2);
  x->b << 0.2, 0.3;

  add("model/M", [robot, x](benchmark::State& st) {
    Mat M;
    for (auto _ : st) {
      robot->mass_matrix(x->q, M);
      benchmark::DoNotOptimize(M.data());
    }
  });
  add("model/C", [robot, x](benchmark::State& st) {
    Mat C;
    for (auto _ : st) {
      robot->coriolis(x->q, x->qd, C);
      benchmark::DoNotOptimize(C.data());
    }
  });
  add("model/G", [robot, x](benchmark::State& st) {
    Vec G;
    for (auto _ : st) {
      robot->gravity(x->q, G);
      benchmark::DoNotOptimize(G.data());
    }
  });
  add("model/Omega1", [robot, x](benchmark::State& st) {
    Regressor W;
    for (auto _ : st) {
      robot->regressor(x->q, x->qd, x->a, x->b, W);
      benchmark::DoNotOptimize(W.data());
    }
  });
  add("model/kinematics", [robot, x](benchmark::State& st) {
    TaskKinematics k;
    for (auto _ : st) {
      robot->kinematics(x->q, x->qd, k);
      benchmark::DoNotOptimize(k.Jp_dot.data());
    }
  });
  add("constraint/evaluate", [constraint, x](benchmark::State& st) {
    ConstraintEval c;
    for (auto _ : st) {
      constraint->evaluate(x->q, x->qd, c);
      benchmark::DoNotOptimize(c.J_dot.data());
    }
  });
  add("constraint/psi_J", [constraint, x](benchmark::State& st) {
    VecC psi;
    MatCN J;
    for (auto _ : st) {
      constraint->value_and_jacobian(x->q, psi, J);
      benchmark::DoNotOptimize(J.data());
    }
  });
}

struct PreparedRun {
  Scenario scenario;
  ScenarioSetup setup;
  ClosedLoopSpec loop;
};

void register_run_benchmark(const RunCase& rc, const std::shared_ptr<const Scenario>& sc) {
  auto run = std::make_shared<PreparedRun>();
  run->scenario = *sc;
  run->setup = build_setup(run->scenario);
  run->loop = rc.make_law(run->scenario, run->setup);
  const std::string name = std::string("run/") + rc.scenario + "/" + rc.name;
  benchmark::RegisterBenchmark(
      name.c_str(),
      [run](benchmark::State& st) {
        double integration_s = 0.0;
        SolverStats stats;
        size_t outputs = 0;
        double last_wall_s = 0.0;
        for (auto _ : st) {
          Simulator sim(run->loop, run->setup.options);
          const Trajectory traj = sim.run(run->setup.q0, run->setup.qd0);
          if (traj.stopped_early) {
            st.SkipWithError(traj.stop_message.c_str());
            break;
          }
          integration_s += traj.wall_time_s;
          last_wall_s = traj.wall_time_s;
          stats = traj.stats;
          outputs = traj.rows.size();
        }
        if (st.error_occurred() || stats.rhs_evals == 0) return;
        using C = benchmark::Counter;
        const double rhs = static_cast<double>(stats.rhs_evals);
        st.counters["rhs_evals"] = rhs;
        st.counters["steps"] = static_cast<double>(stats.steps);
        st.counters["outputs"] = static_cast<double>(outputs);
        st.counters["loop_solves"] = static_cast<double>(stats.loop_solves);
        st.counters["integration_ms"] = C(1e3 * integration_s, C::kAvgIterations);
        st.counters["ns_per_rhs"] = C(1e9 * integration_s / rhs, C::kAvgIterations);
        const double T = run->setup.options.T - run->setup.options.t0;
        st.counters["T_s"] = T;
        st.counters["ms_per_sim_s"] = C(1e3 * integration_s / T, C::kAvgIterations);
        st.counters["loop_newton_iters"] = static_cast<double>(stats.loop_iterations);
        st.counters["loop_share"] = stats.loop_solve_s / last_wall_s;
        st.counters["root_count_share"] = stats.root_count_s / last_wall_s;
      })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();

  add(std::string("instant/") + rc.scenario + "/" + rc.name, [run](benchmark::State& st) {
    const ScenarioSetup& s = run->setup;
    Simulator sim(run->loop, s.options);
    const Partition& P = s.partition;
    const int r = static_cast<int>(P.independent.size());
    std::vector<double> y(static_cast<size_t>(sim.state_size()));
    for (int j = 0; j < r; ++j) {
      y[static_cast<size_t>(j)] = s.q0[P.independent[static_cast<size_t>(j)]];
      y[static_cast<size_t>(r + j)] = s.qd0[P.independent[static_cast<size_t>(j)]];
    }
    {
      Measurement m0;
      m0.q = s.q0;
      m0.qd = s.qd0;
      s.constraint->evaluate(s.q0, s.qd0, m0.c);
      lagrangian_basis(P, m0.c, m0.L, m0.L_dot);
      sim.closed_loop().initial_states(m0, y.data() + 2 * r);
    }
    sim.set_continuation(s.q0);
    Simulator::Instant in = sim.make_instant();
    for (auto _ : st) {
      sim.solve_instant(s.options.t0, y.data(), in);
      benchmark::DoNotOptimize(in.qdd.data());
    }
  });
}

std::string help_footer() {
  std::string text = kHelpFooter;
  for (const RunCase& rc : kRuns) text += std::string(" run/") + rc.scenario + "/" + rc.name + ",";
  text.back() = '.';
  return text;
}

// nproc (CPUs this process may run on), the CPU model and the load average.
struct Machine {
  int nproc = 0;
  std::string cpu = "unknown CPU", loadavg = "?";
};

Machine machine() {
  Machine m;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) m.nproc = CPU_COUNT(&set);
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon != std::string::npos) m.cpu = line.substr(line.find_first_not_of(" \t", colon + 1));
    break;
  }
  std::ifstream load("/proc/loadavg");
  std::string l1, l5, l15;
  if (load >> l1 >> l5 >> l15) m.loadavg = l1 + " " + l5 + " " + l15;
  return m;
}

void run_bench(const BenchArgs& a, const std::vector<std::string>& passthrough) {
  for (const std::string& f : passthrough)
    if (f.rfind("--benchmark_", 0) != 0 || f.find('=') == std::string::npos)
      throw ConfigError("bench: unexpected argument '" + f +
                        "' (expected --benchmark_NAME=VALUE or an option of --help)");
  if (a.min_time < 0.0)
    throw ConfigError("--min-time: expected a non-negative number of seconds, got " +
                      std::to_string(a.min_time));

  const Machine m = machine();
  std::printf("hinfcon bench: hinfcon %s, %s build, SUNDIALS %s; machine: nproc %d, %s; load "
              "average %s\n",
              HINFCON_VERSION, HINFCON_BUILD_TYPE, HINFCON_SUNDIALS, m.nproc, m.cpu.c_str(),
              m.loadavg.c_str());
  std::fflush(stdout);
  benchmark::AddCustomContext("hinfcon_version", HINFCON_VERSION);
  benchmark::AddCustomContext("hinfcon_build_type", HINFCON_BUILD_TYPE);
  benchmark::AddCustomContext("sundials", HINFCON_SUNDIALS);
  benchmark::AddCustomContext("nproc", std::to_string(m.nproc));
  benchmark::AddCustomContext("cpu_model", m.cpu);
  benchmark::AddCustomContext("load_average_at_start", m.loadavg);

  // Each scenario is read and checked once.
  std::map<std::string, std::shared_ptr<const Scenario>> scenarios;
  auto scenario = [&](const std::string& name) {
    auto& s = scenarios[name];
    if (!s) s = std::make_shared<const Scenario>(load_scenario(name));
    return s;
  };
  register_model_benchmarks(build_setup(*scenario(kModelScenario)));
  for (const RunCase& rc : kRuns) register_run_benchmark(rc, scenario(rc.scenario));

  // Google Benchmark writes --benchmark_out itself; write beside the target and rename after.
  const std::string json_tmp = a.json.empty() ? "" : a.json + ".tmp";
  if (!json_tmp.empty() && !std::ofstream(json_tmp))
    throw ConfigError("--json: cannot write " + a.json);
  struct RemoveOnExit {  // the temporary never outlives a failed run
    const std::string& path;
    ~RemoveOnExit() {
      std::error_code ec;
      if (!path.empty()) std::filesystem::remove(path, ec);
    }
  } remove_tmp{json_tmp};

  std::vector<std::string> flags = {"hinfcon bench"};
  if (!a.filter.empty()) flags.push_back("--benchmark_filter=" + a.filter);
  if (a.min_time > 0.0) {
    std::ostringstream s;
    s << "--benchmark_min_time=" << a.min_time;
    flags.push_back(s.str());
  }
  if (!json_tmp.empty()) {
    flags.push_back("--benchmark_out=" + json_tmp);
    flags.push_back("--benchmark_out_format=json");
  }
  flags.insert(flags.end(), passthrough.begin(), passthrough.end());
  std::vector<char*> argv;
  for (std::string& f : flags) argv.push_back(f.data());
  argv.push_back(nullptr);
  int argc = static_cast<int>(flags.size());
  benchmark::Initialize(&argc, argv.data());
  if (benchmark::ReportUnrecognizedArguments(argc, argv.data()))
    throw ConfigError("bench: unknown Google Benchmark flag");
  const size_t ran = benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!json_tmp.empty()) {
    std::error_code ec;
    std::filesystem::rename(json_tmp, a.json, ec);
    if (ec) throw ConfigError("--json: cannot rename " + json_tmp + " to " + a.json);
  }
  if (ran == 0) throw ConfigError("--filter: no benchmark matches '" + a.filter + "'");
}

}  // namespace

void register_bench(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench",
      "Time the robot model, the constraint and full reference runs with Google Benchmark "
      "(ns per evaluation; wall time, RHS evaluations, steps and time per RHS evaluation of a "
      "run).");
  cmd->add_option("--filter", args->filter,
                  "Regular expression over benchmark names (--benchmark_filter), e.g. 'model/' "
                  "or 'run/'");
  cmd->add_option("--json", args->json, "Write Google Benchmark's JSON report to FILE")
      ->type_name("FILE");
  cmd->add_option("--min-time", args->min_time,
                  "Minimum measuring time per benchmark in s (--benchmark_min_time; default 0.5)");
  cmd->allow_extras();
  cmd->footer(help_footer());
  cmd->callback([args, cmd]() { run_bench(*args, cmd->remaining()); });
}

}  // namespace hinfcon::cli
