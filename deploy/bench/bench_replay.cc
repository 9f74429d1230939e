#include "deploy/bench/bench_replay.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "common/perf/stats.h"
#include "common/rng.h"
#include "deploy/bench/replay_wal_cases.h"
#include "deploy/cli/command.h"
#include "replay/snapshot.h"
#include "replay/table.h"

namespace dfc::deploy {
namespace {

struct Options {
  bool json = false;
  std::int64_t rows = 1'000'000;
  int batch = 256;
  int obs_dim = 29;
  int action_dim = 8;
  double seconds = 1.0;
  std::string dir;
  int repetitions = 3;
};

void Emit(const Options& o, nlohmann::json line) {
  if (o.json) {
    std::cout << line.dump() << std::endl;
    return;
  }
  std::printf("%-26s", line["case"].get<std::string>().c_str());
  for (auto it = line.begin(); it != line.end(); ++it) {
    if (it.key() == "case") continue;
    if (it.value().is_number_float()) {
      std::printf("  %s %.4g", it.key().c_str(), it.value().get<double>());
    } else {
      std::printf("  %s %s", it.key().c_str(), it.value().dump().c_str());
    }
  }
  std::printf("\n");
}

// Batches sampled per second over `seconds`.
double SampleRate(const replay::ReplayTable& table, Batch& batch, double seconds) {
  Rng rng(1);
  perf::Stopwatch sw;
  long batches = 0;
  while (sw.Seconds() < seconds) {
    for (int i = 0; i < 64; ++i) table.Sample(rng, batch);
    batches += 64;
  }
  return static_cast<double>(batches) / sw.Seconds();
}

int Run(const Options& o) {
  namespace fs = std::filesystem;
  const fs::path dir = o.dir.empty() ? fs::temp_directory_path() : fs::path(o.dir);
  if (!o.json) {
    std::printf("dfc bench replay: %lld rows, obs %d, action %d, batch %d; snapshots in %s\n",
                static_cast<long long>(o.rows), o.obs_dim, o.action_dim, o.batch,
                dir.string().c_str());
    std::printf("filling the table...\n");
  }
  replay::ReplayTable table({.obs_dim = o.obs_dim, .action_dim = o.action_dim, .capacity = o.rows});
  Rng rng(7);
  std::size_t table_bytes = 0;
  for (int c = 0; c < replay::ReplayTable::kNumColumns; ++c) {
    const std::size_t n = static_cast<std::size_t>(o.rows) * table.ColumnWidth(c);
    float* data = table.UnsafeColumnData(c);
    for (std::size_t i = 0; i < n; ++i) data[i] = static_cast<float>(rng.UniformDouble());
    table_bytes += n * sizeof(float);
  }
  table.RestoreRows(o.rows, o.rows, 0, 0);

  // Sampling, alone and while another thread appends as fast as it can.
  Batch batch = table.MakeBatch(o.batch);
  const double alone = SampleRate(table, batch, o.seconds);
  std::atomic<bool> stop{false};
  std::atomic<long> appended{0};
  std::thread appender([&] {
    std::vector<float> obs(o.obs_dim, 0.5f), act(o.action_dim, 0.1f);
    while (!stop.load(std::memory_order_relaxed)) {
      table.Append({.observations = obs.data(),
                    .actions = act.data(),
                    .next_observations = obs.data(),
                    .masks = 1.0f});
      appended.fetch_add(1, std::memory_order_relaxed);
    }
  });
  perf::Stopwatch contended_sw;
  const double contended = SampleRate(table, batch, o.seconds);
  const double append_rate = static_cast<double>(appended.load()) / contended_sw.Seconds();
  stop = true;
  appender.join();
  // Baseline: copying the same bytes per batch from contiguous memory.
  const std::size_t row_floats = 2 * o.obs_dim + o.action_dim + 3;
  std::vector<float> src(static_cast<std::size_t>(o.batch) * row_floats * 64, 1.0f),
      dst(static_cast<std::size_t>(o.batch) * row_floats);
  perf::Stopwatch copy_sw;
  long copies = 0;
  while (copy_sw.Seconds() < 0.2) {
    const std::size_t offset = static_cast<std::size_t>(copies % 64) * dst.size();
    std::memcpy(dst.data(), src.data() + offset, dst.size() * sizeof(float));
    ++copies;
  }
  const double copy_rate = static_cast<double>(copies) / copy_sw.Seconds();
  Emit(o, {{"case", "sample"},
           {"batch", o.batch},
           {"batches_per_s", alone},
           {"transitions_per_s", alone * o.batch},
           {"vs_contiguous_copy", alone / copy_rate}});
  Emit(o, {{"case", "sample_while_appending"},
           {"batch", o.batch},
           {"batches_per_s", contended},
           {"appends_per_s", append_rate}});

  // Snapshots: write (incl. CRC, fsync, rename) and read (incl. CRC) against memcpy of the bytes.
  const std::string path =
      (dir / ("dfc-bench-replay-" + std::to_string(::getpid()) + ".dfcsnap")).string();
  std::vector<double> write_s, read_s;
  replay::ReplayTable restored(table.spec());
  for (int r = 0; r < o.repetitions; ++r) {
    perf::Stopwatch w;
    const Status ws = replay::WriteTableSnapshot(table, path, nullptr, "bench");
    if (!ws.ok()) {
      std::cerr << "dfc bench replay: " << ws.message() << std::endl;
      return 1;
    }
    write_s.push_back(w.Seconds());
    perf::Stopwatch rd;
    const Status rs = replay::ReadTableSnapshot(path, restored, nullptr);
    if (!rs.ok()) {
      std::cerr << "dfc bench replay: " << rs.message() << std::endl;
      return 1;
    }
    read_s.push_back(rd.Seconds());
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  perf::Stopwatch mc;
  for (int c = 0; c < replay::ReplayTable::kNumColumns; ++c) {
    const std::size_t n = static_cast<std::size_t>(o.rows) * table.ColumnWidth(c);
    std::memcpy(restored.UnsafeColumnData(c), table.UnsafeColumnData(c), n * sizeof(float));
  }
  const double memcpy_mb_s = table_bytes / mc.Seconds() / 1e6;
  const double mb = table_bytes / 1e6;
  const auto w = perf::Summarize(write_s), rd = perf::Summarize(read_s);
  Emit(o, {{"case", "snapshot_write"},
           {"mb", mb},
           {"seconds", w.median},
           {"mb_per_s", mb / w.median},
           {"vs_memcpy", (mb / w.median) / memcpy_mb_s}});
  Emit(o, {{"case", "snapshot_read"},
           {"mb", mb},
           {"seconds", rd.median},
           {"mb_per_s", mb / rd.median},
           {"vs_memcpy", (mb / rd.median) / memcpy_mb_s}});
  Emit(o, {{"case", "memcpy_baseline"}, {"mb", mb}, {"mb_per_s", memcpy_mb_s}});

  // The write-ahead log: ingest with the log off and on, in this run, on this disk.
  if (!o.json) {
    std::printf(
        "write-ahead log: batches of 64 rows ingested (Validate + table append), log off\n"
        "and on in %s, %.2g s per case; vs_log_off = the ratio to the first log_off:\n",
        dir.string().c_str(), o.seconds);
  }
  auto wal = WalAppendCases(o.seconds, dir.string());
  if (!wal.ok()) {
    std::cerr << "dfc bench replay: " << wal.status().message() << std::endl;
    return 1;
  }
  for (nlohmann::json& line : *wal) Emit(o, std::move(line));
  return 0;
}

}  // namespace

void AddBenchReplayCommand(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = bench.add_subcommand(
      "replay",
      "Replay table sampling rate (batches of 256), snapshot write / read MB/s, and ingest of "
      "64-row batches with the write-ahead log off and on (several group-fsync settings)");
  cmd->add_flag("--json", o->json, "One JSON object per line");
  cmd->add_option("--rows", o->rows, "Rows in the table")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--batch", o->batch, "Batch size")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--obs-dim", o->obs_dim, "Observation width")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--seconds", o->seconds, "Seconds per sampling case and per log case")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--repetitions", o->repetitions, "Snapshot write/read repetitions")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--dir", o->dir,
                  "Directory for the snapshot file and the write-ahead log (default: the temp dir)")
      ->check(CLI::ExistingDirectory);
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
