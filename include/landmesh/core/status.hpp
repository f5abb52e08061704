// Status: the error value that travels through landmesh instead of exceptions.
//
// Kernels (grid, simplify, cut, stitch) never fail on valid plain data and do
// not return a Status; adapters (GDAL, TurboJPEG, zstd, files) and the
// pipeline do. The kind maps directly onto the process exit status of the
// command line contract: 2 for bad usage or bad input (said before any work),
// 1 for a failure while running (I/O, a tile that could not be built).
#pragma once

#include <string>
#include <utility>

namespace landmesh {

enum class StatusKind : int {
  kOk = 0,
  kRuntime = 1,   // failure while running: exit status 1
  kBadInput = 2,  // bad usage or bad input: exit status 2
};

class [[nodiscard]] Status {
 public:
  Status() = default;
  static Status ok() { return {}; }
  static Status badInput(std::string message) { return {StatusKind::kBadInput, std::move(message)}; }
  static Status runtime(std::string message) { return {StatusKind::kRuntime, std::move(message)}; }

  bool isOk() const { return kind_ == StatusKind::kOk; }
  explicit operator bool() const { return isOk(); }
  StatusKind kind() const { return kind_; }
  int exitCode() const { return static_cast<int>(kind_); }
  const std::string& message() const { return message_; }

  // Returns a copy whose message is prefixed with `context + ": "`.
  Status withContext(const std::string& context) const {
    if (isOk()) return *this;
    return {kind_, context + ": " + message_};
  }

 private:
  Status(StatusKind kind, std::string message) : kind_(kind), message_(std::move(message)) {}
  StatusKind kind_ = StatusKind::kOk;
  std::string message_;
};

}  // namespace landmesh

#define LANDMESH_RETURN_IF_ERROR(expr)              \
  do {                                             \
    ::landmesh::Status landmesh_status_ = (expr);  \
    if (!landmesh_status_.isOk()) return landmesh_status_; \
  } while (0)
