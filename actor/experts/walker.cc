#include "actor/experts/walker.h"

#include <algorithm>

namespace dfc::actor {

std::string DefaultWalkerPath() {
  return std::string(DFC_SOURCE_DIR) + "/actor/experts/weights/ant-xy-walker.dfcpol";
}

Status CheckWalker(const PolicyFile& f) {
  if (f.kind == PolicyKind::kGaussian && f.obs_dim == 29 && f.action_dim == 8) return Status::Ok();
  return Status::Error(std::string("a ") + PolicyKindName(f.kind) + " policy of " +
                       std::to_string(f.obs_dim) + " -> " + std::to_string(f.action_dim) +
                       ", not a walker (a walker is a gaussian policy of 29 inputs and 8 actions: "
                       "SAC on ant-xy-v0)");
}

StatusOr<PolicyFile> LoadWalker(const std::string& path) {
  const std::string file = path.empty() ? DefaultWalkerPath() : path;
  DFC_ASSIGN_OR_RETURN_CTX(PolicyFile walker, ReadPolicyFile(file),
                           "the ant's walker (train one with `dfc launch --config "
                           "deploy/configs/ant-xy-walker.txtpb`, export it with `dfc "
                           "export-policy`, give it with --walker FILE)");
  if (Status s = CheckWalker(walker); !s.ok()) return Status::Error(file + " is " + s.message());
  return walker;
}

StatusOr<std::unique_ptr<LearnedPolicy>> MakeWalker(const PolicyFile& file) {
  DFC_RETURN_IF_ERROR(CheckWalker(file));
  DFC_ASSIGN_OR_RETURN(std::unique_ptr<LearnedPolicy> policy, MakePolicy(file));
  policy->set_deterministic(true);
  return policy;
}

void WalkerInput(const float* ant_obs, double dx, double dy, float* input) {
  std::copy(ant_obs + 2, ant_obs + 29, input);
  input[27] = static_cast<float>(dx);
  input[28] = static_cast<float>(dy);
}

}  // namespace dfc::actor
