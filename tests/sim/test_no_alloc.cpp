#define BOOST_TEST_MODULE no_alloc
// No heap allocation inside the closed loop's right-hand side (issue 17, item 1): the global
// operator new is replaced by a counting one, and an integration is driven through the
// simulator's own callbacks (Simulator::rhs and Simulator::events, what a run's integrator calls)
// on the scenario's integrator. After a warm-up (the first steps size the workspaces' vectors:
// LawStates, the loop's iterate list), every evaluation of the right-hand side, of the event
// functions and of a recorded sample's solve (Simulator::solve_instant with the root count, and
// the law's signals) must allocate nothing. Every law × actuator in the continuous mode, the
// paper laws in the sampled and sensor modes, on planar2-wall and planar3-wall, and one run with
// all three exogenous channels.
//
// The counter is exact (one per call of operator new), so the bound is 0, not a tolerance.
#include <boost/test/unit_test.hpp>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/integrator.h"
#include "hinfcon/sim/simulator.h"

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
bool g_warm = false;  // past the warm-up of the current case

// HINFCON_NOALLOC_TRAP set: a counted allocation raises SIGUSR1, for a backtrace in a debugger
// (gdb -batch -ex run -ex bt --args test_sim_no_alloc).
const bool g_trap = std::getenv("HINFCON_NOALLOC_TRAP") != nullptr;

void* counted_new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (g_trap && g_warm) std::raise(SIGUSR1);
  }
  if (size == 0) size = 1;
  if (void* p = std::malloc(size)) return p;
  throw std::bad_alloc();
}

void* counted_new_aligned(std::size_t size, std::align_val_t al) {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  const std::size_t rounded = (size + a - 1) / a * a;
  if (void* p = std::aligned_alloc(a, rounded == 0 ? a : rounded)) return p;
  throw std::bad_alloc();
}

// Counts what is allocated between its construction and count().
class Window {
 public:
  Window() {
    before_ = g_allocations.load();
    g_counting = true;
  }
  ~Window() { g_counting = false; }
  long count() const { return g_allocations.load() - before_; }

 private:
  long before_;
};

}  // namespace

void* operator new(std::size_t size) { return counted_new(size); }
void* operator new[](std::size_t size) { return counted_new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_new(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_new(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t al) { return counted_new_aligned(size, al); }
void* operator new[](std::size_t size, std::align_val_t al) {
  return counted_new_aligned(size, al);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

using namespace hinfcon;

namespace {

struct Case {
  std::string scenario, controller, actuator;
  TimeModeKind mode = TimeModeKind::kContinuous;
  std::string disturbance;  // parse_disturbance_spec; empty: none
};

std::string describe(const Case& c) {
  return c.scenario + " " + c.controller + "/" + c.actuator + " " + name_of(c.mode) +
         (c.disturbance.empty() ? "" : " + " + c.disturbance);
}

// The allocations counted in each place, after the warm-up.
struct Counts {
  long rhs = 0, events = 0, samples = 0;
  long rhs_calls = 0, event_calls = 0, sample_calls = 0;
};

// The simulator's callbacks, counted: what Simulator::Run's callbacks do, with the loop's
// recoverable failures returned as a retry (run.cpp).
struct CountingCallbacks final : Integrator::Callbacks {
  Simulator& sim;
  Simulator::Instant in;
  bool warm = false;
  Counts& counts;
  CountingCallbacks(Simulator& s, Counts& c) : sim(s), in(s.make_instant()), counts(c) {}

  int rhs(double t, const double* y, double* yd) override {
    Window w;
    try {
      sim.rhs(t, y, in, yd);
    } catch (const NumericalError&) {
      return 1;
    }
    if (warm) {
      counts.rhs += w.count();
      ++counts.rhs_calls;
    }
    return 0;
  }
  int roots(double t, const double* y, double* g) override {
    Window w;
    sim.events(t, y, in, g);
    if (warm) {
      counts.events += w.count();
      ++counts.event_calls;
    }
    return 0;
  }
};

// Integrates the case over [0, T] through the counting callbacks; the first `warmup` steps are
// not counted. After every step a recorded sample at the step's end is solved (with the root
// count every fifth step, as a run counts every tenth sample) and the law's signals written.
Counts drive(const Case& c, double T, int warmup) {
  Scenario sc = load_scenario(c.scenario);
  sc.numerics.mode = c.mode;
  ScenarioSetup st = build_setup(sc);
  st.options.T = T;
  std::shared_ptr<const ExogenousInput> exo;
  if (!c.disturbance.empty()) exo = make_exogenous(parse_disturbance_spec(c.disturbance), st);
  Simulator sim(make_closed_loop(sc, st, ControllerRequest{c.controller, c.actuator, false, exo}),
                st.options);
  const Eigen::VectorXd y0 = sim.initial_state(st.q0, st.qd0);
  Counts counts;
  CountingCallbacks cb(sim, counts);
  Integrator::Settings s;
  s.method = st.options.method;
  s.rtol = st.options.rtol;
  s.atol = st.options.atol;
  s.num_roots = sim.closed_loop().num_events();
  const std::unique_ptr<Integrator> cv =
      make_integrator(static_cast<int>(y0.size()), 0.0, y0.data(), s, cb);
  Simulator::Instant rec = sim.make_instant();
  Columns columns;
  sim.closed_loop().declare_signals(columns);
  std::vector<double> signals(static_cast<size_t>(columns.count()));
  // A sampled-data law's right-hand side is that of the held input: the held values are those of
  // the first sample (the sample instants' own loop solve, LoopPurpose::kSample, is the run's:
  // writing them from a recorded sample's solve would hold the causal `held` input, which
  // diverges with rigid contact, README: time modes).
  double t = 0.0;
  for (int step = 0; t < T; ++step) {
    cb.warm = g_warm = step >= warmup;
    const Integrator::Outcome o = cv->step(T, t);
    BOOST_REQUIRE_MESSAGE(o != Integrator::Outcome::kFailed,
                          describe(c) << ": the integration failed at t = " << t);
    if (cv->pending) std::rethrow_exception(cv->pending);
    {
      Window w;
      sim.solve_instant(t, cv->y(), rec, step % 5 == 0);
      sim.closed_loop().signals(rec, signals.data());
      if (cb.warm) {
        counts.samples += w.count();
        ++counts.sample_calls;
      }
    }
    if (o == Integrator::Outcome::kRoot) {
      cv->flip_root_directions();
      cv->reinit(t, cv->y());
    }
  }
  g_warm = false;
  return counts;
}

void check(const Case& c) {
  // 0.3 s: from tens (computed torque, smooth) to hundreds of steps; the first 5 warm up. The
  // backlash runs take thousands of steps per 0.1 s (the play's fast transients): 0.02 s; the
  // sampled and sensor modes 0.1 s (the input held since t0 drifts: below).
  const Counts k = drive(c,
                         c.actuator == "backlash"                ? 0.02
                         : c.mode == TimeModeKind::kContinuous ? 0.3
                                                                 : 0.1,
                         5);
  BOOST_TEST_CONTEXT(describe(c)) {
    BOOST_TEST(k.rhs_calls > 10);
    BOOST_TEST(k.sample_calls > 5);
    BOOST_TEST(k.rhs == 0);
    BOOST_TEST(k.events == 0);
    BOOST_TEST(k.samples == 0);
  }
  BOOST_TEST_MESSAGE(describe(c) << ": " << k.rhs_calls << " rhs, " << k.event_calls
                                 << " event, " << k.sample_calls << " sample evaluations; "
                                 << "allocations " << k.rhs << ", " << k.events << ", "
                                 << k.samples);
}

const std::vector<std::string> kPaperLaws = {"adaptive", "adaptive-inverse", "hinf1", "hinf2"};
const std::vector<std::string> kActuators = {"ideal", "deadzone", "backlash"};

}  // namespace

// The counter sees what it should: an allocation inside a window is counted, none outside.
BOOST_AUTO_TEST_CASE(the_counter_counts_heap_allocations) {
  long inside = 0;
  {
    Window w;
    std::vector<double> v(100);
    v[0] = 1.0;
    inside = w.count();
  }
  BOOST_TEST(inside == 1);
  {
    Window w;
    double a[100] = {};
    a[1] = 2.0;
    BOOST_TEST(a[1] + a[0] == 2.0);
    BOOST_TEST(w.count() == 0);
  }
}

// Computed torque is a baseline on the ideal actuator only (factory.cpp refuses the others).
BOOST_AUTO_TEST_CASE(continuous_mode_planar2) {
  check({"planar2-wall", "computed-torque", "ideal", TimeModeKind::kContinuous, ""});
  for (const std::string& law : kPaperLaws)
    for (const std::string& act : kActuators)
      check({"planar2-wall", law, act, TimeModeKind::kContinuous, ""});
}

BOOST_AUTO_TEST_CASE(continuous_mode_planar3) {
  check({"planar3-wall", "computed-torque", "ideal", TimeModeKind::kContinuous, ""});
  for (const std::string& law : kPaperLaws)
    for (const std::string& act : kActuators)
      check({"planar3-wall", law, act, TimeModeKind::kContinuous, ""});
}

BOOST_AUTO_TEST_CASE(sampled_and_sensor_modes) {
  for (const char* sc : {"planar2-wall", "planar3-wall"})
    for (const std::string& law : kPaperLaws)
      for (TimeModeKind mode : {TimeModeKind::kSampled, TimeModeKind::kSensor})
        check({sc, law, "deadzone", mode, ""});
}

BOOST_AUTO_TEST_CASE(exogenous_channels) {
  check({"planar2-wall", "hinf2", "deadzone", TimeModeKind::kContinuous,
         "torque1:sine(0.5,1);force1:sine(0.2,2);velocity2:sine(0.01,3)"});
}
