#include "landmesh/pipeline/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <ctime>

namespace landmesh {

const char* timestampNow(char (&buf)[32]) {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

Progress::Progress(int64_t total, bool quiet)
    : total_(total), quiet_(quiet), terminal_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()), lastPrint_(start_) {}

void Progress::tileDone(bool failed) {
  ++done_;
  failed_ += failed;
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double sinceLast = std::chrono::duration<double>(now - lastPrint_).count();
  if (terminal_) {
    if (sinceLast > 0.1 || done_ == total_) print(false);
  } else if (sinceLast >= 10.0 || (done_ - lastPrintedDone_) * 10 >= total_) {
    print(false);
  }
}

void Progress::print(bool final) {
  const auto now = std::chrono::steady_clock::now();
  lastPrint_ = now;
  lastPrintedDone_ = done_;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
  const double left = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0.0;
  char ts[32];
  if (terminal_) {
    const int width = 30;
    const int filled = total_ > 0 ? static_cast<int>(width * done_ / total_) : width;
    std::fprintf(stderr, "\r[%.*s%*s] %lld/%lld tiles, %.1f tiles/s, %.0f s left%s", filled,
                 "##############################", width - filled, "", static_cast<long long>(done_),
                 static_cast<long long>(total_), rate, left, failed_ ? " (failures)" : "");
    if (final) std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "%s landmesh: %lld/%lld tiles done (%lld failed), %.1f tiles/s, %.0f s left\n",
                 timestampNow(ts), static_cast<long long>(done_), static_cast<long long>(total_),
                 static_cast<long long>(failed_), rate, left);
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (quiet_) return;
  if (terminal_) print(true);
  else if (lastPrintedDone_ != done_) print(true);
}

}  // namespace landmesh
