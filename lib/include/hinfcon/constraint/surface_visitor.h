#pragma once
// How an analysis reaches a constraint's templated Ψ without knowing its concrete type:
// Constraint::accept(visitor) calls the visit for the built-in task-space surface it wraps
// (surfaces.h), or visitor.unsupported(*this) for any other constraint (a user's functor, a
// joint-space constraint, an expression). A visitor rather than virtual functions per scalar
// type for the reasons given in robot/maths_visitor.h: the analysis instantiates Ψ on its own
// scalars (intervals, dual numbers) in its own translation units, and the set of surfaces an
// analysis can rely on is closed here.
#include <type_traits>

namespace hinfcon {

class Constraint;
struct LineSurface;
struct CircleSurface;
struct PlaneSurface;
struct SphereSurface;

class SurfaceVisitor {
 public:
  virtual ~SurfaceVisitor() = default;
  virtual void visit(const LineSurface& surface) = 0;
  virtual void visit(const CircleSurface& surface) = 0;
  virtual void visit(const PlaneSurface& surface) = 0;
  virtual void visit(const SphereSurface& surface) = 0;
  virtual void unsupported(const Constraint& constraint) = 0;
};

// True for the surfaces SurfaceVisitor visits.
template <class S>
inline constexpr bool kBuiltinSurface =
    std::is_same_v<S, LineSurface> || std::is_same_v<S, CircleSurface> ||
    std::is_same_v<S, PlaneSurface> || std::is_same_v<S, SphereSurface>;

}  // namespace hinfcon
