#include "hinfcon/common/interrupt.h"

#include <csignal>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>

namespace hinfcon {

namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void record_signal(int signal) { g_signal = signal; }

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
std::multiset<std::string>& registry() {
  static std::multiset<std::string> r;
  return r;
}

void remove_path(const std::string& path) {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

}  // namespace

Interrupted::Interrupted(int signal)
    : signal_(signal),
      what_(std::string("interrupted by ") +
            (signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal")) {}

void install_interrupt_handlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = record_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupt_signal() { return g_signal; }

void throw_if_interrupted() {
  const int s = g_signal;
  if (s != 0) throw Interrupted(s);
}

void simulate_interrupt(int signal) { g_signal = signal; }
void clear_interrupt() { g_signal = 0; }

TemporaryPath::TemporaryPath(std::string path) : path_(std::move(path)) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  registry().insert(path_);
}

namespace {
void unregister(const std::string& path) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  const auto it = registry().find(path);
  if (it != registry().end()) registry().erase(it);
}
}  // namespace

TemporaryPath::~TemporaryPath() {
  if (kept_) return;
  remove_path(path_);
  unregister(path_);
}

void TemporaryPath::keep() {
  kept_ = true;
  unregister(path_);
}

int remove_registered_temporaries() {
  std::lock_guard<std::mutex> lock(registry_mutex());
  const int n = static_cast<int>(registry().size());
  for (const std::string& p : registry()) remove_path(p);
  registry().clear();
  return n;
}

}  // namespace hinfcon
