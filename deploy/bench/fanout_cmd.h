// The two roles of the weights fan-out (fanout.h) as hidden subcommands of `dfc bench`, so that
// readers are processes of their own (the bench's fanout case starts them) and so that a test can
// start writer and readers in network namespaces of their own:
//   dfc bench dds-reader --out FILE [DDS flags]      a policy reader logging what it takes
//   dfc bench dds-writer --reader-logs F1,F2,... [--rounds R] [DDS flags]
//       waits until as many readers as files are matched, publishes R versions of the paper-size
//       policy (fanout.h's PublishRounds, each round waiting for every reader), prints one JSON
//       object per round and a summary; exit 0 when every reader took every version and every
//       Write returned OK, 1 otherwise.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddFanoutRoleCommands(CLI::App& bench);

}  // namespace dfc::deploy
