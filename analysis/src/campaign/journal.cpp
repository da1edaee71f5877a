#include "hinfcon/analysis/campaign/journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "hinfcon/common/error.h"

namespace hinfcon::campaign {

Journal::Journal(const std::string& path) : path_(path) {
  {
    std::ifstream in(path);
    std::string line;
    // getline also returns a last line without its newline: a record cut by a kill, which the
    // checksum rejects.
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      const auto rec = decode_record(line);
      if (rec)
        records_[rec->first] = rec->second;
      else
        ++damaged_;
    }
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw ConfigError("campaign journal " + path + ": cannot open: " + std::strerror(errno));
  // A cut last line must not glue onto the next record: start a fresh line.
  const off_t end = ::lseek(fd_, 0, SEEK_END);
  if (end > 0) {
    char last = '\n';
    std::ifstream tail(path, std::ios::binary);
    tail.seekg(end - 1);
    tail.get(last);
    if (last != '\n' && ::write(fd_, "\n", 1) != 1)
      throw ConfigError("campaign journal " + path + ": cannot write: " + std::strerror(errno));
  } else {
    const std::string head = "# hinfcon campaign journal: one finished point per line\n";
    if (::write(fd_, head.data(), head.size()) != static_cast<ssize_t>(head.size()))
      throw ConfigError("campaign journal " + path + ": cannot write: " + std::strerror(errno));
  }
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

const PointResult* Journal::find(const std::string& key) const {
  const auto it = records_.find(key);
  return it == records_.end() ? nullptr : &it->second;
}

void Journal::append(const std::string& key, const PointResult& r) {
  const std::string line = encode_record(key, r) + "\n";
  const ssize_t n = ::write(fd_, line.data(), line.size());
  if (n != static_cast<ssize_t>(line.size()))
    throw ConfigError("campaign journal " + path_ + ": cannot append: " + std::strerror(errno));
  records_[key] = r;
}

}  // namespace hinfcon::campaign
