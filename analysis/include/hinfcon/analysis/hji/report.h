#pragma once
// Report of the HJI check (hji_check.h): DIR/hji.json, a one-screen summary, and the heat map of
// the closed-form residual over a 2-D slice (svg and png through analysis/figure.h).
#include <optional>
#include <string>

#include "hinfcon/analysis/hji/hji_check.h"

namespace hinfcon::hji {

struct HjiReport {
  std::string command, scenario, scenario_source, scenario_hash, controller, law;
  int section = 7;
  double tol = 1e-9;
  Box box;  // its layout names the coordinates in every message
  Condition91 c91;
  std::optional<RunSamples> run;
  double run_horizon = 0.0;
  SampleSummary samples;
  std::optional<CertifySummary> certified;
  CertifyOptions certify_options;
  Slice slice;
  std::string verdict;                 // "pass" | "fail" | "inconclusive" | "invalid"
  std::vector<std::string> failures;   // one line each, naming the check and the state
  // Why the evidence proves nothing (no state checked, non-finite residuals); not empty exactly
  // when the verdict is "invalid", which no failure or proof outranks.
  std::vector<std::string> invalid;
};

// Fills verdict, failures and invalid from the parts.
void decide(HjiReport& r);
std::string hji_json(const HjiReport& r);
std::string hji_summary(const HjiReport& r);
// "t=…, theta1=…, …" for messages, in the layout's names (the planar arm's by default).
std::string describe_state(const Layout& layout, const Eigen::VectorXd& s);
std::string describe_state(const Eigen::VectorXd& s);
// The heat map; path ends in .svg or .png.
void write_slice_figure(const HjiReport& r, const std::string& path);

}  // namespace hinfcon::hji
