// ParticipantWatcher: the other DDS participants a DdsBus's participant has discovered, read from
// Cyclone's built-in DCPSParticipant topic, with the process properties Cyclone 0.10 puts in every
// participant's QoS (__ProcessName, __Pid, __Hostname; docs/architecture.md, "Cyclone DDS
// settings"). This is how `dfc monitor` shows every process on a domain, dfc's or not (ddsperf,
// another DDS application).
//
// Owns a reader of the built-in topic under the bus's participant (and holds that participant, so
// it may outlive the bus). Cyclone fills the reader with every participant discovered so far the
// moment it is created, and then as participants come and go; a participant that leaves cleanly
// goes at once, one that dies goes when its lease expires (Discovery/LeaseDuration).
// Call order: Create, then List as often as wanted. Thread-safety: one thread at a time.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace dfc::dds {

class DdsBus;

// One participant, as its own process describes itself. Fields a peer does not send are empty
// (pid 0): other DDS implementations need not set Cyclone's properties.
struct ParticipantInfo {
  std::string name;     // its entity name (USER_DATA when it has none): dfc's processes send
                        // "dfc/<tag>/<role>/<id>/<incarnation>" (ParticipantName)
  std::string process;  // __ProcessName: the executable's name
  int pid = 0;          // __Pid
  std::string host;     // __Hostname
};

// The name a dfc process gives its participant: "dfc/<tag>/<role>/<id>/<incarnation>", so that
// Cyclone's CLI (ps, ls), Wireshark and `dfc monitor` tell launcher, replay, learner and actor k
// apart (an empty tag reads "-").
std::string ParticipantName(const std::string& tag, const std::string& role, std::uint32_t id,
                            std::uint32_t incarnation);

class ParticipantWatcher {
 public:
  // Errors: Cyclone refusing the built-in topic reader (its message).
  static StatusOr<std::unique_ptr<ParticipantWatcher>> Create(const DdsBus& bus);
  ~ParticipantWatcher();
  ParticipantWatcher(const ParticipantWatcher&) = delete;
  ParticipantWatcher& operator=(const ParticipantWatcher&) = delete;

  // The participants alive now, other than the bus's own, sorted by host, process and pid. A
  // process with several participants (several buses) appears once per participant.
  // Errors: a failed read of the built-in topic (Cyclone's message).
  StatusOr<std::vector<ParticipantInfo>> List();

 private:
  struct State;  // the DDS handles; defined in participants.cc so this header needs no dds.h
  explicit ParticipantWatcher(std::unique_ptr<State> state);

  std::unique_ptr<State> state_;
};

}  // namespace dfc::dds
