// DdsPublisher<T> / DdsSubscriber<T>: transport::Publisher and Subscriber (bus.h) over one Cyclone
// DDS writer or reader of T's topic, with the topic's QoS (qos.h) at both ends.
//
// A publisher owns its topic handle and writer; a subscriber owns its topic handle, reader, a read
// condition on every sample in the reader's cache and a waitset on that condition. Both hold the
// Participant they were made in, so it outlives them.
//
// Take() takes samples with loans (Cyclone's own buffers, returned at once after copying them into
// messages) in chunks of kTakeChunk. Samples without data (Cyclone's notices that a writer went or
// disposed an instance) are taken and dropped. Cyclone hands samples out grouped by key; each
// chunk is put back in write order (source timestamps, never reordering within one key), so with
// up to kTakeChunk samples waiting, Take returns them oldest first across keys as well.
// Wait() sleeps on the waitset; when only data-less notices woke it, it drops them and sleeps on,
// so it returns true only when Take has a message to return. To know that it takes one chunk
// itself, keeps it (at most kTakeChunk messages) and Take returns those first.
//
// Thread-safety: as bus.h: one thread at a time per object; distinct objects concurrently.
#pragma once

#include <dds/dds.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <deque>
#include <memory>
#include <numeric>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include "common/dds/convert.h"
#include "common/dds/entity.h"
#include "common/dds/idl_traits.h"
#include "common/dds/participant.h"
#include "common/dds/qos.h"
#include "common/transport/bus.h"
#include "common/transport/topic_traits.h"

namespace dfc::dds {

// T's topic in `participant`, with T's QoS.
template <typename T>
StatusOr<Entity> CreateTopic(const Participant& participant, const dds_qos_t* qos) {
  const char* name = transport::TopicTraits<T>::kTopic;
  return Created(
      std::string("creating DDS topic ") + name,
      dds_create_topic(participant.handle(), IdlTraits<T>::Descriptor(), name, qos, nullptr));
}

template <typename T>
class DdsPublisher final : public transport::Publisher<T> {
 public:
  static StatusOr<std::unique_ptr<transport::Publisher<T>>> Create(
      std::shared_ptr<const Participant> participant) {
    const Qos qos = TopicQos<T>();
    DFC_ASSIGN_OR_RETURN(auto topic, CreateTopic<T>(*participant, qos.get()));
    DFC_ASSIGN_OR_RETURN(
        auto writer,
        Created(std::string("creating a DDS writer for ") + transport::TopicTraits<T>::kTopic,
                dds_create_writer(participant->handle(), topic.get(), qos.get(), nullptr)));
    return std::unique_ptr<transport::Publisher<T>>(
        new DdsPublisher(std::move(participant), std::move(topic), std::move(writer)));
  }

  Status Write(const T& message) override {
    dds_return_t rc;
    if constexpr (std::is_same_v<T, transport::ProcessStatus>) {
      MetricScratch metrics;
      const auto sample = ToIdl(message, metrics);
      rc = dds_write(writer_.get(), &sample);
    } else if constexpr (std::is_same_v<T, transport::ReplayAck>) {
      std::vector<dfc_msg_AckEntry> entries;  // a few per actor, at the log's fsync cadence
      const auto sample = ToIdl(message, entries);
      rc = dds_write(writer_.get(), &sample);
    } else {
      const auto sample = ToIdl(message);
      rc = dds_write(writer_.get(), &sample);
    }
    if (rc == DDS_RETCODE_OK) return Status::Ok();
    const std::string topic = transport::TopicTraits<T>::kTopic;
    if (rc == DDS_RETCODE_TIMEOUT) {
      return Status::Error("writing " + topic +
                           ": timed out after the topic's max blocking time; a matched reader "
                           "is not acknowledging (busy, or dead until its lease expires)");
    }
    return ReturnCodeError("writing " + topic, rc);
  }

  int matched() const override {
    dds_publication_matched_status_t status;
    if (dds_get_publication_matched_status(writer_.get(), &status) < 0) return 0;
    return static_cast<int>(status.current_count);
  }

 private:
  DdsPublisher(std::shared_ptr<const Participant> participant, Entity topic, Entity writer)
      : participant_(std::move(participant)),
        topic_(std::move(topic)),
        writer_(std::move(writer)) {}

  std::shared_ptr<const Participant> participant_;
  Entity topic_;
  Entity writer_;  // after topic_: deleted first
};

template <typename T>
class DdsSubscriber final : public transport::Subscriber<T> {
 public:
  // Samples per dds_take: the transitions topic's history depth per key.
  static constexpr int kTakeChunk = 256;

  static StatusOr<std::unique_ptr<transport::Subscriber<T>>> Create(
      std::shared_ptr<const Participant> participant) {
    const std::string topic_name = transport::TopicTraits<T>::kTopic;
    const Qos qos = TopicQos<T>();
    DFC_ASSIGN_OR_RETURN(auto topic, CreateTopic<T>(*participant, qos.get()));
    DFC_ASSIGN_OR_RETURN(auto reader, Created("creating a DDS reader for " + topic_name,
                                              dds_create_reader(participant->handle(), topic.get(),
                                                                qos.get(), nullptr)));
    DFC_ASSIGN_OR_RETURN(auto condition,
                         Created("creating a read condition for " + topic_name,
                                 dds_create_readcondition(reader.get(), DDS_ANY_STATE)));
    DFC_ASSIGN_OR_RETURN(auto waitset, Created("creating a DDS waitset for " + topic_name,
                                               dds_create_waitset(participant->handle())));
    const dds_return_t rc = dds_waitset_attach(waitset.get(), condition.get(), 0);
    if (rc < 0) return ReturnCodeError("attaching the read condition of " + topic_name, rc);
    return std::unique_ptr<transport::Subscriber<T>>(
        new DdsSubscriber(std::move(participant), std::move(topic), std::move(reader),
                          std::move(condition), std::move(waitset)));
  }

  int Take(std::vector<T>& out, int max) override {
    int n = 0;
    for (; n < max && !pending_.empty(); ++n) {
      out.push_back(std::move(pending_.front()));
      pending_.pop_front();
    }
    while (n < max) {
      const std::size_t before = out.size();
      const int want = std::min(max - n, kTakeChunk);
      const int taken = TakeChunk(out, want);
      n += static_cast<int>(out.size() - before);
      if (taken < want) break;  // the cache is empty
    }
    return n;
  }

  bool Wait(std::chrono::milliseconds timeout) override {
    if (!pending_.empty()) return true;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(
          deadline - std::chrono::steady_clock::now());
      dds_attach_t triggered[1];
      const dds_return_t rc =
          dds_waitset_wait(waitset_.get(), triggered, 1, std::max<dds_duration_t>(0, left.count()));
      if (rc <= 0) return false;  // timed out (or the reader is gone)
      std::vector<T> got;
      TakeChunk(got, kTakeChunk);
      for (T& m : got) pending_.push_back(std::move(m));
      if (!pending_.empty()) return true;
      if (std::chrono::steady_clock::now() >= deadline) return false;
    }
  }

  int matched() const override {
    dds_subscription_matched_status_t status;
    if (dds_get_subscription_matched_status(reader_.get(), &status) < 0) return 0;
    return static_cast<int>(status.current_count);
  }

 private:
  using Sample = typename IdlTraits<T>::Sample;

  DdsSubscriber(std::shared_ptr<const Participant> participant, Entity topic, Entity reader,
                Entity condition, Entity waitset)
      : participant_(std::move(participant)),
        topic_(std::move(topic)),
        reader_(std::move(reader)),
        condition_(std::move(condition)),
        waitset_(std::move(waitset)) {}

  // Takes up to `max` (<= kTakeChunk) samples from the reader's cache and appends the ones with
  // data to `out` in write order; returns how many samples it took (with data or not).
  int TakeChunk(std::vector<T>& out, int max) {
    std::array<void*, kTakeChunk> samples{};  // all null: Cyclone lends its own buffers
    std::array<dds_sample_info_t, kTakeChunk> infos;
    const dds_return_t taken =
        dds_take(reader_.get(), samples.data(), infos.data(), static_cast<std::size_t>(max),
                 static_cast<std::uint32_t>(max));
    if (taken <= 0) return 0;
    // Cyclone groups samples by key, each key's in arrival order. Interleave the keys by source
    // timestamp, each key's timestamps made non-decreasing first so that a clock stepping back
    // can never reorder one key's samples.
    std::vector<int> order(static_cast<std::size_t>(taken));
    std::iota(order.begin(), order.end(), 0);
    std::vector<dds_time_t> when(order.size());
    std::unordered_map<dds_instance_handle_t, dds_time_t> latest;
    for (int i = 0; i < taken; ++i) {
      dds_time_t& last =
          latest.try_emplace(infos[i].instance_handle, infos[i].source_timestamp).first->second;
      last = std::max(last, infos[i].source_timestamp);
      when[i] = last;
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return when[a] < when[b]; });
    for (int i : order) {
      if (!infos[i].valid_data) continue;
      FromIdl(*static_cast<const Sample*>(samples[i]), out.emplace_back());
    }
    dds_return_loan(reader_.get(), samples.data(), taken);
    return taken;
  }

  std::shared_ptr<const Participant> participant_;
  Entity topic_;
  Entity reader_;
  Entity condition_;       // child of reader_
  Entity waitset_;         // attached to condition_; deleted first
  std::deque<T> pending_;  // taken by Wait(), not yet by Take()
};

}  // namespace dfc::dds
