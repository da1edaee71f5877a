// [numerics] and [disturbance] of a scenario file.
#include "section_readers.h"

#include "hinfcon/common/error.h"
#include "hinfcon/common/kinds.h"
#include "hinfcon/common/limits.h"

namespace hinfcon::detail {
namespace {

// The numbers of a term after its channel, component and kind: d.args in the order of
// control/exogenous.h for each signal kind.
void read_term_args(const TomlTable& term, DisturbanceTerm& d) {
  if (d.kind == SignalKind::kConst) {
    term.allow({"channel", "component", "kind", "amplitude"});
    d.args = {term.number("amplitude")};
  } else if (d.kind == SignalKind::kSine) {
    term.allow({"channel", "component", "kind", "amplitude", "frequency", "phase"});
    d.args = {term.number("amplitude"), term.number("frequency"), 0.0};
    term.number("phase", d.args[2]);
  } else if (d.kind == SignalKind::kStep) {
    term.allow({"channel", "component", "kind", "amplitude", "time"});
    d.args = {term.number("amplitude"), term.number("time")};
  } else if (d.kind == SignalKind::kPulse) {
    term.allow({"channel", "component", "kind", "amplitude", "start", "end"});
    d.args = {term.number("amplitude"), term.number("start"), term.number("end")};
    if (!(d.args[2] > d.args[1])) term.fail("end", "must exceed start");
  } else {  // pwc or fourier
    const bool pwc = d.kind == SignalKind::kPwc;
    if (pwc)
      term.allow({"channel", "component", "kind", "start", "end", "values"});
    else
      term.allow({"channel", "component", "kind", "start", "end", "first_harmonic",
                  "coefficients"});
    d.args = {term.number("start"), term.number("end")};
    if (!(d.args[1] > d.args[0])) term.fail("end", "must exceed start");
    if (!pwc) {
      const long h0 = term.find("first_harmonic") ? term.integer("first_harmonic") : 0;
      if (h0 < 0) term.fail("first_harmonic", "must be at least 0");
      d.args.push_back(static_cast<double>(h0));
    }
    const char* key = pwc ? "values" : "coefficients";
    const toml::array& a = term.reader().array(term.need(key), term.field(key));
    std::vector<double> v;
    for (const toml::node& x : a) v.push_back(term.reader().number(x, term.field(key)));
    if (v.empty()) term.fail(key, "expected at least one value");
    d.args.insert(d.args.end(), v.begin(), v.end());
  }
}

// One entry of disturbance.terms; the component counts in the channel's size (m for the force).
DisturbanceTerm read_term(const TomlTable& term, int n, int m) {
  DisturbanceTerm d;
  const std::string channel = term.string("channel");
  if (!lookup_kind(channel, d.channel))
    term.fail("channel", "unknown channel '" + channel + "' (known: " +
                             join_names(names_of<ExoChannel>()) + ")");
  const int size = d.channel == ExoChannel::kForce ? m : n;
  const long c = term.integer("component");
  if (c < 1 || c > size)
    term.fail("component", "expected 1.." + std::to_string(size) + " for the " + channel +
                               " channel, got " + std::to_string(c));
  d.component = static_cast<int>(c - 1);
  const std::string kind = term.string("kind");
  if (!lookup_kind(kind, d.kind))
    term.fail("kind", "unknown kind '" + kind + "' (known: " +
                          join_names(names_of<SignalKind>()) + ")");
  read_term_args(term, d);
  return d;
}

// An optional number within its range (common/limits.h), named with its file and line.
void in_range(const TomlTable& t, const char* key, const ValueRange& r, double& out) {
  if (!t.find(key)) return;
  const double x = t.number(key);
  const std::string problem = range_problem(r, x);
  if (!problem.empty()) t.fail(key, problem);
  out = x;
}

}  // namespace

void read_numerics(const TomlTable& t, NumericsSpec& out) {
  t.allow({"T", "rtol", "atol", "output_rate", "mode", "Ts", "sample_force", "sensor_bandwidth",
           "method"});
  in_range(t, "T", limits::kHorizon, out.T);
  in_range(t, "rtol", limits::kRtol, out.rtol);
  in_range(t, "atol", limits::kAtol, out.atol);
  in_range(t, "output_rate", limits::kOutputRate, out.output_rate);
  const std::string samples = samples_problem(out.T, out.output_rate);
  if (!samples.empty()) t.fail(t.find("T") ? "T" : "output_rate", samples);
  if (t.find("mode")) {
    const std::string mode = t.string("mode");
    if (!lookup_kind(mode, out.mode))
      t.fail("mode", "unknown time mode '" + mode + "' (known: " +
                         join_names(names_of<TimeModeKind>()) + ")");
  }
  in_range(t, "Ts", limits::kControllerPeriod, out.Ts);
  if (t.find("sample_force")) {
    const std::string force = t.string("sample_force");
    if (!lookup_kind(force, out.sample_force))
      t.fail("sample_force", "expected solved or held, got '" + force + "'");
  }
  in_range(t, "sensor_bandwidth", limits::kSensorBandwidth, out.sensor_bandwidth);
  if (t.find("method")) {
    const std::string method = t.string("method");
    IntegratorMethod m{};
    if (!lookup_kind(method, m))
      t.fail("method", "unknown integrator method '" + method + "' (known: " +
                           join_names(names_of<IntegratorMethod>()) + ")");
    out.method = m;
  }
  const std::string controller_samples = controller_samples_problem(out.T, out.Ts);
  if (out.mode == TimeModeKind::kSampled && !controller_samples.empty())
    t.fail(t.find("Ts") ? "Ts" : "T", controller_samples);
}

// [disturbance]: exogenous channels (control/exogenous.h), e.g.
//   enabled = true
//   terms = [{ channel = "torque", component = 1, kind = "sine", amplitude = 0.5, frequency = 1 }]
void read_disturbance(const TomlTable& t, int n, int m, DisturbanceSpec& out) {
  t.allow({"enabled", "terms"});
  const bool enabled = t.find("enabled") ? t.boolean("enabled") : true;
  if (!t.find("terms")) return;
  const toml::array& list = t.reader().array(t.need("terms"), t.field("terms"));
  for (size_t i = 0; i < list.size(); ++i) {
    const toml::node& e = *list.get(i);
    const std::string field = t.field("terms") + "[" + std::to_string(i + 1) + "]";
    if (!e.is_table())
      t.reader().fail(toml_line(e), field, std::string("expected an inline table, got ") +
                                             toml_type_name(e));
    DisturbanceTerm d = read_term(TomlTable(t.reader(), *e.as_table(), field), n, m);
    if (enabled) out.terms.push_back(std::move(d));
  }
}

}  // namespace hinfcon::detail
