// Watching a run's dfc_status from a test, as `dfc monitor` does: a participant of the test's own
// (it takes one of the spare participant indices `dfc launch` sizes its config with) and a thread
// that keeps, per process, the newest status and the largest value seen of each metric. For the
// many-actor tests: who joined, who sent, what the launcher said of them.
// Thread-safety: the accessors lock; the watching thread runs until destruction.
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/config.h"
#include "common/dds/dds_bus.h"

namespace dfc::testing {

class StatusWatch {
 public:
  // `participants`: the config's size, the same the launch gives its processes.
  StatusWatch(const std::string& tag, int domain, int participants) {
    auto bus = dds::DdsBus::Create({.domain_id = domain,
                                    .config_xml_or_uri = dds::LocalConfigXml(tag, participants),
                                    .tag = tag,
                                    .name = "status-watch"});
    if (!bus.ok()) {
      error_ = bus.status().message();
      return;
    }
    bus_ = std::move(bus).value();
    auto sub = bus_->StatusSubscriber();
    if (!sub.ok()) {
      error_ = sub.status().message();
      return;
    }
    thread_ = std::thread([this, sub = std::move(sub).value()] {
      std::vector<transport::ProcessStatus> inbox;
      while (!stop_) {
        inbox.clear();
        sub->Take(inbox, 256);
        {
          std::lock_guard<std::mutex> lock(mu_);
          for (auto& s : inbox) {
            const std::string key = s.role + "/" + std::to_string(s.id);
            auto& most = max_[key];
            for (const auto& [k, v] : s.metrics) {
              if (most.count(k) == 0 || v > most[k]) most[k] = v;
            }
            latest_[key] = std::move(s);
          }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  ~StatusWatch() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  StatusWatch(const StatusWatch&) = delete;
  StatusWatch& operator=(const StatusWatch&) = delete;

  // Empty when watching; else why not.
  const std::string& error() const { return error_; }
  // The largest value of `metric` seen from "role/id"; -1 when never seen.
  double Max(const std::string& key, const std::string& metric) const {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = max_.find(key);
    if (it == max_.end()) return -1;
    auto m = it->second.find(metric);
    return m == it->second.end() ? -1 : m->second;
  }
  // The newest status of every process seen, by "role/id".
  std::map<std::string, transport::ProcessStatus> Latest() const {
    std::lock_guard<std::mutex> lock(mu_);
    return latest_;
  }

 private:
  std::unique_ptr<dds::DdsBus> bus_;
  std::string error_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  std::map<std::string, std::map<std::string, double>> max_;
  std::map<std::string, transport::ProcessStatus> latest_;
  std::thread thread_;
};

}  // namespace dfc::testing
