#include "common/dds/participants.h"

#include <dds/dds.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <tuple>

#include "common/dds/dds_bus.h"
#include "common/dds/entity.h"
#include "common/dds/participant.h"

namespace dfc::dds {

struct ParticipantWatcher::State {
  std::shared_ptr<const Participant> participant;
  dds_guid_t own{};  // the bus's participant: the built-in topic lists it too
  Entity reader;     // of DCPSParticipant; Cyclone's default built-in QoS (the newest per key)
};

namespace {

constexpr std::uint32_t kAnyAlive =
    DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ALIVE_INSTANCE_STATE;
constexpr std::uint32_t kAnyGone = DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE |
                                   DDS_NOT_ALIVE_DISPOSED_INSTANCE_STATE |
                                   DDS_NOT_ALIVE_NO_WRITERS_INSTANCE_STATE;

// The property `name` of `qos`, or "" when the participant did not send it.
std::string Property(const dds_qos_t* qos, const char* name) {
  char* value = nullptr;
  if (qos == nullptr || !dds_qget_prop(qos, name, &value) || value == nullptr) return "";
  std::string text(value);
  dds_free(value);
  return text;
}

// The participant's entity name, else its USER_DATA as text, else "".
std::string Name(const dds_qos_t* qos) {
  if (qos == nullptr) return "";
  char* name = nullptr;
  if (dds_qget_entity_name(qos, &name) && name != nullptr) {
    std::string text(name);
    dds_free(name);
    if (!text.empty()) return text;
  }
  void* data = nullptr;
  std::size_t size = 0;
  if (dds_qget_userdata(qos, &data, &size) && data != nullptr) {
    std::string text(static_cast<const char*>(data), size);
    dds_free(data);
    return text;
  }
  return "";
}

ParticipantInfo Describe(const dds_builtintopic_participant_t& sample) {
  ParticipantInfo info;
  info.name = Name(sample.qos);
  info.process = Property(sample.qos, "__ProcessName");
  info.host = Property(sample.qos, "__Hostname");
  info.pid = std::atoi(Property(sample.qos, "__Pid").c_str());  // 0 when absent or not a number
  return info;
}

}  // namespace

std::string ParticipantName(const std::string& tag, const std::string& role, std::uint32_t id,
                            std::uint32_t incarnation) {
  return "dfc/" + (tag.empty() ? std::string("-") : tag) + "/" + role + "/" + std::to_string(id) +
         "/" + std::to_string(incarnation);
}

StatusOr<std::unique_ptr<ParticipantWatcher>> ParticipantWatcher::Create(const DdsBus& bus) {
  auto state = std::make_unique<State>();
  state->participant = bus.participant();
  const dds_entity_t participant = state->participant->handle();
  if (const dds_return_t rc = dds_get_guid(participant, &state->own); rc < 0) {
    return ReturnCodeError("reading the GUID of this process's DDS participant", rc);
  }
  DFC_ASSIGN_OR_RETURN(
      state->reader,
      Created("creating a reader of the built-in topic DCPSParticipant",
              dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr)));
  return std::unique_ptr<ParticipantWatcher>(new ParticipantWatcher(std::move(state)));
}

ParticipantWatcher::ParticipantWatcher(std::unique_ptr<State> state) : state_(std::move(state)) {}

ParticipantWatcher::~ParticipantWatcher() = default;

StatusOr<std::vector<ParticipantInfo>> ParticipantWatcher::List() {
  const dds_entity_t reader = state_->reader.get();
  // take the participants that left, so the reader's cache holds only the living; List reads them
  // without taking, so each call sees all of them again
  for (;;) {
    constexpr std::uint32_t kChunk = 64;
    void* samples[kChunk] = {};
    dds_sample_info_t infos[kChunk];
    const dds_return_t n = dds_take_mask_wl(reader, samples, infos, kChunk, kAnyGone);
    if (n < 0) return ReturnCodeError("taking departed participants from DCPSParticipant", n);
    if (n > 0) dds_return_loan(reader, samples, n);
    if (static_cast<std::uint32_t>(n) < kChunk) break;
  }

  // read every living participant: a loan of `capacity` samples, doubled until all fit
  std::vector<ParticipantInfo> out;
  for (std::uint32_t capacity = 64;; capacity *= 2) {
    std::vector<void*> samples(capacity, nullptr);
    std::vector<dds_sample_info_t> infos(capacity);
    const dds_return_t n =
        dds_read_mask_wl(reader, samples.data(), infos.data(), capacity, kAnyAlive);
    if (n < 0) return ReturnCodeError("reading the built-in topic DCPSParticipant", n);
    if (static_cast<std::uint32_t>(n) == capacity) {
      dds_return_loan(reader, samples.data(), n);
      continue;
    }
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* sample = static_cast<const dds_builtintopic_participant_t*>(samples[i]);
      if (std::memcmp(sample->key.v, state_->own.v, sizeof(state_->own.v)) == 0) continue;
      out.push_back(Describe(*sample));
    }
    if (n > 0) dds_return_loan(reader, samples.data(), n);
    break;
  }
  std::sort(out.begin(), out.end(), [](const ParticipantInfo& a, const ParticipantInfo& b) {
    return std::tie(a.host, a.process, a.pid, a.name) < std::tie(b.host, b.process, b.pid, b.name);
  });
  return out;
}

}  // namespace dfc::dds
