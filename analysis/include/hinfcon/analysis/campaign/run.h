#pragma once
// Running a campaign (issue 19): every (point, controller) run through the journal (finished runs
// are read back, never recomputed) on an executor, then the existence boundary by bisection where
// the campaign asks for it. The result does not depend on the executor, the number of workers or
// on how often the campaign was interrupted and restarted.
#include <functional>
#include <string>
#include <vector>

#include "hinfcon/analysis/campaign/campaign.h"
#include "hinfcon/analysis/campaign/executor.h"
#include "hinfcon/analysis/campaign/journal.h"

namespace hinfcon::campaign {

// One run of the table: a point of the design for one controller.
struct Row {
  std::size_t point = 0;
  int controller = 0;  // index into CampaignSpec::controllers
  std::vector<double> x;
  std::string hash;  // Scenario::hash() of the point's scenario text
  PointResult result;
};

// A pair of neighbouring grid values along the boundary axis at which the loop exists at one and
// breaks down at the other, narrowed by bisection.
struct Bracket {
  int controller = 0;
  std::vector<double> x;       // the point (the boundary axis's entry is replaced)
  double exists_at = 0.0;      // the closest value at which the loop exists
  double breaks_at = 0.0;      // the closest value at which it breaks down
  PointResult breaking;        // the run at breaks_at (its outcome and stop time)
  std::vector<Row> runs;       // the bisection runs, in order
  std::string status = "bisected";  // or why the bisection stopped early
};

struct CampaignResult {
  std::vector<Row> rows;  // point order, controllers within a point
  std::vector<Bracket> brackets;
  std::size_t reused = 0, computed = 0;  // runs read from the journal / run now
};

// One progress line per call ("120/400 runs, 30 from the journal"), for stderr.
using Progress = std::function<void(const std::string&)>;

CampaignResult run_campaign(const CampaignSpec& spec, Executor& executor, Journal& journal,
                            const Progress& progress = nullptr);

}  // namespace hinfcon::campaign
