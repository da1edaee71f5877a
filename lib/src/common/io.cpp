#include "hinfcon/common/io.h"

#include <cstdint>
#include <cstdio>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "hinfcon/common/error.h"
#include "hinfcon/common/interrupt.h"

namespace hinfcon {

namespace fs = std::filesystem;

void ensure_directory(const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path))
    throw ConfigError("cannot create output directory " + path + ": " +
                      (ec ? ec.message() : std::string("not a directory")));
}

void write_file_atomic(const std::string& path, const std::string& content) {
  TemporaryPath tmp(path + ".tmp." + std::to_string(::getpid()));
  {
    std::ofstream out(tmp.path(), std::ios::binary | std::ios::trunc);
    if (!out) throw ConfigError("cannot write " + path + ": " + std::strerror(errno));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) throw ConfigError("cannot write " + path + ": write failed");
  }
  throw_if_interrupted();
  if (std::rename(tmp.path().c_str(), path.c_str()) != 0)
    throw ConfigError("cannot write " + path + ": " + std::strerror(errno));
  tmp.keep();
}

namespace {

// What `dir` holds that is not an earlier result of `command`: "" when it may be replaced.
std::string foreign_content(const fs::path& dir, const std::string& command) {
  std::error_code ec;
  bool empty = true;
  std::string other;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    empty = false;
    const std::string name = e.path().filename().string();
    if (name == OutputDir::marker_name(command)) return "";
    if (name.rfind(".hinfcon-", 0) == 0) other = name.substr(9);
  }
  if (ec) return "cannot be read (" + ec.message() + ")";
  if (empty) return "";
  if (!other.empty()) return "holds a result of hinfcon " + other + ", not of hinfcon " + command;
  return "holds files that are not a result of hinfcon " + command +
         " (no .hinfcon-" + command + " marker); choose another directory or empty it";
}

}  // namespace

std::string OutputDir::marker_name(const std::string& command) { return ".hinfcon-" + command; }

OutputDir::OutputDir(const std::string& dir, const std::string& command, const std::string& option)
    : command_(command), option_(option) {
  fs::path p = fs::path(dir).lexically_normal();
  if (!p.empty() && !p.has_filename()) p = p.parent_path();  // "out/x/"
  if (p.empty() || p == "." || p == ".." || p == p.root_path())
    throw ConfigError(option + ": expected the name of a directory to create or replace, got '" +
                      dir + "'");
  final_ = p.string();
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st))
      throw ConfigError(option + " " + final_ + ": exists and is not a directory");
    const std::string why = foreign_content(p, command);
    if (!why.empty()) throw ConfigError(option + " " + final_ + ": " + why);
  }
  const fs::path parent = p.has_parent_path() ? p.parent_path() : fs::path(".");
  for (fs::path d = parent; !d.empty() && !fs::exists(d, ec); d = d.parent_path())
    created_parents_.dirs.push_back(d.string());
  fs::create_directories(parent, ec);
  tmp_path_ = (parent / (p.filename().string() + ".tmp-" + std::to_string(::getpid()))).string();
  fs::remove_all(tmp_path_, ec);
  tmp_ = std::make_unique<TemporaryPath>(tmp_path_);
  if (!fs::create_directory(tmp_path_, ec) || ec)
    throw ConfigError(option + " " + final_ + ": cannot create a directory beside it (" +
                      (ec ? ec.message() : std::string("it exists")) + ")");
}

OutputDir::CreatedParents::~CreatedParents() {
  if (keep) return;
  std::error_code ec;
  for (const std::string& d : dirs)
    if (!fs::remove(d, ec)) break;  // not empty (or already gone): leave it and its parents
}

// tmp_ (the temporary directory, unless commit() renamed it) goes first, then the parents it
// was created in (member order).
OutputDir::~OutputDir() = default;

void OutputDir::commit() {
  write_file_atomic(file(marker_name(command_)), "hinfcon " + command_ + " result\n");
  throw_if_interrupted();
  std::error_code ec;
  const fs::path to(final_);
  TemporaryPath old(final_ + ".old-" + std::to_string(::getpid()));
  if (fs::exists(to, ec)) {
    fs::rename(to, old.path(), ec);
    if (ec)
      throw ConfigError(option_ + " " + final_ + ": cannot move the earlier result aside: " +
                        ec.message());
  }
  fs::rename(tmp_path_, to, ec);
  if (ec) {
    std::error_code back;
    if (fs::exists(old.path(), back)) fs::rename(old.path(), to, back);
    if (back) old.keep();  // the earlier result stays under the old-… name rather than be lost
    throw ConfigError(option_ + " " + final_ + ": cannot rename the new result into place: " +
                      ec.message());
  }
  tmp_->keep();
  created_parents_.keep = true;
}

std::string fnv1a_hex(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace hinfcon
