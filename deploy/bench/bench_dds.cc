#include "deploy/bench/bench_dds.h"

#include <omp.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "actor/envs/registry.h"
#include "actor/one_step_policy.h"
#include "common/dds/config.h"
#include "common/dds/dds_bus.h"
#include "common/log/csv_table.h"
#include "common/perf/stats.h"
#include "common/rng.h"
#include "deploy/cli/command.h"
#include "deploy/cli/dds_flags.h"
#include "deploy/cli/security_cmd.h"
#include "deploy/launcher/stop_signal.h"
#include "deploy/launcher/supervisor.h"
#include "learner/agent_options.h"
#include "learner/agents/agent_registry.h"
#include "learner/config.h"
#include "learner/learner_process.h"
#include "learner/presets.h"
#include "learner/trainer/run_seeds.h"
#include "replay/snapshot.h"
#include "replay/table.h"

namespace dfc::deploy {
namespace {

struct Options {
  std::vector<std::string> cases = {"latency", "batches", "learner", "actors"};
  int sends = 50;
  double seconds = 2.0;  // per stream case and config
  int domain = 231;      // out of the way of real runs (they are also apart by tag)
  bool json = false;
  // learner: the agent and its size; random data of these dims.
  std::string agent = "fql";
  std::vector<std::string> presets = {"cpu-small"};
  std::vector<std::string> sets;
  int obs_dim = 29;
  int action_dim = 8;
  std::vector<int> threads = {1, 2};
  std::int64_t learner_steps = 500;
  std::int64_t warmup_steps = 50;
  int rounds = 2;  // of each variant, interleaved
  std::int64_t replay_rows = 100'000;
  int prefetch = 4;
  // actors
  std::string env = "pointmaze-medium-navigate-singletask-task1-v0";
  std::vector<int> actor_counts = {1, 2, 4};
  double actor_seconds = 3.0;
  // --security: each transport and learner case also with DDS Security, in a scratch directory
  // that `dfc security init` makes (security_dir, set by Run).
  bool security = false;
  std::string security_dir;
};

// What `dfc actor` and `dfc launch` use: DFC's exploration noise, the actor's default batch.
constexpr double kActorNoise = 0.3;
constexpr int kActorBatchRows = 64;

struct Config {
  const char* name;
  dds::Tuning tuning;
  bool secured = false;  // DDS Security on (authenticated, access-controlled, encrypted)
};
constexpr Config kConfigs[] = {{"tuned", dds::Tuning::kLargeSamples},
                               {"defaults", dds::Tuning::kLibraryDefaults},
                               {"secured", dds::Tuning::kLargeSamples, true}};

constexpr int kObs = 29, kAct = 8, kRows = 256;
// Batches in flight (written, not yet taken): the sample topic's history depth, the learner's
// prefetch credit; 32 transition batches (2.2 MB). The bytes in flight must stay below the
// reader's socket receive buffer (4 MiB tuned) or datagrams are dropped and retransmitted: in a
// trial on 2 vCPUs, 128 batches (9 MB) fell from ~26k to ~2.9k batches/s.
constexpr int kSampleWindow = 8, kTransitionWindow = 32;

// Two buses that meet (same domain and a tag unique to this process and case) over loopback.
struct Pair {
  std::unique_ptr<dds::DdsBus> writer, reader;
};

// Secured, the writer and the reader take the identities of the roles that use the topic.
StatusOr<Pair> MakePair(const Options& o, const Config& c, const std::string& what,
                        const std::string& writer_role, const std::string& reader_role) {
  const std::string tag = "dfc-bench-" + std::to_string(getpid()) + "-" + what + "-" + c.name;
  dds::DdsOptions options{
      .domain_id = o.domain,
      .config_xml_or_uri = dds::LocalConfigXml(tag, dds::kDefaultMaxParticipants, c.tuning),
      .tag = tag};
  if (c.secured) options.security_dir = o.security_dir;
  options.security_role = c.secured ? writer_role : "";
  DFC_ASSIGN_OR_RETURN(auto a, dds::DdsBus::Create(options));
  options.security_role = c.secured ? reader_role : "";
  DFC_ASSIGN_OR_RETURN(auto b, dds::DdsBus::Create(options));
  return Pair{std::move(a), std::move(b)};
}

bool WaitMatched(const auto& pub, const auto& sub) {
  for (int i = 0; i < 3000; ++i) {  // up to 15 s: a secured pair authenticates first
    if (pub.matched() > 0 && sub.matched() > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t rank = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(rank, v.size() - 1)];
}

double Ms(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// The paper's one-step policy: 37 inputs (obs + noise), 4 x 512, 8 outputs, weights and biases.
std::size_t PaperPolicyWeights() {
  const std::vector<int> widths = {kObs + kAct, 512, 512, 512, 512, kAct};
  std::size_t n = 0;
  for (std::size_t l = 1; l < widths.size(); ++l) n += widths[l - 1] * widths[l] + widths[l];
  return n;
}

StatusOr<nlohmann::json> PolicyLatency(const Options& o, const Config& c) {
  DFC_ASSIGN_OR_RETURN(auto pair, MakePair(o, c, "policy", "learner", "actor"));
  auto pub = pair.writer->PolicyPublisher();
  auto sub = pair.reader->PolicySubscriber();
  if (!pub.ok()) return pub.status();
  if (!sub.ok()) return sub.status();
  if (!WaitMatched(**pub, **sub)) return Status::Error("policy: the two buses never matched");
  transport::PolicyWeights w;
  w.obs_dim = kObs;
  w.action_dim = kAct;
  w.hidden = {512, 512, 512, 512};
  w.weights.assign(PaperPolicyWeights(), 0.001f);
  std::vector<double> latency, write;
  int timeouts = 0, write_errors = 0;
  std::vector<transport::PolicyWeights> got;
  constexpr int kWarmUp = 5;
  for (int i = 0; i < kWarmUp + o.sends; ++i) {
    w.version = i + 1;
    transport::Seal(w);
    const auto t0 = std::chrono::steady_clock::now();
    if (!(*pub)->Write(w).ok()) ++write_errors;
    const auto t1 = std::chrono::steady_clock::now();
    // Keep-last 1: whatever arrives is the newest; done when this version is in.
    bool arrived = false;
    while (!arrived && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
      (*sub)->Wait(std::chrono::milliseconds(10));
      got.clear();
      (*sub)->Take(got, 4);
      for (const auto& g : got) arrived = arrived || g.version == w.version;
    }
    const auto t2 = std::chrono::steady_clock::now();
    if (i < kWarmUp) continue;
    if (!arrived) {
      ++timeouts;
      continue;
    }
    latency.push_back(Ms(t2 - t0));
    write.push_back(Ms(t1 - t0));
  }
  const perf::SampleStats s = perf::Summarize(latency);
  return nlohmann::json{{"case", "policy_latency"},
                        {"config", c.name},
                        {"floats", w.weights.size()},
                        {"bytes", w.weights.size() * sizeof(float)},
                        {"sends", o.sends},
                        {"median_ms", s.median},
                        {"p90_ms", Percentile(latency, 0.9)},
                        {"max_ms", s.max},
                        {"write_median_ms", perf::Summarize(write).median},
                        {"timeouts", timeouts},
                        {"write_errors", write_errors}};
}

transport::TransitionBatch MakeTransitions() {
  transport::TransitionBatch b;
  b.obs_dim = kObs;
  b.action_dim = kAct;
  const std::vector<float> obs(kObs, 0.5f), action(kAct, -0.25f);
  for (int r = 0; r < kRows; ++r) b.Append(obs.data(), action.data(), -1.0f, obs.data(), 1, 0);
  transport::Seal(b);
  return b;
}

transport::SampleBatch MakeSampleBatch() {
  transport::SampleBatch b;
  b.obs_dim = kObs;
  b.action_dim = kAct;
  b.rows = kRows;
  b.observations.assign(kRows * kObs, 0.5f);
  b.actions.assign(kRows * kAct, -0.25f);
  b.rewards.assign(kRows, -1.0f);
  b.next_observations.assign(kRows * kObs, 0.5f);
  b.masks.assign(kRows, 1.0f);
  transport::Seal(b);
  return b;
}

std::size_t Floats(const transport::TransitionBatch& b) {
  return b.observations.size() + b.actions.size() + b.rewards.size() + b.next_observations.size() +
         b.masks.size() + b.terminals.size();
}
std::size_t Floats(const transport::SampleBatch& b) {
  return b.observations.size() + b.actions.size() + b.rewards.size() + b.next_observations.size() +
         b.masks.size();
}

// One writer thread writing `message` for o.seconds with at most `window` batches written but not
// yet taken (the credit a real reader grants: the learner's prefetch, the replay's ingest
// queue), one reader thread taking; then up to 1 s for the reader to drain. Without the window
// the writer outruns the reader and keep-last replaces what the reader had no time to take: that
// measures the reader's speed under a CPU-starved flood, not the transport's.
template <typename T>
nlohmann::json Stream(const Options& o, const Config& c, const char* name, int window,
                      transport::Publisher<T>& pub, transport::Subscriber<T>& sub, T message) {
  std::atomic<bool> reading{true};
  std::atomic<long> received{0};
  std::atomic<std::int64_t> last_ns{0};
  const auto start = std::chrono::steady_clock::now();
  std::thread reader([&] {
    std::vector<T> got;
    while (reading.load()) {
      sub.Wait(std::chrono::milliseconds(10));
      got.clear();
      const int n = sub.Take(got, 1024);
      if (n > 0) {
        received += n;
        last_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now() - start)
                      .count();
      }
    }
  });
  long written = 0, write_errors = 0;
  const auto end = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(o.seconds));
  while (std::chrono::steady_clock::now() < end) {
    if (written - received.load() >= window) {
      std::this_thread::sleep_for(std::chrono::microseconds(20));
      continue;
    }
    if constexpr (requires { message.seq; }) message.seq = static_cast<std::uint64_t>(written);
    if (pub.Write(message).ok()) {
      ++written;
    } else {
      ++write_errors;
    }
  }
  for (int i = 0; i < 100 && received.load() < written; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  reading = false;
  reader.join();
  const double read_s = std::max(1e-9, static_cast<double>(last_ns.load()) * 1e-9);
  const double bytes = static_cast<double>(Floats(message) * sizeof(float));
  const double per_s = static_cast<double>(received.load()) / read_s;
  return nlohmann::json{{"case", name},
                        {"config", c.name},
                        {"rows", kRows},
                        {"bytes_per_batch", bytes},
                        {"window", window},
                        {"seconds", o.seconds},
                        {"received_per_s", per_s},
                        {"mb_per_s", per_s * bytes / 1e6},
                        {"written", written},
                        {"lost", written - received.load()},
                        {"write_errors", write_errors}};
}

StatusOr<nlohmann::json> TransitionRate(const Options& o, const Config& c) {
  DFC_ASSIGN_OR_RETURN(auto pair, MakePair(o, c, "transitions", "actor", "replay"));
  auto pub = pair.writer->TransitionPublisher();
  auto sub = pair.reader->TransitionSubscriber();
  if (!pub.ok()) return pub.status();
  if (!sub.ok()) return sub.status();
  if (!WaitMatched(**pub, **sub)) return Status::Error("transitions: the buses never matched");
  return Stream(o, c, "transition_batches", kTransitionWindow, **pub, **sub, MakeTransitions());
}

StatusOr<nlohmann::json> SampleBatchRate(const Options& o, const Config& c) {
  DFC_ASSIGN_OR_RETURN(auto pair, MakePair(o, c, "samples", "replay", "learner"));
  auto pub = pair.writer->SampleBatchPublisher();
  auto sub = pair.reader->SampleBatchSubscriber();
  if (!pub.ok()) return pub.status();
  if (!sub.ok()) return sub.status();
  if (!WaitMatched(**pub, **sub)) return Status::Error("sample batches: the buses never matched");
  return Stream(o, c, "sample_batches", kSampleWindow, **pub, **sub, MakeSampleBatch());
}

// --- the role cases: `dfc replay` / `dfc actor` processes of this binary over DDS ---------------

// A fresh directory under /tmp for the children's data and logs, removed with what it holds.
class ScratchDir {
 public:
  static StatusOr<std::unique_ptr<ScratchDir>> Make() {
    std::string pattern = "/tmp/dfc-bench-dds-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) {
      return Status::Error("cannot create a directory under /tmp: " +
                           std::string(std::strerror(errno)));
    }
    return std::unique_ptr<ScratchDir>(new ScratchDir(pattern));
  }
  ~ScratchDir() {
    std::error_code ignored;  // best effort: a leftover scratch dir must not fail the bench
    std::filesystem::remove_all(path_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  explicit ScratchDir(std::string path) : path_(std::move(path)) {}
  std::string path_;
};

std::string LogTail(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return text.size() > 2000 ? text.substr(text.size() - 2000) : text;
}

// Why a supervised child is gone, with the end of its log; empty while every child runs.
std::string DeadChild(Supervisor& sup, const std::string& log_dir) {
  sup.Poll();
  for (const ChildState& c : sup.children()) {
    if (!c.running) {
      return c.spec.name + " exited (code " + std::to_string(c.last_exit) + "); its log " +
             log_dir + "/" + c.spec.name + ".log ends:\n" +
             LogTail(log_dir + "/" + c.spec.name + ".log");
    }
  }
  return "";
}

DdsFlags RoleDds(const Options& o, const std::string& what) {
  DdsFlags f;
  f.domain = o.domain;
  f.tag = "dfc-bench-" + std::to_string(getpid()) + "-" + what;
  return f;
}

// A child that is not restarted: a benchmark measures the run it started.
ChildSpec Child(std::string name, std::vector<std::string> args) {
  ChildSpec c;
  c.name = std::move(name);
  c.args = std::move(args);
  c.max_restarts = 0;
  return c;
}

std::vector<std::string> WithDds(std::vector<std::string> args, const DdsFlags& dds) {
  const std::vector<std::string> extra = DdsArgs(dds);
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

std::string Join(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
  return s;
}

StatusOr<learner::RunConfig> BenchConfig(const Options& o) {
  learner::RunConfig config = learner::DefaultRunConfig();
  config.mutable_agent()->set_agent(o.agent);
  for (const auto& p : o.presets) DFC_RETURN_IF_ERROR(learner::ApplyPreset(&config, p));
  for (const auto& s : o.sets) DFC_RETURN_IF_ERROR(learner::ApplyOverride(&config, s));
  DFC_RETURN_IF_ERROR(learner::Validate(config));
  return config;
}

// Random transitions of the learner case's dims: the step's cost does not depend on the values.
replay::Dataset RandomDataset(const Options& o) {
  replay::Dataset d;
  d.source = "dfc bench dds";
  d.format = "snapshot";
  d.obs_dim = o.obs_dim;
  d.action_dim = o.action_dim;
  const std::size_t n = static_cast<std::size_t>(o.replay_rows);
  Rng rng(11);
  d.observations.resize(n * o.obs_dim);
  d.next_observations.resize(n * o.obs_dim);
  d.actions.resize(n * o.action_dim);
  for (float& v : d.observations) v = static_cast<float>(rng.Normal());
  for (float& v : d.next_observations) v = static_cast<float>(rng.Normal());
  for (float& v : d.actions) v = static_cast<float>(rng.Uniform(-1, 1));
  d.rewards.assign(n, -1.0f);
  d.masks.assign(n, 1.0f);
  d.terminals.assign(n, 0.0f);
  for (std::size_t i = 999; i < n; i += 1000) d.terminals[i] = 1.0f;  // 1000-step episodes
  d.ClipActions();
  return d;
}

// The `dfc train` loop: table.Sample + agent.TrainStep in this thread; the seconds `steps` take
// after o.warmup_steps.
StatusOr<double> LocalSeconds(const Options& o, const learner::RunConfig& config,
                              const replay::ReplayTable& table, std::int64_t steps) {
  const learner::AgentOptions options =
      learner::AgentOptionsFromConfig(config, o.obs_dim, o.action_dim);
  DFC_ASSIGN_OR_RETURN(auto agent, learner::MakeAgent(options));
  Rng sampler(learner::TableSamplerSeed(config.seed()));
  Batch batch = table.MakeBatch(options.batch_size);
  learner::StepMetrics metrics;
  metrics.reserve(16);
  perf::Stopwatch sw;
  for (std::int64_t i = 0; i < o.warmup_steps + steps; ++i) {
    if (i == o.warmup_steps) sw = perf::Stopwatch();
    table.Sample(sampler, batch);
    DFC_RETURN_IF_ERROR(agent->TrainStep(batch, metrics));
  }
  return sw.Seconds();
}

// learner::LearnerProcess itself (credits with prefetch, weight publication every 100 steps,
// status, metrics log) fed by the replay process: o.warmup_steps + `steps` offline steps into a
// run directory `out`; the seconds from its metrics.csv between the rows at the warm-up's end and
// the last step (log_every = warm-up, so the final checkpoint is not timed).
StatusOr<double> RemoteSeconds(const Options& o, learner::RunConfig config, transport::Bus& bus,
                               const std::string& out, std::uint32_t id, std::int64_t steps) {
  config.set_log_every(o.warmup_steps);
  config.set_checkpoint_every(0);
  config.set_eval_every(0);
  learner::LearnerProcessOptions lo;
  lo.config = config;
  lo.obs_dim = o.obs_dim;
  lo.action_dim = o.action_dim;
  lo.offline_steps = o.warmup_steps + steps;
  lo.prefetch = o.prefetch;
  lo.out = out;
  lo.id = id;
  lo.pid = getpid();
  lo.progress = false;
  DFC_ASSIGN_OR_RETURN(auto l, learner::LearnerProcess::Make(lo, bus));
  // The replay knows this participant already (WaitForReplay); its reader meets the learner's
  // new request writer within milliseconds. A request sent before that is lost and re-sent
  // after 2 s: harmless (warm-up), only slower.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  DFC_RETURN_IF_ERROR(l->Run(InstallStopSignals()));
  if (InstallStopSignals().load()) return Status::Error("interrupted");
  DFC_ASSIGN_OR_RETURN(auto csv, logging::ReadCsvTable(out + "/metrics.csv"));
  DFC_ASSIGN_OR_RETURN(auto step, csv.Require("step"));
  DFC_ASSIGN_OR_RETURN(auto wall, csv.Require("wall_s"));
  const std::vector<double>& s = *step;
  const std::vector<double>& w = *wall;
  for (std::size_t r = 0; r < s.size(); ++r) {
    if (s[r] != static_cast<double>(o.warmup_steps)) continue;
    return std::max(1e-3, w.back() - w[r]);  // wall_s is rounded to milliseconds
  }
  return Status::Error(out + "/metrics.csv has no row at the end of the warm-up, step " +
                       std::to_string(o.warmup_steps));
}

// Until the replay process says "running" on `status` (it has loaded its data and serves).
Status WaitForReplay(transport::Subscriber<transport::ProcessStatus>& status, Supervisor& sup,
                     const std::string& log_dir, const std::string& name) {
  std::vector<transport::ProcessStatus> got;
  const auto start = std::chrono::steady_clock::now();
  while (Seconds(std::chrono::steady_clock::now() - start) < 60) {
    if (InstallStopSignals().load()) return Status::Error("interrupted");
    const std::string dead = DeadChild(sup, log_dir);
    if (!dead.empty()) return Status::Error(dead);
    status.Wait(std::chrono::milliseconds(50));
    got.clear();
    status.Take(got, 64);
    for (const auto& s : got) {
      if (s.role == "replay" && s.state == "running") return Status::Ok();
    }
  }
  return Status::Error("the replay process did not report running within 60 s; see " + log_dir +
                       "/" + name + ".log");
}

StatusOr<std::vector<nlohmann::json>> LearnerCase(const Options& o) {
  DFC_ASSIGN_OR_RETURN(auto config, BenchConfig(o));
  const learner::AgentOptions agent =
      learner::AgentOptionsFromConfig(config, o.obs_dim, o.action_dim);
  // Whole multiples of the warm-up, the metrics log's interval (RemoteSeconds).
  const std::int64_t steps =
      (o.learner_steps + o.warmup_steps - 1) / o.warmup_steps * o.warmup_steps;
  DFC_ASSIGN_OR_RETURN(auto scratch, ScratchDir::Make());
  const std::string dir = scratch->path();
  const std::string data_path = dir + "/bench.dfcsnap";
  replay::ReplayTable table({.obs_dim = o.obs_dim,
                             .action_dim = o.action_dim,
                             .capacity = std::max<std::int64_t>(1, o.replay_rows)});
  {
    const replay::Dataset data = RandomDataset(o);
    DFC_RETURN_IF_ERROR(table.LoadOffline(data));
    DFC_RETURN_IF_ERROR(replay::WriteDatasetSnapshot(data, data_path));
  }
  std::filesystem::create_directories(dir + "/logs");
  Supervisor sup(SelfExe(), dir + "/logs");
  // One replay process per transport: plain, and with --security a secured one (its own tag),
  // each serving the learner this process runs with a bus of the same kind.
  struct Remote {
    const char* name;
    std::unique_ptr<dds::DdsBus> bus;
  };
  std::vector<Remote> remotes;
  for (const bool secured : {false, true}) {
    if (secured && !o.security) break;
    DdsFlags dds = RoleDds(o, secured ? "learner-secured" : "learner");
    if (secured) dds.security = o.security_dir;
    DFC_ASSIGN_OR_RETURN(auto bus, MakeBus(dds, secured ? "learner" : "bench"));
    DFC_ASSIGN_OR_RETURN(auto status, bus->StatusSubscriber());
    const std::string name = secured ? "replay-secured" : "replay";
    DFC_RETURN_IF_ERROR(sup.Start(Child(
        name,
        WithDds({"replay", "--dataset", data_path, "--capacity", std::to_string(o.replay_rows),
                 "--batch-size", std::to_string(agent.batch_size), "--seed", "1"},
                dds))));
    DFC_RETURN_IF_ERROR(WaitForReplay(*status, sup, dir + "/logs", name));
    remotes.push_back({secured ? "secured" : "remote", std::move(bus)});
  }

  const char* wait_policy = std::getenv("OMP_WAIT_POLICY");
  std::vector<nlohmann::json> lines;
  std::uint32_t learner_id = 0;  // one per measurement: the replay keeps each one's credits
  for (const int threads : o.threads) {
    omp_set_num_threads(threads);
    // Rounds in the order local, remote[, secured], [secured,] remote, local, ...: load that
    // drifts during the run (this VM's host, other builds) then weighs on all about equally.
    const int variants = 1 + static_cast<int>(remotes.size());
    std::vector<double> seconds(variants, 0.0);
    for (int round = 0; round < o.rounds; ++round) {
      for (int k = 0; k < variants; ++k) {
        const int v = round % 2 == 0 ? k : variants - 1 - k;
        if (v == 0) {
          DFC_ASSIGN_OR_RETURN(auto t, LocalSeconds(o, config, table, steps));
          seconds[0] += t;
        } else {
          ++learner_id;
          DFC_ASSIGN_OR_RETURN(auto t, RemoteSeconds(o, config, *remotes[v - 1].bus,
                                                     dir + "/learner-" + std::to_string(learner_id),
                                                     learner_id, steps));
          seconds[v] += t;
        }
        const std::string dead = DeadChild(sup, dir + "/logs");
        if (!dead.empty()) return Status::Error(dead);
      }
    }
    const double timed = static_cast<double>(steps * o.rounds);
    const double local = timed / seconds[0], remote = timed / seconds[1];
    lines.push_back(nlohmann::json{
        {"case", "learner_remote_replay"},
        {"agent", agent.agent},
        {"preset", config.preset()},
        {"hidden", agent.hidden},
        {"batch_size", agent.batch_size},
        {"obs_dim", o.obs_dim},
        {"action_dim", o.action_dim},
        {"threads", threads},
        {"steps", steps},
        {"rounds", o.rounds},
        {"warmup_steps", o.warmup_steps},
        {"replay_rows", o.replay_rows},
        {"prefetch", o.prefetch},
        {"local_steps_per_s", local},
        {"remote_steps_per_s", remote},
        {"ratio", remote / local},
        {"target_ratio", 0.95},
        {"omp_wait_policy", wait_policy != nullptr ? wait_policy : "unset"},
        {"local", "in-process ReplayTable: table.Sample + agent.TrainStep (dfc train)"},
        {"remote",
         "learner::LearnerProcess in this process; a `dfc replay` process serving it over "
         "loopback UDP"}});
    if (remotes.size() > 1) {
      const double secured = timed / seconds[2];
      lines.back()["secured_steps_per_s"] = secured;
      lines.back()["secured_ratio"] = secured / local;
      lines.back()["secured"] = "the same with DDS Security on both sides (dfc security init)";
    }
  }
  sup.Stop(10.0);
  return lines;
}

// One thread stepping the task with the one-step policy and the actors' exploration noise: what
// an actor would do without DDS, batching or the other processes.
StatusOr<double> BareLoopStepsPerS(const Options& o, const std::vector<int>& hidden,
                                   bool layer_norm, const std::vector<float>& weights) {
  omp_set_num_threads(1);
  DFC_ASSIGN_OR_RETURN(auto env, actor::MakeEnv(o.env));
  const actor::EnvSpec& spec = env->spec();
  actor::OneStepPolicy policy(spec.obs_dim, spec.action_dim,
                              nn::MlpSpec{.input_dim = spec.obs_dim + spec.action_dim,
                                          .hidden = hidden,
                                          .output_dim = spec.action_dim,
                                          .layer_norm = layer_norm});
  DFC_RETURN_IF_ERROR(policy.SetWeights(weights.data(), weights.size()));
  std::vector<float> obs(spec.obs_dim), action(spec.action_dim);
  Rng rng(5);
  std::uint64_t seed = 0;
  env->Reset(seed++, obs.data());
  long steps = 0;
  perf::Stopwatch sw;
  while (sw.Seconds() < o.actor_seconds) {
    for (int k = 0; k < 64; ++k, ++steps) {
      policy.Act(obs.data(), action.data(), rng);
      for (float& a : action) {
        a = std::clamp(static_cast<float>(a + kActorNoise * rng.Normal()), -1.0f, 1.0f);
      }
      const actor::StepResult r = env->Step(action.data(), obs.data());
      if (r.terminated || r.truncated) env->Reset(seed++, obs.data());
    }
  }
  return static_cast<double>(steps) / sw.Seconds();
}

// `n` actor processes collecting: this process plays the learner (weights, then a status with
// collect = 1 every 0.2 s) and the replay (a subscriber draining the transitions; the actors see
// no replay status, so no insert budget holds them back). Transitions received per second over
// o.actor_seconds, once every actor has delivered a batch.
StatusOr<nlohmann::json> ActorsRun(const Options& o, int n, const transport::PolicyWeights& w) {
  DFC_ASSIGN_OR_RETURN(auto scratch, ScratchDir::Make());
  const std::string logs = scratch->path() + "/logs";
  std::filesystem::create_directories(logs);
  const DdsFlags dds = RoleDds(o, "actors" + std::to_string(n));
  DFC_ASSIGN_OR_RETURN(auto bus, MakeBus(dds, "bench"));
  DFC_ASSIGN_OR_RETURN(auto weights, bus->PolicyPublisher());
  DFC_ASSIGN_OR_RETURN(auto status, bus->StatusPublisher());
  DFC_ASSIGN_OR_RETURN(auto transitions, bus->TransitionSubscriber());
  // Transient-local: actors that join later still get it.
  DFC_RETURN_IF_ERROR(weights->Write(w));
  transport::ProcessStatus learner_status;
  learner_status.role = "learner";
  learner_status.state = "running";
  learner_status.pid = getpid();
  learner_status.policy_version = w.version;
  learner_status.metrics = {{"collect", 1.0}, {"online", 1.0}};

  Supervisor sup(SelfExe(), logs);
  for (int i = 0; i < n; ++i) {
    DFC_RETURN_IF_ERROR(
        sup.Start(Child("actor-" + std::to_string(i),
                        WithDds({"actor", "--env", o.env, "--id", std::to_string(i), "--seed",
                                 std::to_string(i + 1), "--noise", std::to_string(kActorNoise),
                                 "--batch-rows", std::to_string(kActorBatchRows)},
                                dds))));
  }
  std::map<std::uint32_t, long> rows;  // per actor, in the measured window
  std::vector<transport::TransitionBatch> got;
  auto last_status = std::chrono::steady_clock::time_point{};
  auto window_start = std::chrono::steady_clock::time_point{};
  bool measuring = false;
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (InstallStopSignals().load()) return Status::Error("interrupted");
    if (now - last_status > std::chrono::milliseconds(200)) {
      learner_status.time_s = Seconds(now - start);
      static_cast<void>(status->Write(learner_status));  // the next one replaces a lost one
      last_status = now;
      const std::string dead = DeadChild(sup, logs);
      if (!dead.empty()) return Status::Error(dead);
    }
    if (measuring && Seconds(now - window_start) >= o.actor_seconds) break;
    if (!measuring && static_cast<int>(rows.size()) == n) {
      // Every actor is collecting: count from here.
      measuring = true;
      rows.clear();
      window_start = now;
    }
    if (!measuring && Seconds(now - start) > 60) {
      return Status::Error("only " + std::to_string(rows.size()) + " of " + std::to_string(n) +
                           " actors delivered transitions within 60 s; logs in " + logs);
    }
    transitions->Wait(std::chrono::milliseconds(5));
    got.clear();
    transitions->Take(got, 1024);
    for (const auto& b : got) rows[b.actor_id] += b.rows;
  }
  const double seconds = Seconds(std::chrono::steady_clock::now() - window_start);
  sup.Stop(10.0);
  long total = 0, slowest = std::numeric_limits<long>::max();
  for (const auto& [id, r] : rows) {
    total += r;
    slowest = std::min(slowest, r);
  }
  if (static_cast<int>(rows.size()) < n) slowest = 0;  // one fell silent in the window
  return nlohmann::json{{"case", "actors"},
                        {"env", o.env},
                        {"actors", n},
                        {"policy_hidden", w.hidden},
                        {"batch_rows", kActorBatchRows},
                        {"seconds", seconds},
                        {"transitions", total},
                        {"aggregate_steps_per_s", static_cast<double>(total) / seconds},
                        {"per_actor_steps_per_s", static_cast<double>(total) / seconds / n},
                        {"slowest_actor_steps_per_s", static_cast<double>(slowest) / seconds}};
}

StatusOr<std::vector<nlohmann::json>> ActorsCase(const Options& o) {
  DFC_ASSIGN_OR_RETURN(auto config, BenchConfig(o));
  DFC_ASSIGN_OR_RETURN(auto env, actor::MakeEnv(o.env));
  const actor::EnvSpec& spec = env->spec();
  // The policy the learner case's config would publish for this task.
  const learner::AgentOptions agent =
      learner::AgentOptionsFromConfig(config, spec.obs_dim, spec.action_dim);
  transport::PolicyWeights w;
  w.version = 1;
  w.obs_dim = spec.obs_dim;
  w.action_dim = spec.action_dim;
  w.hidden = agent.hidden;
  w.layer_norm = agent.actor_layer_norm;
  {
    const actor::OneStepPolicy shape(spec.obs_dim, spec.action_dim,
                                     nn::MlpSpec{.input_dim = spec.obs_dim + spec.action_dim,
                                                 .hidden = w.hidden,
                                                 .output_dim = spec.action_dim,
                                                 .layer_norm = w.layer_norm});
    w.weights.resize(shape.weight_count());
  }
  Rng init(3);
  for (float& v : w.weights) v = static_cast<float>(init.Uniform(-0.05, 0.05));
  transport::Seal(w);
  // The bare loop before and after the actor runs, the faster one kept: load from elsewhere
  // only ever slows it, and one slow reading would flatter every ratio.
  DFC_ASSIGN_OR_RETURN(auto before, BareLoopStepsPerS(o, w.hidden, w.layer_norm, w.weights));
  std::vector<nlohmann::json> lines;
  for (int n : o.actor_counts) {
    DFC_ASSIGN_OR_RETURN(auto r, ActorsRun(o, n, w));
    lines.push_back(std::move(r));
  }
  DFC_ASSIGN_OR_RETURN(auto after, BareLoopStepsPerS(o, w.hidden, w.layer_norm, w.weights));
  const double bare = std::max(before, after);
  for (nlohmann::json& r : lines) {
    r["bare_loop_steps_per_s"] = bare;
    r["aggregate_vs_bare_loop"] = r["aggregate_steps_per_s"].get<double>() / bare;
    r["per_actor_vs_bare_loop"] = r["per_actor_steps_per_s"].get<double>() / bare;
    r["cores"] = std::thread::hardware_concurrency();
    r["omp_wait_policy"] = "passive";  // Supervisor sets it for its children
    r["transport"] = "dfc actor processes -> this process over loopback UDP";
  }
  return lines;
}

std::string Cell(const nlohmann::json& r) {
  char text[96];
  if (r["case"] == "policy_latency") {
    std::snprintf(text, sizeof(text), "%.2f / %.2f / %.1f ms (write %.2f)%s",
                  r["median_ms"].get<double>(), r["p90_ms"].get<double>(),
                  r["max_ms"].get<double>(), r["write_median_ms"].get<double>(),
                  r["timeouts"].get<int>() > 0 ? ", timeouts" : "");
  } else {
    std::snprintf(text, sizeof(text), "%.0f/s, %.0f MB/s, %ld lost",
                  r["received_per_s"].get<double>(), r["mb_per_s"].get<double>(),
                  r["lost"].get<long>());
  }
  return text;
}

bool Wants(const Options& o, const char* name) {
  return std::find(o.cases.begin(), o.cases.end(), name) != o.cases.end();
}

int Fail(const Status& s) { return deploy::Fail("bench dds", s.message()); }

int RunTransportCases(const Options& o) {
  using Case = StatusOr<nlohmann::json> (*)(const Options&, const Config&);
  struct Row {
    const char* label;
    Case run;
  };
  std::vector<Row> cases;
  if (Wants(o, "latency")) cases.push_back({"policy 3.25 MB med/p90/max", PolicyLatency});
  if (Wants(o, "batches")) {
    cases.push_back({"transition batches 256 rows", TransitionRate});
    cases.push_back({"sample batches 256 rows", SampleBatchRate});
  }
  if (cases.empty()) return 0;
  if (!o.json) {
    std::printf(
        "Transport: in-process, two participants (each its own Cyclone domain instance) over\n"
        "loopback UDP, domain %d. %d policy sends, %.1f s per stream. tuned = LocalConfigXml\n"
        "(deploy/cyclonedds-local.xml); defaults = lo only, Cyclone's own sizes.\n",
        o.domain, o.sends, o.seconds);
    if (o.security) {
      std::printf(
          "secured = tuned + DDS Security from a scratch `dfc security init` directory\n"
          "(authenticated, access-controlled, submessages and payloads AES-GCM encrypted).\n");
    }
    std::printf("%-30s %-40s %-40s%s\n", "case", "tuned", "defaults", o.security ? "secured" : "");
  }
  const int configs = o.security ? 3 : 2;
  for (const auto& c : cases) {
    std::string cells[3];
    for (int k = 0; k < configs; ++k) {
      StatusOr<nlohmann::json> r = c.run(o, kConfigs[k]);
      if (!r.ok()) return Fail(r.status());
      (*r)["transport"] = "in-process, two domain instances, loopback UDP";
      if (o.json) std::cout << r->dump() << std::endl;
      cells[k] = Cell(*r);
    }
    if (!o.json) {
      std::printf("%-30s %-40s %-40s%s\n", c.label, cells[0].c_str(), cells[1].c_str(),
                  cells[2].c_str());
    }
  }
  return 0;
}

// libgomp reads OMP_WAIT_POLICY once, at load: the only way to the passive policy for this
// process's learner is to start again with it set. Without it the learner's threads spin at
// their barriers against the replay process and whatever else runs (measured on 2 cores under
// load: 9 instead of 123 steps/s on 2 threads), and `dfc launch` starts its learner passive.
// A policy the user set is kept. Returns only when the exec failed.
void ReexecWithPassiveOpenMp() {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string cmdline{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::vector<std::string> args;
  for (std::size_t at = 0; at < cmdline.size();) {
    const std::size_t end = cmdline.find('\0', at);
    args.push_back(cmdline.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  if (args.empty()) return;
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::setenv("OMP_WAIT_POLICY", "passive", 1);
  std::fflush(nullptr);
  const std::string exe = SelfExe();
  ::execv(exe.c_str(), argv.data());
  std::fprintf(stderr, "dfc bench dds: could not restart with OMP_WAIT_POLICY=passive (%s)\n",
               std::strerror(errno));
}

int Run(Options o) {
  if (Wants(o, "learner")) ReexecWithPassiveOpenMp();
  std::unique_ptr<ScratchDir> security_scratch;
  if (o.security) {
    auto scratch = ScratchDir::Make();
    if (!scratch.ok()) return Fail(scratch.status());
    security_scratch = std::move(scratch).value();
    o.security_dir = security_scratch->path() + "/security";
    if (Status s = MakeSecurityDirectory(o.security_dir, 1); !s.ok()) return Fail(s);
  }
  if (int rc = RunTransportCases(o); rc != 0) return rc;
  if (Wants(o, "learner")) {
    auto lines = LearnerCase(o);
    if (!lines.ok()) return Fail(lines.status());
    if (!o.json && !lines->empty()) {
      const nlohmann::json& f = lines->front();
      std::printf(
          "\nLearner steps/s: %s (%s) hidden [%s], batch %d, obs %d / act %d, %lld rows, "
          "prefetch %d,\n%d x %lld steps after %lld warm-up each; OMP_WAIT_POLICY %s.\n"
          "local = in-process table (dfc train); remote = learner::LearnerProcess fed by a\n"
          "`dfc replay` process over loopback UDP.\n",
          f["agent"].get<std::string>().c_str(), f["preset"].get<std::string>().c_str(),
          Join(f["hidden"].get<std::vector<int>>()).c_str(), f["batch_size"].get<int>(), o.obs_dim,
          o.action_dim, static_cast<long long>(o.replay_rows), o.prefetch, o.rounds,
          f["steps"].get<long long>(), static_cast<long long>(o.warmup_steps),
          f["omp_wait_policy"].get<std::string>().c_str());
      std::printf("%-8s %14s %14s %22s", "threads", "local", "remote", "ratio (target 95 %)");
      if (o.security) std::printf(" %14s %15s", "secured", "secured ratio");
      std::printf("\n");
    }
    for (const nlohmann::json& r : *lines) {
      if (o.json) {
        std::cout << r.dump() << std::endl;
      } else {
        std::printf("%-8d %12.1f/s %12.1f/s %21.1f%%", r["threads"].get<int>(),
                    r["local_steps_per_s"].get<double>(), r["remote_steps_per_s"].get<double>(),
                    100.0 * r["ratio"].get<double>());
        if (r.contains("secured_ratio")) {
          std::printf(" %12.1f/s %14.1f%%", r["secured_steps_per_s"].get<double>(),
                      100.0 * r["secured_ratio"].get<double>());
        }
        std::printf("\n");
      }
    }
  }
  if (Wants(o, "actors")) {
    auto lines = ActorsCase(o);
    if (!lines.ok()) return Fail(lines.status());
    if (!o.json && !lines->empty()) {
      const nlohmann::json& f = lines->front();
      std::printf(
          "\nActors: env steps/s of N `dfc actor` processes collecting into this one for %.1f s\n"
          "(%s, policy [%s], noise %.1f, %d-row batches; %u cores).\n"
          "bare loop = one thread stepping env + policy without DDS: %.0f steps/s.\n",
          o.actor_seconds, o.env.c_str(), Join(f["policy_hidden"].get<std::vector<int>>()).c_str(),
          kActorNoise, kActorBatchRows, f["cores"].get<unsigned>(),
          f["bare_loop_steps_per_s"].get<double>());
      std::printf("%-7s %16s %16s %16s %12s\n", "actors", "aggregate", "per actor", "slowest",
                  "vs bare");
    }
    for (const nlohmann::json& r : *lines) {
      if (o.json) {
        std::cout << r.dump() << std::endl;
      } else {
        std::printf("%-7d %14.0f/s %14.0f/s %14.0f/s %11.2fx\n", r["actors"].get<int>(),
                    r["aggregate_steps_per_s"].get<double>(),
                    r["per_actor_steps_per_s"].get<double>(),
                    r["slowest_actor_steps_per_s"].get<double>(),
                    r["aggregate_vs_bare_loop"].get<double>());
      }
    }
  }
  return 0;
}

}  // namespace

void AddBenchDdsCommand(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = bench.add_subcommand(
      "dds",
      "Cyclone DDS: policy latency and batches per second (tuned vs Cyclone's defaults), "
      "learner steps/s with a remote replay process against the in-process table, env steps/s "
      "of 1, 2, 4 actor processes");
  cmd->add_option("--cases", o->cases,
                  "Cases to run, comma-separated: latency, batches, learner, actors")
      ->delimiter(',')
      ->check(CLI::IsMember({"latency", "batches", "learner", "actors"}))
      ->capture_default_str();
  cmd->add_option("--sends", o->sends, "latency: policy sends per config (after 5 warm-up sends)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--seconds", o->seconds, "batches: seconds per stream case and config")
      ->check(CLI::Range(0.1, 60.0))
      ->capture_default_str();
  cmd->add_option("--domain", o->domain, "DDS domain id (runs are kept apart by a unique tag)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd->add_option("--agent", o->agent, "learner: agent (" + learner::AgentNames() + ")")
      ->capture_default_str();
  cmd->add_option("--preset", o->presets,
                  "learner / actors: presets applied in order (e.g. paper; see learner/presets.h)")
      ->capture_default_str();
  cmd->add_option("--set", o->sets,
                  "learner / actors: config override field=value, repeatable (e.g. --set "
                  "hidden_dims=512,512 --set batch_size=128)");
  cmd->add_option("--obs-dim", o->obs_dim, "learner: observation width of the random data")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--action-dim", o->action_dim, "learner: action width of the random data")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--threads", o->threads,
                  "learner: OpenMP thread counts, side by side (OMP_WAIT_POLICY=passive unless "
                  "set: the command restarts itself with it, as dfc launch starts the learner)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--learner-steps", o->learner_steps,
                  "learner: timed steps per variant (rounded up to a multiple of the warm-up)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--rounds", o->rounds,
                  "learner: timed runs of each variant, interleaved local, remote, remote, local")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--warmup-steps", o->warmup_steps, "learner: untimed steps before timing")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--replay-rows", o->replay_rows, "learner: rows of random data in the replay")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--prefetch", o->prefetch, "learner: sample batches in flight (1..8)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_option("--env", o->env, "actors: task the actors step")->capture_default_str();
  cmd->add_option("--actor-counts", o->actor_counts, "actors: actor process counts, in turn")
      ->delimiter(',')
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--actor-seconds", o->actor_seconds,
                  "actors: seconds measured per count (and for the bare loop, run before and "
                  "after them)")
      ->check(CLI::Range(0.1, 60.0))
      ->capture_default_str();
  cmd->add_flag("--security", o->security,
                "latency, batches, learner: each also with DDS Security on (a scratch directory "
                "from `dfc security init`), beside it off, in the same run");
  cmd->add_flag("--json", o->json,
                "One JSON object per line: per case and config for latency / batches "
                "(median_ms / p90_ms / max_ms, received_per_s / mb_per_s / lost); per thread "
                "count for learner (local_steps_per_s, remote_steps_per_s, ratio); per actor "
                "count for actors (aggregate_steps_per_s, per_actor_steps_per_s, "
                "bare_loop_steps_per_s, aggregate_vs_bare_loop)");
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
