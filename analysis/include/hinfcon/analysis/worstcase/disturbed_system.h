#pragma once
// What the worst-case search maximises over: a system driven from a fixed initial state by a
// disturbance w = Σ c_j φ_j of a DisturbanceBasis, reporting the output energy ∫₀ᵀ ‖z‖² dt and
// a terminal storage V(x(T)) − V(x(0)) (zero when the system has none), optionally with their
// gradient with respect to c.
//
// The description (DisturbedSystem, shared and const) is split from the per-thread workspace
// (ResponseEvaluator): the search creates one evaluator per worker thread, so an implementation
// may keep solver memory and scratch vectors in its evaluator without locks. LinearResponse
// (linear_response.h) is the exact linear case; a closed-loop simulation plugs in the same way.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "hinfcon/analysis/worstcase/disturbance_basis.h"

namespace hinfcon::worstcase {

struct Response {
  double output_energy = 0.0;     // ∫₀ᵀ ‖z‖² dt
  double terminal_storage = 0.0;  // V(x(T)) − V(x(0))
  double total() const { return output_energy + terminal_storage; }
};

class ResponseEvaluator {
 public:
  virtual ~ResponseEvaluator() = default;
  ResponseEvaluator(const ResponseEvaluator&) = delete;
  ResponseEvaluator& operator=(const ResponseEvaluator&) = delete;

  // The response to w = Σ c_j φ_j; with `gradient`, also ∂(output_energy + terminal_storage)/∂c
  // (only for systems whose has_gradient() is true). Checks sizes; the gradient is set to NaN
  // before the call so that an implementation that skips an entry is caught.
  Response evaluate(const Eigen::VectorXd& c, Eigen::VectorXd* gradient);

 protected:
  explicit ResponseEvaluator(int size) : size_(size) {}
  virtual Response DoEvaluate(const Eigen::VectorXd& c, Eigen::VectorXd* gradient) = 0;

 private:
  int size_;
  bool has_gradient_ = false;
  friend class DisturbedSystem;
};

class DisturbedSystem {
 public:
  virtual ~DisturbedSystem() = default;

  const DisturbanceBasis& basis() const { return basis_; }
  bool has_gradient() const { return DoHasGradient(); }
  // One-line description for reports, e.g. "linear system sys.toml (n = 2, m = 1, p = 1)".
  std::string describe() const { return DoDescribe(); }
  // A fresh workspace; each thread uses its own. `threads` > 1: the evaluator may spread the
  // work of one evaluation over that many threads (the closed loop: the simulations of a
  // finite-difference gradient), with the same result as on one.
  std::unique_ptr<ResponseEvaluator> make_evaluator(int threads = 1) const;

 protected:
  explicit DisturbedSystem(const DisturbanceBasis& basis);
  virtual bool DoHasGradient() const = 0;
  virtual std::string DoDescribe() const = 0;
  virtual std::unique_ptr<ResponseEvaluator> DoMakeEvaluator() const = 0;
  // An evaluator that uses `threads` (> 1) threads per evaluation; by default the one-thread one.
  virtual std::unique_ptr<ResponseEvaluator> DoMakeParallelEvaluator(int threads) const {
    (void)threads;
    return DoMakeEvaluator();
  }

 private:
  DisturbanceBasis basis_;
};

}  // namespace hinfcon::worstcase
