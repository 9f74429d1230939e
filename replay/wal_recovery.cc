// RecoverWal and WalRecoveryReport::Describe (replay/wal.h): every segment scanned in LSN order
// by replay/wal_format.h's scanner; damage is reported, never an error.
#include <string>

#include "replay/wal.h"
#include "replay/wal_format.h"

namespace dfc::replay {

StatusOr<WalRecoveryReport> RecoverWal(
    const std::string& dir, std::uint64_t after_lsn,
    const std::function<void(const WalKey& key, std::uint64_t lsn, const std::uint8_t* payload,
                             std::size_t bytes)>& apply) {
  DFC_ASSIGN_OR_RETURN(const std::vector<wal_format::SegmentFile> segments,
                       wal_format::ListSegments(dir));
  WalRecoveryReport report;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const bool last = i + 1 == segments.size();
    DFC_ASSIGN_OR_RETURN_CTX(wal_format::Scan scan,
                             wal_format::ScanSegmentFile(segments[i].path, last,
                                                         [&](const wal_format::Record& r) {
                                                           if (r.lsn > report.last_lsn)
                                                             report.last_lsn = r.lsn;
                                                           if (r.lsn <= after_lsn) {
                                                             ++report.skipped_covered;
                                                             return;
                                                           }
                                                           ++report.records;
                                                           apply(r.key, r.lsn, r.payload, r.bytes);
                                                         }),
                             "recovering the write-ahead log " + dir);
    for (WalLoss& loss : scan.corrupt) {
      loss.segment = segments[i].name;
      report.corrupt.push_back(std::move(loss));
    }
    if (scan.torn_tail) {
      report.torn_tail = 1;
      report.torn_tail_offset = scan.torn_offset;
    }
  }
  return report;
}

std::string WalRecoveryReport::Describe() const {
  std::string s = "write-ahead log: " + std::to_string(records) + " records replayed";
  if (skipped_covered > 0) {
    s += ", " + std::to_string(skipped_covered) + " already in the snapshot";
  }
  s += ", last LSN " + std::to_string(last_lsn);
  if (torn_tail > 0) {
    s += "; a torn last record at offset " + std::to_string(torn_tail_offset) +
         " of the last segment dropped (a write cut by the kill)";
  }
  if (!corrupt.empty()) {
    std::uint64_t bytes = 0;
    for (const WalLoss& l : corrupt) bytes += l.bytes;
    s += "; DAMAGE: " + std::to_string(corrupt.size()) + " damaged run(s), " +
         std::to_string(bytes) + " bytes skipped (the records in them are lost):";
    constexpr std::size_t kListed = 8;
    for (std::size_t i = 0; i < corrupt.size() && i < kListed; ++i) {
      s += " " + corrupt[i].segment + " at " + std::to_string(corrupt[i].offset) + " (" +
           std::to_string(corrupt[i].bytes) + " bytes)";
      if (i + 1 < corrupt.size() && i + 1 < kListed) s += ",";
    }
    if (corrupt.size() > kListed) s += " and " + std::to_string(corrupt.size() - kListed) + " more";
  }
  return s;
}

}  // namespace dfc::replay
