// Runs the cases --cases names and prints them: a table per case for people, or with --json one
// JSON object per line (bench_dds.h lists the fields).
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "deploy/bench/dds_cases.h"

namespace dfc::deploy::bench_dds {
namespace {

std::string Cell(const nlohmann::json& r) {
  char text[96];
  if (r["case"] == "policy_latency") {
    std::snprintf(text, sizeof(text), "%.2f / %.2f / %.1f ms (write %.2f)%s",
                  r["median_ms"].get<double>(), r["p90_ms"].get<double>(),
                  r["max_ms"].get<double>(), r["write_median_ms"].get<double>(),
                  r["timeouts"].get<int>() > 0 ? ", timeouts" : "");
  } else if (r.contains("vs_log_off")) {
    std::snprintf(text, sizeof(text), "%.0f/s = %.2fx, %.0f fsyncs/s %.1f ms",
                  r["received_per_s"].get<double>(), r["vs_log_off"].get<double>(),
                  r["fsyncs_per_s"].get<double>(), r["mean_fsync_ms"].get<double>());
  } else {
    std::snprintf(text, sizeof(text), "%.0f/s, %.0f MB/s, %ld lost",
                  r["received_per_s"].get<double>(), r["mb_per_s"].get<double>(),
                  r["lost"].get<long>());
  }
  return text;
}

template <int kRows, int kObs, int kAct>
StatusOr<nlohmann::json> WalCase(const Options& o, const Config& c) {
  return TransitionRateWithWal(o, c, kRows, kObs, kAct);
}

}  // namespace

Status RunTransportCases(const Options& o) {
  using Case = StatusOr<nlohmann::json> (*)(const Options&, const Config&);
  struct Row {
    const char* label;
    Case run;
    bool tuned_only = false;  // the log's cost reads against the tuned path, the one runs use
  };
  std::vector<Row> cases;
  if (Wants(o, "latency")) cases.push_back({"policy 3.25 MB med/p90/max", PolicyLatency});
  if (Wants(o, "batches")) {
    cases.push_back({"transition batches 256 rows", TransitionRate});
    cases.push_back({"  + write-ahead log", WalCase<256, 29, 8>, true});
    cases.push_back({"  64 rows 29/8 + log", WalCase<64, 29, 8>, true});
    cases.push_back({"  64 rows 2/2 + log", WalCase<64, 2, 2>, true});
    cases.push_back({"sample batches 256 rows", SampleBatchRate});
  }
  if (cases.empty()) return Status::Ok();
  if (!o.json) {
    std::printf(
        "Transport: in-process, two participants (each its own Cyclone domain instance) over\n"
        "loopback UDP, domain %d. %d policy sends, %.1f s per stream. tuned = LocalConfigXml\n"
        "(deploy/cyclonedds-local.xml); defaults = lo only, Cyclone's own sizes.\n",
        o.domain, o.sends, o.seconds);
    if (Wants(o, "batches")) {
      std::printf(
          "+ write-ahead log = the transition stream again, the reader appending each batch to\n"
          "the replay's log (%s; fsync every %g ms or %d batches, %s).\n",
          o.wal_dir.empty() ? "a scratch dir under /tmp" : o.wal_dir.c_str(), o.wal_sync_ms,
          o.wal_sync_records, o.wal_inline_fsync ? "inline" : "on the log's sync thread");
    }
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
      if (c.tuned_only && k > 0) {
        cells[k] = "-";
        continue;
      }
      DFC_ASSIGN_OR_RETURN(nlohmann::json r, c.run(o, kConfigs[k]));
      r["transport"] = "in-process, two domain instances, loopback UDP";
      if (o.json) std::cout << r.dump() << std::endl;
      cells[k] = Cell(r);
    }
    if (!o.json) {
      std::printf("%-30s %-40s %-40s%s\n", c.label, cells[0].c_str(), cells[1].c_str(),
                  cells[2].c_str());
    }
  }
  return Status::Ok();
}

Status RunLearnerCase(const Options& o) {
  DFC_ASSIGN_OR_RETURN(const std::vector<nlohmann::json> lines, LearnerCase(o));
  if (!o.json && !lines.empty()) {
    const nlohmann::json& f = lines.front();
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
  for (const nlohmann::json& r : lines) {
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
  return Status::Ok();
}

Status RunActorsCase(const Options& o) {
  DFC_ASSIGN_OR_RETURN(const std::vector<nlohmann::json> lines, ActorsCase(o));
  if (!o.json && !lines.empty()) {
    const nlohmann::json& f = lines.front();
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
  for (const nlohmann::json& r : lines) {
    if (o.json) {
      std::cout << r.dump() << std::endl;
    } else {
      std::printf(
          "%-7d %14.0f/s %14.0f/s %14.0f/s %11.2fx\n", r["actors"].get<int>(),
          r["aggregate_steps_per_s"].get<double>(), r["per_actor_steps_per_s"].get<double>(),
          r["slowest_actor_steps_per_s"].get<double>(), r["aggregate_vs_bare_loop"].get<double>());
    }
  }
  return Status::Ok();
}

}  // namespace dfc::deploy::bench_dds
