#include "hinfcon/common/limits.h"

#include <cmath>

#include "hinfcon/common/error.h"

namespace hinfcon {

std::string range_problem(const ValueRange& r, double x) {
  if (!std::isfinite(x)) return "must be a finite number, got " + format_number(x);
  const bool below = r.lo_open ? !(x > r.lo) : !(x >= r.lo);
  if (below || x > r.hi || (r.integer && x != std::floor(x))) {
    const std::string what = r.integer ? "a whole number in " : "in ";
    return "must be " + what + (r.lo_open ? "(" : "[") + format_number(r.lo) + ", " +
           format_number(r.hi) + "]" + (*r.unit ? std::string(" ") + r.unit : "") + ", got " +
           format_number(x);
  }
  return "";
}

void check_range(const std::string& name, const ValueRange& r, double x) {
  const std::string problem = range_problem(r, x);
  if (!problem.empty()) throw ConfigError(name + ": " + problem);
}

std::string samples_problem(double T, double output_rate) {
  const double n = T * output_rate;
  if (!(n > limits::kMaxSamples)) return "";
  return "T = " + format_number(T) + " s at output_rate = " + format_number(output_rate) +
         " samples/s records " + format_approx(n) + " samples, more than the " +
         format_approx(limits::kMaxSamples) +
         " a trajectory holds in memory; shorten T or lower numerics.output_rate";
}

std::string controller_samples_problem(double T, double Ts) {
  const double n = T / Ts;
  if (!(n > limits::kMaxControllerSamples)) return "";
  return "T = " + format_number(T) + " s at Ts = " + format_number(Ts) + " s is " +
         format_approx(n) + " controller samples, more than the " +
         format_approx(limits::kMaxControllerSamples) + " the sampled mode runs; raise Ts or shorten T";
}

}  // namespace hinfcon
