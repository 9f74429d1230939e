#include "replay/wal_codec.h"

#include <bit>
#include <cstring>
#include <string>

#include "common/columns.h"

namespace dfc::replay {
namespace {

static_assert(std::endian::native == std::endian::little,
              "write-ahead log payloads are little-endian and written with memcpy");

// The fixed part: policy_version, obs_dim, action_dim, rows, checksum, column count.
constexpr std::size_t kFixedBytes = 8 + 4 + 4 + 4 + 4 + 4;
constexpr std::uint32_t kColumns = static_cast<std::uint32_t>(kNumTransitionColumns);

template <typename T>
void Put(std::uint8_t*& p, T v) {
  std::memcpy(p, &v, sizeof(T));
  p += sizeof(T);
}
template <typename T>
T Get(const std::uint8_t*& p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

}  // namespace

void EncodeWalPayload(const transport::TransitionBatch& batch, std::vector<std::uint8_t>& out) {
  std::size_t floats = 0;
#define DFC_WAL_COUNT(name, width) floats += batch.name.size();
  DFC_TRANSITION_COLUMNS(DFC_WAL_COUNT)
#undef DFC_WAL_COUNT
  out.resize(kFixedBytes + floats * sizeof(float));  // capacity kept: no allocation once warm
  std::uint8_t* p = out.data();
  Put<std::int64_t>(p, batch.policy_version);
  Put<std::int32_t>(p, batch.obs_dim);
  Put<std::int32_t>(p, batch.action_dim);
  Put<std::int32_t>(p, batch.rows);
  Put<std::uint32_t>(p, batch.checksum);
  Put<std::uint32_t>(p, kColumns);
#define DFC_WAL_PUT(name, width)                                          \
  if (!batch.name.empty()) {                                              \
    std::memcpy(p, batch.name.data(), batch.name.size() * sizeof(float)); \
    p += batch.name.size() * sizeof(float);                               \
  }
  DFC_TRANSITION_COLUMNS(DFC_WAL_PUT)
#undef DFC_WAL_PUT
}

Status DecodeWalPayload(const WalKey& key, const std::uint8_t* payload, std::size_t bytes,
                        transport::TransitionBatch& batch) {
  // Built only for an error: a good payload decodes without allocating.
  const auto what = [&key] {
    return "write-ahead log record of actor " + std::to_string(key.actor_id) + " incarnation " +
           std::to_string(key.incarnation) + " seq " + std::to_string(key.seq);
  };
  if (bytes < kFixedBytes) {
    return Status::Error(what() + ": a payload of " + std::to_string(bytes) +
                         " bytes is shorter than its " + std::to_string(kFixedBytes) +
                         "-byte fixed part (a foreign file, or a writer bug)");
  }
  const std::uint8_t* p = payload;
  const auto policy_version = Get<std::int64_t>(p);
  const auto obs_dim = Get<std::int32_t>(p);
  const auto action_dim = Get<std::int32_t>(p);
  const auto rows = Get<std::int32_t>(p);
  const auto checksum = Get<std::uint32_t>(p);
  const auto columns = Get<std::uint32_t>(p);
  if (columns != kColumns) {
    return Status::Error(what() + ": written with " + std::to_string(columns) +
                         " transition columns, this build has " + std::to_string(kColumns) +
                         " (a log from a build with another column list, e.g. "
                         "DFC_TEST_EXTRA_COLUMN set differently: recover it with that build)");
  }
  if (obs_dim <= 0 || action_dim <= 0 || rows < 0) {
    return Status::Error(what() + ": dims obs " + std::to_string(obs_dim) + ", action " +
                         std::to_string(action_dim) + ", rows " + std::to_string(rows) +
                         " (dims must be positive, rows not negative)");
  }
  // The floats the header promises, counted without overflow against what the payload holds.
  const ColumnDims dims{.obs = static_cast<std::size_t>(obs_dim),
                        .action = static_cast<std::size_t>(action_dim)};
  const std::uint64_t n = static_cast<std::uint64_t>(rows);
  const std::uint64_t have = (bytes - kFixedBytes) / sizeof(float);
  std::uint64_t need = 0;
  bool over = false;
#define DFC_WAL_NEED(name, width)        \
  if (!over) {                           \
    const std::uint64_t w = dims.width;  \
    if (w != 0 && n > (have - need) / w) \
      over = true;                       \
    else                                 \
      need += n * w;                     \
  }
  DFC_TRANSITION_COLUMNS(DFC_WAL_NEED)
#undef DFC_WAL_NEED
  if (over || (bytes - kFixedBytes) != need * sizeof(float)) {
    return Status::Error(
        what() + ": a payload of " + std::to_string(bytes) + " bytes, but " + std::to_string(rows) +
        " rows of obs " + std::to_string(obs_dim) + " / action " + std::to_string(action_dim) +
        " need " +
        (over ? std::string("more") : std::to_string(kFixedBytes + need * sizeof(float))) +
        " (the sizes do not add up: a foreign file, or a writer bug)");
  }
  batch.actor_id = key.actor_id;
  batch.incarnation = key.incarnation;
  batch.seq = key.seq;
  batch.policy_version = policy_version;
  batch.obs_dim = obs_dim;
  batch.action_dim = action_dim;
  batch.rows = rows;
  batch.checksum = checksum;
#define DFC_WAL_GET(name, width)                                          \
  batch.name.resize(static_cast<std::size_t>(n * dims.width));            \
  if (!batch.name.empty()) {                                              \
    std::memcpy(batch.name.data(), p, batch.name.size() * sizeof(float)); \
    p += batch.name.size() * sizeof(float);                               \
  }
  DFC_TRANSITION_COLUMNS(DFC_WAL_GET)
#undef DFC_WAL_GET
  return Status::Ok();
}

}  // namespace dfc::replay
