// Helpers for tests that talk over a transport::Bus: waiting with a deadline (discovery takes time
// over DDS; in process the waits return at once), taking until n messages arrived, and sealed
// sample messages. The Bus contract suite (bus_contract.h) and the role tests use them.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "common/transport/bus.h"

namespace dfc::transport::testing {

inline bool WaitUntil(const std::function<bool()>& done, double seconds = 10.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

// Takes from `sub` until `n` messages arrived or `seconds` passed.
template <typename T>
std::vector<T> TakeAtLeast(Subscriber<T>& sub, std::size_t n, double seconds = 10.0) {
  std::vector<T> got;
  WaitUntil(
      [&] {
        sub.Wait(std::chrono::milliseconds(10));
        sub.Take(got, 1 << 20);
        return got.size() >= n;
      },
      seconds);
  return got;
}

inline PolicyWeights MakeWeights(std::int64_t version, std::size_t n) {
  PolicyWeights w;
  w.version = version;
  w.obs_dim = 2;
  w.action_dim = 2;
  w.hidden = {8, 8};
  w.exploration_noise = 0.25;  // neither fql's 0 nor dfc's 0.3: a receiver that reads it says so
  w.matmul_precision = 1;      // bf16_inference: not the default, so a lost field shows
  w.learner_precision = "avx512_bf16 / bf16_inference";
  w.weights.resize(n);
  for (std::size_t i = 0; i < n; ++i) w.weights[i] = 0.001f * static_cast<float>(i) + version;
  Seal(w);
  return w;
}

inline TransitionBatch MakeTransitions(std::uint32_t actor, std::uint64_t seq, int rows) {
  TransitionBatch b;
  b.actor_id = actor;
  b.incarnation = 3;
  b.seq = seq;
  b.policy_version = 40 + static_cast<std::int64_t>(seq);
  b.obs_dim = 2;
  b.action_dim = 2;
  for (int r = 0; r < rows; ++r) {
    const float obs[2] = {float(r), float(seq)}, act[2] = {0.5f, -0.5f}, next[2] = {1, 2};
    b.Append({.observations = obs,
              .actions = act,
              .rewards = -1.0f,
              .next_observations = next,
              .masks = 1.0f,
              .terminals = r + 1 == rows ? 1.0f : 0.0f});
  }
  Seal(b);
  return b;
}

}  // namespace dfc::transport::testing
