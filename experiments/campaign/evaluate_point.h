#pragma once
// One campaign run (issue 19): the point's scenario read from its text, the closed loop built as
// `hinfcon simulate` builds it, run, and its outcome with the metrics of summary.json and, for
// hinf1/hinf2, the common γ scale of the run on its existing horizon. Never throws: a scenario
// or controller that cannot be built is an invalid point, a NumericalError a solver failure.
#include "hinfcon/analysis/campaign/executor.h"

namespace hinfcon::cli {

campaign::PointResult evaluate_point(const campaign::Job& job);

}  // namespace hinfcon::cli
