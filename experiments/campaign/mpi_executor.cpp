#include "campaign/mpi_executor.h"

#include <mpi.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <sstream>
#include <thread>

#include "hinfcon/common/error.h"

namespace hinfcon::cli {

namespace {

namespace cp = campaign;

enum Tag { kRequest = 1, kJob = 2, kStop = 3 };

// The CPU time of the calling thread: the master's own work per message, without the time it
// waits for a core on a shared machine (what a dedicated node of a cluster would spend).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Ranks whose request rank 0 has received and not yet answered (they wait for a job or stop).
std::vector<int>& idle_workers() {
  static std::vector<int> idle;
  return idle;
}
bool& stopped() {
  static bool s = false;
  return s;
}

void send_text(const std::string& s, int to, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

std::string receive_text(int from, int tag, MPI_Status& st) {
  MPI_Probe(from, tag, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return s;
}

std::string job_message(const cp::Job& j) {
  return std::to_string(j.id) + "\n" + j.controller + "\n" + j.actuator + "\n" + j.key + "\n" +
         j.scenario_text;
}

cp::Job parse_job(const std::string& m) {
  std::istringstream in(m);
  cp::Job j;
  std::string id;
  std::getline(in, id);
  std::getline(in, j.controller);
  std::getline(in, j.actuator);
  std::getline(in, j.key);
  j.id = std::stoul(id);
  std::ostringstream rest;
  rest << in.rdbuf();
  j.scenario_text = rest.str();
  return j;
}

}  // namespace

double MpiExecutor::service_per_run_s() const {
  if (service_s_.empty()) return 0.0;
  std::vector<double> s = service_s_;
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  return s[s.size() / 2];
}

int mpi_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int mpi_size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

MpiExecutor::MpiExecutor(int local_threads, cp::Evaluate evaluate)
    : local_threads_(local_threads), ranks_(mpi_size()), evaluate_(std::move(evaluate)) {}

std::string MpiExecutor::describe() const {
  return std::to_string(ranks_) + " MPI ranks (rank 0: " + std::to_string(local_threads_) +
         " local " + (local_threads_ == 1 ? "thread)" : "threads)");
}

std::vector<cp::PointResult> MpiExecutor::run(const std::vector<cp::Job>& jobs,
                                               const cp::Done& done) {
  std::vector<cp::PointResult> out(jobs.size());
  std::mutex mutex;
  std::size_t next = 0, finished = 0;
  std::vector<std::size_t> local_done;  // finished by rank 0's threads, not yet handed to `done`
  auto take = [&]() -> long {
    std::lock_guard<std::mutex> lock(mutex);
    return next < jobs.size() ? static_cast<long>(next++) : -1;
  };
  auto local = [&]() {
    for (long k; (k = take()) >= 0;) {
      cp::PointResult r = evaluate_(jobs[k]);
      r.worker = 0;
      std::lock_guard<std::mutex> lock(mutex);
      out[k] = r;
      local_done.push_back(static_cast<std::size_t>(k));
    }
  };
  auto dispatch = [&](int rank) {
    const long k = take();
    if (k >= 0)
      send_text(job_message(jobs[k]), rank, kJob);
    else
      idle_workers().push_back(rank);
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < local_threads_; ++i) pool.emplace_back(local);
  std::vector<int> waiting;
  waiting.swap(idle_workers());
  for (int rank : waiting) dispatch(rank);
  while (finished < jobs.size()) {
    bool progress = false;
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, kRequest, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      const double t0 = thread_cpu_s();
      const std::string m = receive_text(st.MPI_SOURCE, kRequest, st);
      if (!m.empty()) {
        const std::size_t nl = m.find('\n');
        const std::size_t k = std::stoul(m.substr(0, nl));
        const auto rec = cp::decode_record(m.substr(nl + 1));
        if (!rec || k >= jobs.size() || rec->first != jobs[k].key)
          throw NumericalError("campaign: a damaged result from rank " + std::to_string(st.MPI_SOURCE), 0.0, "-", "");
        out[k] = rec->second;
        if (done) done(jobs[k], out[k]);
        ++finished;
      }
      dispatch(st.MPI_SOURCE);
      service_s_.push_back(thread_cpu_s() - t0);
      progress = true;
    }
    std::vector<std::size_t> mine;
    {
      std::lock_guard<std::mutex> lock(mutex);
      mine.swap(local_done);
    }
    for (std::size_t k : mine) {
      if (done) done(jobs[k], out[k]);
      ++finished;
      progress = true;
    }
    if (!progress) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  for (auto& t : pool) t.join();
  return out;
}

int serve_campaign_worker(const cp::Evaluate& evaluate) {
  std::string result;  // the last run's "<id>\n<record>", empty at first
  const int rank = mpi_rank();
  for (;;) {
    send_text(result, 0, kRequest);
    MPI_Status st;
    const std::string m = receive_text(0, MPI_ANY_TAG, st);
    if (st.MPI_TAG == kStop) return 0;
    const cp::Job job = parse_job(m);
    cp::PointResult r = evaluate(job);
    r.worker = rank;
    result = std::to_string(job.id) + "\n" + cp::encode_record(job.key, r);
  }
}

void stop_campaign_workers() {
  if (stopped()) return;
  stopped() = true;
  for (int rank : idle_workers()) send_text("", rank, kStop);
  const std::size_t answered = idle_workers().size();
  idle_workers().clear();
  // Every other rank sends exactly one more request (its first, or the result of a run
  // abandoned by an error on rank 0): answer it with stop.
  for (std::size_t k = answered; k + 1 < static_cast<std::size_t>(mpi_size()); ++k) {
    MPI_Status st;
    receive_text(MPI_ANY_SOURCE, kRequest, st);
    send_text("", st.MPI_SOURCE, kStop);
  }
}

}  // namespace hinfcon::cli
