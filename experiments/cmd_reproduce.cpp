// hinfcon reproduce: runs the experiment of every claim of the paper (reproduce/registry.h) and
// writes the report: DIR/index.md, DIR/index.html (self-contained), DIR/figures/*.svg|png,
// DIR/answers/<experiment>.txt (the key figures compared in CTest) and DIR/scenarios/ (the
// scenario file and command of every run). Everything is written into a temporary directory
// beside DIR and renamed into place at the end (common/io.h, OutputDir), so an interrupted run
// leaves no half-written report, and DIR is replaced only when it holds an earlier report.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common_options.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/interrupt.h"
#include "hinfcon/common/io.h"
#include "reproduce/registry.h"

namespace hinfcon::cli {

namespace {

namespace fs = std::filesystem;
using namespace reproduce;

struct ReproduceArgs {
  std::vector<std::string> only;
  bool list = false;
  bool quick = false;
  std::string out = "out/report";
  int threads = 0;
};

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
  return b;
}

std::vector<const Experiment*> selected(const std::vector<std::string>& only) {
  std::vector<const Experiment*> out;
  if (only.empty()) {
    for (const Experiment& e : registry()) out.push_back(&e);
    return out;
  }
  for (const std::string& name : only) {
    const Experiment* found = nullptr;
    for (const Experiment& e : registry())
      if (e.name == name) found = &e;
    if (!found) {
      std::string known;
      for (const Experiment& e : registry()) known += (known.empty() ? "" : ", ") + e.name;
      throw ConfigError("--only: unknown experiment \"" + name + "\" (known: " + known + ")");
    }
    bool dup = false;
    for (const Experiment* e : out) dup = dup || e == found;
    if (!dup) out.push_back(found);
  }
  return out;
}

void run_reproduce(const ReproduceArgs& a, const std::string& command_line) {
  if (a.list) {
    for (const Experiment& e : registry()) std::printf("%-22s %s\n", e.name.c_str(), e.claims.c_str());
    return;
  }
  const std::vector<const Experiment*> todo = selected(a.only);
  const int threads =
      a.threads > 0 ? a.threads : default_threads();
  OutputDir dir(a.out, "reproduce");  // before any experiment: a bad --out fails at once
  const fs::path tmp = dir.path(), out = dir.final_path();
  ensure_directory((tmp / "answers").string());

  const auto start = std::chrono::steady_clock::now();
  reports::Report report;
  report.title = "hinfcon reproduction of \"Nonlinear Adaptive H-infinity Control of Constrained "
                 "Robotic Manipulators with Input Nonlinearity\"";
  const std::string mode = a.quick ? "quick" : "full";
  int done = 0;
  for (const Experiment* e : todo) {
    throw_if_interrupted();
    const auto t0 = std::chrono::steady_clock::now();
    Context ctx;
    ctx.quick = a.quick;
    ctx.threads = threads;
    ctx.report_dir = tmp.string();
    ctx.command = "hinfcon reproduce --only " + e->name + (a.quick ? " --quick" : "") +
                  " --out out/" + e->name;
    Output o = e->run(ctx);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    o.section.name = e->name;
    o.section.command = ctx.command;
    o.section.elapsed_s = dt;
    for (reports::Claim& c : o.section.claims) c.experiment = e->name;
    o.answers.text("mode", mode);
    // Scenario hashes are provenance, not answers: a comment in a scenario file changes them.
    std::string header = "hinfcon reproduce answers: " + e->name + " (" + mode +
                         " mode)\nregenerate: " + ctx.command + "\nscenarios:";
    for (const reports::ScenarioRef& s : o.section.scenarios)
      header += "\n  " + s.name + " " + s.hash;
    write_file_atomic((tmp / "answers" / (e->name + ".txt")).string(),
                      o.answers.to_text(header));
    report.sections.push_back(std::move(o.section));
    ++done;
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "hinfcon reproduce: [%d/%zu] %s: %s (total %s, %zu remaining)\n", done,
                 todo.size(), e->name.c_str(), seconds(dt).c_str(), seconds(total).c_str(),
                 todo.size() - done);
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const reports::ClaimCounts counts = reports::count_claims(report);
  const std::string counts_line = reports::counts_text(counts);
  report.preamble = {
      "hinfcon " HINFCON_VERSION ", " + mode + " mode (" +
          (a.quick ? std::string("reduced horizons and sweeps, for CI") : std::string("full horizons and sweeps")) +
          "), " + std::to_string(threads) + " thread" + (threads == 1 ? "" : "s") + ", " + utc_now(),
      "command: " + command_line,
      "experiments: " + std::to_string(todo.size()) + ", in " + seconds(total) + "; " +
          std::to_string(counts.total()) + " claims: " + counts_line,
      "Each section's figure is regenerated by the command under it; the scenario file and the "
      "command of every single run are in scenarios/<experiment>/, the key figures in "
      "answers/<experiment>.txt."};
  reports::write_report_files(report, tmp.string());
  dir.commit();
  std::printf("hinfcon reproduce: %d claims: %s (%s)\n  report: %s/index.html and %s/index.md\n",
              counts.total(), counts_line.c_str(), seconds(total).c_str(), out.c_str(), out.c_str());
}

}  // namespace

void register_reproduce(CLI::App& app) {
  auto args = std::make_shared<ReproduceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "Run one experiment per claim of the paper (Theorems 1-4, the dissipation inequalities "
      "(42), (79), (96), (107), (91), the adaptive inverses, the force loop, the conditions of "
      "Theorem 1) and write a report: DIR/index.html (one self-contained page) and DIR/index.md "
      "with a claims table whose verdicts (holds / fails / inconclusive / not applicable) are computed from the "
      "runs, one figure per experiment with the command that regenerates it and the scenario "
      "hashes, DIR/answers/<experiment>.txt (key figures, compared in CTest with "
      "experiments/answers/) and DIR/scenarios/ (every run's scenario file and command). The "
      "report appears at once: it is written to a temporary directory and renamed. Progress: one "
      "line per experiment on stderr.");
  cmd->add_option("--only", args->only,
                  "Run only these experiments (repeat the option or separate names by commas); "
                  "see --list")
      ->delimiter(',');
  cmd->add_flag("--list", args->list, "List the experiments and the claims they check, then exit");
  cmd->add_flag("--quick", args->quick,
                "Reduced horizons (10 s instead of 20 s; 60 s instead of 200 s for Theorem 1) "
                "and sweeps (3-4 points instead of 4-8), coarser manifold traces: under a minute "
                "on 2 cores, for CI; the committed answers are of this mode");
  cmd->add_option("--out", args->out, "Report directory (replaced as a whole when done)")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads,
                  "Parallel runs within an experiment (default: the number of hardware threads)")
      ->check(in_range(ValueRange{0.0, limits::kThreads.hi, false, "", true}));
  cmd->callback([args]() {
    std::string line = "hinfcon reproduce";
    if (!args->only.empty()) {
      line += " --only ";
      for (std::size_t k = 0; k < args->only.size(); ++k) line += (k ? "," : "") + args->only[k];
    }
    if (args->quick) line += " --quick";
    if (args->threads > 0) line += " --threads " + std::to_string(args->threads);
    line += " --out " + args->out;
    run_reproduce(*args, line);
  });
}

}  // namespace hinfcon::cli
