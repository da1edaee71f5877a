#include "runs.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/reports/claims.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"

namespace hinfcon::cli::reproduce {

Variant make_variant(const std::string& base, const std::string& name, const std::string& label,
                     const Edit& edit, const std::string& comment) {
  const std::string text = builtin_scenario_text(base);
  if (!edit) return Variant{label, load_scenario(base), ""};
  toml::table t;
  try {
    t = toml::parse(text, "builtin:" + base);
  } catch (const toml::parse_error& e) {
    throw ConfigError("scenario variant " + name + ": " + std::string(e.description()));
  }
  edit(t);
  std::ostringstream os;
  os << "# " << base << " with " << (comment.empty() ? label : comment)
     << " (written by hinfcon reproduce)\n"
     << t << "\n";
  return Variant{label, parse_scenario(os.str(), "variant:" + name, name), ""};
}

namespace {

toml::table& section_of(toml::table& t, const std::string& section) {
  if (!t.contains(section)) t.insert(section, toml::table{});
  toml::table* s = t[section].as_table();
  if (!s) throw ConfigError("scenario variant: [" + section + "] is not a table");
  return *s;
}

}  // namespace

void set_value(toml::table& t, const std::string& section, const std::string& key, double v) {
  section_of(t, section).insert_or_assign(key, v);
}

void set_text(toml::table& t, const std::string& section, const std::string& key,
              const std::string& v) {
  section_of(t, section).insert_or_assign(key, v);
}

void set_array(toml::table& t, const std::string& section, const std::string& key,
               const std::vector<double>& v) {
  toml::array a;
  for (double x : v) a.push_back(x);
  section_of(t, section).insert_or_assign(key, std::move(a));
}

void set_component(toml::table& t, const std::string& section, const std::string& key,
                   std::size_t index, double v) {
  toml::array* a = section_of(t, section)[key].as_array();
  if (!a || index >= a->size())
    throw ConfigError("scenario variant: " + section + "." + key + " has no entry " +
                      std::to_string(index + 1));
  a->replace(a->begin() + static_cast<std::ptrdiff_t>(index), v);
}

std::string file_id(double x) {
  std::string s = reports::fmt(x);
  for (char& c : s)
    if (c == '.') c = 'p';
  return s;
}

std::vector<RunResult> run_all(const std::vector<RunSpec>& specs, int threads) {
  std::vector<RunResult> out(specs.size());
  std::mutex mutex;
  std::size_t next = 0;
  std::exception_ptr error;
  std::string error_label;
  auto worker = [&]() {
    for (;;) {
      std::size_t k;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (next >= specs.size() || error) return;
        k = next++;
      }
      const RunSpec& s = specs[k];
      try {
        const auto start = std::chrono::steady_clock::now();
        const Scenario& sc = s.variant.scenario;
        ScenarioSetup setup = build_setup(sc);
        setup.options.root_count_every = s.root_count_every;
        const ClosedLoopSpec loop = make_closed_loop(
            sc, setup, ControllerRequest{s.controller, s.actuator, s.allow_violation,
                                  s.disturbance.empty() ? nullptr
                                                        : make_exogenous(s.disturbance, setup)});
        Simulator sim(loop, setup.options);
        out[k].spec = s;
        try {
          out[k].traj = sim.run(setup.q0, setup.qd0);
        } catch (const NumericalError& e) {
          if (!s.failure_is_stop) throw;
          out[k].traj = Trajectory{};
          out[k].traj.stopped_early = true;
          out[k].traj.stop_time = e.time();
          out[k].traj.stop_message = e.what();
        }
        out[k].wall_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) {
          error = std::current_exception();
          error_label = s.variant.label + ", " + s.controller + "/" + s.actuator;
        }
      }
    }
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(specs.size())));
  std::vector<std::thread> pool;
  for (int i = 0; i < n; ++i) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (error) {
    try {
      std::rethrow_exception(error);
    } catch (const NumericalError& e) {
      throw NumericalError("run " + error_label + ": " + e.what(), e.time(), e.state(), e.flag());
    } catch (const ConfigError& e) {
      throw ConfigError("run " + error_label + ": " + e.what());
    }
  }
  return out;
}

std::string stop_text(const Trajectory& tr) {
  if (!tr.stopped_early) return "none";
  const StopInfo& s = tr.stop;
  std::string t = std::string(name_of(s.kind)) + " at t = " + reports::fmt(tr.stop_time) + " s";
  if (is_fold(s.kind) || s.kind == StopKind::kNoSolutionAtStart)
    t += s.certified ? " (certified)" : " (not certified)";
  if (s.kind == StopKind::kNonSmoothFold) t += ", " + s.kink.name;
  return t;
}

std::unique_ptr<Design> design_of(const RunSpec& s) {
  return make_design(s.variant.scenario.controller,
                     parse_kind<ControllerKind>(s.controller, "controller"), s.allow_violation);
}

std::string run_command(const RunSpec& s) {
  const std::string scenario = s.variant.file.empty() ? s.variant.scenario.name : s.variant.file;
  if (s.controller.empty()) return "hinfcon check conditions --scenario " + scenario;
  std::string c = "hinfcon simulate --scenario " + scenario + " --controller " + s.controller +
                  " --actuator " + s.actuator;
  if (s.allow_violation) c += " --allow-violation";
  if (!s.disturbance.empty()) c += " --disturbance '" + s.disturbance.spec() + "'";
  return c;
}

void write_variants(std::vector<RunSpec>& specs, const std::string& report_dir,
                    const std::string& experiment) {
  const std::string rel = "scenarios/" + experiment;
  ensure_directory(report_dir + "/" + rel);
  std::map<std::string, std::string> written;  // scenario name → file
  std::string runs = "# The command of each run of " + experiment + ", from the report directory.\n";
  for (RunSpec& s : specs) {
    const Scenario& sc = s.variant.scenario;
    if (sc.source.rfind("builtin:", 0) != 0) {
      const std::string file = rel + "/" + sc.name + ".toml";
      auto it = written.find(sc.name);
      if (it == written.end()) {
        write_file_atomic(report_dir + "/" + file, sc.text);
        written.emplace(sc.name, file);
      } else if (it->second != file) {
        throw ConfigError("scenario variant name " + sc.name + " used twice in " + experiment);
      }
      s.variant.file = file;
    }
    runs += "# " + s.variant.label + " (hash " + sc.hash() + ")\n" + run_command(s) + "\n";
  }
  write_file_atomic(report_dir + "/" + rel + "/runs.txt", runs);
}

std::vector<reports::ScenarioRef> scenario_refs(const std::vector<RunSpec>& specs) {
  std::vector<reports::ScenarioRef> refs;
  for (const RunSpec& s : specs) {
    const std::string h = s.variant.scenario.hash();
    bool seen = false;
    for (const auto& r : refs) seen = seen || r.hash == h;
    if (!seen) refs.push_back({s.variant.label, s.variant.scenario.name, h});
  }
  return refs;
}

std::string data_block(const std::string& name, const std::vector<std::vector<double>>& rows) {
  std::string o = "$" + name + " << EOD\n";
  char b[32];
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < r.size(); ++k) {
      if (std::isfinite(r[k]))
        std::snprintf(b, sizeof b, "%.10g", r[k]);
      else
        std::snprintf(b, sizeof b, "NaN");
      o += (k ? " " : "") + std::string(b);
    }
    o += "\n";
  }
  return o + "EOD\n";
}

std::vector<std::vector<double>> thinned(const std::vector<double>& t,
                                         const std::vector<std::vector<double>>& columns,
                                         std::size_t max_rows) {
  std::vector<std::vector<double>> rows;
  if (t.empty()) return rows;
  const std::size_t every = std::max<std::size_t>(1, (t.size() + max_rows - 1) / max_rows);
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (k % every != 0 && k + 1 != t.size()) continue;
    std::vector<double> r{t[k]};
    for (const auto& c : columns) r.push_back(c[k]);
    rows.push_back(std::move(r));
  }
  return rows;
}

double log_safe(double v, double floor) {
  const double a = std::abs(v);
  return a > 0.0 ? std::max(a, floor) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace hinfcon::cli::reproduce
