// [robot] and [constraint] of a scenario file.
#include "section_readers.h"

#include <filesystem>
#include <tuple>

#include "hinfcon/common/error.h"
#include "hinfcon/common/kinds.h"
#include "hinfcon/common/limits.h"
#include "hinfcon/robot/builtin_robots.h"
#include "hinfcon/robot/urdf_chain.h"

namespace hinfcon::detail {
namespace {

void read_planar2(const TomlTable& t, RobotSpec& out) {
  t.allow({"type", "l", "lc", "m", "I", "gravity"});
  const std::vector<double> l = t.numbers("l", 2), lc = t.numbers("lc", 2), m = t.numbers("m", 2),
                            I = t.numbers("I", 2), g = t.numbers("gravity", 2);
  for (size_t i = 0; i < 2; ++i) {
    const std::string link = " (link " + std::to_string(i + 1) + ")";
    if (!(l[i] > 0.0)) t.fail("l", "link lengths must be positive, got " + format_number(l[i]) + link);
    for (const auto& [key, v, r] : {std::tuple{"l", l[i], limits::kLinkLength},
                                    std::tuple{"m", m[i], limits::kLinkMass},
                                    std::tuple{"I", I[i], limits::kLinkInertia}})
      if (v > 0.0 && !range_problem(r, v).empty()) t.fail(key, range_problem(r, v) + link);
    if (!(lc[i] >= 0.0 && lc[i] <= l[i]))
      t.fail("lc", "the centre of mass must lie on the link, 0 <= lc <= l = " + format_number(l[i]) +
                       ", got " + format_number(lc[i]) + link);
    if (!(m[i] > 0.0)) t.fail("m", "masses must be positive, got " + format_number(m[i]) + link);
    // With m > 0 and 0 <= lc <= l, I > 0 is what makes M(θ) positive definite for every θ:
    // det M >= (m1 lc1² + I1)(m2 lc2² + I2) + m2 l1² I2 > 0 and M22 = m2 lc2² + I2 > 0.
    if (!(I[i] > 0.0))
      t.fail("I",
             "inertias must be positive (M(theta) positive definite), got " + format_number(I[i]) + link);
  }
  Planar2Params& p = out.planar2;
  p.l1 = l[0];
  p.l2 = l[1];
  p.lc1 = lc[0];
  p.lc2 = lc[1];
  p.m1 = m[0];
  p.m2 = m[1];
  p.I1 = I[0];
  p.I2 = I[1];
  p.gx = g[0];
  p.gy = g[1];
}

// The message of a ConfigError thrown by library checks called with an empty `where`.
std::string library_message(const ConfigError& e) {
  std::string m = e.what();
  if (m.rfind(": ", 0) == 0) m.erase(0, 2);
  return m;
}

Vec3 read_vec3(const TomlTable& t, const char* key) {
  const std::vector<double> v = t.numbers(key, 3);
  return Vec3(v[0], v[1], v[2]);
}

// One row of robot.links: DH numbers and the body's mass, centre of mass and inertia tensor
// about the centre of mass, [Ixx, Ixy, Ixz, Iyy, Iyz, Izz] in the axes of DH frame i (the order
// of Φ1 in serial_chain.h).
DhRow read_dh_row(const TomlTable& t) {
  t.allow({"joint", "a", "alpha", "d", "theta_offset", "mass", "com", "inertia"});
  if (t.find("joint")) {
    const std::string kind = t.string("joint");
    if (kind != "revolute")
      t.fail("joint", "only revolute joints are supported, got \"" + kind + "\"");
  }
  DhRow r;
  r.a = t.number("a");
  r.alpha = t.number("alpha");
  r.d = t.number("d");
  t.number("theta_offset", r.theta_offset);
  // A massless or physically inconsistent body is accepted (published tables hold them); the
  // chain lists the warnings (SerialChain::warnings) and M(θ) is checked where θ is known.
  r.link.mass = t.number("mass");
  if (r.link.mass < 0.0)
    t.fail("mass", "must not be negative (0 is a massless link), got " + format_number(r.link.mass));
  if (r.link.mass > 0.0 && !range_problem(limits::kLinkMass, r.link.mass).empty())
    t.fail("mass", range_problem(limits::kLinkMass, r.link.mass));
  r.link.com = read_vec3(t, "com");
  const std::vector<double> I = t.numbers("inertia", 6);
  r.link.inertia << I[0], I[1], I[2], I[1], I[3], I[4], I[2], I[4], I[5];
  try {
    check_link_inertia(r.link, "");
  } catch (const ConfigError& e) {
    t.fail("inertia", library_message(e));
  }
  return r;
}

void read_dh(const TomlTable& t, RobotSpec& out) {
  t.allow({"type", "name", "convention", "gravity", "links"});
  DhTable& dh = out.dh;
  dh.name = t.find("name") ? t.string("name") : "dh";
  const std::string convention = t.string("convention");
  if (convention == "standard")
    dh.convention = DhConvention::kStandard;
  else if (convention == "modified")
    dh.convention = DhConvention::kModified;
  else
    t.fail("convention", "expected \"standard\" or \"modified\", got \"" + convention + "\"");
  dh.gravity = read_vec3(t, "gravity");
  const std::string field = t.field("links");
  const toml::array& rows = t.reader().array(t.need("links"), field);
  if (rows.size() < 2 || rows.size() > static_cast<size_t>(kMaxDof))
    t.fail("links", "expected 2 to " + std::to_string(kMaxDof) + " links ([[robot.links]] "
                    "tables), got " + std::to_string(rows.size()));
  dh.rows.clear();
  for (size_t i = 0; i < rows.size(); ++i) {
    const toml::node& row = *rows.get(i);
    const std::string name = field + "[" + std::to_string(i + 1) + "]";
    if (!row.is_table())
      t.reader().fail(toml_line(row), name, std::string("expected a table of DH numbers and "
                                                      "inertias, got ") + toml_type_name(row));
    dh.rows.push_back(read_dh_row(TomlTable(t.reader(), *row.as_table(), name)));
  }
}

// Every surface is one scalar constraint (m = 1).
constexpr int kSurfaceConstraints = 1;

// robot.type = "builtin": a named DH table of builtin_robots.h.
void read_builtin(const TomlTable& t, RobotSpec& out) {
  t.allow({"type", "name", "gravity"});
  out.name = t.string("name");
  try {
    out.dh = builtin_robot_table(out.name);
  } catch (const ConfigError&) {
    t.fail("name", "unknown built-in robot \"" + out.name + "\" (known: " +
                       join_names(builtin_robot_names()) + ")");
  }
  if (t.find("gravity")) out.dh.gravity = read_vec3(t, "gravity");
  out.chain = describe_dh(out.dh);
}

// robot.type = "urdf": a chain from a URDF file, relative to the scenario file.
void read_urdf(const TomlTable& t, const std::string& source, RobotSpec& out) {
  t.allow({"type", "file", "gravity"});
  const std::string file = t.string("file");
  std::filesystem::path path(file);
  // Relative to the folder of the scenario file (built-in scenarios: the working directory).
  if (path.is_relative() && source.rfind("builtin:", 0) != 0)
    path = std::filesystem::path(source).parent_path() / path;
  out.urdf_path = path.lexically_normal().string();
  try {
    out.chain = load_urdf_file(out.urdf_path);
  } catch (const ConfigError& e) {
    t.fail("file", e.what());
  }
  if (t.find("gravity")) out.chain.gravity = read_vec3(t, "gravity");
}

// constraint.theta1: the 1-based indices of the r = n − m independent joints.
Partition read_partition(const TomlTable& t, int n) {
  const toml::array& a = t.reader().array(t.need("theta1"), t.field("theta1"));
  Partition P;
  std::vector<bool> used(static_cast<size_t>(n), false);
  for (const toml::node& e : a) {
    const auto* k = e.as_integer();
    if (!k) t.fail("theta1", std::string("expected 1-based joint indices, got ") + toml_type_name(e));
    const long j = static_cast<long>(k->get());
    if (j < 1 || j > n)
      t.fail("theta1",
             "joint index " + std::to_string(j) + " out of range 1.." + std::to_string(n));
    if (used[static_cast<size_t>(j - 1)])
      t.fail("theta1", "joint index " + std::to_string(j) + " is listed twice");
    used[static_cast<size_t>(j - 1)] = true;
    P.independent.push_back(static_cast<int>(j - 1));
  }
  const int r = n - kSurfaceConstraints;
  if (static_cast<int>(P.independent.size()) != r)
    t.fail("theta1", "expected " + std::to_string(r) + " independent joint(s) (n = " +
                         std::to_string(n) + " joints, m = " + std::to_string(kSurfaceConstraints) +
                         " constraint), got " + std::to_string(P.independent.size()));
  for (int j = 0; j < n; ++j)
    if (!used[static_cast<size_t>(j)]) P.dependent.push_back(j);
  return P;
}

}  // namespace

void read_robot(const TomlTable& t, const std::string& source, RobotSpec& out) {
  out.type = t.string("type");
  if (out.type == "planar2") return read_planar2(t, out);
  if (out.type == "builtin") {
    read_builtin(t, out);
  } else if (out.type == "dh") {
    read_dh(t, out);
    out.chain = describe_dh(out.dh);
  } else if (out.type == "urdf") {
    read_urdf(t, source, out);
  } else {
    t.fail("type", "unknown robot type \"" + out.type + "\" (known: planar2, builtin, dh, urdf)");
  }
  try {
    SerialChain check(out.chain);
  } catch (const ConfigError& e) {
    t.fail(out.type == "dh" ? "links" : "type", e.what());
  }
}

void read_constraint(const TomlTable& t, const RobotSpec& robot, int n, int task_dim,
                     ConstraintSpec& out) {
  out.type = t.string("type");
  const bool planar = out.type == "line" || out.type == "circle";
  const bool spatial = out.type == "plane" || out.type == "sphere";
  if (!planar && !spatial)
    t.fail("type", "unknown constraint type \"" + out.type +
                       "\" (known: line, circle, plane, sphere)");
  if (planar && task_dim != 2)
    t.fail("type", "a " + out.type + " needs a planar robot (every joint axis along the base z "
                   "axis); this robot is spatial: use plane or sphere");
  if (spatial && task_dim != 3)
    t.fail("type", "a " + out.type + " needs a spatial robot; this robot is planar (every joint "
                   "axis along the base z axis): use line or circle");
  if (out.type == "line") {
    t.allow({"type", "point", "normal", "theta1", "tool"});
    const std::vector<double> p = t.numbers("point", 2), nv = t.numbers("normal", 2);
    out.point = Eigen::Vector2d(p[0], p[1]);
    out.normal = Eigen::Vector2d(nv[0], nv[1]);
    if (!(out.normal.norm() > 1e-12)) t.fail("normal", "the normal must be non-zero");
  } else if (out.type == "circle") {
    t.allow({"type", "centre", "radius", "theta1", "tool"});
    const std::vector<double> c = t.numbers("centre", 2);
    out.centre = Eigen::Vector2d(c[0], c[1]);
    out.radius = t.positive("radius");
  } else if (out.type == "plane") {
    t.allow({"type", "point", "normal", "theta1", "tool"});
    out.point3 = read_vec3(t, "point");
    out.normal3 = read_vec3(t, "normal");
    if (!(out.normal3.norm() > 1e-12)) t.fail("normal", "the normal must be non-zero");
  } else {
    t.allow({"type", "centre", "radius", "theta1", "tool"});
    out.centre3 = read_vec3(t, "centre");
    out.radius = t.positive("radius");
  }
  if (t.find("tool")) {
    if (!robot.is_chain())
      t.fail("tool", "only chain robots (builtin, dh, urdf) take a tool point; planar2's "
                     "end-effector point is the tip of link 2");
    out.tool = read_vec3(t, "tool");
  }

  if (t.find("theta1")) out.partition = read_partition(t, n);
}

}  // namespace hinfcon::detail
