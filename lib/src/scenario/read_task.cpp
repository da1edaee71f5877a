// [task] and [start] of a scenario file.
#include "section_readers.h"

#include "hinfcon/common/error.h"

namespace hinfcon::detail {
namespace {

// [task.joint]: r = n − m sinusoids on the independent joints, and the optional guess for θ_d(0).
JointMotionSpec read_joint_motion(const TomlTable& t, int n, int r) {
  t.allow({"offset", "amplitude", "omega", "phase", "guess"});
  const size_t rr = static_cast<size_t>(r);
  JointMotionSpec j;
  j.offset = t.vector("offset", rr);
  j.amplitude = t.vector("amplitude", rr);
  j.omega = t.vector("omega", rr);
  j.phase = t.find("phase") ? t.vector("phase", rr) : Eigen::VectorXd(Eigen::VectorXd::Zero(r));
  if (t.find("guess")) {
    const std::vector<double> g = t.numbers("guess", static_cast<size_t>(n));
    j.guess.emplace(n);
    for (int i = 0; i < n; ++i) (*j.guess)[i] = g[static_cast<size_t>(i)];
  }
  return j;
}

void read_path(const TomlTable& t, TaskSpec& out) {
  const long elbow = t.integer("elbow");
  if (elbow != 1 && elbow != -1)
    t.fail("elbow", "the elbow branch must be 1 or -1, got " + std::to_string(elbow));
  out.path.elbow = static_cast<int>(elbow);

  const TomlTable path = t.table("path");
  path.allow({"offset", "amplitude", "omega", "phase"});
  out.path.offset = path.number("offset");
  out.path.amplitude = path.number("amplitude");
  out.path.omega = path.number("omega");
  path.number("phase", out.path.phase);
}

void read_lambda_d(const TomlTable& t, int m, TaskSpec& out) {
  const std::string field = t.field("lambda_d");
  const toml::array& rows = t.reader().array(t.need("lambda_d"), field);
  if (rows.empty()) t.fail("lambda_d", "expected at least one row [time, value]");
  const size_t width = 1 + static_cast<size_t>(m);
  out.lambda_d = {};
  for (const toml::node& row : rows) {
    const int line = toml_line(row);
    if (!row.is_array())
      t.reader().fail(line, field,
                      std::string("expected rows [time, ") + std::to_string(m) +
                          " value(s)], got " + toml_type_name(row));
    const std::vector<double> v = t.reader().numbers(row, field, width);
    const double time = v[0];
    if (out.lambda_d.time.empty() && time != 0.0)
      t.reader().fail(line, field, "the first time must be 0, got " + format_number(time));
    if (!out.lambda_d.time.empty() && !(time > out.lambda_d.time.back()))
      t.reader().fail(line, field,
                      "times must increase strictly, got " + format_number(time) + " after " +
                          format_number(out.lambda_d.time.back()));
    VecC value(m);
    for (int i = 0; i < m; ++i) value[i] = v[static_cast<size_t>(i) + 1];
    out.lambda_d.time.push_back(time);
    out.lambda_d.value.push_back(value);
  }
}

}  // namespace

void read_task(const TomlTable& t, bool planar2, int n, int m, TaskSpec& out) {
  t.allow({"elbow", "path", "joint", "lambda_d"});
  if (t.find("joint")) {
    if (t.find("path") || t.find("elbow"))
      t.fail(t.find("path") ? "path" : "elbow",
             "give either the path form (elbow, path) or [task.joint], not both");
    out.joint = read_joint_motion(t.table("joint"), n, n - m);
  } else if (!planar2) {
    if (t.find("path") || t.find("elbow"))
      t.fail(t.find("path") ? "path" : "elbow",
             "the path form needs robot.type = \"planar2\"; describe the motion in [task.joint]");
    t.fail_table("missing [task.joint] (offset, amplitude, omega of the independent joints)");
  }
  if (!out.joint) read_path(t, out);
  read_lambda_d(t, m, out);
}

void read_start(const TomlTable& t, int n, bool joint_form, StartSpec& out) {
  t.allow({"path_parameter", "theta", "desired", "theta_dot", "project"});
  const bool by_s = t.find("path_parameter") != nullptr, by_theta = t.find("theta") != nullptr;
  const bool by_desired = t.find("desired") && t.boolean("desired");
  if (by_s && by_theta)
    t.fail("theta", "give either start.path_parameter or start.theta, not both");
  if (by_desired && (by_s || by_theta))
    t.fail("desired", std::string("give either start.desired = true or start.") +
                          (by_s ? "path_parameter" : "theta") + ", not both");
  if (joint_form) {
    if (by_s)
      t.fail("path_parameter",
             "a path parameter needs the path form of [task]; give start.theta or "
             "start.desired = true");
    if (!by_theta && !by_desired)
      t.fail_table("missing start.theta or start.desired = true");
  } else {
    if (t.find("desired"))
      t.fail("desired", "start.desired needs [task.joint]; give start.path_parameter");
    if (!by_s && !by_theta) t.fail_table("missing start.path_parameter or start.theta");
  }
  out.desired = by_desired;
  if (by_s) out.path_parameter = t.number("path_parameter");
  const size_t nn = static_cast<size_t>(n);
  if (by_theta) {
    const std::vector<double> q = t.numbers("theta", nn);
    out.theta = Vec(n);
    for (int i = 0; i < n; ++i) (*out.theta)[i] = q[static_cast<size_t>(i)];
  }
  out.theta_dot = Vec::Zero(n);
  if (t.find("theta_dot")) {
    const std::vector<double> v = t.numbers("theta_dot", nn);
    for (int i = 0; i < n; ++i) out.theta_dot[i] = v[static_cast<size_t>(i)];
  }
  out.project = t.find("project") ? t.boolean("project") : false;
}

}  // namespace hinfcon::detail
