#include "replay/snapshot.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

#include "common/atomic_file.h"
#include "common/crc32.h"
#include "replay/direct_io.h"

namespace dfc::replay {
namespace {

constexpr std::uint32_t kVersion = 1;
constexpr std::uint64_t kAlign = kBlock;  // O_DIRECT needs block-aligned offsets

struct ColumnSource {
  const char* name;
  const float* data;
  std::int64_t width;
};

std::uint64_t AlignUp(std::uint64_t x) { return (x + kAlign - 1) / kAlign * kAlign; }

// Lays out and writes header + columns atomically. `header` has everything but the columns.
Status WriteSnapshotFile(const std::string& path, SnapshotHeader header,
                         const std::vector<ColumnSource>& columns) {
  header.set_version(kVersion);
  header.clear_columns();
  // The header's size depends on the offsets it records; offsets are fixed-width (uint64 varints
  // vary), so lay out with a generous header budget computed from a first serialisation.
  for (const ColumnSource& c : columns) {
    ColumnHeader* ch = header.add_columns();
    ch->set_name(c.name);
    ch->set_width(c.width);
    ch->set_bytes(static_cast<std::uint64_t>(header.rows()) * c.width * sizeof(float));
    ch->set_offset(std::uint64_t{1} << 62);  // placeholder of maximal varint width
    ch->set_crc32(0xFFFFFFFFu);
  }
  const std::uint64_t header_budget = header.ByteSizeLong();
  std::uint64_t offset = AlignUp(16 + header_budget);
  for (int i = 0; i < header.columns_size(); ++i) {
    ColumnHeader* ch = header.mutable_columns(i);
    ch->set_offset(offset);
    ch->set_crc32(Crc32(columns[i].data, ch->bytes()));
    offset = AlignUp(offset + ch->bytes());
  }
  std::string header_bytes;
  header.SerializeToString(&header_bytes);
  const std::uint64_t length = header_bytes.size();
  std::vector<char> prefix(16 + length);
  std::memcpy(prefix.data(), kSnapshotMagic, 8);
  std::memcpy(prefix.data() + 8, &length, 8);
  std::memcpy(prefix.data() + 16, header_bytes.data(), length);

  // BlockFile writes the temp file in pieces; Commit fsyncs, renames and fsyncs the directory.
  DFC_ASSIGN_OR_RETURN(AtomicFile out, AtomicFile::Begin(path));
  DFC_ASSIGN_OR_RETURN_CTX(auto file, BlockFile::Create(out.path_for_writing()),
                           "writing snapshot " + path);
  Status s = file.WriteAt(prefix.data(), prefix.size(), 0);
  for (int i = 0; s.ok() && i < header.columns_size(); ++i) {
    s = file.WriteAt(columns[i].data, header.columns(i).bytes(), header.columns(i).offset());
  }
  if (s.ok()) s = file.SyncAndClose();
  DFC_RETURN_IF_ERROR_CTX(s, "writing snapshot " + path);
  return out.Commit();  // on any error above, ~AtomicFile removes the temp file
}

// An open snapshot: the header, validated against the file's size.
struct OpenSnapshot {
  std::optional<BlockFile> file;
  SnapshotHeader header;
};

Status OpenAndValidate(const std::string& path, OpenSnapshot& snap) {
  DFC_ASSIGN_OR_RETURN(auto opened, BlockFile::Open(path));
  snap.file.emplace(std::move(opened));
  BlockFile& file = *snap.file;
  const std::uint64_t file_size = file.size();
  char prefix[16];
  if (file_size < 16 || !file.ReadAt(prefix, 16, 0).ok() ||
      std::memcmp(prefix, kSnapshotMagic, 8) != 0) {
    return Status::Error(path +
                         ": not a dfc snapshot (expected the magic 'DFCSNAP1' at the start)");
  }
  std::uint64_t length;
  std::memcpy(&length, prefix + 8, 8);
  if (length > file_size - 16) {
    return Status::Error(path + ": snapshot header of " + std::to_string(length) +
                         " bytes runs past the end of the " + std::to_string(file_size) +
                         "-byte file (truncated?)");
  }
  std::string head(16 + length, '\0');
  if (!file.ReadAt(head.data(), head.size(), 0).ok() ||
      !snap.header.ParseFromArray(head.data() + 16, static_cast<int>(length))) {
    return Status::Error(path + ": snapshot header does not parse (corrupt file)");
  }
  const SnapshotHeader& h = snap.header;
  if (h.version() != kVersion) {
    return Status::Error(path + ": snapshot version " + std::to_string(h.version()) +
                         ", this dfc reads version " + std::to_string(kVersion));
  }
  if (h.rows() < 0 || h.obs_dim() <= 0 || h.action_dim() <= 0) {
    return Status::Error(path + ": snapshot header has invalid rows or dims");
  }
  for (const ColumnHeader& c : h.columns()) {
    const std::uint64_t expected = static_cast<std::uint64_t>(h.rows()) * c.width() * 4;
    if (c.width() < 0 || c.bytes() != expected) {
      return Status::Error(path + ": column '" + c.name() + "' holds " + std::to_string(c.bytes()) +
                           " bytes, expected rows x width x 4 = " + std::to_string(expected));
    }
    if (c.offset() % kAlign != 0) {
      return Status::Error(path + ": column '" + c.name() + "' starts at byte " +
                           std::to_string(c.offset()) + ", not a multiple of " +
                           std::to_string(kAlign) + " (corrupt header)");
    }
    if (c.offset() > file_size || c.bytes() > file_size - c.offset()) {
      return Status::Error(path + ": column '" + c.name() + "' runs past the end of the file (" +
                           std::to_string(file_size) + " bytes; truncated?)");
    }
  }
  return Status::Ok();
}

const ColumnHeader* FindColumn(const SnapshotHeader& h, const std::string& name) {
  for (const ColumnHeader& c : h.columns()) {
    if (c.name() == name) return &c;
  }
  return nullptr;
}

// Reads column `name` (expected width) into dst, checking its CRC.
Status ReadColumn(const std::string& path, OpenSnapshot& snap, const std::string& name,
                  std::int64_t width, float* dst) {
  const ColumnHeader* c = FindColumn(snap.header, name);
  if (c == nullptr) return Status::Error(path + ": snapshot has no column '" + name + "'");
  if (c->width() != width) {
    return Status::Error(path + ": column '" + name + "' has width " + std::to_string(c->width()) +
                         ", expected " + std::to_string(width));
  }
  DFC_RETURN_IF_ERROR_CTX(snap.file->ReadAt(dst, c->bytes(), c->offset()), "column '" + name + "'");
  if (Crc32(dst, c->bytes()) != c->crc32()) {
    return Status::Error(path + ": column '" + name +
                         "' fails its CRC32 check (the file is corrupt; restore another snapshot)");
  }
  return Status::Ok();
}

}  // namespace

Status WriteTableSnapshot(const ReplayTable& table, const std::string& path,
                          const RateLimiter* limiter, const std::string& source,
                          const SequenceState* sequence) {
  const TableSpec& spec = table.spec();
  SnapshotHeader h;
  h.set_source(source);
  h.set_format("table");
  h.set_rows(table.size());
  h.set_capacity(table.capacity());
  h.set_offline_rows(table.offline_rows());
  h.set_write_cursor(table.write_cursor());
  h.set_total_inserted(table.total_appended());
  h.set_obs_dim(spec.obs_dim);
  h.set_action_dim(spec.action_dim);
  h.set_qpos_dim(spec.qpos_dim);
  h.set_qvel_dim(spec.qvel_dim);
  if (limiter != nullptr) {
    const RateLimiter::State& s = limiter->state();
    h.set_limiter_inserts(s.inserts);
    h.set_limiter_samples(s.samples);
    h.set_limiter_deletes(s.deletes);
    h.set_has_limiter(true);
  }
  if (sequence != nullptr) *h.mutable_sequence() = *sequence;
  std::vector<ColumnSource> cols;
  for (int c = 0; c < ReplayTable::kNumColumns; ++c) {
    if (table.ColumnWidth(c) == 0) continue;
    cols.push_back({ReplayTable::ColumnName(c), table.UnsafeColumnData(c), table.ColumnWidth(c)});
  }
  return WriteSnapshotFile(path, h, cols);
}

Status ReadTableSnapshot(const std::string& path, ReplayTable& table,
                         RateLimiter::State* limiter_state, SequenceState* sequence) {
  OpenSnapshot snap;
  DFC_RETURN_IF_ERROR(OpenAndValidate(path, snap));
  const SnapshotHeader& h = snap.header;
  const TableSpec& spec = table.spec();
  if (h.obs_dim() != spec.obs_dim || h.action_dim() != spec.action_dim ||
      h.qpos_dim() != spec.qpos_dim || h.qvel_dim() != spec.qvel_dim) {
    return Status::Error(
        path + ": snapshot dims (obs " + std::to_string(h.obs_dim()) + ", action " +
        std::to_string(h.action_dim()) + ", qpos " + std::to_string(h.qpos_dim()) + ", qvel " +
        std::to_string(h.qvel_dim()) + ") do not match the table (obs " +
        std::to_string(spec.obs_dim) + ", action " + std::to_string(spec.action_dim) + ", qpos " +
        std::to_string(spec.qpos_dim) + ", qvel " + std::to_string(spec.qvel_dim) + ")");
  }
  const bool wrapped = h.capacity() > 0 && h.rows() == h.capacity() && h.total_inserted() > 0;
  if (h.rows() > table.capacity() || (wrapped && h.capacity() != table.capacity())) {
    return Status::Error(path + ": snapshot of " + std::to_string(h.rows()) +
                         " rows (ring capacity " + std::to_string(h.capacity()) +
                         ") does not fit a table of capacity " + std::to_string(table.capacity()) +
                         "; use the snapshot's capacity");
  }
  for (int c = 0; c < ReplayTable::kNumColumns; ++c) {
    if (table.ColumnWidth(c) == 0) continue;
    DFC_RETURN_IF_ERROR(ReadColumn(path, snap, ReplayTable::ColumnName(c), table.ColumnWidth(c),
                                   table.UnsafeColumnData(c)));
  }
  std::int64_t cursor = h.capacity() > 0 ? h.write_cursor() : h.rows();
  if (cursor >= table.capacity()) cursor %= table.capacity();
  table.RestoreRows(h.rows(), h.capacity() > 0 ? h.offline_rows() : h.rows(), cursor,
                    h.total_inserted());
  if (limiter_state != nullptr) {
    *limiter_state = {h.limiter_inserts(), h.limiter_samples(), h.limiter_deletes()};
  }
  if (sequence != nullptr) *sequence = h.sequence();  // the default instance when absent
  return Status::Ok();
}

Status WriteDatasetSnapshot(const Dataset& d, const std::string& path) {
  DFC_RETURN_IF_ERROR(d.Validate());
  SnapshotHeader h;
  h.set_source(d.source);
  h.set_format(d.format);
  h.set_rows(d.size());
  h.set_obs_dim(d.obs_dim);
  h.set_action_dim(d.action_dim);
  h.set_qpos_dim(d.qpos_dim);
  h.set_qvel_dim(d.qvel_dim);
  // The stored columns in the list's order (the file's order), leaving out those of width 0.
  const ColumnDims dims = d.Dims();
  std::vector<ColumnSource> cols;
#define DFC_SOURCE_COLUMN(name, width) \
  if (dims.width > 0) cols.push_back({#name, d.name.data(), static_cast<std::int64_t>(dims.width)});
  DFC_STORED_COLUMNS(DFC_SOURCE_COLUMN)
#undef DFC_SOURCE_COLUMN
  return WriteSnapshotFile(path, h, cols);
}

StatusOr<Dataset> ReadSnapshotAsDataset(const std::string& path) {
  OpenSnapshot snap;
  DFC_RETURN_IF_ERROR(OpenAndValidate(path, snap));
  const SnapshotHeader& h = snap.header;
  Dataset d;
  d.source = path;
  d.format = "snapshot";
  d.obs_dim = h.obs_dim();
  d.action_dim = h.action_dim();
  d.qpos_dim = h.qpos_dim();
  d.qvel_dim = h.qvel_dim();
  const auto rows = static_cast<std::size_t>(h.rows());
  struct Target {
    const char* name;
    std::vector<float>* column;
    int width;
  };
  const ColumnDims dims = d.Dims();
  std::vector<Target> targets;
#define DFC_TARGET_COLUMN(name, width) \
  if (dims.width > 0) targets.push_back({#name, &d.name, static_cast<int>(dims.width)});
  DFC_STORED_COLUMNS(DFC_TARGET_COLUMN)
#undef DFC_TARGET_COLUMN
  // A full ring that has wrapped stores its oldest row at the write cursor: rotate to time order.
  const bool wrapped = h.capacity() > 0 && h.rows() == h.capacity() && h.write_cursor() > 0 &&
                       h.total_inserted() > 0;
  for (const Target& t : targets) {
    t.column->resize(rows * t.width);
    DFC_RETURN_IF_ERROR(ReadColumn(path, snap, t.name, t.width, t.column->data()));
    if (wrapped) {
      std::rotate(t.column->begin(), t.column->begin() + h.write_cursor() * t.width,
                  t.column->end());
    }
  }
  DFC_RETURN_IF_ERROR(d.Validate());
  return d;
}

StatusOr<SnapshotHeader> ReadSnapshotHeader(const std::string& path) {
  OpenSnapshot snap;
  DFC_RETURN_IF_ERROR(OpenAndValidate(path, snap));
  return snap.header;
}

}  // namespace dfc::replay
