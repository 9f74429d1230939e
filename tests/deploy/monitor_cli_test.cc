// `dfc monitor` as a user runs it against a live domain: this test process plays a run (a DdsBus
// publishing a learner's and an actor's status) and the monitor, a separate process, must report
// both statuses field by field and this process among the domain's DDS participants; a monitor on
// another tag sees nothing and still succeeds.
//
// Real Cyclone DDS over loopback only (LocalConfigXml, the monitor's default config too), on
// domain 150 + pid % 50 with a tag unique to this process and test, so test binaries running side
// by side never see each other. Each monitor run waits 1-2 s for discovery.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "common/dds/config.h"
#include "common/dds/dds_bus.h"
#include "common/dds/participants.h"
#include "tests/support/run_dfc.h"
#include "tests/support/temp_dir.h"

namespace {

using dfc::transport::ProcessStatus;

using dfc::testing::CommandResult;

// CYCLONEDDS_URI is removed so the monitor takes dfc's loopback config, as this process's bus does.
CommandResult RunDfc(const std::string& args) {
  return dfc::testing::RunCommand(DFC_BINARY, args, "env -u CYCLONEDDS_URI");
}

int TestDomainId() { return 150 + static_cast<int>(getpid() % 50); }

std::string UniqueTag() {
  static std::atomic<int> counter{0};
  return "dfc-monitor-test-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
}

std::string Hostname() {
  char name[256] = {};
  gethostname(name, sizeof(name) - 1);
  return name;
}

std::string MonitorArgs(const std::string& tag, double wait_s) {
  return "monitor --once --domain " + std::to_string(TestDomainId()) + " --tag " + tag +
         " --wait " + std::to_string(wait_s);
}

// A stand-in for a run: one bus on the test domain and `tag`, publishing statuses.
struct FakeRun {
  explicit FakeRun(const std::string& tag) {
    auto created = dfc::dds::DdsBus::Create(
        {.domain_id = TestDomainId(),
         .config_xml_or_uri = dfc::dds::LocalConfigXml(tag, dfc::dds::kDefaultMaxParticipants),
         .tag = tag,
         .name = dfc::dds::ParticipantName(tag, "learner", 0, 2)});
    DFC_CHECK(created.ok()) << created.status().message();
    bus = std::move(*created);
    auto publisher = bus->StatusPublisher();
    DFC_CHECK(publisher.ok()) << publisher.status().message();
    statuses = std::move(*publisher);
  }
  void Publish(const ProcessStatus& s) {
    const dfc::Status written = statuses->Write(s);
    DFC_CHECK(written.ok()) << written.message();
  }

  std::unique_ptr<dfc::dds::DdsBus> bus;
  std::unique_ptr<dfc::transport::Publisher<ProcessStatus>> statuses;
};

ProcessStatus MakeLearnerStatus(int pid, const std::string& host) {
  ProcessStatus s;
  s.role = "learner";
  s.id = 0;
  s.incarnation = 2;
  s.host = host;
  s.pid = pid;
  s.state = "running";
  s.steps = 1234;
  s.policy_version = 1200;
  s.time_s = 60;
  s.metrics = {{"steps_per_s", 55.5},
               {"main_critic_loss", 0.25},
               {"flow_critic_loss", 1.5},
               {"actor_loss", -3.0}};
  return s;
}

ProcessStatus MakeActorStatus(int pid, const std::string& host) {
  ProcessStatus s;
  s.role = "actor";
  s.id = 3;
  s.incarnation = 1;
  s.host = host;
  s.pid = pid;
  s.state = "waiting";
  s.steps = 5000;
  s.policy_version = 1000;
  s.metrics = {{"env_steps_per_s", 800}, {"success", 40}, {"weights_age_s", 0.5}};
  s.last_error = "weights rejected: layout differs";
  return s;
}

TEST(MonitorCliTest, HelpAndUsageErrors) {
  const CommandResult help = RunDfc("monitor --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.stdout_text.find("--interval"), std::string::npos) << help.stdout_text;
  EXPECT_EQ(RunDfc("monitor --interval 0").exit_code, 2);
  EXPECT_EQ(RunDfc("monitor --domain 233 --once").exit_code, 2);
}

TEST(MonitorCliTest, JsonListsEveryStatusAndThisProcessAsAParticipant) {
  const std::string tag = UniqueTag();
  FakeRun run(tag);
  run.Publish(MakeLearnerStatus(getpid(), Hostname()));
  run.Publish(MakeActorStatus(/*pid=*/1, "elsewhere"));

  const CommandResult monitor = RunDfc(MonitorArgs(tag, /*wait_s=*/2) + " --json");
  ASSERT_EQ(monitor.exit_code, 0) << monitor.output;
  const auto j = nlohmann::json::parse(monitor.stdout_text);  // exactly one object
  ASSERT_EQ(j.at("processes").size(), 2u) << monitor.stdout_text;

  // launcher, replay, learner, actor: the learner comes first
  const auto& learner = j["processes"][0];
  EXPECT_EQ(learner.at("role"), "learner");
  EXPECT_EQ(learner.at("id"), 0);
  EXPECT_EQ(learner.at("incarnation"), 2);
  EXPECT_EQ(learner.at("host"), Hostname());
  EXPECT_EQ(learner.at("pid"), getpid());
  EXPECT_EQ(learner.at("state"), "running");
  EXPECT_EQ(learner.at("alive"), true);  // its participant, named for it, is on the domain
  EXPECT_EQ(learner.at("steps"), 1234);
  EXPECT_EQ(learner.at("policy_version"), 1200);
  EXPECT_GE(learner.at("age_s").get<double>(), 0.0);
  EXPECT_LE(learner.at("age_s").get<double>(), 10.0);
  EXPECT_EQ(learner.at("metrics"), nlohmann::json({{"steps_per_s", 55.5},
                                                   {"main_critic_loss", 0.25},
                                                   {"flow_critic_loss", 1.5},
                                                   {"actor_loss", -3.0}}));
  EXPECT_EQ(learner.at("last_error"), "");

  const auto& actor = j["processes"][1];
  EXPECT_EQ(actor.at("role"), "actor");
  EXPECT_EQ(actor.at("id"), 3);
  EXPECT_EQ(actor.at("host"), "elsewhere");
  EXPECT_EQ(actor.at("state"), "waiting");
  EXPECT_EQ(actor.at("alive"), false);  // no participant of actor 3 anywhere: gone
  EXPECT_EQ(actor.at("steps"), 5000);
  EXPECT_EQ(actor.at("metrics").at("success"), 40.0);
  EXPECT_EQ(actor.at("metrics").at("weights_age_s"), 0.5);
  EXPECT_EQ(actor.at("last_error"), "weights rejected: layout differs");

  // this process, from the built-in topic, known to publish a status (the learner's pid)
  int mine = 0;
  for (const auto& p : j.at("participants")) {
    if (p.at("pid") != getpid()) continue;
    ++mine;
    EXPECT_EQ(p.at("host"), Hostname());
    EXPECT_NE(p.at("process").get<std::string>().find("monitor_cli_test"), std::string::npos) << p;
    EXPECT_EQ(p.at("has_status"), true);
    EXPECT_EQ(p.at("name"), "dfc/" + tag + "/learner/0/2") << p;
  }
  EXPECT_EQ(mine, 1) << j.at("participants");
}

TEST(MonitorCliTest, TableShowsRoleFiguresAndParticipantsWithoutStatus) {
  const std::string tag = UniqueTag();
  FakeRun run(tag);
  // pids of no process here: this process then publishes "no dfc status" as far as DDS can tell
  run.Publish(MakeLearnerStatus(/*pid=*/1, "elsewhere"));
  run.Publish(MakeActorStatus(/*pid=*/1, "elsewhere"));

  const CommandResult monitor = RunDfc(MonitorArgs(tag, /*wait_s=*/2));
  ASSERT_EQ(monitor.exit_code, 0) << monitor.output;
  const std::string& table = monitor.stdout_text;
  EXPECT_EQ(table.find('\x1b'), std::string::npos) << "no ANSI codes into a pipe";
  for (const char* expected :
       {"ROLE", "AGE_S", "learner", "55.5", "critic=0.25 flow=1.5 actor=-3", "actor",
        "success=40.0% weights_age=0.5s", "actor 3 last error: weights rejected: layout differs",
        "other DDS participants (no dfc status):", "monitor_cli_test"}) {
    EXPECT_NE(table.find(expected), std::string::npos) << expected << " in\n" << table;
  }
  EXPECT_NE(table.find(std::to_string(getpid())), std::string::npos) << table;
}

TEST(MonitorCliTest, AnotherTagSeesNothing) {
  const std::string tag = UniqueTag();
  FakeRun run(tag);
  run.Publish(MakeLearnerStatus(getpid(), Hostname()));

  const CommandResult monitor = RunDfc(MonitorArgs(tag + "-other", /*wait_s=*/1) + " --json");
  ASSERT_EQ(monitor.exit_code, 0) << monitor.output;
  const auto j = nlohmann::json::parse(monitor.stdout_text);
  EXPECT_TRUE(j.at("processes").empty()) << j;
  EXPECT_TRUE(j.at("participants").empty()) << j;
}

// `dfc launch` records each run in the per-user index ($XDG_STATE_HOME/dfc/runs.jsonl); a
// monitor without --tag hears nothing of the run (its default tag is dfc-<dir>), says it listened
// untagged, and lists the run with the flags that reach it. An actors-only launch of 0 actors
// records its run and ends at once.
TEST(MonitorCliTest, WithoutATagItSaysSoAndListsTheRunsLaunchedOnThisHost) {
  dfc::testing::ScopedTempDir dir;
  const std::string state = dir.File("state");
  const std::string env = "env -u CYCLONEDDS_URI XDG_STATE_HOME=" + state;
  const std::string domain = std::to_string(TestDomainId());
  const std::string run = dir.File("indexed-run");
  const CommandResult launch = dfc::testing::RunCommand(
      DFC_BINARY,
      "launch --env pointmaze-tworoute-v0 --roles actors --actors 0 --domain " + domain +
          " --out " + run,
      env);
  ASSERT_EQ(launch.exit_code, 0) << launch.output;
  std::ifstream index(state + "/dfc/runs.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(index, line)) << "launch wrote no index line";
  const auto record = nlohmann::json::parse(line);
  EXPECT_EQ(record.at("dir"), run);
  EXPECT_EQ(record.at("domain"), TestDomainId());
  EXPECT_EQ(record.at("tag"), "dfc-indexed-run");
  EXPECT_EQ(record.at("env"), "pointmaze-tworoute-v0");
  EXPECT_EQ(record.at("host"), Hostname());

  const CommandResult monitor =
      dfc::testing::RunCommand(DFC_BINARY, "monitor --once --wait 0.5 --domain " + domain, env);
  ASSERT_EQ(monitor.exit_code, 0) << monitor.output;
  const std::string& table = monitor.stdout_text;
  EXPECT_NE(table.find("no dfc status seen (yet) on domain " + domain + ", no tag"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find(state + "/dfc/runs.jsonl"), std::string::npos) << table;
  EXPECT_NE(table.find(run), std::string::npos) << table;
  EXPECT_NE(table.find("dfc monitor --domain " + domain + " --tag dfc-indexed-run"),
            std::string::npos)
      << table;
}

}  // namespace

namespace {

// `dfc dds-env` prints the environment a DDS tool needs to join a run: a client that has only
// that CYCLONEDDS_URI and the domain id (no --tag, no dfc config) sees the run's participant,
// named; without it, nothing.
TEST(MonitorCliTest, TheDdsEnvRecipeLetsAToolWithoutDfcFlagsJoinTheRun) {
  const std::string tag = UniqueTag();
  FakeRun run(tag);
  const std::string domain = std::to_string(TestDomainId());
  const CommandResult env = RunDfc("dds-env --domain " + domain + " --tag " + tag);
  ASSERT_EQ(env.exit_code, 0) << env.output;
  const std::string& text = env.stdout_text;
  ASSERT_EQ(text.rfind("export CYCLONEDDS_URI='", 0), 0u) << text;
  EXPECT_NE(text.find("<Tag>" + tag + "</Tag>"), std::string::npos) << text;
  EXPECT_NE(text.find("cyclonedds ps -i " + domain), std::string::npos) << text;
  const std::string first_line = text.substr(0, text.find('\n'));
  const std::string uri = first_line.substr(std::string("export CYCLONEDDS_URI=").size());
  const CommandResult with = dfc::testing::RunCommand(
      DFC_BINARY, "monitor --once --json --wait 2 --domain " + domain, "env CYCLONEDDS_URI=" + uri);
  ASSERT_EQ(with.exit_code, 0) << with.output;
  const auto j = nlohmann::json::parse(with.stdout_text);
  bool named = false;
  for (const auto& p : j.at("participants"))
    named = named || p.at("name") == "dfc/" + tag + "/learner/0/2";
  EXPECT_TRUE(named) << j;
  const CommandResult without = RunDfc("monitor --once --json --wait 1 --domain " + domain);
  ASSERT_EQ(without.exit_code, 0) << without.output;
  EXPECT_TRUE(nlohmann::json::parse(without.stdout_text).at("participants").empty());
}

}  // namespace

namespace {

// Liveness: a real `dfc actor` process is SIGKILLed while a monitor watches; its status stays
// (the monitor heard it) but its participant's lease expires (2 s in dfc's config), so the
// monitor's answer, after lease plus margin, marks it not alive.
TEST(MonitorCliTest, ASigkilledActorIsShownGoneAfterItsLease) {
  const std::string tag = UniqueTag();
  const std::string domain = std::to_string(TestDomainId());
  const pid_t actor = fork();
  ASSERT_GE(actor, 0);
  if (actor == 0) {
    ::unsetenv("CYCLONEDDS_URI");
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDERR_FILENO);
    ::dup2(null, STDOUT_FILENO);
    ::execl(DFC_BINARY, DFC_BINARY, "actor", "--env", "pointmaze-tworoute-v0", "--id", "5",
            "--domain", domain.c_str(), "--tag", tag.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::thread killer([actor] {
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // it has published by then
    ::kill(actor, SIGKILL);
  });
  // The monitor's one answer comes 7 s after it starts: 4.5 s after the kill.
  const CommandResult monitor = RunDfc(MonitorArgs(tag, /*wait_s=*/7) + " --json");
  killer.join();
  int status = 0;
  ::waitpid(actor, &status, 0);
  ASSERT_EQ(monitor.exit_code, 0) << monitor.output;
  const auto j = nlohmann::json::parse(monitor.stdout_text);
  bool seen = false;
  for (const auto& p : j.at("processes")) {
    if (p.at("role") != "actor" || p.at("id") != 5) continue;
    seen = true;
    EXPECT_EQ(p.at("alive"), false) << p;
  }
  EXPECT_TRUE(seen) << j;
  for (const auto& p : j.at("participants")) {
    EXPECT_NE(p.at("name"), "dfc/" + tag + "/actor/5/0") << "its participant outlived its lease";
  }
}

}  // namespace
