// `dfc monitor`: a live view of a run from any terminal that can reach its DDS domain: the newest
// dfc_status of every dfc process (StatusBoard) and every other participant on the domain, from
// Cyclone's built-in DCPSParticipant topic (dds::ParticipantWatcher). Read-only: it writes nothing
// and the run neither waits for it nor notices it.
//
// Watching a run (checked on one host over loopback with Cyclone 0.10.2; give the run's --domain,
// --tag and, for several hosts, its --dds-config):
//
//   dfc monitor --domain 43 --tag myrun
//       redraws the table every second (--interval S); into a pipe or file it appends one table
//       per interval instead of clearing the screen. Ctrl-C quits.
//   dfc monitor --domain 43 --tag myrun --once --json | jq '.processes[] | {role, id, steps}'
//       one JSON object after --wait S (2) seconds of discovery, then exit 0, also when nothing
//       was found (empty lists); --json without --once prints one such line per interval.
//
// Reading it: RATE/S is the learner's steps_per_s, an actor's env_steps_per_s or the replay's
// inserts_per_s. AGE_S counts from when this monitor received the status; processes publish
// about once a second, so a growing age is a stuck or dead process. A monitor started after a
// process died does not list it: its (transient-local) status went with its writer.
//
// Cyclone's own tool sees the same domain. With the run's config and tag, ddsperf appears in
// dfc monitor's "other DDS participants", which shows whether a host can join the run at all:
//
//   export CYCLONEDDS_URI="file://deploy/cyclonedds-local.xml,<Discovery><Tag>T</Tag></Discovery>"
//   ddsperf -i 43 -D 10 sanity
//
// and a ping / pong pair measures the link's latency (per-second percentiles; ~12 us median on
// loopback here):
//
//   CYCLONEDDS_URI=file://deploy/cyclonedds-local.xml ddsperf -i 44 pong        # one terminal
//   CYCLONEDDS_URI=file://deploy/cyclonedds-local.xml ddsperf -i 44 -D 3 ping   # another
//
// Exit codes: 0 (--once printed; the live view runs until interrupted), 1 a DDS failure (bad
// config, no free participant index; the message says which), 2 a usage error.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddMonitorCommand(CLI::App& app);

}  // namespace dfc::deploy
