// hinfcon campaign: robustness maps over a box of scenario keys (issue 19). See
// analysis/include/hinfcon/analysis/campaign/campaign.h for the file and README "Campaigns".
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>
#include <thread>

#include "campaign/evaluate_point.h"
#include "commands.h"
#include "common_options.h"
#include "hinfcon/analysis/campaign/outputs.h"
#include "hinfcon/analysis/campaign/scheduler_model.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"
#include "hinfcon/scenario/scenario_file.h"
#ifdef HINFCON_CAMPAIGN_MPI
#include "campaign/mpi_executor.h"
#endif

namespace hinfcon::cli {

namespace {

namespace cp = campaign;

struct CampaignArgs {
  std::string file, out;
  int threads = 0;  // 0: the hardware's (threads) or 1 (rank 0 of MPI)
  std::vector<int> model_ranks;
  std::vector<long> model_runs;
  double model_latency = 50e-6;
  bool quiet = false;
};

// mpirun started several copies of a build without MPI: each would run the whole campaign.
void refuse_plain_mpirun() {
#ifndef HINFCON_CAMPAIGN_MPI
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    const char* s = std::getenv(v);
    if (s && std::atoi(s) > 1)
      throw ConfigError("campaign: started by mpirun with " + std::string(s) +
                        " ranks, but this hinfcon has no MPI; run hinfcon-mpi campaign (built "
                        "when CMake finds MPI)");
  }
#endif
}

// "executor.txt": how this invocation ran (not deterministic: wall times; not compared).
void write_executor_note(const CampaignArgs& a, const std::string& what, const cp::CampaignResult& r,
                         double wall, double service) {
  double cost = 0.0;  // Σ cost of the table's and the bisection's runs
  for (const cp::Row& row : r.rows) cost += row.result.wall_s;
  for (const cp::Bracket& b : r.brackets)
    for (const cp::Row& row : b.runs) cost += row.result.wall_s;
  std::ostringstream os;
  os << "executor " << what << "\nruns computed " << r.computed << ", from the journal " << r.reused
     << "\nwall_s " << wall << "\nrun_cost_s " << cost << "\nservice_per_run_s " << service
     << "\nthroughput_runs_per_s " << (wall > 0 ? r.computed / wall : 0.0) << "\n";
  write_file_atomic(a.out + "/executor.txt", os.str());
}

// The measured master service time of the last MPI run of this directory, if any.
double measured_service(const std::string& out) {
  std::ifstream in(out + "/executor.txt");
  std::string key;
  double v = 0.0;
  while (in >> key)
    if (key == "service_per_run_s" && in >> v) return v;
  return 0.0;
}

// `service`: the master's measured time per message (0: none measured, the model's default).
void print_model(const CampaignArgs& a, const cp::CampaignResult& r, double service) {
  std::vector<double> costs;  // every run of the campaign: the table's and the bisection's
  for (const cp::Row& row : r.rows) costs.push_back(row.result.wall_s);
  for (const cp::Bracket& b : r.brackets)
    for (const cp::Row& row : b.runs) costs.push_back(row.result.wall_s);
  cp::SchedulerModel m;
  m.latency_s = a.model_latency;
  if (service > 0.0) m.service_s = service;
  std::vector<long> runs = a.model_runs;
  if (runs.empty()) runs = {static_cast<long>(costs.size()), 10000, 100000};
  std::ostringstream os;
  os << "scheduler model: " << costs.size() << " measured run costs (mean "
     << format_approx(std::accumulate(costs.begin(), costs.end(), 0.0) / costs.size())
     << " s), latency " << format_approx(m.latency_s) << " s, master service "
     << format_approx(m.service_s) << " s per run, polling " << format_approx(m.poll_s)
     << " s\nranks runs efficiency makespan_s serial_s longest_run_s\n";
  for (int p : a.model_ranks)
    for (long n : runs) {
      const cp::ScalingPrediction q = cp::predict_scaling(costs, p, n, m);
      os << p << " " << n << " " << format_approx(q.efficiency) << " " << format_approx(q.makespan_s)
         << " " << format_approx(q.serial_s) << " " << format_approx(q.longest_s) << "\n";
    }
  write_file_atomic(a.out + "/scaling.txt", os.str());
  std::printf("%s", os.str().c_str());
}

void run_campaign_command(const CampaignArgs& a0) {
  refuse_plain_mpirun();
  CampaignArgs a = a0;
  const cp::CampaignSpec spec = cp::load_campaign(a.file);
  // The base scenario's robot (an axis over robot parameters can change a point's warnings; the
  // runs themselves do not print, so that a campaign's stderr is not one line per point).
  print_robot_warnings(parse_scenario(spec.base_text, a.file, "campaign base"));
  if (a.out.empty()) a.out = "out/campaign/" + spec.name;
  ensure_directory(a.out);
  cp::Journal journal(a.out + "/journal.tsv");
  const double service_before = measured_service(a.out);  // of an earlier hinfcon-mpi run
#ifdef HINFCON_CAMPAIGN_MPI
  MpiExecutor executor(a.threads > 0 ? a.threads : 1, evaluate_point);
#else
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  cp::ThreadExecutor executor(a.threads > 0 ? a.threads : hw, evaluate_point);
#endif
  const auto start = std::chrono::steady_clock::now();
  const cp::Progress progress = [&](const std::string& s) {
    if (!a.quiet) std::fprintf(stderr, "campaign %s: %s\n", spec.name.c_str(), s.c_str());
  };
  if (journal.damaged() > 0)
    progress(std::to_string(journal.damaged()) + " damaged journal lines skipped");
  const cp::CampaignResult r = cp::run_campaign(spec, executor, journal, progress);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  cp::write_outputs(spec, r, a.out);
#ifdef HINFCON_CAMPAIGN_MPI
  const double service = executor.service_per_run_s();
#else
  const double service = 0.0;
#endif
  write_executor_note(a, executor.describe(), r, wall, service > 0.0 ? service : service_before);
  std::printf("%s", cp::summary_text(spec, r).c_str());
  std::printf("wrote %s/table.csv (%zu rows); runs: %zu computed, %zu from the journal\n",
              a.out.c_str(), r.rows.size(), r.computed, r.reused);
  if (!a.model_ranks.empty()) print_model(a, r, service > 0.0 ? service : service_before);
}

}  // namespace

void register_campaign(CLI::App& app) {
  auto args = std::make_shared<CampaignArgs>();
  CLI::App* cmd = app.add_subcommand(
      "campaign",
      "Run a campaign: one closed-loop run per point of a grid or a Latin hypercube, Sobol or "
      "Halton design over scenario keys, for every listed controller; writes DIR/table.csv (one "
      "row per run, in point order), DIR/summary.txt, DIR/boundary.csv (existence boundary by "
      "bisection, when asked), DIR/maps/ (outcome and metric maps, svg and png) and "
      "DIR/journal.tsv (finished runs: a restarted campaign does not recompute them).");
  cmd->add_option("FILE", args->file, "The campaign file (TOML; see experiments/campaigns/)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--threads", args->threads,
                  "Runs at a time in this process (default: the hardware's threads; under "
                  "hinfcon-mpi the local runs of rank 0, default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", args->out,
                  "Output directory, created if missing; its journal.tsv is resumed (default: "
                  "out/campaign/<campaign name>)");
  cmd->add_option("--model", args->model_ranks,
                  "After the campaign, predict the parallel efficiency of the MPI scheduler on "
                  "these rank counts from the measured run costs (e.g. --model 64,512); writes "
                  "DIR/scaling.txt")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  cmd->add_option("--model-runs", args->model_runs,
                  "Campaign sizes the model predicts for (default: this campaign's, 10000, 100000)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  cmd->add_option("--model-latency", args->model_latency,
                  "Network round trip per run of the model in s")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", args->quiet, "No progress lines on stderr");
  cmd->callback([args]() { run_campaign_command(*args); });
}

}  // namespace hinfcon::cli
