// A TransitionBatch as a write-ahead-log payload (replay/wal.h), and back: the batch's
// policy_version (int64), obs_dim, action_dim, rows (int32 each), checksum and the number of
// transition columns (uint32 each: a log from a build with another column list is named as such,
// not misread), then each column of DFC_TRANSITION_COLUMNS (common/columns.h) as raw float32, in
// that order. The key (actor, incarnation, seq) is in the record's header, not here.
// Little-endian, no padding. Decoding checks sizes only; the batch's checksum is left to
// transport::Validate, as for a batch off the wire.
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
