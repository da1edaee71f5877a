// Theorems 2, 3 and 4: the residual regions of the adaptive-inverse law (Section V) and of the
// two adaptive H-infinity laws (Sections VI, VII) on the dead-zone plant, as functions of the
// design settings the theorems name. A slope test cannot refute an upper bound with an unknown
// constant (issue 16): each point is judged by the residual inequality itself, integrated over a
// stationary tail (sweep.h), and the measured exponents are a description beside those the
// inequality implies.
#include "sweep.h"

namespace hinfcon::cli::reproduce {

namespace {

void set_K(toml::table& t, double v) { set_value(t, "controller", "K", v); }
void set_K_R(toml::table& t, double v) { set_value(t, "controller", "K_R", v); }
void set_hinf1_gamma1(toml::table& t, double v) { set_component(t, "controller", "gamma_hinf1", 0, v); }
void set_hinf1_gamma2(toml::table& t, double v) { set_component(t, "controller", "gamma_hinf1", 1, v); }
void set_hinf1_gamma3(toml::table& t, double v) { set_component(t, "controller", "gamma_hinf1", 2, v); }
void set_hinf2_gamma2(toml::table& t, double v) { set_component(t, "controller", "gamma_hinf2", 1, v); }

// A scalar K (or K_R) = k I: λ_min = k.
Sweep gain_sweep(const std::string& id, const std::string& symbol, bool quick,
                 void (*apply)(toml::table&, double), const std::string& reference,
                 const std::string& inequality) {
  Sweep s;
  s.id = id;
  s.axis = "λ_{min}(" + symbol + ") (N m s/rad)";
  s.x_name = "lambda_min(" + id + ")";
  s.claim = "residual region at every lambda_min(" + id + "): the integrated " + inequality +
            " on a stationary tail";
  s.reference = reference;
  s.values = quick ? std::vector<double>{10, 20, 40, 80}
                   : std::vector<double>{2.5, 5, 10, 20, 40, 80, 160, 320};
  s.stated = -1.0;
  s.apply = apply;
  return s;
}

// A γ swept (x = γ itself).
Sweep gamma_sweep(const std::string& id, const std::string& symbol, const std::string& channel,
                  std::vector<double> values, void (*apply)(toml::table&, double),
                  const std::string& reference, const std::string& inequality) {
  Sweep s;
  s.id = id;
  s.axis = symbol + " (" + channel + " channel)";
  s.x_name = id;
  s.claim = "residual region at every " + id + " (" + channel + " channel): the integrated " +
            inequality + " on a stationary tail";
  s.reference = reference;
  s.values = std::move(values);
  s.apply = apply;
  return s;
}

// What (94) (and its Section VII analogue) implies for a γ that weighs d: ½λ(R̃)‖σ‖² ≤ γ²‖d‖²
// with R̃ ⪰ K_R + I/(2γ²), and (1+α)‖μ‖² ≤ γ²‖d‖².
void d_weight(Sweep& s, const std::string& inequality) {
  s.implied_sigma = 1.0;
  s.implied_mu = 1.0;
  s.implied_note = "From " + inequality + " the region is ||sigma|| <= gamma ||d|| sqrt(2/lambda_min(K_R "
                   "+ I/(2 gamma^2) + ...)) and ||mu|| <= gamma ||d||/sqrt(1+alpha): exponent 1 "
                   "where K_R dominates I/(2 gamma^2) (gamma > 0.16 for K_R = 20 I), 2 for sigma "
                   "below.";
}

// γ1, γ2 of (94) weigh f~ and Phi1~, which (94) does not contain: they enter only the quadratic
// form, which they shrink as they grow, bounded below by K_R.
void quadratic_weight(Sweep& s, const std::string& term) {
  s.stated = 2.0;
  s.implied_note = "In (94) " + s.id + " enters only the quadratic form (" + term + "), which "
                   "falls as " + s.id + " grows but stays above K_R: the region grows with " +
                   s.id + " towards the K_R bound, not as a power; the stated " + s.id +
                   "^2 does not follow from (94).";
}

// K_R of the H∞ laws: (94) and its Section VII analogue bound ‖σ‖ by γ_d‖d‖√(2/λ_min(K_R + …))
// and ‖μ‖ by γ_d‖d‖/√(1+α), independent of K_R.
Sweep kr_sweep(bool quick, const std::string& reference, const std::string& inequality,
               const std::string& gamma_d) {
  Sweep kr = gain_sweep("K_R", "K_R", quick, set_K_R, reference, inequality);
  kr.implied_sigma = -0.5;
  kr.implied_mu = 0.0;
  kr.implied_note = "The " + inequality + " bounds ||sigma|| by " + gamma_d +
                    " ||d|| sqrt(2/lambda_min(K_R + ...)) and ||mu|| by " + gamma_d +
                    " ||d||/sqrt(1+alpha), independent of K_R: the stated lambda_min(K_R)^-1 "
                    "does not follow from it.";
  return kr;
}

}  // namespace

Output run_theorem2(const Context& ctx) {
  SweepSetup st;
  st.experiment = "theorem2";
  st.controller = "adaptive-inverse";
  Sweep k = gain_sweep("K", "K", ctx.quick, set_K, "Theorem 2, (79)", "(79)");
  k.implied_sigma = -1.0;
  k.implied_mu = -0.5;
  k.implied_note = "(79) gives V2' < 0 outside ||sigma|| <= ||d||/lambda and ||mu|| <= "
                   "||d||/sqrt(2(1+alpha) lambda): the mu part of the stated lambda^-1 does not "
                   "follow from (79), which gives lambda^-1/2 (and ||d|| itself depends on K).";
  st.sweeps.push_back(k);
  Output out = run_sweeps(ctx, st);
  out.section.title = "Theorem 2: residual region of the adaptive-inverse law against K";
  out.section.summary =
      "The Section V law (72), (76)-(78) with the smooth dead-zone inverse (53) on the dead-zone "
      "plant, K = k I swept. (79) integrated over the last quarter of a run reads (1+alpha) "
      "int||mu||^2 + (lambda/2) int||sigma||^2 <= V2(t0) - V2(T) + int||d||^2/(2 lambda), lambda "
      "= lambda_min(K), with the measured d. Verdict rule (residual_region_claim): it fails when "
      "the integrated inequality is violated at any point (beyond 1 % quadrature tolerance); it "
      "holds when it holds everywhere and every tail is stationary (|V2(t0) - V2(T)| <= 0.25 of "
      "the d term: the run is in its residual region, not still releasing adaptation energy); "
      "otherwise a transient point is run again over 4x the horizon and, if still transient, the "
      "claim is inconclusive. Theorem 2 states ||(theta~, mu)|| ~ lambda_min(K)^-1; the measured "
      "exponents of sigma and mu are reported beside those (79) implies, as a description.";
  return out;
}

Output run_theorem3(const Context& ctx) {
  SweepSetup st;
  st.experiment = "theorem3";
  st.controller = "hinf1";
  const bool q = ctx.quick;
  const std::string ineq = "(94)";
  // γ1 > 1 keeps (91), γ1² > (1 + α)/2 = 1, on every point.
  Sweep g1 = gamma_sweep("gamma1", "γ_1", "force error",
                         q ? std::vector<double>{1.2, 1.5, 2, 4}
                           : std::vector<double>{1.1, 1.2, 1.5, 2, 3, 4, 6, 8},
                         set_hinf1_gamma1, "Theorem 3, (94)", ineq);
  quadratic_weight(g1, "2(1+alpha)^2/gamma1^2 I");
  Sweep g2 = gamma_sweep("gamma2", "γ_2", "parameter error",
                         q ? std::vector<double>{0.5, 1, 2, 8}
                           : std::vector<double>{0.5, 0.75, 1, 1.5, 2, 4, 8, 16},
                         set_hinf1_gamma2, "Theorem 3, (94)", ineq);
  quadratic_weight(g2, "Omega1'Omega1/gamma2^2");
  Sweep g3 = gamma_sweep("gamma3", "γ_3", "inverse residual d",
                         q ? std::vector<double>{0.25, 0.5, 1, 2}
                           : std::vector<double>{0.125, 0.25, 0.5, 1, 2, 4, 8},
                         set_hinf1_gamma3, "Theorem 3, (94)", ineq);
  d_weight(g3, ineq);
  st.sweeps = {g1, g2, g3, kr_sweep(q, "Theorem 3, (88)-(90), (94)", ineq, "gamma3")};
  Output out = run_sweeps(ctx, st);
  out.section.title = "Theorem 3: residual region of the Section VI adaptive H-infinity law";
  out.section.summary =
      "The Section VI law (92) with R from (89) on the dead-zone plant, one setting swept at a "
      "time around the reference (gamma = (1.5, 2, 1), K_R = 20 I), gamma3 (the d weight, which "
      "Theorem 3 does not name but (94) contains) included. (94) integrated over the last quarter "
      "reads int[-sigma'v - ||sigma||^2/(4 gamma3^2) + (1+alpha)||mu||^2] <= V2(t0) - V2(T) + "
      "gamma3^2 int||d||^2 (-sigma'v = sigma'R^-1 sigma/2 from the recorded v of (92); V2 = V3 + "
      "Phi1~'Gamma1^-1 Phi1~/2). Verdict rule as in theorem2 (residual_region_claim). Theorem 3 "
      "states ||(theta~, mu)|| ~ gamma1^2, gamma2^2, lambda_min(K_R)^-1; the measured exponents "
      "are reported beside those (94) implies, as a description.";
  return out;
}

Output run_theorem4(const Context& ctx) {
  SweepSetup st;
  st.experiment = "theorem4";
  st.controller = "hinf2";
  const bool q = ctx.quick;
  const std::string ineq = "analogue of (94) for (105)";
  Sweep g2 = gamma_sweep("gamma2", "γ_2", "inverse residual d",
                         q ? std::vector<double>{0.25, 0.5, 1, 4}
                           : std::vector<double>{0.125, 0.25, 0.5, 1, 2, 4, 8, 16},
                         set_hinf2_gamma2, "Theorem 4, (103), (105)", ineq);
  d_weight(g2, ineq);
  g2.stated = 2.0;
  st.sweeps = {g2, kr_sweep(q, "Theorem 4, (102)-(105)", ineq, "gamma2")};
  Output out = run_sweeps(ctx, st);
  out.section.title = "Theorem 4: residual region of the Section VII adaptive H-infinity law";
  out.section.summary =
      "The Section VII law (105) with R from (103) on the dead-zone plant, one setting swept at a "
      "time around the reference (gamma = (2, 1), K_R = 20 I). The paper gives no residual "
      "inequality for Section VII; the steps from (93) to (94) with (105) give V2' <= "
      "-sigma'{Omega1'Omega1/gamma1^2 + I/(2 gamma2^2) + K_R}sigma/2 - (1+alpha)||mu||^2 + "
      "gamma2^2||d||^2 (reports/residual.h), integrated over the last quarter with the recorded "
      "v of (105). Verdict rule as in theorem2. Theorem 4 states ||(theta~, mu)|| ~ gamma2^2, "
      "lambda_min(K_R)^-1; the measured exponents are reported beside those the inequality "
      "implies, as a description.";
  return out;
}

}  // namespace hinfcon::cli::reproduce
