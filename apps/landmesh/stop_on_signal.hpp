// SIGTERM and SIGINT end a landmesh run cleanly: the handler only records
// the signal, and the run (RunConfig::stop) takes no new tile, finishes or
// drops the tiles in flight (every file is written atomically) and returns;
// the application then prints one line and exits 128 + the signal's number
// (143, 130), as a shell reports a process the signal ended. A second
// signal ends the process at once (the default action is restored after
// the first): that is safe too, since nothing half-written has a final name.
#pragma once

#include <atomic>

namespace landmesh::app {

// Installs the handlers (process-wide) and returns the flag they set: 0
// until a signal came, then its number.
const std::atomic<int>* stopOnTerminationSignals();

// "SIGTERM", "SIGINT", or "signal N".
const char* signalName(int signal);

}  // namespace landmesh::app
