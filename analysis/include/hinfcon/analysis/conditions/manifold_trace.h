#pragma once
// The constraint manifold {θ : Ψ(θ) = 0} (3) of one constraint on a two-joint arm: a set of curves
// in the (θ1, θ2) plane, traced by pseudo-arclength continuation. Each step predicts along the
// unit tangent t (J t = 0) and corrects by Newton on [Ψ(θ); tᵀ(θ − θ_i) − h] = 0, so the trace
// passes the turning points of the branches θ² = θ²(θ¹) (where J2 is singular, (13) fails) as
// easily as any other point. A simple bifurcation point, where two branches cross and J = 0, shows
// as a flip of the tangent given by J; it is located and recorded, and the crossing branch is
// traced from its own seeds.
//
// Seeds: sign changes of Ψ along lines of constant θ1 and of constant θ2 across the windows,
// refined by a bracketed root solve. A component narrower than the line spacing can be missed.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hinfcon/constraint/constraint.h"

namespace hinfcon::conditions {

// The interval of one joint that the trace covers (0-based joint; angles in rad).
struct JointRange {
  int joint = 0;
  double lower = -3.141592653589793, upper = 3.141592653589793;
};

// "q1=a:b" or "theta1=a:b" (1-based joint), a and b numbers or expressions in pi such as
// "-pi/2". Throws ConfigError naming the problem.
JointRange parse_region(const std::string& text, int dof);

struct TraceOptions {
  JointRange region;       // the other joint spans [−π, π]
  double max_step = 0.02;  // pseudo-arclength step bounds, rad
  double min_step = 1e-10;
  double max_length = 200.0;  // per component, rad
  int seed_lines = 64;        // seeding lines across each joint's window
  int seed_samples = 720;     // samples of Ψ per seeding line
  // Throws ConfigError naming the first invalid field.
  void validate(int dof) const;
};

// The window of one joint: a full turn of a joint in which Ψ is 2π-periodic wraps around (torus
// coordinate); any other window has boundaries at which the trace stops.
struct JointWindow {
  double lower = 0.0, upper = 0.0;
  bool periodic = false;
};

struct TracePoint {
  Vec q;           // on Ψ = 0; unwrapped, so a component is continuous in R²
  Vec tangent;     // unit, along the direction of travel
  double s = 0.0;  // pseudo-arclength from the component's first point, rad
};

struct TraceComponent {
  std::vector<TracePoint> points;
  bool closed = false;     // a loop: the last point is the first one shifted by whole turns
  bool truncated = false;  // stopped at TraceOptions::max_length
  std::string start_end, finish_end;  // how each end came about: "closed", "boundary", …
};

// A point on the trace: component, pseudo-arclength and joint angles.
struct CurvePoint {
  int component = -1;
  double s = 0.0;
  Vec q;
};

struct ManifoldTrace {
  std::vector<JointWindow> windows;  // one per joint
  std::vector<TraceComponent> components;
  std::vector<CurvePoint> branch_points;  // simple bifurcation points (J = 0 on the curve)
  int seeds = 0;                          // roots found on the seeding lines
  double length() const;
  std::size_t size() const;  // number of points
};

// Throws ConfigError unless the constraint is one equation on two joints, or if Ψ = 0 has no
// transversal crossing anywhere in the windows ("never satisfied in the region").
ManifoldTrace trace_manifold(const Constraint& c, const TraceOptions& o);

// Whether Ψ(θ + 2π e_k) = Ψ(θ) (checked at fixed sample points).
bool is_periodic(const Constraint& c, int joint);

// Along a segment from a trace point to the next one, parametrised by the pseudo-arclength
// s ∈ [0, to.s − from.s] (the hyperplane tᵀ(θ − θ_from) = s):
// the curve point, by Newton from a cubic Hermite predictor; throws NumericalError if Newton
// does not converge.
Vec point_on_segment(const Constraint& c, const TracePoint& from, const TracePoint& to, double s);
// A root s of g(point_on_segment(s)), given g at both ends with opposite signs, to
// |Δs| ≤ 1e-14 (Brent).
double segment_root(const Constraint& c, const TracePoint& from, const TracePoint& to,
                    const std::function<double(const Vec&)>& g, double g0, double g1);
// The minimum of f(point_on_segment(s)) by golden-section search (f unimodal on the segment);
// returns s, with f's value in `value`.
double segment_minimum(const Constraint& c, const TracePoint& from, const TracePoint& to,
                       const std::function<double(const Vec&)>& f, double& value);

// θ wrapped into the windows (periodic joints only), for reports and figures.
Vec wrapped(const ManifoldTrace& trace, const Vec& q);
// The bifurcation point on the segment from → to of component `component`, with its
// pseudo-arclength on that segment, if there is one.
std::optional<CurvePoint> bifurcation_on_segment(const ManifoldTrace& trace, int component,
                                                 const TracePoint& from, const TracePoint& to);

}  // namespace hinfcon::conditions
