#include "deploy/bench/replay_wal_cases.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <system_error>

#include "common/column_row.h"
#include "common/columns.h"
#include "common/perf/stats.h"
#include "common/rng.h"
#include "common/transport/messages.h"
#include "replay/table.h"
#include "replay/wal.h"
#include "replay/wal_codec.h"

namespace dfc::deploy {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kRows = 64;                    // an actor's batch (bench_dds.h: kActorBatchRows)
constexpr std::int64_t kCapacity = 1 << 16;  // rows: the ring wraps, so no case grows the table
// The log is kept under this size by dropping what is durable, as snapshots would.
constexpr std::int64_t kKeepBytes = std::int64_t{256} << 20;

struct Dims {
  const char* task;
  int obs, action;
};
constexpr Dims kDims[] = {{"antmaze", 29, 8}, {"pointmaze", 2, 2}};

struct Setting {
  const char* name;
  std::optional<replay::WalOptions> wal;  // none: the log off
  // Through EncodeWalPayload + Append (a copy of the columns and a CRC pass over them) instead
  // of AppendTransitionBatch (neither).
  bool encoded = false;
};

std::vector<Setting> Settings() {
  const replay::WalOptions d;
  auto with = [&](double ms, int records, bool thread = true,
                  std::size_t buffer = replay::WalOptions{}.buffer_bytes) {
    replay::WalOptions o = d;
    o.sync_every_ms = ms;
    o.sync_every_records = records;
    o.sync_thread = thread;
    o.buffer_bytes = buffer;
    return o;
  };
  return {{"log_default", d},
          {"log_default_inline_fsync", with(d.sync_every_ms, d.sync_every_records, false)},
          {"log_default_encoded", d, true},
          {"log_default_writev_per_record", with(d.sync_every_ms, d.sync_every_records, true, 0)},
          {"log_every_record", with(1e9, 1)},
          {"log_every_5ms", with(5, 0)},
          {"log_every_20ms", with(20, 0)},
          {"log_every_100ms", with(100, 0)}};
}

transport::TransitionBatch MakeBatch(const Dims& dims) {
  transport::TransitionBatch b;
  b.obs_dim = dims.obs;
  b.action_dim = dims.action;
  Rng rng(3);
  std::vector<float> obs(dims.obs), next(dims.obs), action(dims.action);
  for (int r = 0; r < kRows; ++r) {
    for (float& v : obs) v = static_cast<float>(rng.Uniform(-1, 1));
    for (float& v : next) v = static_cast<float>(rng.Uniform(-1, 1));
    for (float& v : action) v = static_cast<float>(rng.Uniform(-1, 1));
    b.Append({.observations = obs.data(),
              .actions = action.data(),
              .rewards = -1.0f,
              .next_observations = next.data(),
              .masks = 1.0f});
  }
  transport::Seal(b);
  return b;
}

// What ReplayProcess::Ingest does with a batch after Validate, less the per-actor bookkeeping.
void AppendRows(const transport::TransitionBatch& b, replay::ReplayTable& table) {
  const ColumnDims dims{.obs = static_cast<std::size_t>(b.obs_dim),
                        .action = static_cast<std::size_t>(b.action_dim)};
  for (int r = 0; r < b.rows; ++r) {
    const auto at = static_cast<std::size_t>(r);
    replay::TransitionView row;
#define DFC_ROW_COLUMN(name, width) TakeRow(row.name, b.name.data(), at, dims.width);
    DFC_TRANSITION_COLUMNS(DFC_ROW_COLUMN)
#undef DFC_ROW_COLUMN
    table.Append(row);
  }
}

StatusOr<nlohmann::json> RunCase(const Dims& dims, const Setting& setting, double seconds,
                                 const std::string& dir, replay::ReplayTable& table) {
  transport::TransitionBatch batch = MakeBatch(dims);
  std::unique_ptr<replay::WalWriter> wal;
  if (setting.wal) {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    replay::WalOptions o = *setting.wal;
    o.dir = dir;
    DFC_ASSIGN_OR_RETURN(wal, replay::WalWriter::Open(o, 1));
  }
  std::vector<std::uint8_t> payload;
  const std::int64_t syncs0 = wal ? wal->syncs() : 0;
  const double sync_s0 = wal ? wal->sync_seconds() : 0;
  std::int64_t written_bytes = 0;
  long batches = 0;
  perf::Stopwatch sw;
  const Clock::time_point end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(seconds));
  for (Clock::time_point now = Clock::now(); now < end; now = Clock::now()) {
    batch.seq = static_cast<std::uint64_t>(batches);
    DFC_RETURN_IF_ERROR(transport::Validate(batch, batch.obs_dim, batch.action_dim));
    if (wal) {
      // Logged before its rows become sampleable (docs/architecture.md, "The replay's
      // write-ahead log").
      const std::int64_t before = wal->bytes();
      if (setting.encoded) {
        replay::EncodeWalPayload(batch, payload);
        DFC_RETURN_IF_ERROR(wal->Append({.actor_id = 0, .incarnation = 1, .seq = batch.seq},
                                        payload.data(), payload.size())
                                .status());
      } else {
        DFC_RETURN_IF_ERROR(replay::AppendTransitionBatch(*wal, batch).status());
      }
      written_bytes += wal->bytes() - before;
      DFC_RETURN_IF_ERROR(wal->MaybeSync(now));
      if (wal->bytes() > kKeepBytes) DFC_RETURN_IF_ERROR(wal->DropThrough(wal->durable_lsn()));
    }
    AppendRows(batch, table);
    ++batches;
  }
  const double elapsed = sw.Seconds();
  nlohmann::json line{{"case", std::string("ingest_") + setting.name},
                      {"task_dims", dims.task},
                      {"obs_dim", dims.obs},
                      {"action_dim", dims.action},
                      {"rows", kRows},
                      {"seconds", elapsed},
                      {"batches_per_s", batches / elapsed},
                      {"transitions_per_s", batches * kRows / elapsed}};
  if (wal) {
    const std::int64_t syncs = wal->syncs() - syncs0;
    const double sync_s = wal->sync_seconds() - sync_s0;
    DFC_RETURN_IF_ERROR(wal->Sync());
    line["sync_every_ms"] = setting.wal->sync_every_ms;
    line["sync_every_records"] = setting.wal->sync_every_records;
    line["sync_thread"] = setting.wal->sync_thread;
    line["buffer_bytes"] = setting.wal->buffer_bytes;
    line["append"] = setting.encoded ? "EncodeWalPayload + Append" : "AppendTransitionBatch";
    line["fsyncs_per_s"] = syncs / elapsed;
    line["mean_fsync_ms"] = syncs > 0 ? 1e3 * sync_s / static_cast<double>(syncs) : 0.0;
    line["log_mb_per_s"] = written_bytes / elapsed / 1e6;
    wal.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  return line;
}

}  // namespace

StatusOr<std::vector<nlohmann::json>> WalAppendCases(double seconds, const std::string& dir) {
  const std::string log_dir =
      (std::filesystem::path(dir) / ("dfc-bench-wal-" + std::to_string(::getpid()))).string();
  std::vector<nlohmann::json> lines;
  for (const Dims& dims : kDims) {
    replay::ReplayTable table(
        {.obs_dim = dims.obs, .action_dim = dims.action, .capacity = kCapacity});
    // One pass over the ring first, so no case pays the table's first-touch page faults.
    DFC_RETURN_IF_ERROR(RunCase(dims, {"warmup", std::nullopt}, 0.05, log_dir, table).status());
    while (table.total_appended() < kCapacity) {
      DFC_RETURN_IF_ERROR(RunCase(dims, {"warmup", std::nullopt}, 0.05, log_dir, table).status());
    }
    // The log-off case runs before and after each setting, and each setting reads against the
    // mean of the two beside it: on shared cores the load drifts within a run.
    const Setting off_setting{"log_off", std::nullopt};
    DFC_ASSIGN_OR_RETURN(nlohmann::json off_line,
                         RunCase(dims, off_setting, seconds, log_dir, table));
    std::vector<double> offs = {off_line["batches_per_s"].get<double>()};
    const std::size_t off_at = lines.size();
    lines.push_back(off_line);
    for (const Setting& s : Settings()) {
      DFC_ASSIGN_OR_RETURN(nlohmann::json line, RunCase(dims, s, seconds, log_dir, table));
      DFC_ASSIGN_OR_RETURN(nlohmann::json after,
                           RunCase(dims, off_setting, seconds, log_dir, table));
      offs.push_back(after["batches_per_s"].get<double>());
      const double beside = 0.5 * (offs[offs.size() - 2] + offs.back());
      line["log_off_beside_per_s"] = beside;
      line["vs_log_off"] = line["batches_per_s"].get<double>() / beside;
      lines.push_back(std::move(line));
    }
    const perf::SampleStats off = perf::Summarize(offs);
    nlohmann::json& o = lines[off_at];
    o["batches_per_s"] = off.median;
    o["transitions_per_s"] = off.median * kRows;
    o["runs"] = offs.size();
    o["min_batches_per_s"] = off.min;
    o["max_batches_per_s"] = off.max;
    o["vs_log_off"] = 1.0;
  }
  return lines;
}

}  // namespace dfc::deploy
