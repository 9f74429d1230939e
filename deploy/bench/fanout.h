// Weights fan-out: one policy writer and N reader processes, for `dfc bench dds --cases fanout`
// (dds_fanout.cc) and the namespace test of the multicast option (tests/integration/
// fanout_multicast_test.cc). What it owns:
//   - the reader role (`dfc bench dds-reader`, fanout_cmd.cc): a dfc_policy subscriber that appends
//     one line "VERSION NS" to a file per sample it takes, NS the steady clock (CLOCK_MONOTONIC,
//     one clock for every process of the host, whatever network namespace it is in) when Take
//     returned the sample. SIGUSR1 makes it stop taking (its reader cache keeps the newest
//     sample, as an actor busy stepping would), SIGUSR2 makes it take again;
//   - ReaderLogs: the writer's view of those files, read as they grow;
//   - PublishRounds: one Write per round, then a wait until every reader it waits on has the
//     version; the Write call's own time and the time from the call to the last reader.
// The writer never waits on a reader it was not told to wait on (a stopped one): if Write itself
// waited on it, the round's Write would come back late or with a timeout, which is what the
// bench's stalled variants and the fast test (tests/deploy/fanout_stalled_reader_test.cc) watch.
// Thread-safety: none; one thread runs a writer or a reader.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/transport/bus.h"
#include "common/transport/messages.h"

namespace dfc::deploy::bench_dds {

// The paper's one-step policy (obs 29 + noise 8 in, 4 x 512, 8 out, weights and biases: 811,528
// floats, 3.25 MB), all weights 0.001, version 0 and not sealed.
transport::PolicyWeights PaperPolicy();

// The reader loop: subscribes on `bus`, logs every sample it takes to `out_path` (created or
// truncated) until SIGINT / SIGTERM. Returns the exit code.
int RunFanoutReader(transport::Bus& bus, const std::string& out_path);

// The reader files, read incrementally: which versions each reader has taken, and when.
class ReaderLogs {
 public:
  explicit ReaderLogs(std::vector<std::string> paths);
  ~ReaderLogs();
  ReaderLogs(const ReaderLogs&) = delete;
  ReaderLogs& operator=(const ReaderLogs&) = delete;
  // Reads what the readers appended since the last call.
  void Poll();
  // The steady-clock time reader `i` took `version`, in ns since the clock's epoch; -1 if not yet.
  std::int64_t TakenAt(int i, std::int64_t version) const;
  int size() const { return static_cast<int>(paths_.size()); }

 private:
  std::vector<std::string> paths_;
  std::vector<int> fds_;               // open once a reader has created its file; -1 before
  std::vector<std::int64_t> offsets_;  // bytes consumed per file
  std::vector<std::string> partial_;   // an unfinished last line per file
  std::vector<std::map<std::int64_t, std::int64_t>> taken_;  // version -> ns, per reader
};

struct Round {
  std::int64_t version = 0;
  double write_ms = 0;      // the Write call, wall time
  double write_cpu_ms = 0;  // the CPU time of the calling thread in it (the rest is waiting)
  double to_last_ms = 0;  // from the Write call to the last waited-on reader's Take (complete only)
  bool complete = false;  // every waited-on reader took the version within the timeout
  Status write = Status::Ok();
};

// `rounds` rounds of versions first_version, first_version + 1, ...: seals `w` with the version
// (not timed, as the learner seals before it writes), times the Write, then polls `logs` every
// 2 ms until every reader in `wait_on` has the version or `timeout` passes; the next round starts
// once this one is done. Rounds whose Write failed are kept, with the error.
std::vector<Round> PublishRounds(transport::Publisher<transport::PolicyWeights>& pub,
                                 transport::PolicyWeights& w, ReaderLogs& logs,
                                 const std::vector<int>& wait_on, int rounds,
                                 std::int64_t first_version, std::chrono::milliseconds timeout);

// The q-quantile (0..1, nearest rank) of `v`; 0 for none.
double Quantile(std::vector<double> v, double q);

}  // namespace dfc::deploy::bench_dds
