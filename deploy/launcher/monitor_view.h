// What `dfc monitor` prints: dfc's processes (their newest status, StatusBoard) and every other
// DDS participant on the domain, as a text table for people or a JSON object for scripts. Pure
// functions of a MonitorView; the command (monitor_cmd.cc) gathers it.
//
// Table columns: role, id, host, pid, state, steps, a rate (learner steps_per_s, actor
// env_steps_per_s, replay inserts_per_s), policy version, age of the status in seconds, the
// process's DDS participant name (as in the participants table; "-" when none is on the domain),
// and a role's own figures: replay size, can_insert, limiter cursor and the time its limiter held
// inserts and samples back per call (insert_blocked / sample_blocked, "(held)" while one waits:
// Reverb's RateLimiterInfo, replay/rate_limiter.h) and, with its write-ahead log on, the log's
// bytes and sync lag (wal, wal_lag); the learner's critic, flow critic and actor losses; an
// actor's success rate, weights age and the batches it re-sent (resent). Below it, each non-empty
// last_error, then the DDS participants that publish no dfc status (ddsperf, a DDS tool, a dfc
// process that has not published yet). With no dfc status at all, the table says which domain and
// tag the monitor listened on and lists the runs `dfc launch` recorded on this host (run_index.h)
// with the flags that reach each.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/dds/participants.h"
#include "deploy/launcher/run_index.h"
#include "deploy/launcher/status_board.h"

namespace dfc::deploy {

// Where the monitor listened, and the runs it can point to when it heard nothing there.
struct ListenedOn {
  int domain = 0;
  std::string tag;              // empty: untagged processes only
  std::string run_index;        // the index file read (RunIndexPath), empty when none
  std::vector<RunRecord> runs;  // RecentRunsOn this host, newest first
};

struct MonitorView {
  std::vector<SeenStatus> processes;               // StatusBoard::Snapshot's order
  std::vector<dds::ParticipantInfo> participants;  // every participant but the monitor's own
  ListenedOn listened;
};

// A process whose participant has left the domain (a clean exit, or a lease that expired after
// a crash) is shown "gone" and dropped kGoneDropS seconds after its last status.
constexpr double kGoneDropS = 60;

// True while the process behind `seen` still has a participant on the domain: one named
// "dfc/<tag>/<role>/<id>/<incarnation>" with its role and id, or (a participant without a dfc
// name) one with its pid on its host.
bool Alive(const SeenStatus& seen, const std::vector<dds::ParticipantInfo>& participants);

// The participant Alive finds for `seen`, or nullptr.
const dds::ParticipantInfo* ParticipantOf(const SeenStatus& seen,
                                          const std::vector<dds::ParticipantInfo>& participants);

// The view of a snapshot: gone processes older than kGoneDropS left out.
MonitorView MakeView(std::vector<SeenStatus> processes,
                     std::vector<dds::ParticipantInfo> participants);

// True when `participant` is the process behind one of `processes`: the same pid, on the same host
// where the status names one. (Statuses carry no DDS identity, only what the process says.)
bool PublishesStatus(const std::vector<SeenStatus>& processes,
                     const dds::ParticipantInfo& participant);

// {"processes": [{role, id, incarnation, host, pid, state, alive, name, steps, policy_version,
// age_s, metrics: {name: value}, last_error}], "participants": [{name, process, pid, host,
// has_status}]}. `state` is the process's last; `alive` is Alive (the table shows "gone").
// Participants lists every one; has_status says whether PublishesStatus holds. Non-finite metric
// values are null (JSON has no NaN).
nlohmann::ordered_json ToJson(const MonitorView& view);

// `title` on the first line, then the tables described above; ends with a newline.
std::string FormatTable(const MonitorView& view, const std::string& title);

}  // namespace dfc::deploy
