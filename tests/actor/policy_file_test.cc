// actor/policy_file.h: a policy file round-trips kind, dims, widths, provenance and every weight
// bit for bit, and the policy it makes acts exactly as the network it was written from;
// a damaged, truncated or foreign file, and a header that does not fit its weights, are errors
// naming the file. Also MakeLearnedPolicy's kinds and DeterministicScope.
#include "actor/policy_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "actor/gaussian_policy.h"
#include "actor/one_step_policy.h"
#include "common/crc32.h"
#include "common/rng.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace dfc::actor {
namespace {

PolicyFile Walker() {
  PolicyFile f;
  f.kind = PolicyKind::kGaussian;
  f.obs_dim = 5;
  f.action_dim = 3;
  f.hidden = {16, 8};
  f.env = "ant-xy-v0";
  f.source = "/runs/w/checkpoints/ckpt-0000000100.pb";
  f.step = 100;
  f.weights.resize(MakeLearnedPolicy(f.kind, 5, 3, f.hidden, false)->weight_count());
  Rng rng(4);
  for (float& v : f.weights) v = static_cast<float>(rng.Uniform(-0.5, 0.5));
  return f;
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(PolicyFileTest, RoundTripsEveryFieldAndActsAsTheNetworkItCameFrom) {
  testing::ScopedTempDir dir;
  const PolicyFile f = Walker();
  ASSERT_TRUE(WritePolicyFile(dir.File("w.dfcpol"), f).ok());
  auto back = ReadPolicyFile(dir.File("w.dfcpol"));
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->kind, PolicyKind::kGaussian);
  EXPECT_EQ(back->obs_dim, 5);
  EXPECT_EQ(back->action_dim, 3);
  EXPECT_EQ(back->hidden, f.hidden);
  EXPECT_FALSE(back->layer_norm);
  EXPECT_EQ(back->env, f.env);
  EXPECT_EQ(back->source, f.source);
  EXPECT_EQ(back->step, 100);
  EXPECT_EQ(back->weights, f.weights);  // bit for bit

  auto policy = MakePolicy(*back);
  ASSERT_TRUE(policy.ok()) << policy.status().message();
  EXPECT_EQ((*policy)->kind(), PolicyKind::kGaussian);
  GaussianPolicy direct(5, 3, {.input_dim = 5, .hidden = f.hidden, .output_dim = 6});
  ASSERT_TRUE(direct.SetWeights(f.weights.data(), f.weights.size()).ok());
  const float obs[5] = {0.3f, -1.0f, 0.5f, 2.0f, 0.0f};
  float a[3], b[3];
  Rng r1(9), r2(9);
  (*policy)->Act(obs, a, r1);
  direct.Act(obs, b, r2);
  for (int d = 0; d < 3; ++d) EXPECT_EQ(a[d], b[d]);
  // The text header says what the file is.
  EXPECT_NE(testing::ReadWholeFile(dir.File("w.dfcpol")).find("kind: gaussian\nobs_dim: 5\n"),
            std::string::npos);
}

TEST(PolicyFileTest, DamagedTruncatedOrForeignFilesAreErrorsThatNameTheFile) {
  testing::ScopedTempDir dir;
  const std::string path = dir.File("w.dfcpol");
  ASSERT_TRUE(WritePolicyFile(path, Walker()).ok());
  const std::string good = testing::ReadWholeFile(path);
  auto error = [&](const std::string& bytes) {
    WriteBytes(path, bytes);
    auto r = ReadPolicyFile(path);
    EXPECT_FALSE(r.ok());
    return r.ok() ? std::string() : r.status().message();
  };
  std::string flipped = good;
  flipped[good.size() - 7] ^= 0x10;
  EXPECT_NE(error(flipped).find("CRC mismatch"), std::string::npos);
  EXPECT_NE(error(good.substr(0, good.size() - 4)).find("truncated"), std::string::npos);
  EXPECT_NE(error("DFCCKPT1 a checkpoint, not a policy").find("not a dfc policy file"),
            std::string::npos);
  // A well-formed frame around a header that is not one (an empty first line, no fields).
  const std::string payload = "\nkind\n\n";
  std::string crafted(kPolicyFileMagic, 8);
  const std::uint64_t length = payload.size();
  const std::uint32_t crc = Crc32(payload.data(), payload.size());
  crafted.append(reinterpret_cast<const char*>(&length), 8);
  crafted.append(reinterpret_cast<const char*>(&crc), 4);
  EXPECT_NE(error(crafted + payload).find("unknown kind"), std::string::npos);
  const std::string missing = ReadPolicyFile(dir.File("none.dfcpol")).status().message();
  EXPECT_NE(missing.find("none.dfcpol"), std::string::npos) << missing;
  EXPECT_NE(error(flipped).find(path), std::string::npos);
}

TEST(PolicyFileTest, AHeaderThatDoesNotFitItsWeightsIsRefused) {
  testing::ScopedTempDir dir;
  PolicyFile f = Walker();
  f.hidden = {16, 16};  // the weights are for {16, 8}
  ASSERT_TRUE(WritePolicyFile(dir.File("w.dfcpol"), f).ok());
  auto back = ReadPolicyFile(dir.File("w.dfcpol"));
  ASSERT_TRUE(back.ok());
  auto policy = MakePolicy(*back);
  ASSERT_FALSE(policy.ok());
  EXPECT_NE(policy.status().message().find("ant-xy-v0"), std::string::npos);
  // The context in front, then the network's own reason.
  EXPECT_EQ(policy.status().message().rfind("policy file for ant-xy-v0: ", 0), 0u)
      << policy.status().message();
  f = Walker();
  f.weights[2] = std::nanf("");
  ASSERT_TRUE(WritePolicyFile(dir.File("nan.dfcpol"), f).ok());
  auto nan = ReadPolicyFile(dir.File("nan.dfcpol"));
  ASSERT_TRUE(nan.ok());
  EXPECT_FALSE(MakePolicy(*nan).ok());
}

TEST(LearnedPolicyTest, EachKindBuildsItsNetworkAndEvaluationTakesTheMode) {
  auto one_step = MakeLearnedPolicy(PolicyKind::kOneStep, 5, 3, {16}, true);
  EXPECT_EQ(one_step->kind(), PolicyKind::kOneStep);
  EXPECT_EQ(one_step->spec().input_dim, 8);  // [s | eps]
  EXPECT_EQ(one_step->spec().output_dim, 3);
  EXPECT_TRUE(one_step->spec().layer_norm);
  auto gaussian = MakeLearnedPolicy(PolicyKind::kGaussian, 5, 3, {16}, false);
  EXPECT_EQ(gaussian->kind(), PolicyKind::kGaussian);
  EXPECT_EQ(gaussian->spec().input_dim, 5);
  EXPECT_EQ(gaussian->spec().output_dim, 6);  // [mu | log_std]

  const PolicyFile f = Walker();
  auto policy = MakePolicy(f);
  ASSERT_TRUE(policy.ok());
  const float obs[5] = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f};
  float a[3], b[3];
  Rng r1(1), r2(2);
  {
    const DeterministicScope eval(**policy);
    (*policy)->Act(obs, a, r1);
    (*policy)->Act(obs, b, r2);  // other noise, the same mode
    for (int d = 0; d < 3; ++d) EXPECT_EQ(a[d], b[d]);
  }
  (*policy)->Act(obs, a, r1);  // sampling again after the scope
  (*policy)->Act(obs, b, r2);
  bool differ = false;
  for (int d = 0; d < 3; ++d) differ |= a[d] != b[d];
  EXPECT_TRUE(differ);
}

}  // namespace
}  // namespace dfc::actor
