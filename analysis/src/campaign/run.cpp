#include "hinfcon/analysis/campaign/run.h"

#include <chrono>
#include <map>

#include "hinfcon/common/error.h"
#include "hinfcon/scenario/scenario.h"

namespace hinfcon::campaign {

namespace {

std::string scenario_hash(const std::string& text) {
  Scenario s;
  s.text = text;
  return s.hash();
}

Row make_row(const CampaignSpec& spec, std::size_t point, int controller,
             const std::vector<double>& x, Job& job) {
  Row r{point, controller, x, "", {}};
  job.controller = spec.controllers[controller];
  job.actuator = spec.actuator;
  job.scenario_text = point_scenario_text(spec, x);
  job.key = job_key(job.controller, job.actuator, job.scenario_text);
  r.hash = scenario_hash(job.scenario_text);
  return r;
}

// Results of `jobs`: from the journal where it has them, the others run on the executor (each
// distinct key once) and appended to the journal as they finish.
std::vector<PointResult> through_journal(const std::vector<Job>& jobs, Executor& executor,
                                         Journal& journal, CampaignResult& counts,
                                         const Progress& progress) {
  std::vector<PointResult> out(jobs.size());
  std::vector<Job> pending;
  std::map<std::string, std::size_t> first;  // key → position in pending
  for (const Job& j : jobs) {
    if (journal.find(j.key) || first.count(j.key)) continue;
    first[j.key] = pending.size();
    pending.push_back(j);
    pending.back().id = pending.size() - 1;
  }
  counts.reused += jobs.size() - pending.size();
  const auto start = std::chrono::steady_clock::now();
  std::size_t finished = 0;
  const std::size_t every = std::max<std::size_t>(1, pending.size() / 10);
  executor.run(pending, [&](const Job& j, const PointResult& r) {
    journal.append(j.key, r);
    ++finished;
    if (progress && (finished % every == 0 || finished == pending.size())) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      progress(std::to_string(finished) + "/" + std::to_string(pending.size()) + " runs (" +
               std::to_string(jobs.size() - pending.size()) + " more from the journal), " +
               format_approx(s) + " s on " + executor.describe());
    }
  });
  counts.computed += pending.size();
  for (std::size_t k = 0; k < jobs.size(); ++k) out[k] = *journal.find(jobs[k].key);
  return out;
}

// Brackets along the boundary axis: neighbouring grid values with decided, differing existence.
std::vector<Bracket> find_brackets(const CampaignSpec& spec, const std::vector<Row>& rows) {
  std::vector<Bracket> out;
  const int a = spec.axis_index(spec.boundary->axis);
  std::size_t stride = 1;
  for (std::size_t d = a + 1; d < spec.axes.size(); ++d) stride *= spec.axes[d].values.size();
  const std::size_t nc = spec.controllers.size(), n = spec.axes[a].values.size();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::size_t p = rows[r].point, k = (p / stride) % n;
    if (k + 1 >= n) continue;
    const Row& lo = rows[r];
    const Row& hi = rows[r + stride * nc];
    const Outcome ol = lo.result.outcome, oh = hi.result.outcome;
    if (!((exists(ol) && breaks_down(oh)) || (breaks_down(ol) && exists(oh)))) continue;
    Bracket b;
    b.controller = lo.controller;
    b.x = lo.x;
    b.exists_at = exists(ol) ? lo.x[a] : hi.x[a];
    b.breaks_at = exists(ol) ? hi.x[a] : lo.x[a];
    b.breaking = exists(ol) ? hi.result : lo.result;
    out.push_back(std::move(b));
  }
  return out;
}

// Bisection in rounds: each round runs the midpoints of every open bracket as one batch.
void bisect(const CampaignSpec& spec, std::vector<Bracket>& brackets, Executor& executor,
            Journal& journal, CampaignResult& counts, const Progress& progress) {
  const int a = spec.axis_index(spec.boundary->axis);
  const Axis& axis = spec.axes[a];
  for (int it = 0; it < spec.boundary->iterations; ++it) {
    std::vector<Job> jobs;
    std::vector<std::size_t> which;
    for (std::size_t b = 0; b < brackets.size(); ++b) {
      if (brackets[b].status != "bisected") continue;
      std::vector<double> x = brackets[b].x;
      x[a] = axis.middle(brackets[b].exists_at, brackets[b].breaks_at);
      Job j;
      brackets[b].runs.push_back(make_row(spec, 0, brackets[b].controller, x, j));
      jobs.push_back(j);
      which.push_back(b);
    }
    if (jobs.empty()) return;
    if (progress) progress("bisection round " + std::to_string(it + 1) + ": " + std::to_string(jobs.size()) + " brackets");
    const std::vector<PointResult> res = through_journal(jobs, executor, journal, counts, progress);
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      Bracket& b = brackets[which[k]];
      Row& run = b.runs.back();
      run.result = res[k];
      if (exists(res[k].outcome)) {
        b.exists_at = run.x[a];
      } else if (breaks_down(res[k].outcome)) {
        b.breaks_at = run.x[a];
        b.breaking = res[k];
      } else {
        b.status = std::string("stopped: ") + name_of(res[k].outcome) + " at the midpoint";
      }
    }
  }
}

}  // namespace

CampaignResult run_campaign(const CampaignSpec& spec, Executor& executor, Journal& journal,
                            const Progress& progress) {
  CampaignResult out;
  const std::vector<std::vector<double>> points = campaign_points(spec);
  std::vector<Job> jobs;
  for (std::size_t p = 0; p < points.size(); ++p)
    for (int c = 0; c < static_cast<int>(spec.controllers.size()); ++c) {
      Job j;
      out.rows.push_back(make_row(spec, p, c, points[p], j));
      jobs.push_back(j);
    }
  const std::vector<PointResult> res = through_journal(jobs, executor, journal, out, progress);
  for (std::size_t k = 0; k < res.size(); ++k) out.rows[k].result = res[k];
  if (spec.boundary) {
    out.brackets = find_brackets(spec, out.rows);
    bisect(spec, out.brackets, executor, journal, out, progress);
  }
  return out;
}

}  // namespace hinfcon::campaign
