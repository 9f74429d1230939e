#include "deploy/launcher/run_index.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

namespace dfc::deploy {

std::string RunIndexPath() {
  const char* state = std::getenv("XDG_STATE_HOME");
  // XDG: a relative value is invalid and is ignored.
  if (state != nullptr && state[0] == '/') return std::string(state) + "/dfc/runs.jsonl";
  const char* home = std::getenv("HOME");
  if (home == nullptr || home[0] == '\0') return "";
  return std::string(home) + "/.local/state/dfc/runs.jsonl";
}

Status AppendRunRecord(const std::string& path, const RunRecord& r) {
  namespace fs = std::filesystem;
  if (path.empty()) {
    return Status::Error(
        "no run index: set XDG_STATE_HOME or HOME (the index lives in "
        "$XDG_STATE_HOME/dfc/runs.jsonl)");
  }
  const fs::path dir = fs::path(path).parent_path();
  std::error_code ec;
  if (fs::create_directories(dir, ec); ec) {
    return Status::Error("cannot create " + dir.string() + ": " + ec.message());
  }
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace, ec);  // best effort
  const nlohmann::json j = {{"dir", r.dir},
                            {"domain", r.domain},
                            {"tag", r.tag},
                            {"env", r.env},
                            {"host", r.host},
                            {"pid", r.pid},
                            {"started_unix_s", r.started_unix_s}};
  const std::string line = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
  if (fd < 0) return Status::Error("cannot open " + path + ": " + std::strerror(errno));
  // One write of the whole line: O_APPEND puts it at the end as one piece.
  const ssize_t written = ::write(fd, line.data(), line.size());
  const int write_errno = errno;
  ::close(fd);
  if (written != static_cast<ssize_t>(line.size())) {
    return Status::Error("cannot append to " + path + ": " +
                         (written < 0 ? std::strerror(write_errno) : "short write (disk full?)"));
  }
  return Status::Ok();
}

StatusOr<std::vector<RunRecord>> ReadRunIndex(const std::string& path) {
  std::vector<RunRecord> records;
  std::error_code ec;
  if (path.empty() || !std::filesystem::exists(path, ec)) return records;
  std::ifstream in(path);
  if (!in) return Status::Error("cannot read " + path);
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("dir") || !j["dir"].is_string()) continue;
    RunRecord r;
    r.dir = j["dir"];
    r.domain = j.value("domain", 0);
    r.tag = j.value("tag", "");
    r.env = j.value("env", "");
    r.host = j.value("host", "");
    r.pid = j.value("pid", std::int64_t{0});
    r.started_unix_s = j.value("started_unix_s", std::int64_t{0});
    records.push_back(std::move(r));
  }
  return records;
}

std::vector<RunRecord> RecentRunsOn(const std::vector<RunRecord>& records, const std::string& host,
                                    std::size_t limit) {
  std::vector<RunRecord> out;
  std::set<std::string> seen;
  for (auto it = records.rbegin(); it != records.rend() && out.size() < limit; ++it) {
    if (it->host != host || !seen.insert(it->dir).second) continue;
    out.push_back(*it);
  }
  return out;
}

}  // namespace dfc::deploy
