#include "progress.h"

#include <unistd.h>

#include <cstdio>

#include "hinfcon/common/error.h"

namespace hinfcon::cli {

std::string duration_text(double s) {
  char b[48];
  if (s < 120.0)
    std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 7200.0)
    std::snprintf(b, sizeof b, "%.1f min", s / 60.0);
  else if (s < 172800.0)
    std::snprintf(b, sizeof b, "%.1f h", s / 3600.0);
  else
    std::snprintf(b, sizeof b, "%.3g days", s / 86400.0);
  return b;
}

Progress::Progress(std::string label, double total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total),
      terminal_(::isatty(STDERR_FILENO) == 1), begin_(Clock::now()), last_(begin_) {}

Progress::~Progress() {
  if (drawn_) std::fprintf(stderr, "\n");
}

void Progress::update(double done) {
  std::lock_guard<std::mutex> lock(mutex_);
  const Clock::time_point now = Clock::now();
  const double elapsed = std::chrono::duration<double>(now - begin_).count();
  if (elapsed < 1.0 || !(done > 0.0)) return;
  if (std::chrono::duration<double>(now - last_).count() < 1.0 && drawn_) return;
  last_ = now;
  const double left = elapsed * (total_ - done) / done;
  const std::string where = format_approx(done) + " of " + format_approx(total_) + " " + unit_;
  if (!warned_ && left > kLongWork) {
    warned_ = true;
    std::fprintf(stderr,
                 "%s%s: warning: this will take about %s more at the rate so far (%s after %s); "
                 "Ctrl-C stops it and removes its temporaries\n",
                 drawn_ ? "\n" : "", label_.c_str(), duration_text(left).c_str(), where.c_str(),
                 duration_text(elapsed).c_str());
    drawn_ = false;
  }
  if (!terminal_) return;
  std::fprintf(stderr, "\r%s: %s (%.1f %%), %s, about %s left   ", label_.c_str(), where.c_str(),
               100.0 * done / total_, duration_text(elapsed).c_str(),
               duration_text(left).c_str());
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace hinfcon::cli
