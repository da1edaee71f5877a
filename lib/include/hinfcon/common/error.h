#pragma once
// Exceptions that carry context. The command line turns each into one line and a non-zero exit.
#include <stdexcept>
#include <string>

#include "hinfcon/common/types.h"

namespace hinfcon {

// Misuse or invalid input: a scenario field, an option, a size. The message names what to fix.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A numerical failure: says when (simulation time), where (state) and why (solver flag or test).
class NumericalError : public std::runtime_error {
 public:
  NumericalError(const std::string& what, double time, const std::string& state,
                 const std::string& flag)
      : std::runtime_error(what + " at t = " + std::to_string(time) + " s; state " + state +
                           (flag.empty() ? "" : "; " + flag)),
        time_(time), state_(state), flag_(flag) {}
  double time() const { return time_; }
  const std::string& state() const { return state_; }
  const std::string& flag() const { return flag_; }

 private:
  double time_;
  std::string state_;
  std::string flag_;
};

// The shortest text that reads back as exactly x (std::to_chars), for messages and outputs.
std::string format_number(double x);

// Six significant digits (%.6g), for computed values (not ones read from a file) in messages.
std::string format_approx(double x);

// "[a, b, c]" with format_number, for messages.
std::string format_vector(const Eigen::Ref<const Eigen::VectorXd>& v);

// Throws ConfigError("<what>: expected <expected>, got <got>") when expected != got.
void check_size(const char* what, long expected, long got);

}  // namespace hinfcon
