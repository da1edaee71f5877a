#pragma once
// Output files are written to a temporary file beside the target and renamed into place, so a
// failure never leaves a half-written result; an output directory is filled as a temporary
// directory and replaces the old one as a whole (OutputDir).
#include <memory>
#include <string>
#include <vector>

namespace hinfcon {

class TemporaryPath;

// Writes `content` to `path` atomically (temporary file + rename). Throws ConfigError naming the
// path when the directory is missing or not writable.
void write_file_atomic(const std::string& path, const std::string& content);

// FNV-1a (64 bit) of `text` as 16 lower-case hex digits: scenario hashes, campaign job keys and
// journal checksums.
std::string fnv1a_hex(const std::string& text);
// Creates the directory (and parents) if missing; throws ConfigError when it cannot.
void ensure_directory(const std::string& path);

// The output directory of a command, replaced as a whole and only over an earlier result of the
// same command. The constructor runs before any work: it refuses a path that is not a directory,
// and a directory that holds anything but an earlier result of `command` (marked by the file
// .hinfcon-<command>, e.g. .hinfcon-simulate), and creates the temporary directory DIR.tmp-PID
// beside it, which proves that it can be written. The outputs go into path(); commit() writes the
// marker and renames the temporary directory into place (the earlier result is moved aside and
// removed only then). Without commit() the temporary directory is removed and DIR is untouched.
class OutputDir {
 public:
  // `option` names the directory in messages ("--out").
  OutputDir(const std::string& dir, const std::string& command, const std::string& option = "--out");
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  // The temporary directory the outputs are written to, and a file inside it.
  const std::string& path() const { return tmp_path_; }
  std::string file(const std::string& name) const { return tmp_path_ + "/" + name; }
  // The final directory, for messages.
  const std::string& final_path() const { return final_; }
  void commit();

  // ".hinfcon-<command>"
  static std::string marker_name(const std::string& command);

 private:
  // The parent directories this object created (innermost first), removed again if still empty
  // unless kept (commit): an interrupted `simulate --out out/sim` leaves no empty out/. A member
  // of its own, declared before tmp_ so that it is destroyed after the temporary directory inside
  // them is gone, also when the constructor throws after creating them.
  struct CreatedParents {
    std::vector<std::string> dirs;
    bool keep = false;
    CreatedParents() = default;
    CreatedParents(const CreatedParents&) = delete;
    CreatedParents& operator=(const CreatedParents&) = delete;
    ~CreatedParents();
  };

  std::string final_, tmp_path_, command_, option_;
  CreatedParents created_parents_;
  std::unique_ptr<TemporaryPath> tmp_;
};

}  // namespace hinfcon
