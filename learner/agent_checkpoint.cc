#include "learner/agent_checkpoint.h"

#include <cstring>

#include "common/checkpoint/checkpoint_io.h"
#include "learner/agent_options.h"
#include "learner/checkpoint_numerics.h"
#include "learner/config.h"

namespace dfc::learner {

// Checkpoint contents: every agent buffer and counter, both RNG streams, the effective config,
// the numerics that ran (checkpoint_numerics.h).
checkpoint::Checkpoint MakeCheckpoint(Agent& agent, const Rng& sampler,
                                      const std::string& config_text, std::int64_t step) {
  checkpoint::Checkpoint ckpt;
  ckpt.set_step(step);
  ckpt.set_config_text(config_text);
  ckpt.set_created_by("dfc");
  RecordNumerics(agent.options().matmul_precision, &ckpt);
  checkpoint::SetCounter(&ckpt, "env/obs_dim", agent.options().obs_dim);
  checkpoint::SetCounter(&ckpt, "env/action_dim", agent.options().action_dim);
  for (const auto& t : agent.State()) checkpoint::AddTensor(&ckpt, t.name, {t.data, t.size});
  for (const auto& [name, value] : agent.Counters()) checkpoint::SetCounter(&ckpt, name, *value);
  std::uint64_t words[2 * Rng::kStateWords];
  agent.rng().SaveState(words);
  sampler.SaveState(words + Rng::kStateWords);
  ckpt.set_rng_state(std::string(reinterpret_cast<const char*>(words), sizeof(words)));
  return ckpt;
}

Status RestoreCheckpoint(const checkpoint::Checkpoint& ckpt, Agent& agent, Rng& sampler) {
  for (const auto& t : agent.State()) {
    DFC_RETURN_IF_ERROR(checkpoint::ReadTensor(ckpt, t.name, {t.data, t.size}));
  }
  for (const auto& [name, value] : agent.Counters()) {
    DFC_ASSIGN_OR_RETURN(auto v, checkpoint::GetCounter(ckpt, name));
    *value = v;
  }
  std::uint64_t words[2 * Rng::kStateWords];
  if (ckpt.rng_state().size() != sizeof(words)) {
    return Status::Error("checkpoint has no RNG state of the expected size");
  }
  std::memcpy(words, ckpt.rng_state().data(), sizeof(words));
  agent.rng().LoadState(words);
  sampler.LoadState(words + Rng::kStateWords);
  return Status::Ok();
}

StatusOr<LoadedAgent> LoadAgent(const std::string& checkpoint_or_run_dir) {
  DFC_ASSIGN_OR_RETURN(auto ckpt, checkpoint::ReadCheckpoint(checkpoint_or_run_dir));
  auto obs = checkpoint::GetCounter(ckpt, "env/obs_dim");
  auto act = checkpoint::GetCounter(ckpt, "env/action_dim");
  if (!obs.ok() || !act.ok()) {
    return Status::Error(checkpoint_or_run_dir + ": checkpoint has no env/obs_dim, env/action_dim");
  }
  const int obs_dim = static_cast<int>(*obs), action_dim = static_cast<int>(*act);
  LoadedAgent out;
  DFC_ASSIGN_OR_RETURN(out.config,
                       ParseRunConfigText(ckpt.config_text(), checkpoint_or_run_dir + " (config)"));
  DFC_ASSIGN_OR_RETURN(out.agent,
                       MakeAgent(AgentOptionsFromConfig(out.config, obs_dim, action_dim)));
  Rng sampler(0);
  DFC_RETURN_IF_ERROR_CTX(RestoreCheckpoint(ckpt, *out.agent, sampler),
                          checkpoint_or_run_dir +
                              ": the checkpoint does not fit an agent with obs " +
                              std::to_string(obs_dim) + " / action " + std::to_string(action_dim));
  out.step = ckpt.step();
  auto latest = checkpoint::LatestCheckpointPath(checkpoint_or_run_dir);
  out.path = latest.ok() ? *latest : checkpoint_or_run_dir;
  return out;
}

}  // namespace dfc::learner
