// The scaffold every case of `dfc bench dds` (bench_dds.h) shares: its options, the DDS configs
// the transport cases compare, pairs of buses that meet over loopback, and the processes of the
// role cases: a scratch directory removed with what it holds, child specs for `dfc replay` /
// `dfc actor` processes of this binary on a tag unique to this process and case, and why a
// supervised child died, with the end of its log.
// Thread-safety: none; the bench runs its cases one after another on one thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/config.h"
#include "common/dds/dds_bus.h"
#include "common/status.h"
#include "deploy/cli/dds_flags.h"
#include "deploy/launcher/supervisor.h"
#include "learner/config.h"
#include "replay/wal.h"

namespace dfc::deploy::bench_dds {

struct Options {
  std::vector<std::string> cases = {"latency", "batches", "learner", "actors"};
  int sends = 50;
  double seconds = 2.0;  // per stream case and config
  int domain = 231;      // out of the way of real runs (they are also apart by tag)
  bool json = false;
  // learner: the agent and its size; random data of these dims.
  std::string agent = "fql";
  std::vector<std::string> presets = {"cpu-small"};
  std::vector<std::string> sets;
  int obs_dim = 29;
  int action_dim = 8;
  std::vector<int> threads = {1, 2};
  std::int64_t learner_steps = 500;
  std::int64_t warmup_steps = 50;
  int rounds = 2;  // of each variant, interleaved
  std::int64_t replay_rows = 100'000;
  int prefetch = 4;
  // actors
  std::string env = "pointmaze-medium-navigate-singletask-task1-v0";
  std::vector<int> actor_counts = {1, 2, 4};
  double actor_seconds = 3.0;
  // fanout (not run by default: 64 reader processes take a while)
  std::vector<int> fanout_counts = {1, 8, 32, 64};
  int fanout_rounds = 10;
  // --security: each transport and learner case also with DDS Security, in a scratch directory
  // that `dfc security init` makes (security_dir, set by Run).
  bool security = false;
  std::string security_dir;
  // batches: the transition stream again with the reader appending each batch to the replay's
  // write-ahead log (replay/wal.h) at these group-fsync settings (the log's defaults unless set),
  // in wal_dir (empty: a scratch directory under /tmp).
  std::string wal_dir;
  double wal_sync_ms = replay::WalOptions{}.sync_every_ms;
  int wal_sync_records = replay::WalOptions{}.sync_every_records;
  bool wal_inline_fsync = false;
  std::size_t wal_buffer_bytes = replay::WalOptions{}.buffer_bytes;
};

// What `dfc actor` and `dfc launch` use: DFC's exploration noise, the actor's default batch.
inline constexpr double kActorNoise = 0.3;
inline constexpr int kActorBatchRows = 64;

// Whether `--cases` names `name`.
bool Wants(const Options& o, const char* name);

// One DDS config of the transport cases.
struct Config {
  const char* name;
  dds::Tuning tuning;
  bool secured = false;  // DDS Security on (authenticated, access-controlled, encrypted)
};
inline constexpr Config kConfigs[] = {{"tuned", dds::Tuning::kLargeSamples},
                                      {"defaults", dds::Tuning::kLibraryDefaults},
                                      {"secured", dds::Tuning::kLargeSamples, true}};

// Two buses that meet (same domain and a tag unique to this process and case) over loopback.
struct Pair {
  std::unique_ptr<dds::DdsBus> writer, reader;
};
// Secured, the writer and the reader take the identities of the roles that use the topic.
StatusOr<Pair> MakePair(const Options& o, const Config& c, const std::string& what,
                        const std::string& writer_role, const std::string& reader_role);

// Until both ends see each other, up to 15 s (a secured pair authenticates first).
template <typename Pub, typename Sub>
bool WaitMatched(const Pub& pub, const Sub& sub);

// A fresh directory under /tmp for the children's data and logs, removed with what it holds.
class ScratchDir {
 public:
  static StatusOr<std::unique_ptr<ScratchDir>> Make();
  ~ScratchDir();
  const std::string& path() const { return path_; }

 private:
  explicit ScratchDir(std::string path) : path_(std::move(path)) {}
  std::string path_;
};

// Why a supervised child is gone, with the end of its log; empty while every child runs.
std::string DeadChild(Supervisor& sup, const std::string& log_dir);

// The DDS flags of a role case's children: the bench's domain, a tag unique to it.
DdsFlags RoleDds(const Options& o, const std::string& what);
// A child that is not restarted (a benchmark measures the run it started), with `dds`'s flags.
ChildSpec Child(std::string name, std::vector<std::string> args, const DdsFlags& dds);

// The learner case's run config: the agent, presets and overrides of the options.
StatusOr<learner::RunConfig> BenchConfig(const Options& o);

double Seconds(std::chrono::steady_clock::duration d);
std::string Join(const std::vector<int>& v);

// libgomp reads OMP_WAIT_POLICY once, at load: the only way to the passive policy for this
// process's learner is to start again with it set. Without it the learner's threads spin at
// their barriers against the replay process and whatever else runs (measured on 2 cores under
// load: 9 instead of 123 steps/s on 2 threads), and `dfc launch` starts its learner passive.
// A policy the user set is kept. Returns only when the exec failed.
void ReexecWithPassiveOpenMp();

template <typename Pub, typename Sub>
bool WaitMatched(const Pub& pub, const Sub& sub) {
  for (int i = 0; i < 3000; ++i) {
    if (pub.matched() > 0 && sub.matched() > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

}  // namespace dfc::deploy::bench_dds
