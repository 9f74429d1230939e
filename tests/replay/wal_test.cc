// The replay's write-ahead log (replay/wal.h) on real files in a temp dir: round trips across
// segments and reopens, a torn last record cut at several points, a flipped byte mid-file in each
// header field and the payload, a few hundred seeded random damages (no crash, every intact record
// back), the group-fsync rules, Rotate / DropThrough, and no allocation per append once warm.
// The layout the tests expect is parsed here from the header's table, not through the log's code.
#include "replay/wal.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "common/rng.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/temp_dir.h"

namespace dfc::replay {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using Bytes = std::vector<std::uint8_t>;

struct Got {
  WalKey key;
  std::uint64_t lsn = 0;
  Bytes payload;
};

// The record with LSN `lsn` as the tests write it: a key and a payload of 0..700 seeded bytes.
WalKey KeyOf(std::uint64_t lsn) {
  return {.actor_id = static_cast<std::uint32_t>(lsn % 5),
          .incarnation = static_cast<std::uint32_t>(lsn % 3 + 1),
          .seq = lsn * 10 + 7};
}
Bytes PayloadOf(std::uint64_t lsn) {
  Rng rng(1000 + lsn);
  Bytes b(static_cast<std::size_t>(rng.Next() % 700));
  for (auto& x : b) x = static_cast<std::uint8_t>(rng.Next());
  return b;
}

WalOptions Options(const std::string& dir, std::int64_t segment_bytes = 64 << 20) {
  return {.dir = dir, .sync_every_ms = 5, .sync_every_records = 8, .segment_bytes = segment_bytes};
}

// Appends LSNs first .. last (the writer continues at `first`).
void Write(const WalOptions& o, std::uint64_t first, std::uint64_t last) {
  auto w = WalWriter::Open(o, first);
  ASSERT_TRUE(w.ok()) << w.status().message();
  for (std::uint64_t lsn = first; lsn <= last; ++lsn) {
    const Bytes p = PayloadOf(lsn);
    auto got = (*w)->Append(KeyOf(lsn), p.data(), p.size());
    ASSERT_TRUE(got.ok()) << got.status().message();
    ASSERT_EQ(*got, lsn);
  }
  ASSERT_TRUE((*w)->Sync().ok());
  EXPECT_EQ((*w)->durable_lsn(), last);
}

struct Recovered {
  WalRecoveryReport report;
  std::vector<Got> records;
};
Recovered Recover(const std::string& dir, std::uint64_t after = 0) {
  Recovered r;
  auto rep = RecoverWal(
      dir, after, [&](const WalKey& k, std::uint64_t lsn, const std::uint8_t* p, std::size_t n) {
        r.records.push_back({k, lsn, Bytes(p, p + n)});
      });
  EXPECT_TRUE(rep.ok()) << rep.status().message();
  if (rep.ok()) r.report = *rep;
  return r;
}

// Each recovered record is the one written with its LSN.
void ExpectWritten(const std::vector<Got>& got) {
  for (const Got& g : got) {
    const WalKey k = KeyOf(g.lsn);
    EXPECT_EQ(g.key.actor_id, k.actor_id) << "lsn " << g.lsn;
    EXPECT_EQ(g.key.incarnation, k.incarnation) << "lsn " << g.lsn;
    EXPECT_EQ(g.key.seq, k.seq) << "lsn " << g.lsn;
    EXPECT_EQ(g.payload, PayloadOf(g.lsn)) << "lsn " << g.lsn;
  }
}
std::vector<std::uint64_t> Lsns(const std::vector<Got>& got) {
  std::vector<std::uint64_t> v;
  for (const Got& g : got) v.push_back(g.lsn);
  return v;
}
std::vector<std::uint64_t> Range(std::uint64_t first, std::uint64_t last) {
  std::vector<std::uint64_t> v;
  for (std::uint64_t i = first; i <= last; ++i) v.push_back(i);
  return v;
}

std::vector<std::string> SegmentNames(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 4 && n.substr(n.size() - 4) == ".seg") names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  return names;
}

Bytes ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}
void WriteFile(const std::string& path, const Bytes& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Where each record lies, read from the header table of replay/wal.h: magic at 0, length at 4,
// LSN at 28, payload at 40.
struct Placed {
  std::string segment;
  std::uint64_t offset = 0, size = 0, lsn = 0;
};
std::vector<Placed> Layout(const std::string& dir) {
  std::vector<Placed> out;
  for (const std::string& name : SegmentNames(dir)) {
    const Bytes b = ReadFile(dir + "/" + name);
    std::uint64_t pos = 0;
    while (pos + 40 <= b.size()) {
      EXPECT_EQ(std::memcmp(b.data() + pos, "DFCW", 4), 0) << name << " at " << pos;
      std::uint32_t len = 0;
      std::uint64_t lsn = 0;
      std::memcpy(&len, b.data() + pos + 4, 4);
      std::memcpy(&lsn, b.data() + pos + 28, 8);
      out.push_back({name, pos, 40 + std::uint64_t{len}, lsn});
      pos += 40 + len;
    }
    EXPECT_EQ(pos, b.size()) << name;
  }
  return out;
}

TEST(WalTest, RecordsComeBackInOrderAcrossSegmentsAndAReopen) {
  testing::ScopedTempDir tmp;
  const std::string dir = tmp.File("replay.wal");
  const WalOptions o = Options(dir, 2048);
  Write(o, 1, 40);
  EXPECT_GE(SegmentNames(dir).size(), 4u);  // ~350 bytes a record: several segments
  Recovered r = Recover(dir);
  EXPECT_EQ(Lsns(r.records), Range(1, 40));
  ExpectWritten(r.records);
  EXPECT_EQ(r.report.records, 40);
  EXPECT_EQ(r.report.last_lsn, 40u);
  EXPECT_EQ(r.report.torn_tail, 0);
  EXPECT_TRUE(r.report.corrupt.empty()) << r.report.Describe();

  // Reopened after recovery, the LSNs continue in a new segment named by its first LSN.
  Write(o, r.report.last_lsn + 1, 55);
  EXPECT_TRUE(fs::exists(dir + "/00000000000000000041.seg"));
  r = Recover(dir);
  EXPECT_EQ(Lsns(r.records), Range(1, 55));
  ExpectWritten(r.records);

  // Records at or below the snapshot's LSN are counted, not applied.
  r = Recover(dir, 30);
  EXPECT_EQ(Lsns(r.records), Range(31, 55));
  EXPECT_EQ(r.report.skipped_covered, 30);
  EXPECT_EQ(r.report.last_lsn, 55u);

  // A missing directory is an empty log; files that are not segments are left alone.
  WriteFile(dir + "/notes.txt", Bytes{'h', 'i'});
  EXPECT_EQ(Recover(dir).records.size(), 55u);
  Recovered none = Recover(tmp.File("no-such.wal"));
  EXPECT_TRUE(none.records.empty());
  EXPECT_EQ(none.report.last_lsn, 0u);
}

TEST(WalTest, OpenRefusesToReuseLsnsTheLogHolds) {
  testing::ScopedTempDir tmp;
  const WalOptions o = Options(tmp.File("w"));
  Write(o, 1, 5);
  auto again = WalWriter::Open(o, 3);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.status().message().find("already holds LSN 5"), std::string::npos)
      << again.status().message();
  EXPECT_NE(again.status().message().find("last_lsn + 1"), std::string::npos);
  // A snapshot ahead of the log: the LSNs jump, and stay increasing.
  Write(o, 100, 102);
  EXPECT_EQ(Lsns(Recover(o.dir).records),
            (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 100, 101, 102}));
}

TEST(WalTest, ATornLastRecordIsDroppedCountedAndTruncatedOnReopen) {
  testing::ScopedTempDir tmp;
  const std::string source = tmp.File("source");
  Write(Options(source), 1, 10);
  const std::vector<Placed> layout = Layout(source);
  ASSERT_EQ(layout.size(), 10u);
  const Placed last = layout.back();
  ASSERT_GT(last.size, 41u);  // payload of LSN 10 is not empty
  const Bytes whole = ReadFile(source + "/" + last.segment);
  for (const std::uint64_t cut :
       {std::uint64_t{1}, std::uint64_t{3}, std::uint64_t{4}, std::uint64_t{20}, std::uint64_t{39},
        std::uint64_t{40}, std::uint64_t{41}, last.size / 2, last.size - 1}) {
    SCOPED_TRACE("cut " + std::to_string(cut) + " bytes into the last record");
    const std::string dir = tmp.File("cut" + std::to_string(cut));
    fs::create_directory(dir);
    WriteFile(dir + "/" + last.segment, Bytes(whole.begin(), whole.begin() + last.offset + cut));
    Recovered r = Recover(dir);
    EXPECT_EQ(Lsns(r.records), Range(1, 9));
    ExpectWritten(r.records);
    EXPECT_EQ(r.report.torn_tail, 1);
    EXPECT_EQ(r.report.torn_tail_offset, last.offset);
    EXPECT_TRUE(r.report.corrupt.empty()) << r.report.Describe();
    EXPECT_NE(r.report.Describe().find("torn"), std::string::npos) << r.report.Describe();

    // The writer truncates the torn bytes and continues; a second recovery sees no damage.
    Write(Options(dir), r.report.last_lsn + 1, 14);
    EXPECT_EQ(fs::file_size(dir + "/" + last.segment), last.offset);
    r = Recover(dir);
    EXPECT_EQ(Lsns(r.records), Range(1, 14));
    ExpectWritten(r.records);
    EXPECT_EQ(r.report.torn_tail, 0);
    EXPECT_TRUE(r.report.corrupt.empty()) << r.report.Describe();
  }
  // Cut exactly between records: nothing torn.
  const std::string dir = tmp.File("boundary");
  fs::create_directory(dir);
  WriteFile(dir + "/" + last.segment, Bytes(whole.begin(), whole.begin() + last.offset));
  const Recovered r = Recover(dir);
  EXPECT_EQ(Lsns(r.records), Range(1, 9));
  EXPECT_EQ(r.report.torn_tail, 0);
}

TEST(WalTest, AFlippedByteMidFileLosesOnlyThatRecordAndReportsItsOffset) {
  testing::ScopedTempDir tmp;
  const std::string source = tmp.File("source");
  Write(Options(source, 4096), 1, 30);
  const std::vector<Placed> layout = Layout(source);
  ASSERT_EQ(layout.size(), 30u);
  ASSERT_GE(SegmentNames(source).size(), 2u);
  // Byte positions within a record: magic, length, CRC, actor, incarnation, seq, LSN, reserved,
  // and the payload's first, middle and last bytes.
  Rng rng(28);
  int cases = 0;
  for (int k = 0; k < 29; k += 2) {  // never the very last record (that is a torn tail)
    const Placed& victim = layout[static_cast<std::size_t>(k)];
    std::vector<std::uint64_t> at = {0, 3, 5, 9, 13, 17, 22, 30, 37};
    if (victim.size > 40) at.insert(at.end(), {40, 40 + (victim.size - 40) / 2, victim.size - 1});
    for (const std::uint64_t in : at) {
      SCOPED_TRACE("lsn " + std::to_string(victim.lsn) + " byte " + std::to_string(in));
      const std::string dir = tmp.File("flip" + std::to_string(cases++));
      fs::copy(source, dir);
      const std::string path = dir + "/" + victim.segment;
      Bytes b = ReadFile(path);
      b[victim.offset + in] ^= static_cast<std::uint8_t>(1 + rng.Next() % 255);
      WriteFile(path, b);
      const Recovered r = Recover(dir);
      std::vector<std::uint64_t> expected = Range(1, 30);
      expected.erase(expected.begin() + k);
      EXPECT_EQ(Lsns(r.records), expected);
      ExpectWritten(r.records);
      EXPECT_EQ(r.report.torn_tail, 0);
      ASSERT_EQ(r.report.corrupt.size(), 1u) << r.report.Describe();
      EXPECT_EQ(r.report.corrupt[0].segment, victim.segment);
      EXPECT_EQ(r.report.corrupt[0].offset, victim.offset);
      EXPECT_EQ(r.report.corrupt[0].bytes, victim.size);
      EXPECT_NE(r.report.Describe().find(victim.segment + " at " + std::to_string(victim.offset)),
                std::string::npos)
          << r.report.Describe();
      fs::remove_all(dir);
    }
  }
  EXPECT_GT(cases, 150);
}

// Seeded random damage to a three-segment log: truncations, inserted garbage, overwritten
// ranges, scattered flips, whole garbage segments. Recovery never fails and never crashes; every
// record whose bytes are untouched comes back, and nothing comes back that was not written.
TEST(WalTest, RandomDamageNeverCrashesAndKeepsEveryIntactRecord) {
  testing::ScopedTempDir tmp;
  const std::string source = tmp.File("source");
  Write(Options(source, 6000), 1, 45);
  const std::vector<Placed> layout = Layout(source);
  const std::vector<std::string> names = SegmentNames(source);
  ASSERT_GE(names.size(), 3u);
  std::map<std::string, Bytes> original;
  for (const std::string& n : names) original[n] = ReadFile(source + "/" + n);

  Rng rng(2028);
  const std::string dir = tmp.File("damaged");
  for (int trial = 0; trial < 300; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    fs::remove_all(dir);
    fs::create_directory(dir);
    std::map<std::string, Bytes> files = original;
    // intact[i]: record i's bytes unchanged and still where a scan can find them.
    std::vector<bool> intact(layout.size(), true);
    const std::string& seg = names[rng.Next() % names.size()];
    Bytes& b = files[seg];
    const int kind = static_cast<int>(rng.Next() % 5);
    auto touch = [&](std::uint64_t from, std::uint64_t to) {  // [from, to) of `seg` changed
      for (std::size_t i = 0; i < layout.size(); ++i) {
        const Placed& p = layout[i];
        if (p.segment == seg && p.offset < to && from < p.offset + p.size) intact[i] = false;
      }
    };
    auto garbage = [&](std::size_t n) {
      Bytes g(n);
      for (auto& x : g) x = static_cast<std::uint8_t>(rng.Next());
      // Now and then a fake header: the magic, then any length (huge ones included).
      if (n >= 8 && rng.Next() % 2 == 0) {
        std::memcpy(g.data(), "DFCW", 4);
        const std::uint32_t len = static_cast<std::uint32_t>(rng.Next());
        std::memcpy(g.data() + 4, &len, 4);
      }
      return g;
    };
    if (kind == 0) {  // truncation anywhere
      const std::uint64_t cut = rng.Next() % (b.size() + 1);
      touch(cut, b.size());
      b.resize(cut);
    } else if (kind == 1) {  // garbage inserted at a record boundary or anywhere
      const std::uint64_t at = rng.Next() % (b.size() + 1);
      const Bytes g = garbage(1 + rng.Next() % 300);
      touch(at, at + 1);  // a record split by the insertion is lost; the rest just moves
      for (std::size_t i = 0; i < layout.size(); ++i) {
        if (layout[i].segment == seg && layout[i].offset == at) intact[i] = true;
      }
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), g.begin(), g.end());
    } else if (kind == 2) {  // a range overwritten
      const std::uint64_t at = rng.Next() % b.size();
      const std::uint64_t n = std::min<std::uint64_t>(1 + rng.Next() % 500, b.size() - at);
      const Bytes g = garbage(n);
      std::copy(g.begin(), g.end(), b.begin() + static_cast<std::ptrdiff_t>(at));
      touch(at, at + n);
    } else if (kind == 3) {  // scattered flips
      const int flips = 1 + static_cast<int>(rng.Next() % 8);
      for (int f = 0; f < flips; ++f) {
        const std::uint64_t at = rng.Next() % b.size();
        b[at] ^= static_cast<std::uint8_t>(1 + rng.Next() % 255);
        touch(at, at + 1);
      }
    } else {  // a whole segment of garbage (any size, empty included)
      b = garbage(rng.Next() % 5000);
      touch(0, UINT64_MAX);
    }
    for (const auto& [name, bytes] : files) WriteFile(dir + "/" + name, bytes);

    const Recovered r = Recover(dir);
    ExpectWritten(r.records);  // nothing invented
    const std::vector<std::uint64_t> got = Lsns(r.records);
    EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));
    for (std::size_t i = 0; i < layout.size(); ++i) {
      if (intact[i]) {
        EXPECT_TRUE(std::binary_search(got.begin(), got.end(), layout[i].lsn))
            << "intact lsn " << layout[i].lsn << " lost; " << r.report.Describe();
      }
    }
    // A writer opened on whatever is left continues cleanly (every 15th trial: each open costs
    // directory fsyncs, tens of ms each on this disk).
    if (trial % 15 != 0) continue;
    Write(Options(dir, 6000), std::max<std::uint64_t>(r.report.last_lsn, 45) + 1, 48);
    const Recovered again = Recover(dir);
    EXPECT_EQ(again.report.torn_tail, 0) << again.report.Describe();
    ExpectWritten(again.records);
    EXPECT_EQ(again.records.back().lsn, 48u);
  }
}

// Waits (up to 5 s: the sync thread's fdatasync) until the durable LSN reaches `lsn`, checking
// on the way that it only ever stands on a group boundary (a multiple of `group`) at or below the
// last LSN.
std::uint64_t AwaitDurable(const WalWriter& w, std::uint64_t lsn, std::uint64_t group) {
  const auto until = Clock::now() + std::chrono::seconds(5);
  for (;;) {
    const std::uint64_t d = w.durable_lsn();
    EXPECT_EQ(d % group, 0u) << "durable " << d;
    EXPECT_LE(d, w.last_lsn());
    if (d >= lsn || Clock::now() > until) return d;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

// Count rule: with sync_every_records = 4 (and a far deadline) the durable LSN moves in steps of
// 4 and never passes the last LSN, also while appends race the sync thread; on the sync thread
// and inline alike.
TEST(WalTest, GroupFsyncByCountAdvancesInStepsOfFour) {
  for (const bool thread : {true, false}) {
    SCOPED_TRACE(thread ? "sync thread" : "inline");
    testing::ScopedTempDir tmp;
    auto w = WalWriter::Open({.dir = tmp.File("w"),
                              .sync_every_ms = 1e7,
                              .sync_every_records = 4,
                              .sync_thread = thread},
                             1);
    ASSERT_TRUE(w.ok()) << w.status().message();
    const Bytes p = PayloadOf(3);
    for (std::uint64_t lsn = 1; lsn <= 14; ++lsn) {
      ASSERT_TRUE((*w)->Append(KeyOf(lsn), p.data(), p.size()).ok());
      const std::uint64_t expected = lsn / 4 * 4;
      ASSERT_EQ(AwaitDurable(**w, expected, 4), expected) << "after lsn " << lsn;
      EXPECT_EQ((*w)->last_lsn(), lsn);
      // Not due: MaybeSync leaves the group alone.
      ASSERT_TRUE((*w)->MaybeSync(Clock::now()).ok());
      EXPECT_EQ((*w)->durable_lsn(), expected);
    }
    EXPECT_EQ((*w)->syncs(), 3);  // three groups (Open's directory fsync is not a group's)
    EXPECT_GT((*w)->lag_ms(Clock::now()), 0.0);  // 13 and 14 wait
    ASSERT_TRUE((*w)->Sync().ok());
    EXPECT_EQ((*w)->durable_lsn(), 14u);
    EXPECT_EQ((*w)->lag_ms(Clock::now()), 0.0);

    // A burst: appends run ahead of the syncs, and groups that come due while one runs are
    // covered together; the durable LSN still stands only where a group ended (groups count
    // from the last sync, LSN 14).
    // Paced (20 us apart) so that many syncs complete during it.
    for (std::uint64_t lsn = 15; lsn <= 414; ++lsn) {
      ASSERT_TRUE((*w)->Append(KeyOf(lsn), p.data(), p.size()).ok());
      const std::uint64_t d = (*w)->durable_lsn();
      ASSERT_EQ((d - 14) % 4, 0u) << "durable " << d << " after lsn " << lsn;
      ASSERT_LE(d, lsn);
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
    EXPECT_EQ(AwaitDurable(**w, 414, 1), 414u);
  }
}

// Time rule: MaybeSync past the deadline of the oldest unsynced record makes everything durable;
// before it, nothing.
TEST(WalTest, GroupFsyncByTimeSyncsEverythingAfterTheDeadline) {
  for (const bool thread : {true, false}) {
    SCOPED_TRACE(thread ? "sync thread" : "inline");
    testing::ScopedTempDir tmp;
    auto w = WalWriter::Open({.dir = tmp.File("w"),
                              .sync_every_ms = 200,
                              .sync_every_records = 0,  // no count rule
                              .sync_thread = thread},
                             1);
    ASSERT_TRUE(w.ok()) << w.status().message();
    const Bytes p = PayloadOf(9);
    const Clock::time_point start = Clock::now();
    for (std::uint64_t lsn = 1; lsn <= 5; ++lsn) {
      ASSERT_TRUE((*w)->Append(KeyOf(lsn), p.data(), p.size()).ok());
    }
    ASSERT_TRUE((*w)->MaybeSync(start).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_EQ((*w)->durable_lsn(), 0u);
    EXPECT_GT((*w)->lag_ms(Clock::now()), 0.0);
    ASSERT_TRUE((*w)->MaybeSync(Clock::now() + std::chrono::milliseconds(250)).ok());
    ASSERT_EQ(AwaitDurable(**w, 5, 5), 5u);
    EXPECT_GT((*w)->sync_seconds(), 0.0);
  }
}

TEST(WalTest, DropThroughRemovesExactlyTheCoveredSegmentsNeverTheLiveOne) {
  testing::ScopedTempDir tmp;
  const std::string dir = tmp.File("w");
  auto w = WalWriter::Open(Options(dir, 1), 1);  // a segment per record
  ASSERT_TRUE(w.ok()) << w.status().message();
  for (std::uint64_t lsn = 1; lsn <= 6; ++lsn) {
    const Bytes p = PayloadOf(lsn);
    ASSERT_TRUE((*w)->Append(KeyOf(lsn), p.data(), p.size()).ok());
  }
  // Rotate starts a segment; on a segment still empty it does nothing.
  ASSERT_TRUE((*w)->Rotate().ok());
  ASSERT_TRUE((*w)->Rotate().ok());
  ASSERT_EQ(SegmentNames(dir).size(), 7u);        // 1..6, and the empty 7
  for (std::uint64_t lsn = 7; lsn <= 9; ++lsn) {  // 7 and 8 join a segment each: size rule
    const Bytes p = PayloadOf(lsn);
    ASSERT_TRUE((*w)->Append(KeyOf(lsn), p.data(), p.size()).ok());
  }
  ASSERT_TRUE((*w)->Sync().ok());
  auto names = [&](std::vector<int> firsts) {
    std::vector<std::string> v;
    for (int f : firsts) {
      v.push_back(std::string(20 - std::to_string(f).size(), '0') + std::to_string(f) + ".seg");
    }
    return v;
  };
  ASSERT_EQ(SegmentNames(dir), names({1, 2, 3, 4, 5, 6, 7, 8, 9}));
  const std::int64_t before = (*w)->bytes();

  ASSERT_TRUE((*w)->DropThrough(0).ok());
  EXPECT_EQ(SegmentNames(dir), names({1, 2, 3, 4, 5, 6, 7, 8, 9}));
  ASSERT_TRUE((*w)->DropThrough(3).ok());
  EXPECT_EQ(SegmentNames(dir), names({4, 5, 6, 7, 8, 9}));
  const Bytes p1 = PayloadOf(1), p2 = PayloadOf(2), p3 = PayloadOf(3);
  EXPECT_EQ((*w)->bytes(),
            before - static_cast<std::int64_t>(120 + p1.size() + p2.size() + p3.size()));
  EXPECT_EQ(Lsns(Recover(dir, 3).records), Range(4, 9));
  ASSERT_TRUE((*w)->DropThrough(1000).ok());
  EXPECT_EQ(SegmentNames(dir), names({9}));  // the live segment stays
  const Bytes p9 = PayloadOf(9);
  EXPECT_EQ((*w)->bytes(), static_cast<std::int64_t>(40 + p9.size()));
  EXPECT_EQ(Lsns(Recover(dir, 8).records), Range(9, 9));

  // A larger segment: two records in one, dropped only when both are covered.
  testing::ScopedTempDir tmp2;
  Write(Options(tmp2.path(), 2 * (40 + 700)), 1, 12);
  const std::vector<Placed> layout = Layout(tmp2.path());
  std::map<std::string, std::uint64_t> last_of;
  for (const Placed& p : layout) last_of[p.segment] = p.lsn;
  auto w2 = WalWriter::Open(Options(tmp2.path(), 1 << 20), 13);
  ASSERT_TRUE(w2.ok());
  const std::string first = SegmentNames(tmp2.path()).front();
  ASSERT_GE(last_of[first], 2u);
  ASSERT_TRUE((*w2)->DropThrough(last_of[first] - 1).ok());
  EXPECT_EQ(SegmentNames(tmp2.path()).front(), first);
  ASSERT_TRUE((*w2)->DropThrough(last_of[first]).ok());
  EXPECT_NE(SegmentNames(tmp2.path()).front(), first);
}

TEST(WalTest, AppendAllocatesNothingOnceWarm) {
  testing::ScopedTempDir tmp;
  auto w = WalWriter::Open({.dir = tmp.File("w"), .sync_every_ms = 1, .sync_every_records = 4}, 1);
  ASSERT_TRUE(w.ok());
  const Bytes p = PayloadOf(5);
  for (std::uint64_t lsn = 1; lsn <= 8; ++lsn)
    ASSERT_TRUE((*w)->Append(KeyOf(lsn), p.data(), p.size()).ok());
  std::int64_t allocations = 0;
  {
    testing::ScopedAllocCounter counter;
    for (std::uint64_t lsn = 9; lsn <= 200; ++lsn) {
      if (!(*w)->Append(KeyOf(lsn), p.data(), p.size()).ok()) break;
      if (!(*w)->MaybeSync(Clock::now()).ok()) break;
    }
    allocations = counter.count();
  }
  EXPECT_EQ((*w)->last_lsn(), 200u);
  EXPECT_EQ(allocations, 0);
}

TEST(WalTest, ErrorsNameTheProblem) {
  testing::ScopedTempDir tmp;
  auto no_dir = WalWriter::Open({}, 1);
  ASSERT_FALSE(no_dir.ok());
  EXPECT_NE(no_dir.status().message().find("directory"), std::string::npos);
  auto zero = WalWriter::Open(Options(tmp.File("w")), 0);
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.status().message().find("start at 1"), std::string::npos);
  // A directory where a file is: the path is named.
  WriteFile(tmp.File("file"), Bytes{1});
  auto blocked = WalWriter::Open(Options(tmp.File("file")), 1);
  ASSERT_FALSE(blocked.ok());
  EXPECT_NE(blocked.status().message().find(tmp.File("file")), std::string::npos)
      << blocked.status().message();
  auto w = WalWriter::Open(Options(tmp.File("w")), 1);
  ASSERT_TRUE(w.ok());
  // Refused before a byte is read, so the buffer need not be that large.
  const Bytes small(16);
  auto too_big = (*w)->Append({}, small.data(), kWalMaxPayloadBytes + 1);
  ASSERT_FALSE(too_big.ok());
  EXPECT_NE(too_big.status().message().find("larger than a record may hold"), std::string::npos);
}

}  // namespace
}  // namespace dfc::replay
