#pragma once
// Holonomic constraints Ψ(θ) = 0 (3) with J = ∂Ψ/∂θ (5) and J̇ = Σ_k ∂J/∂θ_k θ̇_k.
//
// A constraint is written once as a templated functor and wrapped into the runtime object
// `Constraint`, the way ceres::AutoDiffCostFunction wraps a cost functor:
//   - JointSpaceConstraint<F, N, M>: F maps joint angles to Ψ,
//       template <class T> void operator()(const T* theta, T* psi) const;
//     J comes from ceres::Jet<double, N>, J̇ from a nested Jet seeded with θ̇ (exact second
//     derivatives, no finite differences).
//   - TaskSpaceConstraint<S, D>: S maps the end-effector position p ∈ R^D to Ψ,
//       template <class T> void operator()(const T* p, T* psi) const;
//     and the robot supplies p, Jp and J̇p: J = ∇h Jp, J̇ = (∇²h ṗ)ᵀ Jp + ∇h J̇p per row.
// A user adds a constraint by writing such a functor; nothing in the library changes. Write
// constants as lift<T>(c): the functor is also called with nested Jets, which neither mix with
// double nor convert from it.
#include <memory>
#include <string>

#include <ceres/jet.h>

#include "hinfcon/common/error.h"
#include "hinfcon/common/types.h"
#include "hinfcon/constraint/surface_visitor.h"
#include "hinfcon/robot/robot_model.h"

namespace hinfcon {

// A double constant as scalar T, for T = double, ceres::Jet<double, N> or nested Jets.
template <class T>
struct Lift {
  static T of(double c) { return T(c); }
};
template <class S, int N>
struct Lift<ceres::Jet<S, N>> {
  static ceres::Jet<S, N> of(double c) { return ceres::Jet<S, N>(Lift<S>::of(c)); }
};
template <class T>
T lift(double c) {
  return Lift<T>::of(c);
}

struct ConstraintEval {
  VecC psi;     // Ψ(θ), m
  MatCN J;      // J(θ), m×n (5)
  MatCN J_dot;  // J̇(θ, θ̇), m×n
};

class Constraint {
 public:
  virtual ~Constraint() = default;
  int num_constraints() const { return m_; }
  int dof() const { return n_; }
  virtual std::string name() const = 0;
  // One line describing the surface with its numbers, for summaries.
  virtual std::string describe() const = 0;

  // Ψ, J and J̇ at (θ, θ̇).
  void evaluate(const Vec& q, const Vec& qd, ConstraintEval& out) const;
  // Ψ and J only (the Newton projection onto Ψ = 0 needs no J̇).
  void value_and_jacobian(const Vec& q, VecC& psi, MatCN& J) const;
  // Hands a built-in task-space surface to an analysis (surface_visitor.h); any other
  // constraint calls visitor.unsupported(*this).
  void accept(SurfaceVisitor& visitor) const { DoAccept(visitor); }

 protected:
  Constraint(int n, int m);
  virtual void DoEvaluate(const Vec& q, const Vec& qd, ConstraintEval& out,
                          bool with_dot) const = 0;
  virtual void DoAccept(SurfaceVisitor& visitor) const { visitor.unsupported(*this); }

 private:
  int n_, m_;
};

template <class F, int N, int M>
class JointSpaceConstraint final : public Constraint {
 public:
  JointSpaceConstraint(F functor, std::string name, std::string description)
      : Constraint(N, M), f_(std::move(functor)), name_(std::move(name)),
        description_(std::move(description)) {}
  std::string name() const override { return name_; }
  std::string describe() const override { return description_; }
  const F& functor() const { return f_; }

 protected:
  void DoEvaluate(const Vec& q, const Vec& qd, ConstraintEval& out, bool with_dot) const override {
    if (!with_dot) {
      using Jet = ceres::Jet<double, N>;
      Jet x[N], y[M];
      for (int k = 0; k < N; ++k) x[k] = Jet(q[k], k);
      f_(static_cast<const Jet*>(x), y);
      for (int i = 0; i < M; ++i) {
        out.psi[i] = y[i].a;
        for (int k = 0; k < N; ++k) out.J(i, k) = y[i].v[k];
      }
      return;
    }
    // Outer dual: direction θ̇ (one component); inner Jet: gradient. y.v[k].v[0] = Σ_j ∂²Ψ/∂θ_k∂θ_j θ̇_j.
    using D1 = ceres::Jet<double, 1>;
    using JJ = ceres::Jet<D1, N>;
    JJ x[N], y[M];
    for (int k = 0; k < N; ++k) {
      x[k].a = D1(q[k]);
      x[k].a.v[0] = qd[k];
      x[k].v.setZero();
      x[k].v[k] = D1(1.0);
    }
    f_(static_cast<const JJ*>(x), y);
    for (int i = 0; i < M; ++i) {
      out.psi[i] = y[i].a.a;
      for (int k = 0; k < N; ++k) {
        out.J(i, k) = y[i].v[k].a;
        out.J_dot(i, k) = y[i].v[k].v[0];
      }
    }
  }

 private:
  F f_;
  std::string name_, description_;
};

// D: dimension of the task space the surface lives in (2 planar, 3 spatial).
template <class S, int D, int M>
class TaskSpaceConstraint final : public Constraint {
 public:
  TaskSpaceConstraint(std::shared_ptr<const RobotModel> robot, S surface, std::string name,
                      std::string description)
      : Constraint(robot->dof(), M), robot_(std::move(robot)), s_(std::move(surface)),
        name_(std::move(name)), description_(std::move(description)) {
    if (robot_->task_dim() != D)
      throw ConfigError("constraint " + name_ + ": needs a " + std::to_string(D) +
                        "-D task space, robot " + robot_->name() + " has " +
                        std::to_string(robot_->task_dim()));
  }
  std::string name() const override { return name_; }
  std::string describe() const override { return description_; }
  const S& surface() const { return s_; }

 protected:
  void DoEvaluate(const Vec& q, const Vec& qd, ConstraintEval& out, bool with_dot) const override {
    TaskKinematics k;
    robot_->kinematics(q, qd, k);
    const int n = dof();
    const Eigen::Matrix<double, D, 1> pd = k.Jp.topRows(D) * qd;  // ṗ
    using D1 = ceres::Jet<double, 1>;
    using JJ = ceres::Jet<D1, D>;
    JJ x[D], y[M];
    for (int a = 0; a < D; ++a) {
      x[a].a = D1(k.p[a]);
      x[a].a.v[0] = pd[a];
      x[a].v.setZero();
      x[a].v[a] = D1(1.0);
    }
    s_(static_cast<const JJ*>(x), y);
    for (int i = 0; i < M; ++i) {
      out.psi[i] = y[i].a.a;
      Eigen::Matrix<double, 1, D> grad, hess_pd;
      for (int a = 0; a < D; ++a) {
        grad[a] = y[i].v[a].a;
        hess_pd[a] = y[i].v[a].v[0];  // (∇²h ṗ)_a
      }
      out.J.row(i) = grad * k.Jp.topRows(D);
      if (with_dot) out.J_dot.row(i) = hess_pd * k.Jp.topRows(D) + grad * k.Jp_dot.topRows(D);
    }
    (void)n;
  }
  void DoAccept(SurfaceVisitor& visitor) const override {
    if constexpr (kBuiltinSurface<S> && M == 1)
      visitor.visit(s_);
    else
      visitor.unsupported(*this);
  }

 private:
  std::shared_ptr<const RobotModel> robot_;
  S s_;
  std::string name_, description_;
};

}  // namespace hinfcon
