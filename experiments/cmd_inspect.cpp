// hinfcon inspect: what a robot model (and a constraint on it) computes at one state, with the
// identities that check it (analysis/include/hinfcon/analysis/inspect/inspect.h).
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "commands.h"
#include "common_options.h"
#include "hinfcon/analysis/inspect/inspect.h"
#include "hinfcon/common/error.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"

namespace hinfcon::cli {

namespace {

struct InspectArgs {
  std::string robot;
  std::string q, qd;  // comma-separated; empty: the defaults below
  std::string format = "text";
  std::uint64_t seed = 1;
};

// "0.1, -0.2,3" → (0.1, −0.2, 3); `n` values unless the text is empty (then `fallback` n times).
Vec parse_state(const std::string& text, const char* option, int n, double fallback) {
  if (text.empty()) return Vec::Constant(n, fallback);
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (used == 0 || used != item.size())
      throw ConfigError(std::string(option) + ": expected comma-separated numbers, got \"" +
                        item + "\"");
    v.push_back(x);
  }
  Vec out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t k = 0; k < v.size(); ++k) out[static_cast<Eigen::Index>(k)] = v[k];
  return out;
}

void run_inspect(const InspectArgs& a) {
  if (a.format != "text" && a.format != "json")
    throw ConfigError("--format: expected text or json, got \"" + a.format + "\"");
  const RobotFile f = load_robot_file(a.robot);
  const std::shared_ptr<const RobotModel> robot = build_robot(f.robot);
  std::shared_ptr<const Constraint> constraint;
  if (f.constraint) constraint = build_constraint(*f.constraint, robot);
  const int n = robot->dof();
  const Vec q = parse_state(a.q, "--q", n, 0.3);
  const Vec qd = parse_state(a.qd, "--qd", n, 0.5);
  inspect::InspectOptions o;
  o.seed = a.seed;
  const inspect::InspectReport r = inspect::inspect(*robot, constraint.get(), q, qd, o);
  // After the checks, so that a refusal (M(q) not positive definite) stays one line on stderr.
  print_robot_warnings(*robot);
  const std::string out = a.format == "json" ? inspect::inspect_json(r) : inspect::inspect_text(r);
  std::fwrite(out.data(), 1, out.size(), stdout);
}

}  // namespace

void register_inspect(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "Show what a robot model computes at one state, with the identities that check it: M(q) "
      "and its eigenvalues, C(q, qd), G(q), the regressor Omega1 of (8) with the check Omega1' "
      "Phi1 = M a + C b + G at random a, b, the skew symmetry of M_dot - 2C, the base "
      "parameters, and with a [constraint] its Psi, J, the best partition, J2's singular values "
      "and L of (15). The file needs only [robot] (and optionally [constraint]); a scenario file "
      "or a built-in scenario name works too. Output on stdout. A massless or physically "
      "inconsistent link (published tables hold them) is a warning, one line each on stderr and "
      "in the output; the robot is refused only if M(q) is not positive definite at --q.");
  cmd->add_option("--robot", args->robot,
                  "A TOML file with [robot] (type planar2, builtin, dh or urdf, as in a scenario) "
                  "and optionally [constraint], or a built-in scenario name")
      ->required();
  cmd->add_option("--q", args->q,
                  "Joint angles (rad), comma-separated, one per joint (default 0.3 each: a "
                  "generic configuration)");
  cmd->add_option("--qd", args->qd,
                  "Joint velocities (rad/s), comma-separated (default 0.5 each, so that C and "
                  "the skew check are not trivially zero)");
  cmd->add_option("--format", args->format, "text or json")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of the random a, b of the regressor check")
      ->capture_default_str();
  cmd->callback([args]() { run_inspect(*args); });
}

}  // namespace hinfcon::cli
