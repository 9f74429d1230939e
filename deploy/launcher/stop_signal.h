// SIGINT / SIGTERM as a flag the long-running roles poll: the first signal asks for a clean stop
// (flush, snapshot, final status); the handler only stores to an atomic, as a handler must.
#pragma once

#include <atomic>

namespace dfc::deploy {

// Installs the handlers (idempotent) and returns the flag they set.
const std::atomic<bool>& InstallStopSignals();

}  // namespace dfc::deploy
