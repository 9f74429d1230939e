// Policy files (*.dfcpol): a trained acting policy alone, without its critics, optimizer state or
// run, the way dfc ships a policy in the repo (the ant's walker, actor/experts/weights/) and the
// way `dfc export-policy` hands one to a user. What a PolicyWeights message carries, on disk.
//
// Layout (little-endian):
//   bytes 0-7    magic "DFCPOL01"
//   bytes 8-15   uint64 length N of the payload
//   bytes 16-19  uint32 zlib crc32 of the payload
//   bytes 20..   the payload: a text header of "key: value" lines (kind, obs_dim, action_dim,
//                hidden, layer_norm, weights, env, source, step), an empty line, then the
//                weights as float32, nn::Mlp's flat layout for that network
// The length and CRC make a truncated or damaged file an error that names it; the text header
// lets `head -c 400 FILE` say what the file is.
//
// Writing is atomic (common/atomic_file.h). Thread-safety: free functions on their arguments.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "actor/learned_policy.h"
#include "common/policy_kind.h"
#include "common/status.h"

namespace dfc::actor {

inline constexpr char kPolicyFileMagic[9] = "DFCPOL01";

struct PolicyFile {
  PolicyKind kind = PolicyKind::kOneStep;
  int obs_dim = 0;
  int action_dim = 0;
  std::vector<int> hidden;
  bool layer_norm = false;
  std::string env;     // the task it was trained on
  std::string source;  // the checkpoint it came from
  std::int64_t step = 0;
  std::vector<float> weights;
};

Status WritePolicyFile(const std::string& path, const PolicyFile& file);
// Errors name the file: missing, not a policy file, truncated, CRC mismatch, a malformed header,
// a weight count that does not fit the network, non-finite weights.
StatusOr<PolicyFile> ReadPolicyFile(const std::string& path);

// The network the file describes, holding its weights.
StatusOr<std::unique_ptr<LearnedPolicy>> MakePolicy(const PolicyFile& file);

}  // namespace dfc::actor
