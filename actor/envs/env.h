// Env: one episode-based environment instance, the interface actors, collectors, evaluation and
// benchmarks drive. An Env owns its simulation state (for MuJoCo tasks one mjData; the mjModel is
// shared, read-only, by every instance of the same task) and its own random stream, re-seeded by
// Reset, so an episode is a pure function of (seed, actions).
//
// Call order: Reset, then Step until a result says terminated or truncated, then Reset again.
// Step after the end of an episode is a programmer error (checked).
// Thread-safety: none per instance; distinct instances may run on distinct threads.
#pragma once

#include <cstdint>
#include <string>

namespace dfc::actor {

struct EnvSpec {
  std::string name;
  int obs_dim = 0;
  int action_dim = 0;  // actions live in [-1, 1]^action_dim
  int qpos_dim = 0;    // what datasets store beside the observation (OGBench's qpos / qvel)
  int qvel_dim = 0;
  int max_episode_steps = 0;
};

// The outcome of one Step. reward, success and terminated follow OGBench's singletask 'pre'
// timing: they are judged on the state before the action, as the datasets are labelled.
struct StepResult {
  float reward = 0;
  bool terminated = false;  // a true end (success): no bootstrapping past it
  bool truncated = false;   // time limit, or the simulator refused the state (see warnings)
  bool success = false;
};

class Env {
 public:
  virtual ~Env() = default;
  virtual const EnvSpec& spec() const = 0;

  // Starts an episode from `seed`; writes the first observation (obs_dim floats).
  virtual void Reset(std::uint64_t seed, float* obs) = 0;

  // Applies `action` (action_dim floats; values outside [-1, 1] are clipped, non-finite values
  // make the simulator refuse the step) and writes the next observation.
  virtual StepResult Step(const float* action, float* obs) = 0;

  // The simulator state the datasets store (qpos_dim / qvel_dim floats), as of now.
  virtual void GetQpos(float* qpos) const = 0;
  virtual void GetQvel(float* qvel) const = 0;

  // Steps the simulator refused (MuJoCo's bad qpos / qvel / qacc warnings) since construction;
  // each one ended its episode as truncated.
  virtual std::int64_t simulator_warnings() const = 0;
  // Steps taken in the current episode.
  virtual int episode_step() const = 0;
};

}  // namespace dfc::actor
