#include "deploy/bench/fanout_cmd.h"

#include <unistd.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "deploy/bench/fanout.h"
#include "deploy/cli/command.h"
#include "deploy/cli/dds_flags.h"
#include "deploy/launcher/stop_signal.h"

namespace dfc::deploy {
namespace {

struct ReaderFlags {
  DdsFlags dds;
  std::string out;
};

struct WriterFlags {
  DdsFlags dds;
  std::vector<std::string> reader_logs;
  int rounds = 10;
  double match_timeout_s = 60;
  double round_timeout_s = 10;
};

int RunReader(const ReaderFlags& f) {
  DFC_ASSIGN_OR_FAIL(auto bus, MakeBus(f.dds, "actor", static_cast<std::uint32_t>(getpid())),
                     "bench dds-reader", 1);
  return bench_dds::RunFanoutReader(*bus, f.out);
}

int RunWriter(const WriterFlags& f) {
  constexpr const char* kCommand = "bench dds-writer";
  DFC_ASSIGN_OR_FAIL(auto bus, MakeBus(f.dds, "learner"), kCommand, 1);
  DFC_ASSIGN_OR_FAIL(auto pub, bus->MakePublisher<transport::PolicyWeights>(), kCommand, 1);
  const int n = static_cast<int>(f.reader_logs.size());
  const auto start = std::chrono::steady_clock::now();
  while (pub->matched() < n) {
    if (InstallStopSignals().load()) return Fail(kCommand, "interrupted");
    if (std::chrono::steady_clock::now() - start >
        std::chrono::duration<double>(f.match_timeout_s)) {
      return Fail(kCommand, std::to_string(pub->matched()) + " of " + std::to_string(n) +
                                " readers matched within " + std::to_string(f.match_timeout_s) +
                                " s: check that they run with the same --domain, --tag and "
                                "--dds-config, and that the network between them is up");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  bench_dds::ReaderLogs logs(f.reader_logs);
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  transport::PolicyWeights w = bench_dds::PaperPolicy();
  const auto rounds = bench_dds::PublishRounds(
      *pub, w, logs, all, f.rounds, 1,
      std::chrono::milliseconds(static_cast<long>(f.round_timeout_s * 1000)));
  std::vector<double> write_ms, to_last_ms;
  int incomplete = 0, write_errors = 0;
  for (const auto& r : rounds) {
    nlohmann::json j{{"case", "fanout_round"}, {"version", r.version},
                     {"write_ms", r.write_ms}, {"to_last_ms", r.to_last_ms},
                     {"complete", r.complete}, {"write_ok", r.write.ok()}};
    if (!r.write.ok()) j["write_error"] = r.write.message();
    std::cout << j.dump() << std::endl;
    write_ms.push_back(r.write_ms);
    if (r.complete) to_last_ms.push_back(r.to_last_ms);
    incomplete += r.complete ? 0 : 1;
    write_errors += r.write.ok() ? 0 : 1;
  }
  std::cout << nlohmann::json{{"case", "fanout_summary"},
                              {"readers", n},
                              {"rounds", f.rounds},
                              {"bytes", w.weights.size() * sizeof(float)},
                              {"multicast", f.dds.multicast},
                              {"write_median_ms", bench_dds::Quantile(write_ms, 0.5)},
                              {"to_last_median_ms", bench_dds::Quantile(to_last_ms, 0.5)},
                              {"to_last_p90_ms", bench_dds::Quantile(to_last_ms, 0.9)},
                              {"incomplete", incomplete},
                              {"write_errors", write_errors}}
                   .dump()
            << std::endl;
  return incomplete == 0 && write_errors == 0 ? 0 : 1;
}

}  // namespace

void AddFanoutRoleCommands(CLI::App& bench) {
  auto r = std::make_shared<ReaderFlags>();
  CLI::App* reader = bench.add_subcommand(
      "dds-reader", "Policy reader of the fan-out bench: logs 'VERSION NS' per sample taken");
  reader->group("");  // a role of `dfc bench dds --cases fanout` and its tests, not a user command
  reader->add_option("--out", r->out, "The file it appends a line to per sample taken")->required();
  AddDdsFlags(*reader, r->dds);
  OnRun(reader, [r] { return RunReader(*r); });

  auto w = std::make_shared<WriterFlags>();
  CLI::App* writer = bench.add_subcommand(
      "dds-writer", "Policy writer of the fan-out bench: paper-size policy to the readers");
  writer->group("");
  writer
      ->add_option("--reader-logs", w->reader_logs,
                   "The --out files of the readers it waits for, comma-separated")
      ->delimiter(',')
      ->required();
  writer
      ->add_option("--rounds", w->rounds,
                   "Versions published, each once all readers have the "
                   "previous one")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  writer->add_option("--match-timeout", w->match_timeout_s, "Seconds to wait for the readers")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  writer
      ->add_option("--round-timeout", w->round_timeout_s,
                   "Seconds a round waits for its last reader")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  AddDdsFlags(*writer, w->dds);
  OnRun(writer, [w] { return RunWriter(*w); });
}

}  // namespace dfc::deploy
