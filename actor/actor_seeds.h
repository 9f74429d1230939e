// The seeds an actor process derives from its run seed, its id and its incarnation (how many
// times the launcher restarted it), named, with why each is what it is. Their values are part of
// every online result (which episodes an actor plays, which noise it explores with), so they keep
// the numbers they always had. The multipliers are large odd constants (the first the 64-bit
// golden ratio, the others primes) only so that nearby seeds, ids and incarnations give streams
// far apart; nothing else is special about them.
//
// Pure functions; safe from any thread.
#pragma once

#include <cstdint>

namespace dfc::actor {

// The exploration-noise stream: a restarted actor (incarnation + 1) draws fresh noise instead of
// repeating what its previous life sent, and no two actors of a run share a stream.
inline std::uint64_t ActorNoiseSeed(std::uint64_t seed, std::uint32_t id,
                                    std::uint32_t incarnation) {
  return seed * 0x9E3779B97F4A7C15ull + id * 7919ull + incarnation;
}

// The first episode's reset seed (later episodes count up from it): different per actor and per
// incarnation, so the actors of a run, and a restarted one, do not replay the same start states.
inline std::uint64_t ActorEpisodeSeed(std::uint64_t seed, std::uint32_t id,
                                      std::uint32_t incarnation) {
  return seed * 1000003ull + id * 10007ull + incarnation * 101ull;
}

// The episodes of the learner's evaluation request (seed: the request's, learner/trainer/
// run_seeds.h EvalRequestSeed) that actor `id` runs: offset per actor, so that the actors
// answering one request evaluate different episodes.
inline std::uint64_t ActorEvalSeed(std::uint64_t request_seed, std::uint32_t id) {
  return request_seed + 1000003ull * id;
}

}  // namespace dfc::actor
