// The write-ahead log's cases of `dfc bench replay` (replay/wal.h): transition batches of 64 rows
// (an actor's batch) ingested as the replay does (Validate, then each row appended to the table),
// with the log off and then on (AppendTransitionBatch, and once through EncodeWalPayload + Append)
// under several group-fsync settings, in one run, on the disk of the bench's --dir. One JSON object
// per (dims, setting): batches/s, the ratio to the log-off runs just before and after it (the
// log-off line: their median, min and max), fsyncs/s, the mean fsync time and the log's MB/s.
//
// Thread-safety: none; runs on the bench's thread (the log's own sync thread aside).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/status.h"

namespace dfc::deploy {

// `seconds` per case; the log goes in a fresh directory under `dir`, removed afterwards.
StatusOr<std::vector<nlohmann::json>> WalAppendCases(double seconds, const std::string& dir);

}  // namespace dfc::deploy
