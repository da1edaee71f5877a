#pragma once
// Progress of long work on stderr. When stderr is a terminal: one line, rewritten at most once a
// second, with the work done, the time taken and an estimate of the time left. Whatever stderr is:
// one warning as soon as the estimate (from the rate after at least a second of work) says the
// work will take more than kLongWork, so that a horizon or a sweep typed by mistake is noticed.
#include <chrono>
#include <mutex>
#include <string>

namespace hinfcon::cli {

class Progress {
 public:
  static constexpr double kLongWork = 180.0;  // s

  // `label` starts every line ("hinfcon simulate"); the work is `total` `unit` ("s", "points").
  Progress(std::string label, double total, std::string unit);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // The work done so far (thread-safe).
  void update(double done);

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_, unit_;
  double total_;
  bool terminal_;
  bool warned_ = false, drawn_ = false;
  Clock::time_point begin_, last_;
  std::mutex mutex_;
};

// "42 s", "3.5 min", "2.1 h", "4.2 days"
std::string duration_text(double seconds);

}  // namespace hinfcon::cli
