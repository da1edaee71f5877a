#pragma once
// Reports of the Theorem 1 condition check (theorem_conditions.h): conditions.json, a one-screen
// text summary, and the figure of the manifold in joint space coloured by the condition-2 margin.
#include <string>
#include <vector>

#include "hinfcon/analysis/conditions/theorem_conditions.h"

namespace hinfcon::conditions {

// Where a report came from, written into the JSON so that it can be traced to its inputs.
struct ConditionsProvenance {
  std::string command;  // the command line
  std::string scenario, scenario_source, scenario_hash;
  std::string constraint_source;             // "scenario" or "--constraint"
  std::string constraint;                    // Constraint::describe()
  std::vector<std::string> psi, jacobian;    // symbolic Ψ and J (expression constraints)
  std::vector<std::string> parameter_names;  // of Φ1
};

std::string conditions_json(const ConditionsReport& r, const ConditionsProvenance& from);
std::string conditions_summary(const ConditionsReport& r, const ConditionsProvenance& from);

// The gnuplot commands (with inline data) that draw the figure, without terminal and output.
std::string conditions_figure_script(const ConditionsReport& r, const ConditionsProvenance& from);
// Runs gnuplot on that script with the svg terminal into a temporary file beside `path`, renamed
// into place once gnuplot has exited. Throws ConfigError if gnuplot writes nothing.
void write_conditions_figure(const ConditionsReport& r, const ConditionsProvenance& from,
                             const std::string& path);

}  // namespace hinfcon::conditions
