// Progress for people and for cron logs: a one-line bar on a terminal,
// plain timestamped lines (about every 10 % or 10 s) otherwise, nothing with
// --quiet. Written to stderr.
#pragma once

#include <chrono>
#include <cstdint>

namespace landmesh {

class Progress {
 public:
  Progress(int64_t total, bool quiet);
  // Called once per finished tile, from one thread at a time.
  void tileDone(bool failed);
  void finish();

 private:
  void print(bool final);
  int64_t total_, done_ = 0, failed_ = 0;
  bool quiet_, terminal_;
  std::chrono::steady_clock::time_point start_, lastPrint_;
  int64_t lastPrintedDone_ = 0;
};

// "2026-12-13 14:02:11" in local time, for log lines.
const char* timestampNow(char (&buf)[32]);

}  // namespace landmesh
