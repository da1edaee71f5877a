// [actuator] and [controller] of a scenario file.
#include "section_readers.h"

#include <cmath>

#include "hinfcon/common/error.h"

namespace hinfcon::detail {
namespace {

// A [lower, upper] pair with lower < upper.
Eigen::Vector2d read_interval(const TomlTable& t, const char* key, const Eigen::Vector2d& fallback) {
  if (!t.find(key)) return fallback;
  const Eigen::VectorXd v = t.vector(key, 2);
  if (!(v[0] < v[1])) t.fail(key, "expected [lower, upper] with lower < upper, got " + format_vector(v));
  return {v[0], v[1]};
}

void check_inside(const TomlTable& t, const char* key, double x, const Eigen::Vector2d& box,
                  const char* box_key) {
  if (!(box[0] <= x && x <= box[1]))
    t.fail(t.find(key) ? key : box_key, "initial estimate " + format_number(x) + " lies outside " +
                                            t.field(box_key) + " = [" + format_number(box[0]) + ", " +
                                            format_number(box[1]) + "]");
}

// b_l < 0 < b_r for every joint; `what` names them in the message ("breakpoint", "gap").
void check_sides(const TomlTable& t, const std::vector<double>& b_r, const std::vector<double>& b_l,
                 const std::string& what) {
  for (size_t i = 0; i < b_r.size(); ++i) {
    const std::string joint = " (joint " + std::to_string(i + 1) + ")";
    if (!(b_r[i] > 0.0))
      t.fail("b_r", "the right " + what + " must be positive (b_l < 0 < b_r), got " +
                        format_number(b_r[i]) + joint);
    if (!(b_l[i] < 0.0))
      t.fail("b_l", "the left " + what + " must be negative (b_l < 0 < b_r), got " +
                        format_number(b_l[i]) + joint);
  }
}

std::string component_suffix(int k) { return " (component " + std::to_string(k + 1) + ")"; }

// [actuator.deadzone], (47).
DeadzoneSpec read_deadzone(const TomlTable& dz, size_t nn) {
  dz.allow({"m_r", "b_r", "m_l", "b_l"});
  DeadzoneSpec d;
  d.m_r = dz.positives("m_r", nn, "slopes");
  d.b_r = dz.numbers("b_r", nn);
  d.m_l = dz.positives("m_l", nn, "slopes");
  d.b_l = dz.numbers("b_l", nn);
  check_sides(dz, d.b_r, d.b_l, "breakpoint");
  return d;
}

// [actuator.backlash], (51).
BacklashSpec read_backlash(const TomlTable& bl, size_t nn) {
  bl.allow({"m", "b_r", "b_l"});
  BacklashSpec b;
  b.m = bl.positives("m", nn, "slopes");
  b.b_r = bl.numbers("b_r", nn);
  b.b_l = bl.numbers("b_l", nn);
  check_sides(bl, b.b_r, b.b_l, "gap");
  return b;
}

// The gains and attenuation levels: Λ, κ, α, K, K_R, the γ's, Γ1, Γ2 and e0.
void read_gains(const TomlTable& t, int n, int gamma2_size, int p, ControllerSpec& out) {
  t.positive("Lambda", out.Lambda);
  t.positive("kappa", out.kappa);
  t.positive("alpha", out.alpha);
  out.K = t.gain("K", n);
  out.K_R = t.gain("K_R", n);
  const std::vector<double> g1 = t.positives("gamma_hinf1", 3, "attenuation levels");
  const std::vector<double> g2 = t.positives("gamma_hinf2", 2, "attenuation levels");
  out.gamma_hinf1 = Eigen::Map<const Eigen::VectorXd>(g1.data(), 3);
  out.gamma_hinf2 = Eigen::Map<const Eigen::VectorXd>(g2.data(), 2);
  out.Gamma1 = t.gain("Gamma1", p);
  out.Gamma2 = t.gain("Gamma2", gamma2_size);
  t.positive("e0", out.e0);
}

// The box of Φ̂1: phi1_box (absolute) or phi1_box_scale (default [0.25, 4]) times Φ1, widened by
// phi1_box_margin.
void read_phi1_box(const TomlTable& t, const Eigen::VectorXd& phi1, ControllerSpec& out) {
  if (t.find("phi1_box_scale") && t.find("phi1_box"))
    t.fail("phi1_box", "give either phi1_box_scale or phi1_box, not both");
  if (t.find("phi1_box_margin") && t.find("phi1_box"))
    t.fail("phi1_box_margin", "a margin widens phi1_box_scale only; phi1_box is absolute");
  out.phi1_box_relative = !t.find("phi1_box");
  if (t.find("phi1_box")) {
    const TomlTable box = t.table("phi1_box");
    box.allow({"lower", "upper"});
    out.phi1_box.lower = box.vector("lower", static_cast<size_t>(phi1.size()));
    out.phi1_box.upper = box.vector("upper", static_cast<size_t>(phi1.size()));
    return;
  }
  // Component k spans s0 Φ1_k .. s1 Φ1_k (in increasing order, so a negative entry such as a
  // chain's m c_x works too), widened by the absolute margin on both sides: a chain has entries
  // that are zero (products of inertia, off-axis moments), whose box would be empty otherwise.
  const Eigen::Vector2d s = read_interval(t, "phi1_box_scale", {0.25, 4.0});
  double margin = 0.0;
  if (t.find("phi1_box_margin")) {
    margin = t.number("phi1_box_margin");
    if (!(margin >= 0.0))
      t.fail("phi1_box_margin", "must be non-negative, got " + format_number(margin));
  }
  out.phi1_box_scale = s;
  out.phi1_box_margin = margin;
  out.phi1_box.lower = (s[0] * phi1).cwiseMin(s[1] * phi1).array() - margin;
  out.phi1_box.upper = (s[0] * phi1).cwiseMax(s[1] * phi1).array() + margin;
}

// Φ̂1(0) and its box; defaults 0.5 Φ1 and [0.25, 4] Φ1 as in scenarios/planar2-wall.md.
void read_phi1_estimate(const TomlTable& t, const Eigen::VectorXd& phi1, ControllerSpec& out) {
  const int p = static_cast<int>(phi1.size());
  if (t.find("phi1_hat0_scale") && t.find("phi1_hat0"))
    t.fail("phi1_hat0", "give either phi1_hat0_scale or phi1_hat0, not both");
  double scale = 0.5;
  t.number("phi1_hat0_scale", scale);
  out.phi1_hat0 = t.find("phi1_hat0") ? t.vector("phi1_hat0", static_cast<size_t>(p))
                                      : Eigen::VectorXd(scale * phi1);
  const char* box_key = t.find("phi1_box") ? "phi1_box" : "phi1_box_scale";
  read_phi1_box(t, phi1, out);
  for (int k = 0; k < p; ++k) {
    const double lo = out.phi1_box.lower[k], hi = out.phi1_box.upper[k];
    if (!std::isfinite(lo) || !std::isfinite(hi))
      t.fail(box_key, "the box [" + format_number(lo) + ", " + format_number(hi) + "]" +
                          component_suffix(k) + " overflows a double");
    if (!(lo < hi))
      t.fail(box_key,
             "the box needs lower < upper, got [" + format_number(lo) + ", " + format_number(hi) + "]" + component_suffix(k) +
                 (t.find("phi1_box") ? ""
                                     : "; Phi1 has a zero entry there: set controller."
                                       "phi1_box_margin > 0"));
  }
  const char* hat_key = t.find("phi1_hat0")         ? "phi1_hat0"
                        : t.find("phi1_hat0_scale") ? "phi1_hat0_scale"
                                                    : box_key;
  for (int k = 0; k < p; ++k) {
    const double lo = out.phi1_box.lower[k], hi = out.phi1_box.upper[k], x = out.phi1_hat0[k];
    if (!(lo <= x && x <= hi))
      t.fail(hat_key, "Phi1_hat(0) = " + format_number(x) + " lies outside the box [" + format_number(lo) + ", " +
                          format_number(hi) + "]" + component_suffix(k));
  }
}

// The actuator estimates: slope and m·b estimates in their boxes, or Φ̂2(0) itself.
void read_phi2_estimate(const TomlTable& t, int n, ControllerSpec& out) {
  t.number("slope_hat0", out.slope_hat0);
  t.number("mb_hat0", out.mb_hat0);
  out.slope_box = read_interval(t, "slope_box", out.slope_box);
  // (65): the slope estimates stay positive, the smooth inverses (54) divide by them.
  if (!(out.slope_box[0] > 0.0))
    t.fail("slope_box",
           "slope estimates must stay positive, got lower bound " + format_number(out.slope_box[0]));
  out.mb_r_box = read_interval(t, "mb_r_box", out.mb_r_box);
  out.mb_l_box = read_interval(t, "mb_l_box", out.mb_l_box);
  check_inside(t, "slope_hat0", out.slope_hat0, out.slope_box, "slope_box");
  check_inside(t, "mb_hat0", out.mb_hat0, out.mb_r_box, "mb_r_box");
  check_inside(t, "mb_hat0", out.mb_hat0, out.mb_l_box, "mb_l_box");

  // Φ̂2(0) in regressor coordinates, e.g. from `hinfcon fit … --toml-fragment`: 4 per joint for
  // the dead-zone (56) or 3 per joint for the backlash (61); overrides slope_hat0 / mb_hat0.
  if (const toml::node* node = t.find("phi2_hat0")) {
    const size_t len = node->is_array() ? node->as_array()->size() : 0;
    const size_t dz = 4 * static_cast<size_t>(n), bl = 3 * static_cast<size_t>(n);
    if (len != dz && len != bl)
      t.fail("phi2_hat0", "expected " + std::to_string(dz) + " (dead-zone) or " +
                              std::to_string(bl) + " (backlash) values, got " +
                              std::to_string(len));
    out.phi2_hat0 = t.vector("phi2_hat0", len);
  }
}

// The coordinates and the projection of Φ̂1, and the scaling of Γ1 (scenario.h).
void read_phi1_law(const TomlTable& t, int n, const Eigen::VectorXd& phi1, ControllerSpec& out) {
  if (t.find("parameters")) {
    const std::string v = t.string("parameters");
    if (v == "full") out.parameters = Phi1Coordinates::kFull;
    else if (v == "base") out.parameters = Phi1Coordinates::kBase;
    else t.fail("parameters", "expected \"full\" or \"base\", got \"" + v + "\"");
  }
  if (t.find("phi1_projection")) {
    const std::string v = t.string("phi1_projection");
    if (v == "box") out.phi1_projection = Phi1Projection::kBox;
    else if (v == "consistent") out.phi1_projection = Phi1Projection::kConsistent;
    else t.fail("phi1_projection", "expected \"box\" or \"consistent\", got \"" + v + "\"");
  }
  if (out.phi1_projection == Phi1Projection::kConsistent) {
    // The pseudo-inertias are those of a chain's ten parameters per link; base parameters are
    // combinations of several links' and have no pseudo-inertia.
    if (phi1.size() != 10 * n)
      t.fail("phi1_projection", "\"consistent\" needs a serial chain's parameters (10 per link, " +
                                    std::to_string(10 * n) + "), this robot has " +
                                    std::to_string(phi1.size()));
    if (out.parameters != Phi1Coordinates::kFull)
      t.fail("phi1_projection",
             "\"consistent\" acts on the links' own parameters: set controller.parameters = "
             "\"full\"");
  }
  if (t.find("consistency_layer")) {
    if (out.phi1_projection != Phi1Projection::kConsistent)
      t.fail("consistency_layer", "only with phi1_projection = \"consistent\"");
    out.consistency_layer = t.number("consistency_layer");
    if (!(out.consistency_layer > 0.0 && out.consistency_layer < 1.0))
      t.fail("consistency_layer", "must lie in (0, 1) (a fraction of the smallest pseudo-inertia "
                                  "eigenvalue of Phi1_hat(0)), got " +
                                      format_number(out.consistency_layer));
  }
  if (t.find("Gamma1_scaling")) {
    const std::string v = t.string("Gamma1_scaling");
    if (v == "none") out.Gamma1_nominal_scaling = false;
    else if (v == "nominal") out.Gamma1_nominal_scaling = true;
    else t.fail("Gamma1_scaling", "expected \"none\" or \"nominal\", got \"" + v + "\"");
  }
  if (t.find("Gamma1_floor")) {
    if (!out.Gamma1_nominal_scaling) t.fail("Gamma1_floor", "only with Gamma1_scaling = \"nominal\"");
    out.Gamma1_floor = t.number("Gamma1_floor");
    if (!(out.Gamma1_floor > 0.0 && out.Gamma1_floor <= 1.0))
      t.fail("Gamma1_floor", "must lie in (0, 1], got " + format_number(out.Gamma1_floor));
  }
}

// The gains of the computed-torque baseline.
void read_computed_torque(const TomlTable& t, ControllerSpec& out) {
  t.positive("ct_kp", out.ct_kp);
  t.positive("ct_kd", out.ct_kd);
  if (t.find("ct_kf")) {
    out.ct_kf = t.number("ct_kf");
    if (!(out.ct_kf >= 0.0)) t.fail("ct_kf", "must be non-negative, got " + format_number(out.ct_kf));
  }
}

}  // namespace

void read_actuator(const TomlTable& t, int n, ActuatorSpec& out) {
  t.allow({"deadzone", "backlash"});
  const size_t nn = static_cast<size_t>(n);
  if (const auto dz = t.optional_table("deadzone")) out.deadzone = read_deadzone(*dz, nn);
  if (const auto bl = t.optional_table("backlash")) out.backlash = read_backlash(*bl, nn);
}

void read_controller(const TomlTable& t, int n, int gamma2_size, const Eigen::VectorXd& phi1,
                     ControllerSpec& out) {
  t.allow({"Lambda",          "kappa",       "alpha",          "K",        "K_R",
           "gamma_hinf1",     "gamma_hinf2", "Gamma1",         "Gamma2",   "e0",
           "phi1_hat0_scale", "phi1_hat0",   "phi1_box_scale", "phi1_box", "slope_hat0",
           "mb_hat0",         "slope_box",   "mb_r_box",       "mb_l_box", "ct_kp",
           "ct_kd",           "ct_kf",       "phi2_hat0",      "phi1_box_margin",
           "parameters",      "phi1_projection", "consistency_layer", "Gamma1_scaling",
           "Gamma1_floor"});
  read_gains(t, n, gamma2_size, static_cast<int>(phi1.size()), out);
  read_phi1_estimate(t, phi1, out);
  read_phi1_law(t, n, phi1, out);
  read_phi2_estimate(t, n, out);
  read_computed_torque(t, out);
}

}  // namespace hinfcon::detail
