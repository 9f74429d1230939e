#include "deploy/launcher/stop_signal.h"

#include <csignal>

namespace dfc::deploy {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnStopSignal(int /*sig*/) { g_stop.store(true); }

}  // namespace

const std::atomic<bool>& InstallStopSignals() {
  struct sigaction sa = {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return g_stop;
}

}  // namespace dfc::deploy
