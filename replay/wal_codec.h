// A TransitionBatch as a write-ahead-log payload (replay/wal.h), and back: the batch's
// policy_version, obs_dim, action_dim, rows and checksum, then each column of
// DFC_TRANSITION_COLUMNS (common/columns.h) as raw float32, in that order. The key (actor,
// incarnation, seq) is in the record's header, not here. Little-endian, no padding.
//
// Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/status.h"
#include "common/transport/messages.h"
#include "replay/wal.h"

namespace dfc::replay {

// Appends the payload to `out` (cleared first; its capacity is kept, so a replay that reuses one
// buffer does not allocate per batch once it has seen its largest batch).
void EncodeWalPayload(const transport::TransitionBatch& batch, std::vector<std::uint8_t>& out);

// The batch back, with the key's actor_id / incarnation / seq; errors when the payload's sizes do
// not add up (the record's CRC passed, so this means a bug or a foreign file, named in the error).
Status DecodeWalPayload(const WalKey& key, const std::uint8_t* payload, std::size_t bytes,
                        transport::TransitionBatch& batch);

}  // namespace dfc::replay
