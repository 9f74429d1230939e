#include "deploy/cli/launch_cmd.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "actor/envs/ant_maze_env.h"
#include "actor/envs/maze_specs.h"
#include "actor/experts/maze_collector.h"
#include "actor/experts/walker.h"
#include "common/atomic_file.h"
#include "common/cpu_cores.h"
#include "common/dds/config.h"
#include "common/dds/security.h"
#include "common/log/csv_table.h"
#include "common/log/progress.h"
#include "common/tasks/goal_conditioned.h"
#include "common/tasks/task_registry.h"
#include "deploy/cli/command.h"
#include "deploy/cli/config_flags.h"
#include "deploy/cli/dds_flags.h"
#include "deploy/cli/generate_cmd.h"
#include "deploy/cli/launch_plan.h"
#include "deploy/cli/manip_generate.h"
#include "deploy/launcher/run_index.h"
#include "deploy/launcher/status_board.h"
#include "deploy/launcher/stop_signal.h"
#include "deploy/launcher/supervisor.h"
#include "learner/o2o.h"
#include "replay/datasets/npz_dataset.h"

namespace dfc::deploy {
namespace {

constexpr char kCommand[] = "launch";

// An ant maze's dataset, collected with the shipped walker: OGBench's navigate or stitch (a
// singletask name gets its maze's dataset, relabelled when loaded), D4RL's play or diverse.
StatusOr<std::string> EnsureAntDataset(const actor::AntMazeSpec& ant, const std::string& dir) {
  DFC_ASSIGN_OR_RETURN(const tasks::TaskInfo task, tasks::FindTask(ant.env_name));
  actor::AntMazeSpec base = ant;
  base.env_name = task.dataset_name;
  const std::string path =
      dir + "/" + base.env_name + (ant.family == actor::AntFamily::kD4rl ? ".hdf5" : ".npz");
  if (std::filesystem::exists(path)) return path;
  DFC_ASSIGN_OR_RETURN(actor::PolicyFile walker, actor::LoadWalker());
  std::filesystem::create_directories(dir);
  DFC_RETURN_IF_ERROR(
      GenerateAntData(base, walker, {}, path, "launch: generating the default dataset of"));
  return path;
}

// The default dataset of a task dfc generates data for, generated once into the run's data folder.
StatusOr<std::string> EnsureDataset(const std::string& env, const std::string& dir) {
  const std::string path = dir + "/" + env + ".npz";
  if (std::filesystem::exists(path)) return path;
  DFC_ASSIGN_OR_RETURN_CTX(const tasks::TaskInfo task,
                           tasks::FindTaskFor(env, tasks::Capability::kGenerate),
                           "no --dataset, and launch generates the default one");
  if (task.body == tasks::Body::kAnt) {
    DFC_ASSIGN_OR_RETURN(const actor::AntMazeSpec ant, actor::FindAntMazeSpec(env));
    return EnsureAntDataset(ant, dir);
  }
  if (task.body == tasks::Body::kArm) {
    // A singletask name trains on its scene's play file, relabelled when loaded.
    const std::string manip_path = dir + "/" + task.dataset_name + ".npz";
    if (std::filesystem::exists(manip_path)) return manip_path;
    std::filesystem::create_directories(dir);
    DFC_RETURN_IF_ERROR(
        GenerateManipData(task, {}, manip_path, "launch: generating the default dataset of"));
    return manip_path;
  }
  DFC_ASSIGN_OR_RETURN(const actor::MazeSpec spec, actor::FindMazeSpec(env));
  actor::CollectOptions c = actor::DefaultCollectOptions(spec);
  c.threads = UsableCores();
  std::fprintf(stderr, "launch: generating the default dataset %s (%d episodes x %d steps)\n",
               path.c_str(), c.episodes, c.episode_steps);
  logging::Progress progress("episodes", c.episodes);
  progress.set_unit("episodes");
  c.progress = [&](int done, int) { progress.Update(done); };
  DFC_ASSIGN_OR_RETURN(auto raw, actor::CollectMazeData(spec, c));
  progress.Finish();
  std::filesystem::create_directories(dir);
  DFC_RETURN_IF_ERROR(replay::SaveOgbenchNpz(path, raw));
  return path;
}

// The last offline evaluation (before fine-tuning) and the last online one, from eval.csv.
// `init_from`: the checkpoint the learner started from, which stands for the offline phase.
std::string ResultsSummary(const std::string& run, const std::string& init_from) {
  auto table = logging::ReadCsvTable(run + "/eval.csv");
  if (!table.ok()) return "no evaluations were recorded (" + table.status().message() + ")";
  const auto* step = table->Find("step");
  const auto* success = table->Find("success");
  const auto* ret = table->Find("return_mean");
  const auto* online = table->Find("online");
  if (step == nullptr || success == nullptr || ret == nullptr || step->empty()) {
    return "no evaluations recorded";
  }
  std::string out;
  for (const bool want_online : {false, true}) {
    std::int64_t row = -1;
    for (std::size_t i = 0; i < step->size(); ++i) {
      if ((online != nullptr && (*online)[i] > 0.5) == want_online)
        row = static_cast<std::int64_t>(i);
    }
    char line[200];
    if (row < 0 && !want_online && !init_from.empty()) {
      out += "  before online fine-tuning: the learner started from " + init_from +
             "; measure it with: dfc eval --checkpoint " + init_from + "\n";
      continue;
    }
    if (row < 0) {
      std::snprintf(line, sizeof(line), "%s: no evaluation\n",
                    want_online ? "after online fine-tuning" : "before online fine-tuning");
    } else {
      std::snprintf(line, sizeof(line), "%s (step %.0f): success %.1f%%, return %.1f\n",
                    want_online ? "after online fine-tuning " : "before online fine-tuning",
                    (*step)[row], (*success)[row], (*ret)[row]);
    }
    out += "  " + std::string(line);
  }
  return out;
}

double Metric(const transport::ProcessStatus& s, const char* name) {
  for (const auto& [k, v] : s.metrics) {
    if (k == name) return v;
  }
  return NAN;
}

// A config the user gave (--dds-config, CYCLONEDDS_URI, --dds-participants) is used as written;
// when its participant cap can be read and is below what the launch starts here, the processes
// that come last will exit with "Failed to find a free participant index": say so before.
void WarnAboutParticipantCap(const LaunchFlags& f) {
  const HostParticipants need = CountHostParticipants(f);
  std::string source;
  int cap = -1;
  if (!UsesBuiltInConfig(f.dds)) {
    const char* env = std::getenv("CYCLONEDDS_URI");
    source = f.dds.config.empty() ? "CYCLONEDDS_URI" : "--dds-config";
    cap = dds::ParticipantCap(f.dds.config.empty() ? std::string(env) : f.dds.config);
  } else if (f.dds.participants > 0) {
    source = "--dds-participants";
    cap = f.dds.participants;
  }
  if (cap < 0 || cap >= need.total()) return;
  std::fprintf(stderr,
               "launch: warning: %s lets %d DDS participants start on this host "
               "(MaxAutoParticipantIndex %d), but this launch needs %d (%s): the processes that "
               "start last will fail with \"Failed to find a free participant index\". Raise "
               "MaxAutoParticipantIndex to %d or more (at most %d), or leave the config to dfc, "
               "which sizes it\n",
               source.c_str(), cap, cap, need.total(), need.Describe().c_str(), need.total(),
               dds::kMaxParticipantsPerHost);
}

int Run(LaunchFlags f) {
  namespace fs = std::filesystem;
  const std::atomic<bool>& stop = InstallStopSignals();
  if (f.out.empty()) return Fail(kCommand, "give --out DIR", 2);
  const std::string out = fs::absolute(f.out).string();
  if (f.dds.tag.empty()) f.dds.tag = "dfc-" + fs::path(out).filename().string();
  // A plan one host cannot hold is refused before anything starts.
  if (Status s = CheckHostLimit(f); !s.ok()) return Fail(kCommand, s.message(), 2);
  WarnAboutParticipantCap(f);
  // Every process of the launch, this one included, gets the same sized config.
  f.dds = SizedDds(f);
  DFC_ASSIGN_OR_FAIL(const learner::RunConfig cfg, BuildRunConfig(f.config), kCommand, 2);
  if (cfg.env().empty()) return Fail(kCommand, "give --env NAME", 2);
  const std::string env = cfg.env();
  if (Status gc = tasks::RefuseGoalConditioned(env, kCommand); !gc.ok()) {
    return Fail(kCommand, gc.message(), 2);
  }
  // Actors step the env: a task dfc does not simulate is refused before anything starts.
  if (HasRole(f.roles, "actors")) {
    if (auto task = tasks::FindTaskFor(env, tasks::Capability::kSimulate); !task.ok()) {
      return Fail(kCommand, task.status().message(), 2);
    }
  }
  // Everything each child is told that launch works out (steps, alpha, warmup, noise).
  const LaunchDerivation derived = DeriveLaunch(f, cfg);
  const learner::O2oPlan& plan = derived.plan;
  // A secured run starts only when every identity it needs is good: a process that cannot be
  // secured never joins unsecured, and the first bad file is named here rather than in a log.
  if (!f.dds.security.empty()) {
    std::vector<std::string> roles = {"launcher"};
    if (HasRole(f.roles, "replay")) roles.push_back("replay");
    if (HasRole(f.roles, "learner")) roles.push_back("learner");
    if (HasRole(f.roles, "actors")) roles.push_back("actor");
    for (const auto& role : roles) {
      StatusOr<dds::SecurityFiles> files = dds::RoleSecurityFiles(f.dds.security, role);
      const Status s = files.ok() ? dds::CheckSecurityFiles(*files) : files.status();
      if (!s.ok()) return Fail(kCommand, "--security: the " + role + "'s files: " + s.message(), 2);
    }
  }
  // Every child would fail the same way: refuse once, before starting any.
  if (f.dds.multicast) {
    if (StatusOr<std::string> c = dds::WithMulticast(f.dds.config); !c.ok()) {
      return Fail(kCommand, "--dds-multicast: " + c.status().message(), 2);
    }
  }
  std::error_code ec;
  fs::create_directories(out + "/logs", ec);
  if (ec) return Fail(kCommand, "cannot create " + out + "/logs: " + ec.message());

  std::string dataset = cfg.dataset();
  if (derived.from_scratch) {
    std::fprintf(stderr,
                 "launch: online from scratch (no dataset, no offline steps): the learner's first "
                 "step waits for %lld transitions (online_warmup)\n",
                 static_cast<long long>(derived.online_warmup));
  } else if (HasRole(f.roles, "replay") && dataset.empty()) {
    DFC_ASSIGN_OR_FAIL(dataset, EnsureDataset(env, out + "/data"), kCommand, 2);
  }
  // The launcher's own bus first, so its participant index is taken before the children race for
  // theirs; its status subscription counts who joined.
  auto bus = MakeBus(f.dds, "launcher");
  if (!bus.ok() && !f.dds.security.empty()) {
    return Fail(kCommand,
                "--security: the launcher's secured DDS participant: " + bus.status().message());
  }
  if (!bus.ok()) {
    std::fprintf(stderr, "launch: no DDS participant of its own (%s): it cannot report progress\n",
                 bus.status().message().c_str());
  }
  std::unique_ptr<transport::Subscriber<transport::ProcessStatus>> status;
  std::unique_ptr<transport::Publisher<transport::ProcessStatus>> own_status;
  if (bus.ok()) {
    auto s = (*bus)->StatusSubscriber();
    if (s.ok()) status = std::move(s).value();
    auto p = (*bus)->StatusPublisher();
    if (p.ok()) own_status = std::move(p).value();
  }
  StatusBoard board;
  std::vector<transport::ProcessStatus> inbox;
  auto take_statuses = [&] {
    if (!status) return;
    inbox.clear();
    status->Take(inbox, 256);
    board.Update(inbox, StatusBoard::Clock::now());
  };

  Supervisor sup(SelfExe(), out + "/logs");
  if (!derived.noise_note.empty()) {
    std::fprintf(stderr, "launch: %s\n", derived.noise_note.c_str());
  }
  const std::vector<ChildSpec> specs =
      LaunchChildSpecs(f, cfg, derived, {.out = out, .dataset = dataset});
  // The replay and the learner first; the actors once both have said they are up (or after
  // kStartWait): the actors have nothing to do before, and with a participant cap too small
  // (a user's --dds-config) it is then actors that miss out, not the learner.
  constexpr double kStartWait = 60.0;
  bool waiting_for_core = false;
  for (const ChildSpec& spec : specs) {
    if (spec.name != "replay" && spec.name != "learner") continue;
    if (Status s = sup.Start(spec); !s.ok()) return Fail(kCommand, s.message());
    waiting_for_core = true;
  }
  if (waiting_for_core && status) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(kStartWait);
    auto up = [&](const char* role) { return !HasRole(f.roles, role) || board.Seen(role); };
    while (!stop.load() && !(up("replay") && up("learner")) &&
           std::chrono::steady_clock::now() < deadline) {
      for (const std::string& line : sup.Poll()) std::fprintf(stderr, "launch: %s\n", line.c_str());
      if (sup.essential_failed()) break;
      take_statuses();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (!(up("replay") && up("learner"))) {
      std::fprintf(stderr,
                   "launch: the replay / learner did not report within %.0f s; starting the "
                   "actors anyway\n",
                   kStartWait);
    }
  }
  for (const ChildSpec& spec : specs) {
    if (spec.name == "replay" || spec.name == "learner") continue;
    if (Status s = sup.Start(spec); !s.ok()) return Fail(kCommand, s.message());
  }
  // The per-user run index, so `dfc monitor` can name this run's domain and tag (best effort: a
  // run without its line is only harder to find).
  {
    char host[256] = {};
    gethostname(host, sizeof(host) - 1);
    const std::string index = RunIndexPath();
    const Status recorded = AppendRunRecord(index, {.dir = out,
                                                    .domain = f.dds.domain,
                                                    .tag = f.dds.tag,
                                                    .env = env,
                                                    .host = host,
                                                    .pid = getpid(),
                                                    .started_unix_s = std::time(nullptr)});
    if (!recorded.ok()) {
      std::fprintf(stderr, "launch: not in the run index (dfc monitor will not list it): %s\n",
                   recorded.message().c_str());
    }
  }
  // Without the learner this launcher is one host's share of a multi-host run: it knows neither
  // the step counts nor when the run ends, so it says what it started and runs until stopped.
  const bool learner_here = HasRole(f.roles, "learner");
  const int actors_here = HasRole(f.roles, "actors") ? f.actors : 0;
  // The monitor needs the run's monitor identity to read a secured run, and the run's
  // participant count when it is above the built-in default (it would find no free index).
  const std::string tag_flags =
      f.dds.tag +
      (f.dds.participants > dds::kDefaultMaxParticipants
           ? " --dds-participants " + std::to_string(f.dds.participants)
           : std::string()) +
      (f.dds.security.empty() ? std::string()
                              : " --security " + fs::absolute(f.dds.security).string());
  if (learner_here) {
    std::fprintf(stderr,
                 "launch: %s on %s, %d actor(s); run in %s\n"
                 "launch: %s%s\n"
                 "        logs in %s/logs; watch with: dfc monitor --domain %d --tag %s\n",
                 cfg.agent().agent().c_str(), env.c_str(), actors_here, out.c_str(),
                 plan.Describe().c_str(),
                 f.init_from.empty() ? "" : ("; the learner starts from " + f.init_from).c_str(),
                 out.c_str(), f.dds.domain, tag_flags.c_str());
  } else {
    const std::string ids = actors_here > 0
                                ? " (actor ids " + std::to_string(f.actor_id_base) + ".." +
                                      std::to_string(f.actor_id_base + f.actors - 1) + ")"
                                : "";
    std::fprintf(stderr,
                 "launch: %s%s on %s for the run tagged %s on domain %d, until Ctrl-C / SIGTERM\n"
                 "        logs in %s/logs; watch with: dfc monitor --domain %d --tag %s\n",
                 f.roles.c_str(), ids.c_str(), env.c_str(), f.dds.tag.c_str(), f.dds.domain,
                 out.c_str(), f.dds.domain, tag_flags.c_str());
  }

  // The recipe for DDS tools, printed and kept as RUN/dds-env.sh (`source` it in another shell).
  if (auto recipe = ToolRecipe(f.dds); recipe.ok()) {
    const std::string env_file = out + "/dds-env.sh";
    if (!WriteFileAtomically(env_file, *recipe).ok()) {
      std::fprintf(stderr, "launch: could not write %s\n", env_file.c_str());
    }
    std::fprintf(stderr, "launch: DDS tools join with (also in %s):\n%s", env_file.c_str(),
                 recipe->c_str());
  }

  const auto started = std::chrono::steady_clock::now();
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  // This host's actors as seen on the bus, and those the supervisor gave up.
  auto tally = [&] {
    ActorTally t = board.Actors(static_cast<std::uint32_t>(f.actor_id_base), actors_here);
    for (const ChildState& c : sup.children()) t.failed += c.failed && c.spec.pass_incarnation;
    return t;
  };
  auto publish_own = [&](const char* state) {
    if (!own_status) return;
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    static_cast<void>(
        own_status->Write(LauncherStatus(sup, state, host, getpid(), t, tally())));  // best effort
  };
  // The failed actors' lines for the final report: "actor-31: <its last log line>".
  auto failed_actors = [&] {
    std::string names;
    for (const ChildState& c : sup.children()) {
      if (!c.failed || !c.spec.pass_incarnation) continue;
      names += "\n  " + c.spec.name + " failed " + std::to_string(c.same_failures) +
               " times in a row: " + c.last_error;
      if (!c.last_error_before.empty()) names += "\n    (before it: " + c.last_error_before + ")";
    }
    return names;
  };
  auto last_own = started - std::chrono::seconds(1);
  auto last_print = std::chrono::steady_clock::now();
  bool all_gone = false;
  // Without --allow-fewer-actors the launch stops as soon as an actor is given up: the run is no
  // longer the one asked for (its collection rate, its wall-clock), and a long learner would
  // only say so hours later; the learner's checkpoint lets the same command continue once the
  // cause is fixed. With it, the rest go on, unless no actor is left to collect.
  bool actors_failed = false;
  while (!stop.load()) {
    for (const std::string& line : sup.Poll()) std::fprintf(stderr, "launch: %s\n", line.c_str());
    if (learner_here && (sup.essential_done() || sup.essential_failed())) break;
    const ActorTally t = tally();
    if (t.failed > 0 && (!f.allow_fewer_actors || t.failed == actors_here)) {
      actors_failed = true;
      break;
    }
    // Nothing left to supervise (each child stopped on a stop command or ran out of restarts).
    all_gone = std::all_of(sup.children().begin(), sup.children().end(),
                           [](const ChildState& c) { return c.finished; });
    if (!learner_here && all_gone) break;
    take_statuses();
    if (std::chrono::steady_clock::now() - last_own >= std::chrono::seconds(1)) {
      last_own = std::chrono::steady_clock::now();
      publish_own("running");
    }
    if (std::chrono::steady_clock::now() - last_print > std::chrono::seconds(5)) {
      last_print = std::chrono::steady_clock::now();
      // "launch: learner ... | replay ... | actors J/P collecting", as before the board.
      std::string learner_part, replay_part;
      int remote_actors = 0;
      for (const SeenStatus& seen : board.Snapshot(StatusBoard::Clock::now())) {
        const transport::ProcessStatus& s = seen.status;
        if (s.role == "learner") {
          char b[160];
          // The total is known only where the learner was started with this launcher's flags.
          const std::string total =
              learner_here ? "/" + std::to_string(plan.offline_steps + plan.online_steps) : "";
          std::snprintf(b, sizeof(b), " learner %lld%s (%s, %.0f steps/s)",
                        static_cast<long long>(s.steps), total.c_str(),
                        Metric(s, "online") > 0.5 ? "online" : "offline", Metric(s, "steps_per_s"));
          learner_part = b;
        } else if (s.role == "replay") {
          char b[96];
          std::snprintf(b, sizeof(b), " | replay %.0f rows", Metric(s, "size"));
          replay_part = b;
        } else if (s.role == "actor" &&
                   (s.id < static_cast<std::uint32_t>(f.actor_id_base) ||
                    s.id >= static_cast<std::uint32_t>(f.actor_id_base + actors_here))) {
          ++remote_actors;
        }
      }
      std::string line = "launch:" + learner_part + replay_part;
      // joined / planned: an actor joins when its first status arrives.
      if (actors_here > 0) {
        line += " | actors " + std::to_string(t.joined) + "/" + std::to_string(t.planned);
        line += t.collecting == t.joined
                    ? " collecting"
                    : " joined, " + std::to_string(t.collecting) + " collecting";
        if (t.failed > 0) line += ", " + std::to_string(t.failed) + " failed";
      }
      if (remote_actors > 0) {
        line += " | " + std::to_string(remote_actors) + " actor(s) of other hosts";
      }
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const bool interrupted = stop.load();
  const bool failed = sup.essential_failed();
  const ActorTally final_tally = tally();
  std::fprintf(stderr, "launch: stopping every process...\n");
  publish_own("stopping");
  sup.Stop(15.0);
  publish_own("stopped");
  if (interrupted) {
    if (learner_here) {
      std::fprintf(stderr,
                   "launch: interrupted; the run can continue with the same command plus "
                   "--set ... (the learner resumes from %s/checkpoints)\n",
                   out.c_str());
    } else {
      std::fprintf(stderr, "launch: interrupted; every process on this host stopped\n");
    }
    return 130;
  }
  if (actors_failed) {
    const std::string why =
        final_tally.failed == actors_here && f.allow_fewer_actors
            ? "every actor on this host failed, so nothing would collect"
            : std::to_string(final_tally.failed) + " of " + std::to_string(actors_here) +
                  " actors failed for good, and the run was asked for all of them";
    return Fail(kCommand, why + ":" + failed_actors() + "\nFix the cause (see " + out +
                              "/logs/<actor>.log), then run the same command again" +
                              (learner_here ? " (the learner resumes from its checkpoint)" : "") +
                              "; or give --allow-fewer-actors to go on with the actors that run");
  }
  if (!learner_here && all_gone) {
    for (const ChildState& c : sup.children()) {
      if (c.last_exit != 0) {
        return Fail(kCommand, c.spec.name + " stopped for good (exit " +
                                  std::to_string(c.last_exit) + "); see " + out + "/logs/" +
                                  c.spec.name + ".log");
      }
    }
    std::fprintf(stderr, "launch: every process on this host stopped\n");
  }
  if (failed) return Fail(kCommand, "the learner failed; see " + out + "/logs/learner.log");
  if (final_tally.failed > 0) {
    std::fprintf(stderr, "launch: %d of %d actors ran (--allow-fewer-actors):%s\n",
                 actors_here - final_tally.failed, actors_here, failed_actors().c_str());
  }
  if (learner_here) {
    std::printf(
        "run done: %s\n%s  metrics %s/metrics.csv, evaluations %s/eval.csv, logs %s/logs\n"
        "  report: dfc report %s\n",
        out.c_str(), ResultsSummary(out, f.init_from).c_str(), out.c_str(), out.c_str(),
        out.c_str(), out.c_str());
  }
  return 0;
}

}  // namespace

void AddLaunchCommand(CLI::App& app) {
  auto f = std::make_shared<LaunchFlags>();
  CLI::App* cmd = app.add_subcommand(
      "launch",
      "Run offline-to-online training as separate processes on this host (replay, learner, N "
      "actors over DDS), or only some roles (--roles) for a multi-host run");
  AddConfigFlags(*cmd, f->config);
  AddDdsFlags(*cmd, f->dds);
  cmd->add_option("--actors", f->actors,
                  "Actor processes on this host: at most " +
                      std::to_string(dds::kMaxParticipantsPerHost - 3 - kParticipantHeadroom) +
                      " beside the replay and the learner, " +
                      std::to_string(dds::kMaxParticipantsPerHost - 1 - kParticipantHeadroom) +
                      " on an actors-only host (one DDS participant each; docs/running.md, "
                      "\"Scaling actors\"); more on other hosts with --roles actors")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--allow-fewer-actors", f->allow_fewer_actors,
                "Go on when actors fail for good (the same failure 5 times in a row): the run "
                "ends as usual and says how many ran. Without it the launch stops at once and "
                "exits 1, naming each failed actor and its last log line");
  cmd->add_option("--offline-steps", f->offline_steps,
                  "Gradient steps on the offline data (default: the config's o2o_offline_steps, "
                  "FQL's 1M, or the task preset's)");
  cmd->add_option("--online-steps", f->online_steps,
                  "Gradient steps online, one per collected transition (default: the config's "
                  "online_steps, FQL's 1M)");
  cmd->add_option("--out", f->out, "Run directory")->required();
  cmd->add_option("--init-from", f->init_from,
                  "The learner starts from this checkpoint (file or run directory, e.g. the end of "
                  "a `dfc train` run with the same agent and presets) instead of fresh networks; "
                  "its step counts toward --offline-steps, so a checkpoint at or past them goes "
                  "straight online")
      ->check(CLI::ExistingPath);
  cmd->add_option("--roles", f->roles,
                  "Roles started here, comma-separated: replay, learner, actors")
      ->capture_default_str();
  cmd->add_option("--actor-id-base", f->actor_id_base,
                  "First actor id (multi-host: give each host its own range)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--noise", f->noise,
                  "Exploration noise std while collecting, never in evaluations. With the "
                  "learner here it sets the run's agent.exploration_noise, which the learner "
                  "publishes to every actor with its weights; on an actors-only host it overrides "
                  "the published value there. Default: the config's (-1 there = 0 for fql and "
                  "sac, 0.3 for dfc, fc, dc)");
  cmd->add_option("--snapshot-every", f->snapshot_every_s, "Seconds between replay snapshots")
      ->capture_default_str();
  cmd->add_flag("--no-wal", f->no_wal,
                "Run the replay without its write-ahead log (RUN/replay.wal): a kill -9 of the "
                "replay then loses the online transitions since its last snapshot");
  cmd->add_option("--prefetch", f->prefetch, "Sample batches in flight to the learner (1..8)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_option("--publish-every", f->publish_every, "Learner steps between weight publications")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--learner-threads", f->learner_threads,
                  "The learner's OpenMP threads (same as --set threads=N; wins over it). Default: "
                  "the usable cores less one per 4 actors on this host (docs/running.md, Threads)")
      ->check(CLI::NonNegativeNumber);
  OnRun(cmd, [f] { return Run(*f); });
}

}  // namespace dfc::deploy
