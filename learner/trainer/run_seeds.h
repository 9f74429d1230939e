// The seeds a training run derives from its config's `seed`, named, with why each is what it is.
// Their values are part of every result: a checkpoint stores the sampler's stream, eval.csv the
// episodes evaluated, so changing one changes every run's numbers (tests/bench/same_results.sh
// compares checkpoints bit for bit). None of the offsets is special beyond that; they only have to
// keep the streams apart.
//
// Constants and pure functions; safe from any thread.
#pragma once

#include <cstdint>

namespace dfc::learner {

// `dfc train`'s batch sampler (TableBatchSource) draws from seed + 7919, a prime offset, so that
// its stream is not the agent's own (Rng(seed): the noise of its flows and actors). `dfc bench
// dds` times the same loop and seeds its sampler the same way.
inline constexpr std::uint64_t kTableSamplerSeedOffset = 7919;
inline std::uint64_t TableSamplerSeed(std::int64_t seed) {
  return static_cast<std::uint64_t>(seed) + kTableSamplerSeedOffset;
}

// The learner role's sampler Rng draws nothing (its batches come from the replay), but a
// checkpoint holds a sampler stream in every run, so that `dfc train` and the learner role write
// one format and either can resume or --init-from the other's. Seeded with 0 from the start:
// every learner checkpoint already holds that stream.
inline constexpr std::uint64_t kRemoteSamplerSeed = 0;

// `dfc train`'s in-process evaluation (TrainEval) at step S runs its episodes from seed
// seed * 1000003 + 17 + S: a stream of its own (never the agent's or the sampler's, so evaluating
// does not change the training), the large prime factor keeping the episode seeds of runs with
// nearby seeds far apart.
inline constexpr std::uint64_t kTrainEvalSeedFactor = 1000003;
inline constexpr std::uint64_t kTrainEvalSeedOffset = 17;
inline std::uint64_t TrainEvalSeed(std::int64_t seed, std::int64_t step) {
  return static_cast<std::uint64_t>(seed) * kTrainEvalSeedFactor + kTrainEvalSeedOffset +
         static_cast<std::uint64_t>(step);
}

// The learner role's evaluation request R (R = its step + 1) asks the actors for episodes from
// seed * 7919 + R: one fresh seed per request (each actor offsets it by its own id,
// actor/actor_process.cc, so no two evaluate the same episodes), different across run seeds.
inline constexpr std::uint64_t kEvalRequestSeedFactor = 7919;
inline std::uint64_t EvalRequestSeed(std::int64_t seed, std::uint64_t request_id) {
  return static_cast<std::uint64_t>(seed) * kEvalRequestSeedFactor + request_id;
}

}  // namespace dfc::learner
