#include "actor/sent_log.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace dfc::actor {

StatusOr<std::unique_ptr<SentLog>> SentLog::Open(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) {
      return Status::Error("sent log: cannot create " + parent.string() + ": " + ec.message() +
                           " (check --sent-log's directory and its permissions)");
    }
  }
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (f == nullptr) {
    return Status::Error("sent log: cannot open " + path +
                         " for appending: " + std::strerror(errno) + " (check --sent-log)");
  }
  return std::unique_ptr<SentLog>(new SentLog(path, f));
}

SentLog::~SentLog() { std::fclose(file_); }

Status SentLog::Record(const transport::TransitionBatch& b) {
  const bool episode_done = b.rows > 0 && b.terminals[b.rows - 1] != 0.0f;
  if (std::fprintf(file_, "%u %u %llu %d %d\n", b.actor_id, b.incarnation,
                   static_cast<unsigned long long>(b.seq), b.rows, episode_done ? 1 : 0) < 0 ||
      std::fflush(file_) != 0) {
    return Status::Error("sent log: cannot write " + path_ + ": " + std::strerror(errno) +
                         " (is its disk full?)");
  }
  return Status::Ok();
}

}  // namespace dfc::actor
