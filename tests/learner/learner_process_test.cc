// The three roles of a distributed run — replay server, learner, actor — on one InProcessBus, each
// on its own thread, as `dfc launch` runs them as processes: a short offline-to-online job on a
// simulated maze. Checks the protocol end to end: weights reach the actor, its transitions reach
// the replay, the online phase holds learner steps to inserted transitions within the limiter's
// buffer, evaluation results come back into eval.csv, and checkpoints and versions behave.
#include "learner/learner_process.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <thread>

#include "actor/actor_process.h"
#include "actor/envs/maze_specs.h"
#include "actor/experts/maze_collector.h"
#include "common/checkpoint/checkpoint_io.h"
#include "common/rng.h"
#include "common/transport/in_process.h"
#include "learner/agent_checkpoint.h"
#include "learner/config.h"
#include "learner/o2o.h"
#include "learner/policy_export.h"
#include "learner/trainer/run_seeds.h"
#include "replay/datasets/load.h"
#include "replay/datasets/npz_dataset.h"
#include "replay/replay_process.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace dfc {
namespace {

constexpr char kEnv[] = "pointmaze-tworoute-v0";

using testing::CsvRows;

// `episodes` expert episodes of the two-route maze, saved as an OGBench file in `dir` and loaded
// back as the replay reads it.
replay::Dataset ExpertData(const testing::ScopedTempDir& dir, int episodes) {
  auto spec = actor::FindMazeSpec(kEnv);
  DFC_CHECK(spec.ok()) << spec.status().message();
  actor::CollectOptions collect = actor::DefaultCollectOptions(*spec);
  collect.episodes = episodes;
  auto raw = actor::CollectMazeData(*spec, collect);
  DFC_CHECK(raw.ok()) << raw.status().message();
  const std::string data_path = dir.path() + "/data.npz";
  DFC_CHECK(replay::SaveOgbenchNpz(data_path, *raw).ok());
  auto data = replay::LoadDataset(data_path, kEnv);
  DFC_CHECK(data.ok()) << data.status().message();
  return std::move(data).value();
}

TEST(DistributedRunInProcessTest, OfflineThenOnlineWithOneActor) {
  omp_set_num_threads(1);
  testing::ScopedTempDir dir;
  const replay::Dataset data = ExpertData(dir, 4);  // the offline data

  transport::InProcessBus bus;
  const int batch = 16;
  replay::ReplayProcessOptions ro;
  ro.obs_dim = 2;
  ro.action_dim = 2;
  ro.capacity = 10000;
  ro.samples_per_insert = batch;  // one learner step per inserted transition
  ro.error_buffer = batch * 8.0;
  ro.status_every_s = 0.05;
  auto server = replay::ReplayProcess::Make(ro, bus);
  ASSERT_TRUE(server.ok()) << server.status().message();
  ASSERT_TRUE((*server)->LoadOffline(data).ok());

  learner::LearnerProcessOptions lo;
  lo.config = learner::DefaultRunConfig();
  ASSERT_TRUE(learner::ApplyOverride(&lo.config, "agent.agent=dfc").ok());
  ASSERT_TRUE(learner::ApplyOverride(&lo.config, "hidden_dims=16,16").ok());
  ASSERT_TRUE(learner::ApplyOverride(&lo.config, "batch_size=16").ok());
  ASSERT_TRUE(learner::ApplyOverride(&lo.config, "num_return_samples=4").ok());
  ASSERT_TRUE(learner::ApplyOverride(&lo.config, "flow_steps=2").ok());
  ASSERT_TRUE(learner::ApplyOverride(&lo.config, "eval_every=100").ok());
  ASSERT_TRUE(learner::ApplyOverride(&lo.config, "eval_episodes=2").ok());
  ASSERT_TRUE(learner::ApplyOverride(&lo.config, "checkpoint_every=100").ok());
  ASSERT_TRUE(learner::ApplyOverride(&lo.config, "log_every=20").ok());
  lo.config.set_env(kEnv);
  lo.obs_dim = 2;
  lo.action_dim = 2;
  lo.offline_steps = 100;
  lo.online_steps = 200;
  lo.publish_every = 20;
  lo.out = dir.path() + "/run";
  lo.status_every_s = 0.05;
  lo.progress = false;
  lo.eval_timeout_s = 20;
  auto learner = learner::LearnerProcess::Make(lo, bus);
  ASSERT_TRUE(learner.ok()) << learner.status().message();

  actor::ActorProcessOptions ao;
  ao.id = 1;
  ao.env = kEnv;
  ao.batch_rows = 8;  // no exploration_noise: the one the learner's weights carry
  ao.status_every_s = 0.05;
  auto actor = actor::ActorProcess::Make(ao, bus);
  ASSERT_TRUE(actor.ok()) << actor.status().message();

  std::atomic<bool> stop{false};
  Status replay_status = Status::Ok(), actor_status = Status::Ok();
  std::thread replay_thread([&] {
    while (!stop) {
      auto r = (*server)->Poll(std::chrono::milliseconds(2));
      if (!r.ok()) {
        replay_status = r.status();
        return;
      }
    }
  });
  std::thread actor_thread([&] { actor_status = (*actor)->Run(stop); });
  const Status learner_status = (*learner)->Run(stop);
  stop = true;
  replay_thread.join();
  actor_thread.join();
  ASSERT_TRUE(learner_status.ok()) << learner_status.message();
  ASSERT_TRUE(replay_status.ok()) << replay_status.message();
  ASSERT_TRUE(actor_status.ok()) << actor_status.message();

  EXPECT_EQ((*learner)->step(), 300);
  // Weights reached the actor: it acted with a version the learner published.
  EXPECT_GE((*actor)->counters().weights_adopted, 2);
  EXPECT_GE((*actor)->policy_version(), 100);
  // ... and with them dfc's exploration noise, which the actor was not given.
  EXPECT_EQ((*actor)->exploration_noise(), 0.3);
  // Transitions reached the replay, counted once each, and the online phase held the ratio: the
  // limiter's cursor (inserts x 16 - samples) ended inside its error buffer [-112, 144], give or
  // take one actor batch (8 rows = 128) in flight. Measured: inserts 190-198 for 196-200 steps.
  const replay::ReplayCounters& rc = (*server)->counters();
  EXPECT_EQ(rc.rejected, 0);
  EXPECT_EQ(rc.duplicates, 0);
  EXPECT_EQ(rc.gaps, 0);
  const replay::RateLimiterOptions& lim = (*server)->limiter().options();
  EXPECT_GE((*server)->limiter().cursor(), lim.min_diff - batch);
  EXPECT_LE((*server)->limiter().cursor(), lim.max_diff + 8 * batch);
  EXPECT_LE(rc.over_limit, 16);
  // Every online step's batch was counted, but for the up to `prefetch` (4) credits asked for
  // before the switch, which the replay may still serve as offline ones.
  EXPECT_LE((*server)->limiter().state().samples, 200 * batch);
  EXPECT_GE((*server)->limiter().state().samples, (200 - 4) * batch);
  EXPECT_EQ(rc.transitions_inserted, (*actor)->counters().env_steps);
  // Evaluations at steps 100 (the offline -> online switch), 200 and 300 came back.
  EXPECT_EQ(CsvRows(lo.out + "/eval.csv"), 3);
  EXPECT_GE((*actor)->counters().evaluations, 3);
  EXPECT_EQ(CsvRows(lo.out + "/metrics.csv"), 15);
  // Checkpoints and the version file: a resumed learner continues with a newer version.
  const std::int64_t published = (*learner)->published_version();
  EXPECT_GE(published, 300);
  // Its checkpoint holds the sampler stream it never draws from, seeded kRemoteSamplerSeed as every
  // learner checkpoint so far (learner/trainer/run_seeds.h).
  {
    auto ckpt = checkpoint::ReadCheckpoint(lo.out);
    ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
    Rng sampler(12345);
    ASSERT_TRUE(learner::RestoreCheckpoint(*ckpt, (*learner)->agent(), sampler).ok());
    EXPECT_EQ(sampler.Next(), Rng(learner::kRemoteSamplerSeed).Next());
  }
  learner->reset();
  lo.resume = true;
  lo.online_steps = 220;  // 20 more steps
  auto resumed = learner::LearnerProcess::Make(lo, bus);
  ASSERT_TRUE(resumed.ok()) << resumed.status().message();
  EXPECT_EQ((*resumed)->step(), 300);
  // Its next publication must be newer than anything the actors saw from the first learner.
  EXPECT_EQ((*resumed)->published_version(), published);

  // --init-from: a new run starts from this run's checkpoint, at its step and with its weights
  // (the one-step policy the actors would get), not from fresh networks.
  auto saved_span = learner::ExportPolicy((*resumed)->agent());
  ASSERT_TRUE(saved_span.ok());
  const std::vector<float> saved(saved_span->weights.begin(), saved_span->weights.end());
  resumed->reset();
  learner::LearnerProcessOptions init = lo;
  init.resume = false;
  init.init_from = lo.out;
  init.out = dir.path() + "/continued";
  auto continued = learner::LearnerProcess::Make(init, bus);
  ASSERT_TRUE(continued.ok()) << continued.status().message();
  EXPECT_EQ((*continued)->step(), 300);
  auto weights = learner::ExportPolicy((*continued)->agent());
  ASSERT_TRUE(weights.ok());
  EXPECT_EQ(std::vector<float>(weights->weights.begin(), weights->weights.end()), saved);
  EXPECT_TRUE(std::ifstream(init.out + "/config.txt").good());
  continued->reset();
  // A checkpoint of other network shapes is refused with the fix, not loaded half-way.
  ASSERT_TRUE(learner::ApplyOverride(&init.config, "hidden_dims=32,32").ok());
  init.out = dir.path() + "/mismatched";
  auto mismatched = learner::LearnerProcess::Make(init, bus);
  ASSERT_FALSE(mismatched.ok());
  EXPECT_NE(mismatched.status().message().find("--init-from"), std::string::npos)
      << mismatched.status().message();
  EXPECT_NE(mismatched.status().message().find("same --agent, presets and network sizes"),
            std::string::npos)
      << mismatched.status().message();
}

}  // namespace
}  // namespace dfc

namespace dfc {
namespace {

// An actor that announced itself and then went silent (killed with no supervisor to restart it)
// owes an evaluation it will never send: the learner releases it after actor_silence_s, so the
// run ends without waiting out eval_timeout_s (120 s here).
TEST(DistributedRunInProcessTest, ASilentActorDoesNotHoldTheLastEvaluation) {
  omp_set_num_threads(1);
  testing::ScopedTempDir dir;
  const replay::Dataset data = ExpertData(dir, 2);

  transport::InProcessBus bus;
  replay::ReplayProcessOptions ro;
  ro.obs_dim = 2;
  ro.action_dim = 2;
  ro.capacity = 10000;
  ro.samples_per_insert = 16;
  ro.status_every_s = 0.05;
  auto server = replay::ReplayProcess::Make(ro, bus);
  ASSERT_TRUE(server.ok()) << server.status().message();
  ASSERT_TRUE((*server)->LoadOffline(data).ok());

  // The ghost: one "running" status of actor 9, then nothing.
  auto ghost = bus.StatusPublisher();
  ASSERT_TRUE(ghost.ok());
  transport::ProcessStatus s;
  s.role = "actor";
  s.id = 9;
  s.state = "running";
  ASSERT_TRUE((*ghost)->Write(s).ok());

  learner::LearnerProcessOptions lo;
  lo.config = learner::DefaultRunConfig();
  for (const char* o : {"agent.agent=fql", "hidden_dims=8,8", "batch_size=16", "eval_every=20",
                        "eval_episodes=2", "log_every=10"}) {
    ASSERT_TRUE(learner::ApplyOverride(&lo.config, o).ok()) << o;
  }
  lo.config.set_env(kEnv);
  lo.obs_dim = 2;
  lo.action_dim = 2;
  lo.offline_steps = 40;
  lo.out = dir.path() + "/run";
  lo.status_every_s = 0.05;
  lo.progress = false;
  lo.eval_timeout_s = 120;
  lo.actor_silence_s = 1;
  auto learner = learner::LearnerProcess::Make(lo, bus);
  ASSERT_TRUE(learner.ok()) << learner.status().message();

  std::atomic<bool> stop{false};
  std::thread replay_thread([&] {
    while (!stop) static_cast<void>((*server)->Poll(std::chrono::milliseconds(2)));
  });
  const auto start = std::chrono::steady_clock::now();
  const Status run = (*learner)->Run(stop);
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stop = true;
  replay_thread.join();
  ASSERT_TRUE(run.ok()) << run.message();
  EXPECT_EQ((*learner)->step(), 40);
  // Released after about a second of silence, not after eval_timeout_s.
  EXPECT_LT(took, 60) << "the learner waited for the silent actor's evaluation";
}

}  // namespace
}  // namespace dfc

namespace dfc {
namespace {

// config.txt records the values the run uses, not "-1 = the default": the agent's exploration
// noise (fql 0, dfc 0.3, an explicit value as given) and the online warmup (1 after offline steps,
// 10000 online from scratch); and a resumed run, which reads config.txt back, resolves it to
// itself.
TEST(LearnerProcessTest, ConfigTxtRecordsTheEffectiveNoiseAndWarmup) {
  testing::ScopedTempDir dir;
  transport::InProcessBus bus;
  struct Case {
    const char* agent;
    const char* extra;  // one more override, or ""
    std::int64_t offline_steps;
    double noise;
    std::int64_t warmup;
  };
  for (const Case& c : {Case{"fql", "", 10, 0.0, 1}, Case{"dfc", "", 10, 0.3, 1},
                        Case{"dfc", "exploration_noise=0.05", 10, 0.05, 1},
                        Case{"sac", "", 0, 0.0, learner::kFromScratchWarmup}}) {
    SCOPED_TRACE(std::string(c.agent) + " " + c.extra);
    learner::LearnerProcessOptions lo;
    lo.config = learner::DefaultRunConfig();
    ASSERT_TRUE(learner::ApplyOverride(&lo.config, std::string("agent.agent=") + c.agent).ok());
    ASSERT_TRUE(learner::ApplyOverride(&lo.config, "hidden_dims=8,8").ok());
    if (*c.extra != '\0') ASSERT_TRUE(learner::ApplyOverride(&lo.config, c.extra).ok());
    ASSERT_EQ(lo.config.online_warmup(), -1);
    lo.config.set_env(kEnv);
    lo.obs_dim = 2;
    lo.action_dim = 2;
    lo.offline_steps = c.offline_steps;
    lo.online_steps = 10;
    lo.out = dir.path() + "/" + c.agent + (*c.extra != '\0' ? "-noise" : "");
    lo.progress = false;
    auto l = learner::LearnerProcess::Make(lo, bus);
    ASSERT_TRUE(l.ok()) << l.status().message();
    const std::string text = testing::ReadWholeFile(lo.out + "/config.txt");
    std::ostringstream noise, warmup;
    noise << "  exploration_noise: " << c.noise << "\n";
    warmup << "\nonline_warmup: " << c.warmup << "\n";
    EXPECT_NE(text.find(noise.str()), std::string::npos) << text;
    EXPECT_NE(text.find(warmup.str()), std::string::npos) << text;
    EXPECT_EQ(text.find(": -1\n"), std::string::npos) << text;
    auto loaded = learner::LoadRunConfigFile(lo.out + "/config.txt");
    ASSERT_TRUE(loaded.ok()) << loaded.status().message();
    EXPECT_DOUBLE_EQ(loaded->agent().exploration_noise(), c.noise);
    EXPECT_EQ(loaded->online_warmup(), c.warmup);
    const learner::O2oPlan plan{.offline_steps = c.offline_steps, .online_steps = 10};
    EXPECT_EQ(learner::ToText(learner::LearnerRunConfig(*loaded, plan)), learner::ToText(*loaded));
  }
}

}  // namespace
}  // namespace dfc
