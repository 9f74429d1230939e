#include "common/transport/in_process.h"

#include <condition_variable>
#include <deque>
#include <map>
#include <set>
#include <string>

#include "common/mutex.h"
#include "common/transport/topic_traits.h"

namespace dfc::transport {
namespace {

// One topic: the subscribers' queues (per key, at most kDepth each, the oldest replaced) and,
// for transient-local topics, the newest sample per key for subscribers that join later.
template <typename T>
class Channel {
 public:
  struct Queue {
    std::map<std::string, std::deque<T>> by_key;
    std::deque<std::string> order;  // keys in arrival order, one entry per queued sample
    std::size_t size = 0;
  };

  std::shared_ptr<Queue> Subscribe() {
    MutexLock lock(mutex_);
    auto q = std::make_shared<Queue>();
    if (TopicTraits<T>::kTransientLocal) {
      for (const auto& [key, message] : latched_) PushLocked(*q, key, message);
    }
    queues_.insert(q);
    return q;
  }
  void Unsubscribe(const std::shared_ptr<Queue>& q) {
    MutexLock lock(mutex_);
    queues_.erase(q);
  }
  void AddPublisher() {
    MutexLock lock(mutex_);
    ++publishers_;
  }
  void RemovePublisher() {
    MutexLock lock(mutex_);
    --publishers_;
    // As a DDS writer's history goes with the writer: nothing latched outlives the last one.
    if (publishers_ == 0) latched_.clear();
  }
  void Write(const T& m) {
    const std::string key = TopicTraits<T>::Key(m);
    {
      MutexLock lock(mutex_);
      if (TopicTraits<T>::kTransientLocal) latched_[key] = m;
      for (const auto& q : queues_) PushLocked(*q, key, m);
    }
    ready_.notify_all();
  }
  int Take(Queue& q, std::vector<T>& out, int max) {
    MutexLock lock(mutex_);
    int n = 0;
    while (n < max && !q.order.empty()) {
      const std::string key = q.order.front();
      q.order.pop_front();
      auto& d = q.by_key[key];
      out.push_back(std::move(d.front()));
      d.pop_front();
      --q.size;
      ++n;
    }
    return n;
  }
  bool Wait(Queue& q, std::chrono::milliseconds timeout) {
    MutexLock lock(mutex_);
    // condition_variable_any releases and retakes mutex_ itself while it waits.
    return ready_.wait_for(mutex_, timeout, [&] { return q.size > 0; });
  }
  int subscribers() const {
    MutexLock lock(mutex_);
    return static_cast<int>(queues_.size());
  }
  int publishers() const {
    MutexLock lock(mutex_);
    return publishers_;
  }

 private:
  void PushLocked(Queue& q, const std::string& key, const T& m) DFC_REQUIRES(mutex_) {
    auto& d = q.by_key[key];
    if (static_cast<int>(d.size()) >= TopicTraits<T>::kDepth) {
      // Keep-last: drop this key's oldest sample (and its place in the arrival order).
      d.pop_front();
      for (auto it = q.order.begin(); it != q.order.end(); ++it) {
        if (*it == key) {
          q.order.erase(it);
          break;
        }
      }
      --q.size;
    }
    d.push_back(m);
    q.order.push_back(key);
    ++q.size;
  }

  // One mutex for the channel: its subscriber set, latched samples and publisher count, and the
  // queues' contents (each queue is only touched under it).
  mutable Mutex mutex_;
  std::condition_variable_any ready_;
  std::set<std::shared_ptr<Queue>> queues_ DFC_GUARDED_BY(mutex_);
  std::map<std::string, T> latched_ DFC_GUARDED_BY(mutex_);
  int publishers_ DFC_GUARDED_BY(mutex_) = 0;
};

template <typename T>
class InProcessPublisher final : public Publisher<T> {
 public:
  explicit InProcessPublisher(std::shared_ptr<Channel<T>> c) : channel_(std::move(c)) {
    channel_->AddPublisher();
  }
  ~InProcessPublisher() override { channel_->RemovePublisher(); }
  Status Write(const T& m) override {
    channel_->Write(m);
    return Status::Ok();
  }
  int matched() const override { return channel_->subscribers(); }

 private:
  std::shared_ptr<Channel<T>> channel_;
};

template <typename T>
class InProcessSubscriber final : public Subscriber<T> {
 public:
  explicit InProcessSubscriber(std::shared_ptr<Channel<T>> c)
      : channel_(std::move(c)), queue_(channel_->Subscribe()) {}
  ~InProcessSubscriber() override { channel_->Unsubscribe(queue_); }
  int Take(std::vector<T>& out, int max) override { return channel_->Take(*queue_, out, max); }
  bool Wait(std::chrono::milliseconds timeout) override { return channel_->Wait(*queue_, timeout); }
  int matched() const override { return channel_->publishers(); }

 private:
  std::shared_ptr<Channel<T>> channel_;
  std::shared_ptr<typename Channel<T>::Queue> queue_;
};

}  // namespace

struct InProcessBus::Channels {
#define DFC_CHANNEL(Type, Name, Idl) \
  std::shared_ptr<Channel<Type>> Name##_ = std::make_shared<Channel<Type>>();
  DFC_TOPICS(DFC_CHANNEL)
#undef DFC_CHANNEL
};

InProcessBus::InProcessBus() : channels_(std::make_shared<Channels>()) {}
InProcessBus::~InProcessBus() = default;

#define DFC_IN_PROCESS_TOPIC(Type, Name, Idl)                                    \
  StatusOr<std::unique_ptr<Publisher<Type>>> InProcessBus::Name##Publisher() {   \
    return std::unique_ptr<Publisher<Type>>(                                     \
        std::make_unique<InProcessPublisher<Type>>(channels_->Name##_));         \
  }                                                                              \
  StatusOr<std::unique_ptr<Subscriber<Type>>> InProcessBus::Name##Subscriber() { \
    return std::unique_ptr<Subscriber<Type>>(                                    \
        std::make_unique<InProcessSubscriber<Type>>(channels_->Name##_));        \
  }

DFC_TOPICS(DFC_IN_PROCESS_TOPIC)

#undef DFC_IN_PROCESS_TOPIC

}  // namespace dfc::transport
