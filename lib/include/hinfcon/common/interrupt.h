#pragma once
// SIGINT and SIGTERM, and the temporaries a command leaves while it works.
//
// The signal handler only records the signal (async-signal-safe). The long loops (the
// integrator's steps, the searches, the sweeps) call throw_if_interrupted(), which unwinds by the
// exception Interrupted; every temporary file or directory is a TemporaryPath, registered while it
// exists and removed by its destructor on the way out, so an interrupted command leaves nothing
// behind and an earlier result in place (results are renamed into place only when complete).
#include <exception>
#include <string>

namespace hinfcon {

class Interrupted : public std::exception {
 public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }
  const char* what() const noexcept override { return what_.c_str(); }

 private:
  int signal_;
  std::string what_;
};

// Installs the handler for SIGINT and SIGTERM (once, from main).
void install_interrupt_handlers();
// The signal received, 0 when none.
int interrupt_signal();
// Throws Interrupted when a signal was received.
void throw_if_interrupted();
// Records `signal` as the handler does; for tests.
void simulate_interrupt(int signal);
void clear_interrupt();

// A path that is removed (recursively) when this object goes out of scope, unless keep() was
// called after it was renamed into place. Registered while it exists.
class TemporaryPath {
 public:
  explicit TemporaryPath(std::string path);
  ~TemporaryPath();
  TemporaryPath(const TemporaryPath&) = delete;
  TemporaryPath& operator=(const TemporaryPath&) = delete;
  const std::string& path() const { return path_; }
  void keep();

 private:
  std::string path_;
  bool kept_ = false;
};

// Removes every registered temporary that still exists (the command's last step, whatever ended
// it); returns how many there were.
int remove_registered_temporaries();

}  // namespace hinfcon
