// Theorems 2, 3 and 4: the residual regions of the adaptive-inverse law (Section V) and of the
// two adaptive H-infinity laws (Sections VI, VII) on the dead-zone plant, as functions of the
// design settings the theorems name. Each claim "‖(θ̃ᵀ, μᵀ)‖ ~ x^p" is read as an upper bound
// r ≤ c x^p and tested on the log–log slope of the measured residual (sweep.h).
#include "sweep.h"

namespace hinfcon::cli::reproduce {

namespace {

double identity(double v) { return v; }
double square(double v) { return v * v; }

void set_K(toml::table& t, double v) { set_value(t, "controller", "K", v); }
void set_K_R(toml::table& t, double v) { set_value(t, "controller", "K_R", v); }
void set_hinf1_gamma1(toml::table& t, double v) { set_component(t, "controller", "gamma_hinf1", 0, v); }
void set_hinf1_gamma2(toml::table& t, double v) { set_component(t, "controller", "gamma_hinf1", 1, v); }
void set_hinf2_gamma2(toml::table& t, double v) { set_component(t, "controller", "gamma_hinf2", 1, v); }

// A scalar K (or K_R) = k I: λ_min = k.
Sweep gain_sweep(const std::string& id, const std::string& symbol, bool quick,
                 void (*apply)(toml::table&, double), const std::string& reference) {
  Sweep s;
  s.id = id;
  s.axis = "λ_{min}(" + symbol + ") (N m s/rad)";
  s.x_name = "lambda_min(" + id + ")";
  s.claimed = -1.0;
  s.claim = "residual region ~ lambda_min(" + id + ")^-1";
  s.reference = reference;
  s.values = quick ? std::vector<double>{10, 20, 40, 80}
                   : std::vector<double>{2.5, 5, 10, 20, 40, 80, 160, 320};
  s.x_of = identity;
  s.apply = apply;
  return s;
}

// γ swept: the claim is r ~ γ², so the slope against γ² must not exceed 1.
Sweep gamma_sweep(const std::string& id, const std::string& symbol, const std::string& channel,
                  std::vector<double> values, void (*apply)(toml::table&, double),
                  const std::string& reference) {
  Sweep s;
  s.id = id;
  s.axis = symbol + "^2 (" + channel + " channel)";
  s.x_name = id + "^2";
  s.claimed = 1.0;
  s.claim = "residual region ~ " + id + "^2 (" + channel + " channel)";
  s.reference = reference;
  s.values = std::move(values);
  s.x_of = square;
  s.apply = apply;
  return s;
}

}  // namespace

Output run_theorem2(const Context& ctx) {
  SweepSetup st;
  st.experiment = "theorem2";
  st.controller = "adaptive-inverse";
  st.sweeps.push_back(gain_sweep("K", "K", ctx.quick, set_K, "Theorem 2, (79)"));
  Output out = run_sweeps(ctx, st);
  out.section.title = "Theorem 2: residual region of the adaptive-inverse law against K";
  out.section.summary =
      "The Section V law (72), (76)-(78) with the smooth dead-zone inverse (53) on the dead-zone "
      "plant, K = k I swept. By (79) the residual terms d of the inverse keep sigma in a region of "
      "size ||d|| / lambda_min(K), and Theorem 2 claims ||(theta~, mu)|| ~ lambda_min(K)^-1. "
      "Verdict rule: the log-log slope of the measured residual (RMS over the last quarter) "
      "against lambda_min(K) is at most -1 within two standard errors of the fit.";
  return out;
}

Output run_theorem3(const Context& ctx) {
  SweepSetup st;
  st.experiment = "theorem3";
  st.controller = "hinf1";
  const bool q = ctx.quick;
  // γ1 > 1 keeps (91), γ1² > (1 + α)/2 = 1, on every point.
  st.sweeps.push_back(gamma_sweep("gamma1", "γ_1", "force error",
                                  q ? std::vector<double>{1.2, 1.5, 2, 4}
                                    : std::vector<double>{1.1, 1.2, 1.5, 2, 3, 4, 6, 8},
                                  set_hinf1_gamma1, "Theorem 3, (89), (96)"));
  st.sweeps.push_back(gamma_sweep("gamma2", "γ_2", "parameter error",
                                  q ? std::vector<double>{0.5, 1, 2, 8}
                                    : std::vector<double>{0.5, 0.75, 1, 1.5, 2, 4, 8, 16},
                                  set_hinf1_gamma2, "Theorem 3, (89), (96)"));
  st.sweeps.push_back(gain_sweep("K_R", "K_R", q, set_K_R, "Theorem 3, (88)-(90)"));
  Output out = run_sweeps(ctx, st);
  out.section.title = "Theorem 3: residual region of the Section VI adaptive H-infinity law";
  out.section.summary =
      "The Section VI law (92) with R from (89) on the dead-zone plant, one setting swept at a "
      "time around the reference (gamma = (1.5, 2, 1), K_R = 20 I). Theorem 3 claims "
      "||(theta~, mu)|| ~ gamma1^2, gamma2^2, lambda_min(K_R)^-1. Verdict rule: the log-log slope "
      "against gamma_i^2 is at most +1, and against lambda_min(K_R) at most -1, within two "
      "standard errors.";
  return out;
}

Output run_theorem4(const Context& ctx) {
  SweepSetup st;
  st.experiment = "theorem4";
  st.controller = "hinf2";
  const bool q = ctx.quick;
  st.sweeps.push_back(gamma_sweep("gamma2", "γ_2", "inverse residual d",
                                  q ? std::vector<double>{0.25, 0.5, 1, 4}
                                    : std::vector<double>{0.125, 0.25, 0.5, 1, 2, 4, 8, 16},
                                  set_hinf2_gamma2, "Theorem 4, (103), (107)"));
  st.sweeps.push_back(gain_sweep("K_R", "K_R", q, set_K_R, "Theorem 4, (102)-(104)"));
  Output out = run_sweeps(ctx, st);
  out.section.title = "Theorem 4: residual region of the Section VII adaptive H-infinity law";
  out.section.summary =
      "The Section VII law (105) with R from (103) on the dead-zone plant, one setting swept at a "
      "time around the reference (gamma = (2, 1), K_R = 20 I). Theorem 4 claims "
      "||(theta~, mu)|| ~ gamma2^2, lambda_min(K_R)^-1. Verdict rule: the log-log slope against "
      "gamma2^2 is at most +1, and against lambda_min(K_R) at most -1, within two standard "
      "errors.";
  return out;
}

}  // namespace hinfcon::cli::reproduce
