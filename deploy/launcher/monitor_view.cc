#include "deploy/launcher/monitor_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <optional>
#include <string>

#include "common/nn/isa.h"

namespace dfc::deploy {
namespace {

using transport::ProcessStatus;

// The value of metric `name`; the last one when a status repeats a name.
std::optional<double> Metric(const ProcessStatus& s, const char* name) {
  std::optional<double> value;
  for (const auto& [key, v] : s.metrics) {
    if (key == name) value = v;
  }
  return value;
}

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

// The one rate that says whether a role is making progress.
std::string Rate(const ProcessStatus& s) {
  const char* name = s.role == "learner"  ? "steps_per_s"
                     : s.role == "actor"  ? "env_steps_per_s"
                     : s.role == "replay" ? "inserts_per_s"
                                          : nullptr;
  const std::optional<double> rate = name ? Metric(s, name) : std::nullopt;
  return rate ? Format("%.1f", *rate) : "-";
}

// "label=value" for each metric present, with `format` for the value.
void AddFigure(std::string& out, const ProcessStatus& s, const char* label, const char* name,
               const char* format) {
  const std::optional<double> value = Metric(s, name);
  if (!value) return;
  if (!out.empty()) out += ' ';
  out += std::string(label) + "=" + Format(format, *value);
}

// "label=<ms>ms/call": the time the replay's limiter held calls of `kind` back (insert or
// sample, its open wait included) per call, from the status's limiter_<kind>_* metrics.
void AddBlockedPerCall(std::string& out, const ProcessStatus& s, const char* label,
                       const std::string& kind) {
  const std::optional<double> blocked = Metric(s, ("limiter_" + kind + "_blocked_s").c_str());
  const std::optional<double> calls = Metric(s, ("limiter_" + kind + "_calls").c_str());
  if (!blocked || !calls) return;
  const double pending = Metric(s, ("limiter_" + kind + "_pending").c_str()).value_or(0.0);
  const double n = *calls + (pending > 0 ? 1.0 : 0.0);
  if (!out.empty()) out += ' ';
  out += std::string(label) + "=" + Format("%.3gms/call", n > 0 ? 1e3 * *blocked / n : 0.0);
  if (pending > 0) out += "(held)";
}

// "matmul=<kernel set>/<precision>": what the gradient-free products of a learner or an actor
// run (the statuses' kernel_set and bf16 metrics; common/nn/matmul_precision.h).
void AddMatmul(std::string& out, const ProcessStatus& s) {
  const std::optional<double> set = Metric(s, "kernel_set");
  const std::optional<double> bf16 = Metric(s, "bf16");
  if (!set || !bf16) return;
  const int isa = static_cast<int>(*set);
  const std::string name = isa >= 0 && isa < nn::kKernelIsaCount
                               ? nn::KernelIsaName(static_cast<nn::KernelIsa>(isa))
                               : "set" + std::to_string(isa);
  if (!out.empty()) out += ' ';
  out += "matmul=" + name + "/" + (*bf16 != 0 ? "bf16_inference" : "fp32");
}

std::string Details(const ProcessStatus& s) {
  std::string out;
  if (s.role == "replay") {
    AddFigure(out, s, "size", "size", "%.0f");
    AddFigure(out, s, "can_insert", "can_insert", "%.0f");
    AddFigure(out, s, "cursor", "limiter_cursor", "%.4g");
    AddBlockedPerCall(out, s, "insert_blocked", "insert");
    AddBlockedPerCall(out, s, "sample_blocked", "sample");
    // The write-ahead log (docs/running.md, "Nothing lost on kill -9"): its size on disk and
    // how long its oldest unsynced record has waited; absent or 0 when the replay runs without.
    if (Metric(s, "wal").value_or(0.0) != 0.0) {
      if (const std::optional<double> bytes = Metric(s, "wal_bytes")) {
        out += (out.empty() ? "" : " ") + std::string("wal=") + Format("%.1fMB", *bytes / 1e6);
      }
      AddFigure(out, s, "wal_lag", "wal_lag_ms", "%.0fms");
    }
  } else if (s.role == "learner") {
    // DFC names its critics main_ / flow_; the other agents have one critic_loss
    AddFigure(out, s, "critic", Metric(s, "main_critic_loss") ? "main_critic_loss" : "critic_loss",
              "%.4g");
    AddFigure(out, s, "flow", "flow_critic_loss", "%.4g");
    AddFigure(out, s, "actor", "actor_loss", "%.4g");
    AddMatmul(out, s);
  } else if (s.role == "actor") {
    AddFigure(out, s, "success", "success", "%.1f%%");
    AddFigure(out, s, "weights_age", "weights_age_s", "%.1fs");
    // Batches sent again after a replay restart or a loss in flight (actor/actor_process.h).
    AddFigure(out, s, "resent", "resent", "%.0f");
    AddMatmul(out, s);
  }
  return out;
}

// Rows of cells printed in columns as wide as their widest cell; `right[i]` right-aligns column
// i (numbers). The last column is not padded, so lines carry no trailing blanks.
void AppendColumns(std::string& out, const std::vector<std::vector<std::string>>& rows,
                   const std::vector<bool>& right) {
  std::vector<std::size_t> width(right.size(), 0);
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
  }
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) {
      const std::string pad(width[i] - row[i].size(), ' ');
      if (i > 0) line += "  ";
      line += right[i] ? pad + row[i] : (i + 1 < row.size() ? row[i] + pad : row[i]);
    }
    line.erase(line.find_last_not_of(' ') + 1);
    out += line + "\n";
  }
}

// The participant name of `seen`, `none` when it has none (or it is unnamed).
std::string NameOf(const SeenStatus& seen, const std::vector<dds::ParticipantInfo>& participants,
                   const std::string& none) {
  const dds::ParticipantInfo* p = ParticipantOf(seen, participants);
  return p == nullptr || p->name.empty() ? none : p->name;
}

// What the monitor says when it heard no dfc status: where it listened, and the runs of this host
// with the flags that reach them.
std::string NothingHeard(const ListenedOn& l) {
  std::string out = "no dfc status seen (yet) on domain " + std::to_string(l.domain) + ", " +
                    (l.tag.empty() ? std::string("no tag (only untagged processes; `dfc launch` "
                                                 "tags each run dfc-<its directory's name>)")
                                   : "tag " + l.tag) +
                    "\n";
  if (l.run_index.empty()) return out;
  if (l.runs.empty()) return out + "no runs recorded on this host in " + l.run_index + "\n";
  out += "\nruns dfc launch recorded on this host (" + l.run_index + "), newest first:\n";
  std::vector<std::vector<std::string>> rows = {{"DIR", "ENV", "STARTED", "WATCH WITH"}};
  for (const RunRecord& r : l.runs) {
    char started[32] = "?";
    const std::time_t t = static_cast<std::time_t>(r.started_unix_s);
    std::tm local{};
    if (r.started_unix_s > 0 && localtime_r(&t, &local) != nullptr) {
      std::strftime(started, sizeof(started), "%Y-%m-%d %H:%M", &local);
    }
    rows.push_back({r.dir, r.env.empty() ? "-" : r.env, started,
                    "dfc monitor --domain " + std::to_string(r.domain) +
                        (r.tag.empty() ? std::string() : " --tag " + r.tag)});
  }
  AppendColumns(out, rows, {false, false, false, false});
  return out;
}

}  // namespace

const dds::ParticipantInfo* ParticipantOf(const SeenStatus& seen,
                                          const std::vector<dds::ParticipantInfo>& participants) {
  const ProcessStatus& s = seen.status;
  const std::string suffix = "/" + s.role + "/" + std::to_string(s.id) + "/";
  for (const dds::ParticipantInfo& p : participants) {
    if (p.name.rfind("dfc/", 0) == 0) {
      // dfc/<tag>/<role>/<id>/<incarnation>: the tag may hold '/', so match from the end.
      const std::size_t last = p.name.rfind('/');
      if (last == std::string::npos || last < suffix.size()) continue;
      if (p.name.compare(last - suffix.size() + 1, suffix.size(), suffix) == 0) return &p;
    } else if (p.pid != 0 && p.pid == s.pid && (s.host.empty() || s.host == p.host)) {
      return &p;
    }
  }
  return nullptr;
}

bool Alive(const SeenStatus& seen, const std::vector<dds::ParticipantInfo>& participants) {
  return ParticipantOf(seen, participants) != nullptr;
}

MonitorView MakeView(std::vector<SeenStatus> processes,
                     std::vector<dds::ParticipantInfo> participants) {
  MonitorView view{{}, std::move(participants)};
  for (SeenStatus& seen : processes) {
    if (!Alive(seen, view.participants) && seen.age_s > kGoneDropS) continue;
    view.processes.push_back(std::move(seen));
  }
  return view;
}

bool PublishesStatus(const std::vector<SeenStatus>& processes,
                     const dds::ParticipantInfo& participant) {
  if (participant.pid == 0) return false;
  return std::any_of(processes.begin(), processes.end(), [&](const SeenStatus& seen) {
    return seen.status.pid == participant.pid &&
           (seen.status.host.empty() || seen.status.host == participant.host);
  });
}

nlohmann::ordered_json ToJson(const MonitorView& view) {
  nlohmann::ordered_json processes = nlohmann::ordered_json::array();
  for (const SeenStatus& seen : view.processes) {
    const ProcessStatus& s = seen.status;
    nlohmann::ordered_json metrics = nlohmann::ordered_json::object();
    for (const auto& [name, value] : s.metrics) {
      metrics[name] = std::isfinite(value) ? nlohmann::ordered_json(value) : nullptr;
    }
    processes.push_back({{"role", s.role},
                         {"id", s.id},
                         {"incarnation", s.incarnation},
                         {"host", s.host},
                         {"pid", s.pid},
                         {"state", s.state},
                         {"alive", Alive(seen, view.participants)},
                         {"name", NameOf(seen, view.participants, "")},
                         {"steps", s.steps},
                         {"policy_version", s.policy_version},
                         {"age_s", seen.age_s},
                         {"metrics", std::move(metrics)},
                         {"last_error", s.last_error}});
  }
  nlohmann::ordered_json participants = nlohmann::ordered_json::array();
  for (const dds::ParticipantInfo& p : view.participants) {
    participants.push_back({{"name", p.name},
                            {"process", p.process},
                            {"pid", p.pid},
                            {"host", p.host},
                            {"has_status", PublishesStatus(view.processes, p)}});
  }
  return {{"processes", std::move(processes)}, {"participants", std::move(participants)}};
}

std::string FormatTable(const MonitorView& view, const std::string& title) {
  std::string out = title + "\n\n";
  if (view.processes.empty()) {
    out += NothingHeard(view.listened);
  } else {
    std::vector<std::vector<std::string>> rows = {{"ROLE", "ID", "HOST", "PID", "STATE", "STEPS",
                                                   "RATE/S", "VERSION", "AGE_S", "NAME",
                                                   "DETAILS"}};
    for (const SeenStatus& seen : view.processes) {
      const ProcessStatus& s = seen.status;
      const std::string state = Alive(seen, view.participants) ? s.state : "gone";
      rows.push_back({s.role, std::to_string(s.id), s.host, std::to_string(s.pid), state,
                      std::to_string(s.steps), Rate(s), std::to_string(s.policy_version),
                      Format("%.1f", seen.age_s), NameOf(seen, view.participants, "-"),
                      Details(s)});
    }
    AppendColumns(out, rows,
                  {false, true, false, true, false, true, true, true, true, false, false});
    for (const SeenStatus& seen : view.processes) {
      if (seen.status.last_error.empty()) continue;
      out += seen.status.role + " " + std::to_string(seen.status.id) +
             " last error: " + seen.status.last_error + "\n";
    }
  }

  std::vector<std::vector<std::string>> others = {{"NAME", "PROCESS", "PID", "HOST"}};
  for (const dds::ParticipantInfo& p : view.participants) {
    if (PublishesStatus(view.processes, p)) continue;
    others.push_back({p.name.empty() ? "-" : p.name, p.process.empty() ? "?" : p.process,
                      p.pid ? std::to_string(p.pid) : "?", p.host.empty() ? "?" : p.host});
  }
  if (others.size() > 1) {
    out += "\nother DDS participants (no dfc status):\n";
    AppendColumns(out, others, {false, false, true, false});
  }
  return out;
}

}  // namespace dfc::deploy
