#pragma once
// What the experiments of `hinfcon reproduce` share: scenario variants (the reference scenario
// with a few keys changed, re-read from their TOML text so that a variant's hash is the hash of
// what ran), closed-loop runs in parallel threads, and gnuplot data blocks.
#include <functional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "hinfcon/control/stabilizer.h"
#include "hinfcon/reports/report.h"
#include "hinfcon/scenario/scenario.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon::cli::reproduce {

// A scenario an experiment runs, with the label its report gives it ("K = 20 I").
struct Variant {
  std::string label;
  Scenario scenario;
  std::string file;  // where it was written, relative to the report directory ("" for a built-in)
};

using Edit = std::function<void(toml::table&)>;

// The built-in `base` unchanged (its own text and hash) when `edit` is empty; otherwise its TOML
// table with `edit` applied, written back as text with a comment line naming the change, and
// read again through the scenario reader (so every field is checked as in a user's file).
// `name` becomes the variant's scenario name (the file stem when it is written out).
Variant make_variant(const std::string& base, const std::string& name, const std::string& label,
                     const Edit& edit = nullptr, const std::string& comment = "");

// toml::table edits: set `section.key`, creating the section if missing.
void set_value(toml::table& t, const std::string& section, const std::string& key, double v);
void set_text(toml::table& t, const std::string& section, const std::string& key,
              const std::string& v);
void set_array(toml::table& t, const std::string& section, const std::string& key,
               const std::vector<double>& v);
// Replaces entry `index` (0-based) of the numeric array `section.key`; ConfigError if missing.
void set_component(toml::table& t, const std::string& section, const std::string& key,
                   std::size_t index, double v);

// x as it appears in a variant's file name: the decimal point written as 'p' (0.25 → "0p25").
std::string file_id(double x);

struct RunSpec {
  Variant variant;
  std::string controller, actuator;  // empty controller: a condition check, not a run
  bool allow_violation = false;
  int root_count_every = 0;  // force-loop root scans (off: they cost time and are not used)
  DisturbanceSpec disturbance = {};  // exogenous input (control/exogenous.h); empty: none
  // A NumericalError of the run (e.g. the loop folding at a sample instant of the sampled mode,
  // which the simulator raises instead of stopping early) is recorded as a stop: stopped_early,
  // stop_time = the error's time, stop_message = its text. Otherwise it is rethrown.
  bool failure_is_stop = false;
};

struct RunResult {
  RunSpec spec;
  Trajectory traj;
  double wall_s = 0.0;
};

// Runs every spec, `threads` at a time; results in the order of `specs`. A run that stops early
// (a fold, a singular J2) is returned with stopped_early set; any exception is rethrown after all
// threads have finished, with the run's label prefixed.
std::vector<RunResult> run_all(const std::vector<RunSpec>& specs, int threads);

// "none" or how the run stopped: its kind (sim/stop.h), time and whether it is certified, e.g.
// "smooth fold at t = 0.044 s (certified)".
std::string stop_text(const Trajectory& tr);

// The section design a run's controller uses (its γ's and inequality, for the gain analyses).
std::unique_ptr<Design> design_of(const RunSpec& s);

// The command that repeats one run, with the scenario file relative to the report directory:
// `hinfcon simulate …`, or `hinfcon check conditions …` for a spec without a controller.
std::string run_command(const RunSpec& s);

// Writes the non-built-in variants of `specs` into DIR/scenarios/<experiment>/<name>.toml
// (setting Variant::file) and DIR/scenarios/<experiment>/runs.txt (one simulate command per run).
void write_variants(std::vector<RunSpec>& specs, const std::string& report_dir,
                    const std::string& experiment);

// Scenario references of a section: one per distinct scenario hash, in order of appearance.
std::vector<reports::ScenarioRef> scenario_refs(const std::vector<RunSpec>& specs);

// gnuplot inline data: "$name << EOD … EOD" with one row per (x, y…) tuple, every column with
// 10 significant digits; non-finite values written as NaN (gnuplot skips them).
std::string data_block(const std::string& name, const std::vector<std::vector<double>>& rows);

// Rows of (t, columns…) from a series set, thinned to at most `max_rows` rows (every k-th sample,
// the last one always kept).
std::vector<std::vector<double>> thinned(const std::vector<double>& t,
                                         const std::vector<std::vector<double>>& columns,
                                         std::size_t max_rows = 800);

// For the logarithmic axes of a figure: max(|v|, floor), and NaN (a gap) for an exact zero.
double log_safe(double v, double floor = 1e-14);

}  // namespace hinfcon::cli::reproduce
