#define BOOST_TEST_MODULE output_dir
// Output directories (common/io.h), temporaries and interrupts (common/interrupt.h) and the ranges
// of numeric settings (common/limits.h), issue 18.
#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>

#include "hinfcon/common/error.h"
#include "hinfcon/common/interrupt.h"
#include "hinfcon/common/io.h"
#include "hinfcon/common/limits.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("hinfcon-test-output-dir-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string read(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

bool nothing_beside(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir.parent_path())) {
    const std::string n = e.path().filename().string();
    if (n.rfind(dir.filename().string() + ".", 0) == 0) return false;  // .tmp-PID, .old-PID
  }
  return true;
}

// The message of the ConfigError that `f` throws ("" when it throws none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_result_appears_whole_and_replaces_only_its_own_kind) {
  const fs::path d = scratch("whole");
  {
    OutputDir out(d.string(), "simulate");
    BOOST_TEST(!fs::exists(d));  // nothing in place before commit
    write(out.file("a.txt"), "first");
    out.commit();
  }
  BOOST_TEST(read(d / "a.txt") == "first");
  BOOST_TEST(fs::exists(d / ".hinfcon-simulate"));
  {
    OutputDir out(d.string(), "simulate");
    write(out.file("b.txt"), "second");
    out.commit();
  }
  BOOST_TEST(!fs::exists(d / "a.txt"));  // replaced as a whole
  BOOST_TEST(read(d / "b.txt") == "second");
  BOOST_TEST(nothing_beside(d));
  BOOST_TEST(error_of([&] { OutputDir(d.string(), "gain"); }).find(
                 "holds a result of hinfcon simulate, not of hinfcon gain") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(without_commit_the_earlier_result_stays) {
  const fs::path d = scratch("kept");
  {
    OutputDir out(d.string(), "gain");
    write(out.file("gain.json"), "earlier");
    out.commit();
  }
  {
    OutputDir out(d.string(), "gain");
    write(out.file("gain.json"), "half");
  }  // an exception or an interrupt unwinds here
  BOOST_TEST(read(d / "gain.json") == "earlier");
  BOOST_TEST(nothing_beside(d));
}

BOOST_AUTO_TEST_CASE(foreign_directories_and_files_are_refused_before_any_work) {
  const fs::path d = scratch("foreign");
  fs::create_directories(d);
  write(d / "notes.txt", "mine");
  BOOST_TEST(error_of([&] { OutputDir(d.string(), "reproduce"); })
                 .find("holds files that are not a result of hinfcon reproduce") !=
             std::string::npos);
  BOOST_TEST(read(d / "notes.txt") == "mine");
  const fs::path f = scratch("file");
  write(f, "x");
  BOOST_TEST(error_of([&] { OutputDir(f.string(), "reproduce"); })
                 .find("exists and is not a directory") != std::string::npos);
  for (const char* bad : {"", ".", "/", ".."})
    BOOST_TEST(error_of([&] { OutputDir(bad, "simulate"); }).find("expected the name") !=
               std::string::npos);
  BOOST_TEST(nothing_beside(d));
}

BOOST_AUTO_TEST_CASE(parents_created_for_a_directory_that_cannot_be_made_are_removed) {
  // The parents are created first; the temporary directory beside the target then fails (a name
  // of 300 characters is longer than a file name may be: ENAMETOOLONG, also for root). The
  // constructor throws, and the directories it created are gone again; a parent that existed
  // before stays.
  const fs::path base = scratch("parents");
  fs::create_directories(base);
  const fs::path d = base / "a" / "b" / std::string(300, 'x');
  BOOST_TEST(error_of([&] { OutputDir(d.string(), "simulate"); })
                 .find("cannot create a directory beside it") != std::string::npos);
  BOOST_TEST(!fs::exists(base / "a"));
  BOOST_TEST(fs::exists(base));
}

BOOST_AUTO_TEST_CASE(an_empty_directory_may_be_filled) {
  const fs::path d = scratch("empty");
  fs::create_directories(d);
  OutputDir out((d.string() + "/"), "simulate");
  write(out.file("x"), "1");
  out.commit();
  BOOST_TEST(read(d / "x") == "1");
}

BOOST_AUTO_TEST_CASE(temporaries_are_registered_until_kept_or_gone) {
  const fs::path d = scratch("temporaries");
  fs::create_directories(d);
  {
    TemporaryPath t((d / "x.tmp").string());
    write(t.path(), "x");
  }
  BOOST_TEST(!fs::exists(d / "x.tmp"));
  auto kept = std::make_unique<TemporaryPath>((d / "y").string());
  write(kept->path(), "y");
  kept->keep();
  kept.reset();
  BOOST_TEST(fs::exists(d / "y"));
  // A temporary whose destructor never ran (the process is ending) is removed in one place.
  auto* leaked = new TemporaryPath((d / "z.tmp").string());
  write(leaked->path(), "z");
  BOOST_TEST(remove_registered_temporaries() == 1);
  BOOST_TEST(!fs::exists(d / "z.tmp"));
  leaked->keep();
  delete leaked;
}

BOOST_AUTO_TEST_CASE(a_signal_stops_a_run_by_the_exception_interrupted) {
  const Scenario sc = load_scenario("planar2-wall");
  ScenarioSetup setup = build_setup(sc);
  setup.options.T = 1.0;
  long samples = 0;
  setup.options.on_sample = [&](double t) {
    if (++samples == 10) simulate_interrupt(SIGTERM);
    BOOST_TEST(t <= 1.0);
  };
  const ClosedLoopSpec loop =
      make_closed_loop(sc, setup, ControllerRequest{"hinf2", "deadzone", false, nullptr});
  Simulator sim(loop, setup.options);
  try {
    sim.run(setup.q0, setup.qd0);
    BOOST_ERROR("the run did not stop");
  } catch (const Interrupted& e) {
    BOOST_TEST(e.signal() == SIGTERM);
    BOOST_TEST(std::string(e.what()) == "interrupted by SIGTERM");
  }
  clear_interrupt();
  BOOST_TEST(samples == 10);
  BOOST_CHECK_NO_THROW(throw_if_interrupted());
}

BOOST_AUTO_TEST_CASE(ranges_name_the_bounds_and_refuse_non_finite_values) {
  BOOST_TEST(range_problem(limits::kHorizon, 20.0) == "");
  BOOST_TEST(range_problem(limits::kHorizon, 0.0) == "must be in (0, 1e+06] s, got 0");
  BOOST_TEST(range_problem(limits::kHorizon, -5.0) == "must be in (0, 1e+06] s, got -5");
  BOOST_TEST(range_problem(limits::kHorizon, std::nan("")) == "must be a finite number, got nan");
  BOOST_TEST(range_problem(limits::kRtol, 1e-300) == "must be in [1e-14, 0.1], got 1e-300");
  BOOST_TEST(range_problem(limits::kRtol, 1e-14) == "");
  BOOST_TEST(range_problem(limits::kThreads, 1.5) == "must be a whole number in [1, 1024], got 1.5");
  BOOST_TEST(range_problem(limits::kThreads, 1024.0) == "");
  BOOST_TEST(range_problem(limits::kSeed, -1.0).find("got -1") != std::string::npos);
  BOOST_TEST(samples_problem(20.0, 100.0) == "");
  BOOST_TEST(samples_problem(2e4, 100.0) == "");  // exactly the limit
  BOOST_TEST(samples_problem(1e5, 100.0).find("records 1e+07 samples") != std::string::npos);
  BOOST_TEST(error_of([] { check_range("--T", limits::kHorizon, -1.0); }) ==
             "--T: must be in (0, 1e+06] s, got -1");
}

BOOST_AUTO_TEST_CASE(the_simulator_checks_its_options_against_the_same_ranges) {
  const Scenario sc = load_scenario("planar2-wall");
  ScenarioSetup setup = build_setup(sc);
  const ClosedLoopSpec loop =
      make_closed_loop(sc, setup, ControllerRequest{"hinf2", "deadzone", false, nullptr});
  SimOptions o = setup.options;
  o.rtol = 1e-300;
  BOOST_TEST(error_of([&] { Simulator(loop, o); }) ==
             "simulator: rtol: must be in [1e-14, 0.1], got 1e-300");
  o = setup.options;
  o.T = std::numeric_limits<double>::infinity();
  BOOST_TEST(error_of([&] { Simulator(loop, o); }).find("simulator: T - t0: must be a finite") ==
             0u);
  o = setup.options;
  o.T = 5e4;
  BOOST_TEST(error_of([&] { Simulator(loop, o); }).find("records 5e+06 samples") !=
             std::string::npos);
}
