#include "deploy/cli/monitor_cmd.h"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/dds_bus.h"
#include "common/dds/participants.h"
#include "deploy/cli/command.h"
#include "deploy/cli/dds_flags.h"
#include "deploy/launcher/monitor_view.h"
#include "deploy/launcher/run_index.h"
#include "deploy/launcher/status_board.h"

namespace dfc::deploy {
namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  DdsFlags dds;
  double interval_s = 1.0;
  bool once = false;
  bool json = false;
  double wait_s = 2.0;
};

constexpr char kCommand[] = "monitor";
constexpr std::size_t kRunsListed = 10;

std::string Hostname() {
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  return host;
}

std::string Title(const Options& o) {
  char clock[16];
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  std::strftime(clock, sizeof(clock), "%H:%M:%S", &local);
  std::string title = "dfc monitor  domain " + std::to_string(o.dds.domain) + "  tag " +
                      (o.dds.tag.empty() ? "(none)" : o.dds.tag) + "  " + clock;
  if (!o.once) title += "  (Ctrl-C quits)";
  return title;
}

// The monitor's DDS side and what it has heard: a bus on the user's domain and tag, its status
// reader, the built-in topic watcher (both hold the bus's participant, so any order of
// destruction is safe) and the newest status per process.
struct Watch {
  std::unique_ptr<dds::DdsBus> bus;
  std::unique_ptr<transport::Subscriber<transport::ProcessStatus>> statuses;
  std::unique_ptr<dds::ParticipantWatcher> participants;
  StatusBoard board;

  // Takes statuses into the board as they come, until `deadline`.
  void CollectUntil(Clock::time_point deadline) {
    std::vector<transport::ProcessStatus> received;
    for (;;) {
      received.clear();
      statuses->Take(received, 1024);
      board.Update(received, Clock::now());
      const Clock::time_point now = Clock::now();
      if (now >= deadline) return;
      statuses->Wait(std::chrono::ceil<std::chrono::milliseconds>(deadline - now));
    }
  }
};

StatusOr<Watch> Open(const Options& o) {
  Watch w;
  DFC_ASSIGN_OR_RETURN_CTX(w.bus, MakeBus(o.dds, "monitor"), "the monitor's DDS participant");
  DFC_ASSIGN_OR_RETURN_CTX(w.statuses, w.bus->StatusSubscriber(), "reading dfc_status");
  DFC_ASSIGN_OR_RETURN_CTX(w.participants, dds::ParticipantWatcher::Create(*w.bus),
                           "watching DDS's built-in participant topic");
  return w;
}

// One print of everything known now: a JSON line, or the table (after clearing a terminal).
Status Print(const Options& o, Watch& w, bool terminal) {
  DFC_ASSIGN_OR_RETURN(auto participants, w.participants->List());
  MonitorView view = MakeView(w.board.Snapshot(Clock::now()), std::move(participants));
  view.listened.domain = o.dds.domain;
  view.listened.tag = o.dds.tag;
  if (view.processes.empty()) {
    // Nothing heard: point to the runs this host launched (a run's default tag is not the
    // monitor's default, no tag).
    view.listened.run_index = RunIndexPath();
    if (auto runs = ReadRunIndex(view.listened.run_index); runs.ok()) {
      view.listened.runs = RecentRunsOn(*runs, Hostname(), kRunsListed);
    }
  }
  if (o.json) {
    // replace, not throw, on invalid UTF-8: a status's strings are cut at byte bounds on the wire
    std::cout << ToJson(view).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
              << std::endl;
    return Status::Ok();
  }
  if (terminal) std::cout << "\x1b[H\x1b[2J";  // cursor home, clear screen
  std::cout << FormatTable(view, Title(o));
  if (!terminal && !o.once) std::cout << "\n";  // tables in a log or pipe stay apart
  std::cout << std::flush;
  return Status::Ok();
}

int Run(const Options& o) {
  StatusOr<Watch> watch = Open(o);
  if (!watch.ok()) return Fail(kCommand, watch.status().message());
  Watch& w = *watch;
  const bool terminal = !o.json && isatty(STDOUT_FILENO) == 1;
  const auto seconds = [](double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  };

  if (o.once) {
    w.CollectUntil(Clock::now() + seconds(o.wait_s));
    const Status printed = Print(o, w, /*terminal=*/false);
    return printed.ok() ? 0 : Fail(kCommand, printed.message());
  }
  // until interrupted (SIGINT's default action: the monitor has nothing to flush)
  for (;;) {
    w.CollectUntil(Clock::now() + seconds(o.interval_s));
    if (const Status printed = Print(o, w, terminal); !printed.ok())
      return Fail(kCommand, printed.message());
  }
}

}  // namespace

void AddMonitorCommand(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "monitor",
      "Live view of a run: every dfc process's status (dfc_status) and every other DDS "
      "participant on the domain and tag; hearing none, it lists the runs `dfc launch` recorded "
      "on this host ($XDG_STATE_HOME/dfc/runs.jsonl) with the --domain / --tag of each");
  AddDdsFlags(*cmd, o->dds);
  cmd->add_option("--interval", o->interval_s, "Seconds between redraws")
      ->check(CLI::Range(0.05, 3600.0))
      ->capture_default_str();
  cmd->add_flag("--once", o->once, "Print once, after --wait seconds of discovery, and exit");
  cmd->add_flag("--json", o->json,
                "JSON instead of the table: one object per print, {\"processes\": [...], "
                "\"participants\": [...]}");
  cmd->add_option("--wait", o->wait_s,
                  "With --once: seconds to discover processes and receive statuses first")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
