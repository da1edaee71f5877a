// hinfcon fit deadzone|backlash: identify an actuator's parameters from measured (or synthetic)
// data with Ceres; writes DIR/fit.json, DIR/fit.svg (or .png) and, on request, a scenario
// fragment holding the estimate as the initial value Φ̂2(0) of the adaptive law (77).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common_options.h"
#include "hinfcon/analysis/fit/backlash_fit.h"
#include "hinfcon/analysis/fit/deadzone_fit.h"
#include "hinfcon/analysis/fit/report.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"
#include "hinfcon/scenario/scenario_file.h"

namespace hinfcon::cli {

namespace {

namespace fs = std::filesystem;

struct FitArgs {
  std::string data;
  bool synth = false;
  std::uint64_t seed = 1;
  double noise = 0.02, outliers = 0.0;
  int samples = 2000;
  std::vector<std::string> truth, init, lower, upper;
  std::string loss = "none";
  double loss_scale = 0.0;
  int max_iterations = 200;
  std::string out, figure = "svg", toml_fragment;
};

// The numbers of a comma-separated option; infinities only where `infinite_ok` (bounds).
std::vector<double> numbers(const char* option, const std::vector<std::string>& text,
                            bool infinite_ok = false) {
  std::vector<double> v;
  for (const std::string& s : text) {
    char* end = nullptr;
    const double x = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size())
      throw ConfigError(std::string(option) + ": cannot read '" + s + "' as a number");
    if (std::isnan(x) || (!infinite_ok && std::isinf(x)))
      throw ConfigError(std::string(option) + ": expected a finite number, got '" + s + "'");
    v.push_back(x);
  }
  return v;
}

// Checks the combination of options, turns them into the fit's options and creates --out.
fit::FitOptions fit_options(const FitArgs& a, const CLI::App& cmd) {
  if (a.synth == !a.data.empty())
    throw ConfigError("give exactly one of --data FILE.csv and --synth");
  if (!a.synth)
    for (const char* o : {"--seed", "--noise", "--outliers", "--samples", "--true"})
      if (cmd.count(o) > 0) throw ConfigError(std::string(o) + ": only meaningful with --synth");
  if (a.out.empty() && cmd.count("--figure") > 0)
    throw ConfigError("--figure: only meaningful with --out DIR");
  fit::FitOptions o;
  o.loss = fit::parse_loss(a.loss);
  o.loss_scale = a.loss_scale;
  o.init = numbers("--init", a.init);
  o.lower = numbers("--lower", a.lower, true);
  o.upper = numbers("--upper", a.upper, true);
  o.max_iterations = a.max_iterations;
  if (!a.toml_fragment.empty()) {
    const fs::path dir = fs::path(a.toml_fragment).parent_path();
    if (!dir.empty() && !fs::is_directory(dir))
      throw ConfigError("--toml-fragment " + a.toml_fragment + ": no directory " + dir.string());
  }
  return o;
}

// --out, opened before the fit so that a bad directory fails fast; null without --out.
std::unique_ptr<OutputDir> open_out(const FitArgs& a, const char* model) {
  if (a.out.empty()) return nullptr;
  return std::make_unique<OutputDir>(a.out, std::string("fit-") + model);
}

fit::SynthOptions synth_options(const FitArgs& a) {
  fit::SynthOptions s;
  s.samples = a.samples;
  s.noise = a.noise;
  s.outliers = a.outliers;
  s.seed = a.seed;
  s.validate();
  return s;
}

std::string command_line(const char* model, const FitArgs& a) {
  std::string c = std::string("hinfcon fit ") + model;
  if (a.synth) {
    c += " --synth --seed " + std::to_string(a.seed) + " --samples " + std::to_string(a.samples);
    char buf[96];
    std::snprintf(buf, sizeof buf, " --noise %.17g --outliers %.17g", a.noise, a.outliers);
    c += buf;
    if (!a.truth.empty()) {
      c += " --true ";
      for (std::size_t i = 0; i < a.truth.size(); ++i) c += (i ? "," : "") + a.truth[i];
    }
  } else {
    c += " --data " + a.data;
  }
  c += " --loss " + a.loss;
  if (a.loss_scale > 0.0) c += " --loss-scale " + std::to_string(a.loss_scale);
  return c;
}

void print_summary(const char* label, const fit::FitSummary& s) {
  std::printf("%s:", label);
  for (std::size_t i = 0; i < s.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    std::printf("%s %s = %.6g +- %.2g%s", i ? "," : "", s.names[i].c_str(), s.estimate[k],
                s.std_error[k], s.at_bound[i] ? " (at bound)" : "");
  }
  std::printf("\n  %d samples, residual rms %.4g N m (robust sigma %.4g), loss %s", s.samples(),
              s.stats.rms, s.stats.robust_sigma, fit::loss_name(s.loss));
  if (s.loss != fit::Loss::kNone) std::printf(" scale %.4g N m", s.loss_scale);
  std::printf(", %d iterations, %s, %.3f s\n", s.iterations, s.termination.c_str(), s.time_s);
}

// What a fit can write; the fragment and the figure are made only when asked for.
struct Outputs {
  std::string json, csv;  // csv: the synthetic data, empty for measured data
  std::function<std::string()> fragment;
  std::function<void(const std::string& path)> figure;
};

// Writes the outputs that were asked for; every file appears complete or not at all, and --out
// is replaced as a whole (no data.csv of an earlier synthetic fit stays beside a measured one).
void write_outputs(const FitArgs& a, const Outputs& o, OutputDir* out) {
  const std::string fragment_text = a.toml_fragment.empty() ? "" : o.fragment();
  if (out) {
    if (!o.csv.empty()) write_file_atomic(out->file("data.csv"), o.csv);
    write_file_atomic(out->file("fit.json"), o.json);
    o.figure(out->file("fit." + a.figure));
    out->commit();
    std::printf("wrote %s/fit.json and %s/fit.%s%s\n", a.out.c_str(), a.out.c_str(),
                a.figure.c_str(), o.csv.empty() ? "" : ", with the data in data.csv");
  }
  if (!a.toml_fragment.empty()) {
    write_file_atomic(a.toml_fragment, fragment_text);
    std::printf("wrote %s\n", a.toml_fragment.c_str());
  }
}

void run_deadzone(const FitArgs& a, const CLI::App& cmd) {
  const fit::FitOptions opt = fit_options(a, cmd);
  const std::unique_ptr<OutputDir> out = open_out(a, "deadzone");
  fit::Provenance from{command_line("deadzone", a), a.synth ? "synthetic" : a.data, {}, {}};
  std::vector<fit::DeadzoneSamples> data;
  if (a.synth) {
    const fit::SynthOptions so = synth_options(a);
    std::vector<DeadzoneParams> truth;
    if (a.truth.empty()) {  // the reference scenario's dead-zone, every joint
      const DeadzoneSpec dz = *load_scenario("planar2-wall").actuator.deadzone;
      for (std::size_t j = 0; j < dz.m_r.size(); ++j)
        truth.push_back({dz.m_r[j], dz.b_r[j], dz.m_l[j], dz.b_l[j]});
    } else {
      const std::vector<double> v = numbers("--true", a.truth);
      if (v.size() % 4 != 0)
        throw ConfigError("--true: expected 4 values (m_r, b_r, m_l, b_l) per joint, got " +
                          std::to_string(v.size()));
      for (std::size_t j = 0; j < v.size(); j += 4)
        truth.push_back({v[j], v[j + 1], v[j + 2], v[j + 3]});
    }
    from.truth.emplace();
    from.synth = so;
    for (std::size_t j = 0; j < truth.size(); ++j) {
      fit::SynthOptions sj = so;
      sj.seed = so.seed + j;  // independent noise per joint
      data.push_back(fit::synth_deadzone(truth[j], static_cast<int>(j) + 1, sj));
      const Eigen::Vector4d t(truth[j].m_r, truth[j].b_r, truth[j].m_l, truth[j].b_l);
      from.truth->push_back(t);
    }
  } else {
    data = fit::read_deadzone_csv(a.data);
  }
  std::vector<fit::DeadzoneFit> fits;
  for (const fit::DeadzoneSamples& d : data) {
    fits.push_back(fit::fit_deadzone(d, opt));
    print_summary(("joint " + std::to_string(d.joint)).c_str(), fits.back().summary);
  }
  write_outputs(a,
                {fit::deadzone_fit_json(fits, from), a.synth ? fit::deadzone_csv(data) : "",
                 [&] { return fit::deadzone_toml_fragment(fits, from); },
                 [&](const std::string& path) { fit::write_deadzone_figure(data, fits, path); }},
                out.get());
}

void run_backlash(const FitArgs& a, const CLI::App& cmd) {
  const fit::FitOptions opt = fit_options(a, cmd);
  const std::unique_ptr<OutputDir> out = open_out(a, "backlash");
  fit::Provenance from{command_line("backlash", a), a.synth ? "synthetic" : a.data, {}, {}};
  fit::BacklashSeries data;
  if (a.synth) {
    BacklashParams truth;
    if (a.truth.empty()) {  // joint 1 of the reference scenario's backlash
      const BacklashSpec bl = *load_scenario("planar2-wall").actuator.backlash;
      truth = {bl.m[0], bl.b_r[0], bl.b_l[0]};
    } else {
      const std::vector<double> v = numbers("--true", a.truth);
      if (v.size() != 3)
        throw ConfigError("--true: expected 3 values (m, b_r, b_l), got " +
                          std::to_string(v.size()));
      truth = {v[0], v[1], v[2]};
    }
    from.synth = synth_options(a);
    from.truth = std::vector<Eigen::VectorXd>{Eigen::Vector3d(truth.m, truth.b_r, truth.b_l)};
    data = fit::synth_backlash(truth, *from.synth);
  } else {
    data = fit::read_backlash_csv(a.data);
  }
  const fit::BacklashFit f = fit::fit_backlash(data, opt);
  print_summary("backlash", f.summary);
  write_outputs(a, {fit::backlash_fit_json(f, from), a.synth ? fit::backlash_csv(data) : "",
                    [&] { return fit::backlash_toml_fragment(f, from); },
                    [&](const std::string& path) { fit::write_backlash_figure(data, f, path); }},
                out.get());
}

void add_common_options(CLI::App* cmd, FitArgs& a, const char* params, const char* truth_help) {
  cmd->add_option("--data", a.data, "CSV file with a header row (see the subcommand's help)");
  cmd->add_flag("--synth", a.synth, "Fit synthetic data generated from known parameters");
  cmd->add_option("--true", a.truth, truth_help)->delimiter(',');
  cmd->add_option("--seed", a.seed, "Seed of the synthetic data")
      ->capture_default_str()
      ->check(in_range(limits::kSeed));
  cmd->add_option("--noise", a.noise, "Standard deviation of the synthetic noise on tau (N m)")
      ->capture_default_str();
  cmd->add_option("--outliers", a.outliers,
                  "Fraction of synthetic samples with a one-sided gross error, in [0, 0.5)")
      ->capture_default_str();
  cmd->add_option("--samples", a.samples, "Number of synthetic samples (per joint)")
      ->capture_default_str()
      ->check(in_range(ValueRange{1.0, 1e7, false, "", true}));
  cmd->add_option("--loss", a.loss, "Loss: none (least squares), huber or cauchy")
      ->capture_default_str();
  cmd->add_option("--loss-scale", a.loss_scale,
                  "Robust loss scale in N m (default: 1.345 or 2.385 x 1.4826 MAD of a "
                  "preliminary fit's residuals)")
      ->check(in_range(ValueRange{0.0, 1e300, true, "N m"}));
  const std::string values = std::string("comma-separated ") + params;
  cmd->add_option("--init", a.init, "Initial guess, " + values + " (default: automatic)")
      ->delimiter(',');
  cmd->add_option("--lower", a.lower, "Lower bounds, " + values + " (inf allowed)")->delimiter(',');
  cmd->add_option("--upper", a.upper, "Upper bounds, " + values + " (inf allowed)")->delimiter(',');
  cmd->add_option("--max-iterations", a.max_iterations, "Ceres iterations per solve")
      ->capture_default_str()
      ->check(in_range(ValueRange{1.0, 1e6, false, "", true}));
  cmd->add_option("--out", a.out, "Output directory for fit.json and the figure");
  cmd->add_option("--figure", a.figure, "Figure format: svg or png")
      ->capture_default_str()
      ->check(CLI::IsMember({"svg", "png"}));
  cmd->add_option("--toml-fragment", a.toml_fragment,
                  "Write the estimate as a scenario fragment ([controller] phi2_hat0) to FILE");
}

}  // namespace

void register_fit(CLI::App& app) {
  CLI::App* fit_cmd = app.add_subcommand(
      "fit", "Identify actuator parameters (dead-zone (47), backlash (51)) from data with Ceres");
  fit_cmd->require_subcommand(1);

  auto dz = std::make_shared<FitArgs>();
  CLI::App* dz_cmd = fit_cmd->add_subcommand(
      "deadzone",
      "Fit m_r, b_r, m_l, b_l of the dead-zone (47) per joint from (u, tau) samples. CSV "
      "columns: joint,u,tau (or u,tau for one joint).");
  add_common_options(dz_cmd, *dz, "m_r,b_r,m_l,b_l (every joint)",
                     "True m_r,b_r,m_l,b_l per joint for --synth (default: the planar2-wall "
                     "scenario's dead-zone)");
  dz_cmd->callback([dz, dz_cmd]() { run_deadzone(*dz, *dz_cmd); });

  auto bl = std::make_shared<FitArgs>();
  CLI::App* bl_cmd = fit_cmd->add_subcommand(
      "backlash",
      "Fit m, b_r, b_l of the backlash (51) from a time series, simulating the hysteresis along "
      "the recorded u. CSV columns: t,u,tau.");
  add_common_options(bl_cmd, *bl, "m,b_r,b_l",
                     "True m,b_r,b_l for --synth (default: joint 1 of the planar2-wall "
                     "scenario's backlash)");
  bl_cmd->callback([bl, bl_cmd]() { run_backlash(*bl, *bl_cmd); });
}

}  // namespace hinfcon::cli
