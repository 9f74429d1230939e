#include "actor/experts/walker.h"

namespace dfc::actor {

std::string DefaultWalkerPath() {
  return std::string(DFC_SOURCE_DIR) + "/actor/experts/weights/ant-xy-walker.dfcpol";
}

StatusOr<PolicyFile> LoadWalker(const std::string& path) {
  const std::string file = path.empty() ? DefaultWalkerPath() : path;
  auto walker = ReadPolicyFile(file);
  if (!walker.ok()) {
    return walker.status().WithContext(
        "the ant's walker (train one with `dfc launch --config "
        "deploy/configs/ant-xy-walker.txtpb`, export it with `dfc export-policy`, give it with "
        "--walker FILE)");
  }
  if (walker->kind != PolicyKind::kGaussian || walker->obs_dim != 29 || walker->action_dim != 8) {
    return Status::Error(file + " is a " + PolicyKindName(walker->kind) + " policy of " +
                         std::to_string(walker->obs_dim) + " -> " +
                         std::to_string(walker->action_dim) +
                         ", not a walker (a gaussian policy of ant-xy-v0's 29 inputs to 8 "
                         "actions)");
  }
  return walker;
}

}  // namespace dfc::actor
