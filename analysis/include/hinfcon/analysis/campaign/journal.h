#pragma once
// The journal of a campaign (issue 19, "nothing lost"): every finished point is appended as one
// line (point_result.h's record, one write(2) on an O_APPEND descriptor) as soon as it is known,
// so a campaign killed at any moment loses only the points in flight. Reopened, it gives back
// every intact record by its key (the hash of what ran, so a changed campaign reuses exactly the
// points that did not change); a damaged line (cut by a kill) is skipped and counted.
#include <map>
#include <string>

#include "hinfcon/analysis/campaign/point_result.h"

namespace hinfcon::campaign {

class Journal {
 public:
  // Opens (creating if missing) the journal at `path` and reads its records. ConfigError when
  // the file cannot be opened.
  explicit Journal(const std::string& path);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const PointResult* find(const std::string& key) const;
  // Appends one record and keeps it; ConfigError when the write fails.
  void append(const std::string& key, const PointResult& r);

  std::size_t size() const { return records_.size(); }
  std::size_t damaged() const { return damaged_; }
  const std::map<std::string, PointResult>& records() const { return records_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::map<std::string, PointResult> records_;
  std::size_t damaged_ = 0;
};

}  // namespace hinfcon::campaign
