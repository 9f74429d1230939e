// `dfc bench dds`: what the Cyclone DDS bus (common/dds) costs, with dfc's tuned loopback config
// beside Cyclone's own sizes (lo only, nothing else tuned) in the same run:
//   policy    latency of the paper-size one-step policy (obs 29, act 8, 4 x 512: 811,528 floats,
//             3.25 MB a sample) from Write to Take returning it (serialisation, loopback UDP,
//             deserialisation and the copy into the message), median / p90 / max over --sends
//             sends, each sent once the previous one arrived (5 warm-up sends not counted);
//   streams   transition batches (256 rows of obs 29 / act 8, 70.7 KB) and sample batches (256
//             rows, 69.6 KB) per second: one writer thread as fast as a window of batches in
//             flight allows (32 transition batches; 8 sample batches, the learner's credit), one
//             reader thread taking; `lost` counts batches keep-last replaced (0 expected); and,
//             tuned only, the transition stream with the reader appending each batch to the
//             replay's write-ahead log (replay/wal.h; --wal-dir, --wal-sync-ms,
//             --wal-sync-records, --wal-inline-fsync), interleaved off, on, on, off with the log
//             off on the same pair: vs_log_off is the log's cost against the DDS path's rate;
// Both ends are buses in this process, each its own Cyclone domain instance talking over loopback
// UDP (common/dds/participant.h): the network path of two processes on one host, without a
// second process.
// The role cases run the real roles as processes of this binary (unique --tag per case, data and
// logs in a /tmp directory removed at the end), each against a baseline measured in the same run:
//   learner   gradient steps/s of the same agent and config (default FQL, cpu-small: [256, 256],
//             batch 256, on random obs 29 / act 8 data), (a) sampling a replay::ReplayTable in
//             process (`dfc train`'s learner::Trainer) and (b) learner::LearnerProcess, the
//             `dfc learner` code, fed by a `dfc replay` process through the credit protocol with
//             prefetch;
//             the ratio b / a (target >= 0.95), per OpenMP thread count, from interleaved rounds
//             (a, b, b, a, ...) so drifting load weighs on both;
//   actors    env steps/s of N `dfc actor` processes (OMP_WAIT_POLICY=passive, as `dfc launch`
//             starts them) collecting into this process, which plays the learner (weights,
//             collect = 1) and the replay (drains the transitions); aggregate and per actor,
//             against one thread stepping env + policy with no DDS (the bare loop).
//   fanout    the paper-size policy from this process to N `dfc bench dds-reader` processes
//             (N in --fanout-counts, default 1, 8, 32, 64) over loopback unicast: the Write
//             call's time and the time to the last reader, healthy and with one reader not
//             taking or SIGSTOPped (dds_fanout.cc); only when --cases names it.
// --cases picks among latency, batches, learner, actors, fanout. This file is the command (its
// flags); each case is a file of its own (dds_cases.h), over one shared scaffold (dds_scaffold.h).
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddBenchDdsCommand(CLI::App& bench);

}  // namespace dfc::deploy
