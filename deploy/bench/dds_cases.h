// The cases of `dfc bench dds` (bench_dds.h describes what each measures), one file each:
//   dds_latency.cc   PolicyLatency: one JSON line per config
//   dds_batches.cc   TransitionRate, TransitionRateWithWal, SampleBatchRate: one JSON line per
//                    config
//   dds_learner.cc   LearnerCase: one JSON line per OpenMP thread count
//   dds_actors.cc    ActorsCase: one JSON line per actor count
//   dds_fanout.cc    FanoutCase: one JSON line per reader count and variant (printed there too)
// and dds_print.cc, which runs the cases --cases names and prints their tables (or the lines, with
// --json). Their shared scaffold (options, bus pairs, child processes) is dds_scaffold.h.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "common/status.h"
#include "deploy/bench/dds_scaffold.h"

namespace dfc::deploy::bench_dds {

StatusOr<nlohmann::json> PolicyLatency(const Options& o, const Config& c);
StatusOr<nlohmann::json> TransitionRate(const Options& o, const Config& c);
// The same stream, the reader appending each batch it takes to a write-ahead log
// (AppendTransitionBatch, the group-fsync rule; DropThrough keeps the log small, as snapshots
// would), interleaved with the log off on the same pair (off, on, on, off, half of --seconds
// each): received_per_s with the log, log_off_per_s without, vs_log_off their ratio. Run for the
// tuned config only.
// Batches of `rows` rows of obs_dim / action_dim: the 256-row case above, and an actor's 64-row
// batches of antmaze (29 / 8) and a point maze (2 / 2).
StatusOr<nlohmann::json> TransitionRateWithWal(const Options& o, const Config& c, int rows,
                                               int obs_dim, int action_dim);
StatusOr<nlohmann::json> SampleBatchRate(const Options& o, const Config& c);
StatusOr<std::vector<nlohmann::json>> LearnerCase(const Options& o);
StatusOr<std::vector<nlohmann::json>> ActorsCase(const Options& o);
StatusOr<std::vector<nlohmann::json>> FanoutCase(const Options& o);

// The cases `--cases` names, in turn, printed (dds_print.cc); an error stops the run.
Status RunTransportCases(const Options& o);  // latency and batches: one table
Status RunLearnerCase(const Options& o);
Status RunActorsCase(const Options& o);
Status RunFanoutCase(const Options& o);

}  // namespace dfc::deploy::bench_dds
