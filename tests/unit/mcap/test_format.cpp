// MCAP writer/reader/recovery: round trips, every truncation offset, corrupted bytes, full disk.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "../hostile_files.h"
#include "affordflow/mcap/reader.h"
#include "affordflow/mcap/recover.h"
#include "affordflow/mcap/ros2.h"
#include "affordflow/mcap/writer.h"

namespace fs = std::filesystem;
using namespace affordflow::mcap;

namespace {

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("affordflow_mcap_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

/// Removes the test files when the tests end.
class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(temp_dir(), ec);
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempCleanup);

std::string read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

void write_bytes(const fs::path& p, const std::string& s, size_t n) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(s.data(), static_cast<std::streamsize>(n));
}

struct Msg {
  uint16_t channel;
  std::string topic;
  uint32_t sequence;
  uint64_t log_time;
  std::string data;
  /// Channel ids may be renumbered (recovery): messages compare by topic.
  bool operator==(const Msg& o) const {
    return topic == o.topic && sequence == o.sequence && log_time == o.log_time && data == o.data;
  }
};

std::string payload(size_t i, size_t size) {
  std::string s(size, '\0');
  std::mt19937 rng(static_cast<uint32_t>(i));
  for (auto& c : s) c = static_cast<char>(rng() % 7);  // compressible, not constant
  return s;
}

/// Writes `n` messages on two channels, an attachment and a metadata record.
std::vector<Msg> write_sample(const fs::path& path, const WriterOptions& options, size_t n,
                              size_t size) {
  Writer w;
  EXPECT_TRUE(w.open(path.string(), options).ok());
  const uint16_t s1 = w.add_schema("sensor_msgs/msg/PointCloud2", ros2::kSchemaEncoding,
                                   ros2::schema_text("sensor_msgs/msg/PointCloud2"));
  const uint16_t s2 = w.add_schema("sensor_msgs/msg/Image", ros2::kSchemaEncoding,
                                   ros2::schema_text("sensor_msgs/msg/Image"));
  const uint16_t c1 = w.add_channel(s1, "/cloud", ros2::kMessageEncoding,
                                    {{ros2::kQosKey, ros2::offered_qos_yaml({})}});
  const uint16_t c2 = w.add_channel(s2, "/image", ros2::kMessageEncoding,
                                    {{ros2::kQosKey, ros2::offered_qos_yaml({})}});
  EXPECT_TRUE(w.attach({5, 6, "graph.yaml", "application/yaml", "nodes: {}\n"}).ok());
  EXPECT_TRUE(w.add_metadata({"affordflow", {{"seed", "1"}, {"version", "0.1.0"}}}).ok());
  std::vector<Msg> msgs;
  for (size_t i = 0; i < n; ++i) {
    Msg m{i % 3 == 0 ? c2 : c1, i % 3 == 0 ? "/image" : "/cloud", static_cast<uint32_t>(i),
          1000 + 10 * i, payload(i, size + i)};
    EXPECT_TRUE(
        w.write(m.channel, m.sequence, m.log_time, m.log_time, m.data.data(), m.data.size()).ok());
    msgs.push_back(m);
  }
  EXPECT_TRUE(w.close().ok());
  return msgs;
}

std::vector<Msg> read_all(const Reader& r, Result* error = nullptr) {
  std::vector<Msg> out;
  RecordCursor c(r);
  MessageView m;
  while (c.next_message(&m))
    out.push_back({m.channel_id, c.channels().at(m.channel_id).topic, m.sequence, m.log_time,
                   std::string(reinterpret_cast<const char*>(m.data), m.size)});
  if (error) *error = c.error();
  return out;
}

class Compression : public ::testing::TestWithParam<std::string> {};

TEST_P(Compression, RoundTripWithSummary) {
  const fs::path path = temp_dir() / ("round_" + GetParam() + ".mcap");
  WriterOptions o;
  o.compression = GetParam();
  o.chunk_size = 4096;
  const auto msgs = write_sample(path, o, 200, 300);

  Reader r;
  ASSERT_TRUE(r.open(path.string()).ok());
  EXPECT_FALSE(r.summary_from_scan());
  EXPECT_TRUE(r.warnings().empty());
  const Summary& s = r.summary();
  EXPECT_EQ(s.profile, "ros2");
  ASSERT_EQ(s.schemas.size(), 2u);
  EXPECT_EQ(s.schemas.at(1).name, "sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(s.schemas.at(1).encoding, "ros2msg");
  ASSERT_EQ(s.channels.size(), 2u);
  EXPECT_EQ(s.channels.at(1).topic, "/cloud");
  EXPECT_EQ(s.channels.at(1).message_encoding, "cdr");
  EXPECT_NE(s.channels.at(1).metadata.at("offered_qos_profiles").find("reliability: 1"),
            std::string::npos);
  ASSERT_TRUE(s.has_statistics);
  EXPECT_EQ(s.statistics.message_count, 200u);
  EXPECT_EQ(s.statistics.channel_message_counts.at(2), 67u);  // i % 3 == 0
  EXPECT_EQ(s.statistics.message_start_time, 1000u);
  EXPECT_EQ(s.statistics.message_end_time, 1000u + 10 * 199);
  EXPECT_GT(s.chunks.size(), 5u);
  EXPECT_EQ(s.statistics.chunk_count, s.chunks.size());
  for (const ChunkIndex& ci : s.chunks) {
    EXPECT_EQ(ci.compression, GetParam());
    EXPECT_EQ(r.data()[ci.chunk_start_offset], static_cast<uint8_t>(Opcode::kChunk));
    for (const auto& [ch, off] : ci.message_index_offsets)
      EXPECT_EQ(r.data()[off], static_cast<uint8_t>(Opcode::kMessageIndex)) << ch;
  }
  ASSERT_EQ(s.attachments.size(), 1u);
  Attachment a;
  ASSERT_TRUE(r.read_attachment(s.attachments[0], &a).ok());
  EXPECT_EQ(a.name, "graph.yaml");
  EXPECT_EQ(a.media_type, "application/yaml");
  EXPECT_EQ(a.data, "nodes: {}\n");
  EXPECT_EQ(a.log_time, 5u);
  ASSERT_EQ(s.metadata.size(), 1u);
  Metadata md;
  ASSERT_TRUE(r.read_metadata(s.metadata[0], &md).ok());
  EXPECT_EQ(md.name, "affordflow");
  EXPECT_EQ(md.values.at("seed"), "1");

  Result e;
  EXPECT_EQ(read_all(r, &e), msgs);
  EXPECT_TRUE(e.ok()) << e.message();
  EXPECT_TRUE(r.verify().ok()) << r.verify().message();
}

INSTANTIATE_TEST_SUITE_P(All, Compression, ::testing::Values("zstd", "lz4", ""),
                         [](const auto& param_info) {
                           return param_info.param.empty() ? std::string("none") : param_info.param;
                         });

}  // namespace

TEST(McapWriter, SameBytesEveryTime) {
  const fs::path a = temp_dir() / "det_a.mcap", b = temp_dir() / "det_b.mcap";
  WriterOptions o;
  o.chunk_size = 2048;
  write_sample(a, o, 50, 100);
  write_sample(b, o, 50, 100);
  EXPECT_EQ(read_bytes(a), read_bytes(b));
}

TEST(McapWriter, EmptyFileIsValid) {
  const fs::path path = temp_dir() / "empty.mcap";
  Writer w;
  ASSERT_TRUE(w.open(path.string()).ok());
  ASSERT_TRUE(w.close().ok());
  Reader r;
  ASSERT_TRUE(r.open(path.string()).ok());
  EXPECT_FALSE(r.summary_from_scan());
  EXPECT_EQ(r.summary().statistics.message_count, 0u);
  EXPECT_TRUE(r.verify().ok());
}

TEST(McapReader, RejectsWhatIsNotMcap) {
  const fs::path path = temp_dir() / "not.mcap";
  write_bytes(path, "hello world, this is not an mcap file at all", 44);
  Reader r;
  Result res = r.open(path.string());
  ASSERT_FALSE(res.ok());
  EXPECT_NE(res.message().find("bad magic"), std::string::npos) << res.message();
  EXPECT_NE(res.message().find(path.string()), std::string::npos);
  EXPECT_FALSE(r.open((temp_dir() / "missing.mcap").string()).ok());
}

// Truncating a file at every byte offset: the reader never crashes, and recovery gives a valid
// file with exactly the messages of the chunks that were complete.
TEST(McapRecover, EveryTruncationOffset) {
  const fs::path full = temp_dir() / "trunc_full.mcap";
  WriterOptions o;
  o.chunk_size = 600;
  const auto msgs = write_sample(full, o, 24, 100);
  const std::string bytes = read_bytes(full);
  Reader ref;
  ASSERT_TRUE(ref.open(full.string()).ok());
  // Messages per chunk, in file order, and where each chunk record ends.
  std::vector<std::pair<uint64_t, size_t>> chunk_ends;  // end offset, messages so far
  {
    size_t so_far = 0;
    for (const ChunkIndex& ci : ref.summary().chunks) {
      Reader one;  // count this chunk's messages from its index record sizes
      uint64_t n = 0;
      for (const auto& [ch, off] : ci.message_index_offsets) {
        uint64_t len;
        std::memcpy(&len, ref.data() + off + 1, 8);
        n += (len - 2 - 4) / 16;
      }
      so_far += n;
      chunk_ends.emplace_back(ci.chunk_start_offset + ci.chunk_length, so_far);
    }
    ASSERT_EQ(so_far, msgs.size());
    ASSERT_GE(chunk_ends.size(), 4u);
  }
  const fs::path cut = temp_dir() / "trunc_cut.mcap";
  const fs::path fixed = temp_dir() / "trunc_fixed.mcap";
  for (size_t len = 0; len < bytes.size(); ++len) {
    write_bytes(cut, bytes, len);
    size_t expected = 0;
    for (const auto& [end, n] : chunk_ends)
      if (end <= len) expected = n;
    {
      Reader r;  // opening the cut file itself: never a crash; reads what is complete
      if (r.open(cut.string()).ok()) {
        EXPECT_LE(read_all(r).size(), msgs.size());
      }
    }
    RecoverReport rep;
    Result res = recover(cut.string(), fixed.string(), {}, &rep);
    if (len < 8 + 9 + 4 + 4 + 4 + 10) {  // magic + header ("ros2", "affordflow") incomplete
      EXPECT_FALSE(res.ok()) << len;
      continue;
    }
    ASSERT_TRUE(res.ok()) << len << ": " << res.message();
    Reader r;
    ASSERT_TRUE(r.open(fixed.string()).ok()) << len;
    ASSERT_FALSE(r.summary_from_scan()) << len;
    ASSERT_TRUE(r.verify().ok()) << len;
    const auto got = read_all(r);
    ASSERT_EQ(got.size(), expected) << "truncated at " << len;
    EXPECT_TRUE(std::equal(got.begin(), got.end(), msgs.begin())) << len;
    EXPECT_EQ(rep.messages, expected);
    // The attachment and metadata precede the first chunk.
    EXPECT_EQ(
        r.summary().attachments.size(),
        len >= ref.summary().attachments[0].offset + ref.summary().attachments[0].length ? 1u : 0u)
        << len;
    const ChunkIndex& last = ref.summary().chunks.back();
    const uint64_t data_end = last.chunk_start_offset + last.chunk_length +
                              last.message_index_length + 9 + 4;  // Data End record's end
    EXPECT_EQ(rep.clean, len >= data_end) << len;
    EXPECT_EQ(rep.stopped.empty(), len >= data_end) << len;
  }
  // The whole file recovers cleanly.
  RecoverReport rep;
  ASSERT_TRUE(recover(full.string(), fixed.string(), {}, &rep).ok());
  EXPECT_TRUE(rep.clean);
  EXPECT_EQ(rep.messages, msgs.size());
}

// A flipped byte inside a chunk: the chunk CRC (or decompression) reports file, offset, record.
TEST(McapReader, FlippedByteReportsCrc) {
  const fs::path full = temp_dir() / "flip_full.mcap";
  WriterOptions o;
  o.compression = "";  // uncompressed: the flip reaches the CRC, not the decompressor
  o.chunk_size = 1000;
  write_sample(full, o, 20, 100);
  std::string bytes = read_bytes(full);
  Reader ref;
  ASSERT_TRUE(ref.open(full.string()).ok());
  const ChunkIndex ci = ref.summary().chunks.at(1);
  const uint64_t at = ci.chunk_start_offset + ci.chunk_length - 10;  // inside the records
  bytes[at] = static_cast<char>(bytes[at] ^ 0x40);
  const fs::path bad = temp_dir() / "flip_bad.mcap";
  write_bytes(bad, bytes, bytes.size());
  Reader r;
  ASSERT_TRUE(r.open(bad.string()).ok());  // the summary is intact
  Result e;
  const auto got = read_all(r, &e);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.message().find(bad.string() + ": offset " + std::to_string(ci.chunk_start_offset) +
                             ": Chunk: uncompressed CRC mismatch"),
            std::string::npos)
      << e.message();
  Result v = r.verify();
  EXPECT_FALSE(v.ok());
  // Recovery keeps the chunks before the damaged one.
  RecoverReport rep;
  ASSERT_TRUE(recover(bad.string(), (temp_dir() / "flip_fixed.mcap").string(), {}, &rep).ok());
  EXPECT_EQ(rep.chunks, 1u);
  EXPECT_EQ(rep.messages, got.size());
}

TEST(McapReader, FlippedByteInAttachmentAndSummary) {
  const fs::path full = temp_dir() / "flip2_full.mcap";
  write_sample(full, {}, 5, 50);
  Reader ref;
  ASSERT_TRUE(ref.open(full.string()).ok());
  std::string bytes = read_bytes(full);
  // Attachment data byte.
  {
    std::string b = bytes;
    const auto& ai = ref.summary().attachments.at(0);
    b[ai.offset + ai.length - 6] ^= 0x01;
    const fs::path bad = temp_dir() / "flip2_att.mcap";
    write_bytes(bad, b, b.size());
    Reader r;
    ASSERT_TRUE(r.open(bad.string()).ok());
    Attachment a;
    Result res = r.read_attachment(r.summary().attachments.at(0), &a);
    ASSERT_FALSE(res.ok());
    EXPECT_NE(res.message().find("Attachment 'graph.yaml': CRC mismatch"), std::string::npos)
        << res.message();
    EXPECT_NE(res.message().find("offset " + std::to_string(ai.offset)), std::string::npos);
  }
  // A byte of the summary section: the footer's CRC catches it, the reader falls back to a scan.
  {
    std::string b = bytes;
    b[b.size() - 8 - 29 - 30] ^= 0x01;
    const fs::path bad = temp_dir() / "flip2_sum.mcap";
    write_bytes(bad, b, b.size());
    Reader r;
    ASSERT_TRUE(r.open(bad.string()).ok());
    EXPECT_TRUE(r.summary_from_scan());
    ASSERT_FALSE(r.warnings().empty());
    EXPECT_NE(r.warnings()[0].find("summary section CRC mismatch"), std::string::npos)
        << r.warnings()[0];
    EXPECT_EQ(r.summary().statistics.message_count, 5u);
  }
  // A byte of the data section outside any chunk (the metadata record): the Data End CRC.
  {
    std::string b = bytes;
    const auto& mi = ref.summary().metadata.at(0);
    b[mi.offset + mi.length - 1] ^= 0x01;  // last byte of a value: still parses
    const fs::path bad = temp_dir() / "flip2_data.mcap";
    write_bytes(bad, b, b.size());
    Reader r;
    ASSERT_TRUE(r.open(bad.string()).ok());
    Result v = r.verify();
    ASSERT_FALSE(v.ok());
    EXPECT_NE(v.message().find("data section CRC mismatch"), std::string::npos) << v.message();
  }
}

// Random damage anywhere (lengths, opcodes, CRCs, compressed bytes): never a crash or a hang;
// whatever is read back is a prefix of what was written, and recovery always gives a valid file.
TEST(McapReader, RandomDamageNeverCrashes) {
  for (const std::string compression : {"zstd", "lz4", ""}) {
    const fs::path full = temp_dir() / "damage_full.mcap";
    WriterOptions o;
    o.compression = compression;
    o.chunk_size = 700;
    const auto msgs = write_sample(full, o, 30, 80);
    const std::string bytes = read_bytes(full);
    std::mt19937 rng(7);
    const fs::path bad = temp_dir() / "damage_bad.mcap";
    const fs::path fixed = temp_dir() / "damage_fixed.mcap";
    for (int trial = 0; trial < 200; ++trial) {
      std::string b = bytes;
      const int flips = 1 + static_cast<int>(rng() % 3);
      for (int k = 0; k < flips; ++k) {
        const size_t at = rng() % b.size();
        b[at] = static_cast<char>(rng() % 4 == 0 ? 0xFF : b[at] ^ (1 << (rng() % 8)));
      }
      write_bytes(bad, b, b.size());
      Reader r;
      if (r.open(bad.string()).ok()) {
        const auto got = read_all(r);
        ASSERT_LE(got.size(), msgs.size());
        r.verify();
        for (const auto& a : r.summary().attachments) {
          Attachment att;
          r.read_attachment(a, &att);
        }
      }
      RecoverReport rep;
      if (recover(bad.string(), fixed.string(), {}, &rep).ok()) {
        Reader fr;
        ASSERT_TRUE(fr.open(fixed.string()).ok()) << trial;
        ASSERT_TRUE(fr.verify().ok()) << trial;
      }
    }
  }
}

namespace {

/// A file on a disk of `capacity` bytes: reserve and write fail with ENOSPC beyond it.
class SmallDisk final : public OutputFile {
 public:
  SmallDisk(std::unique_ptr<OutputFile> real, uint64_t capacity)
      : real_(std::move(real)), capacity_(capacity) {}
  bool write(const uint8_t* data, size_t size, std::string& error) override {
    if (size_ + size > std::max(capacity_, allocated_)) {
      // A partial write, as a real full disk gives.
      const uint64_t room = std::max(capacity_, allocated_) - size_;
      real_->write(data, room, error);
      size_ += room;
      error = std::strerror(ENOSPC);
      return false;
    }
    size_ += size;
    return real_->write(data, size, error);
  }
  int reserve(uint64_t offset, uint64_t length) override {
    if (offset + length > capacity_) return ENOSPC;
    allocated_ = std::max(allocated_, offset + length);
    return 0;
  }
  bool truncate(uint64_t size, std::string& error) override {
    size_ = size;
    allocated_ = std::min(allocated_, std::max(size, allocated_));
    return real_->truncate(size, error);
  }
  bool close(std::string& error) override { return real_->close(error); }

 private:
  std::unique_ptr<OutputFile> real_;
  uint64_t capacity_;
  uint64_t size_ = 0, allocated_ = 0;
};

}  // namespace

TEST(McapWriter, FullDiskGivesErrorAndValidFile) {
  for (uint64_t capacity : {300000u, 1500000u, 2600000u}) {
    const fs::path path = temp_dir() / "full.mcap";
    std::string e;
    auto file = open_output_file(path.string(), e);
    ASSERT_TRUE(file);
    WriterOptions o;
    o.compression = "";
    o.chunk_size = 64 << 10;
    o.tail_reserve = 64 << 10;
    Writer w;
    ASSERT_TRUE(
        w.open(std::make_unique<SmallDisk>(std::move(file), capacity), path.string(), o).ok());
    const uint16_t s = w.add_schema("sensor_msgs/msg/Image", "ros2msg", "x");
    const uint16_t c = w.add_channel(s, "/image", "cdr");
    ASSERT_TRUE(w.attach({0, 0, "graph.yaml", "application/yaml", "a: 1\n"}).ok());
    const std::string data(10000, 'x');
    Result err;
    uint64_t written = 0;
    for (uint32_t i = 0; i < 100000 && err.ok(); ++i) {
      err = w.write(c, i, i, i, data.data(), data.size());
      if (err.ok()) ++written;
    }
    ASSERT_FALSE(err.ok()) << "the disk never filled";
    EXPECT_NE(err.message().find(path.string() + ": offset "), std::string::npos) << err.message();
    EXPECT_NE(err.message().find("disk full"), std::string::npos) << err.message();
    // Further calls return the same error; close() too.
    EXPECT_EQ(w.write(c, 0, 0, 0, "x", 1).message(), err.message());
    EXPECT_EQ(w.close().message(), err.message());

    Reader r;
    ASSERT_TRUE(r.open(path.string()).ok());
    EXPECT_FALSE(r.summary_from_scan()) << capacity;  // the summary fitted the reserve
    EXPECT_TRUE(r.verify().ok()) << r.verify().message();
    EXPECT_LE(fs::file_size(path), capacity);
    const auto got = read_all(r);
    EXPECT_GT(got.size(), 0u);
    EXPECT_LE(got.size(), written);
    EXPECT_EQ(r.summary().statistics.message_count, got.size());
    EXPECT_EQ(r.summary().attachments.size(), 1u);
    // Every message up to the last complete chunk: at most one chunk's worth is lost.
    EXPECT_GE(got.size() + (o.chunk_size / data.size()) + 1, written) << capacity;
  }
}

TEST(McapRos2, SchemasAndNames) {
  const std::string t = ros2::schema_text("sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(t.rfind("std_msgs/Header header\n", 0), 0u) << t;
  EXPECT_NE(t.find("\nMSG: sensor_msgs/PointField\n"), std::string::npos);
  EXPECT_NE(t.find("\nMSG: std_msgs/Header\n"), std::string::npos);
  EXPECT_NE(t.find("\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"),
            std::string::npos);
  EXPECT_EQ(ros2::schema_text("nope/msg/Nope"), "");
}

TEST(McapCrc, KnownValue) {
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc32_update(crc32("12345", 5), "6789", 4), 0xCBF43926u);
}

// Hostile files (tests/data/hostile/mcap, made from seed_ticks.mcap by make_hostile.py): opening,
// reading every record, attachment and metadata record, and verifying end in a clear error
// naming the file, within a second and 100 MB. The seed itself reads clean.
namespace {
std::string read_whole_mcap(const std::string& path) {
  using namespace affordflow::mcap;
  Reader reader;
  Result r = reader.open(path);
  if (!r.ok()) return r.message();
  RecordCursor cursor(reader);
  ScanEvent event;
  while (cursor.next(&event)) {
  }
  if (!cursor.error().ok()) return cursor.error().message();
  for (const auto& index : reader.summary().attachments) {
    Attachment a;
    r = reader.read_attachment(index, &a);
    if (!r.ok()) return r.message();
  }
  for (const auto& index : reader.summary().metadata) {
    Metadata m;
    r = reader.read_metadata(index, &m);
    if (!r.ok()) return r.message();
  }
  r = reader.verify();
  return r.ok() ? std::string() : r.message();
}
}  // namespace

TEST(HostileFiles, McapFilesAreClearErrors) {
  EXPECT_EQ(read_whole_mcap("tests/data/hostile/mcap/seed_ticks.mcap"), "");
  affordflow::testing::check_hostile_inputs("mcap", read_whole_mcap);
  // A footer whose summary offset is wrong leaves the data intact: read by a linear scan, with a
  // warning saying why.
  for (const char* name :
       {"accept_summary_start_past_end.mcap", "accept_summary_start_inside_header.mcap"}) {
    Reader reader;
    ASSERT_TRUE(reader.open(std::string("tests/data/hostile/mcap/") + name).ok()) << name;
    EXPECT_TRUE(reader.summary_from_scan()) << name;
    EXPECT_FALSE(reader.warnings().empty()) << name;
    EXPECT_EQ(reader.summary().statistics.message_count, 12u) << name;
  }
}

// A chunk whose uncompressed size is more than its compressed bytes can expand to (LZ4 at most
// about 255 times, zstd about 32768 times, an uncompressed chunk not at all) is an error before
// the reader allocates (and zeroes) what it says: 3 GB for a chunk of a few KB.
TEST(McapReader, AChunkPromisingMoreThanItsCompressionCanHoldIsAnError) {
  for (const std::string compression : {"lz4", "zstd", ""}) {
    const fs::path path = temp_dir() / ("lying_" + compression + ".mcap");
    WriterOptions o;
    o.compression = compression;
    o.chunk_size = 4096;
    write_sample(path, o, 20, 300);
    std::string bytes;
    {
      std::ifstream in(path, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    size_t off = 8;  // the first Chunk record (opcode 0x06)
    while (off + 9 <= bytes.size() && static_cast<uint8_t>(bytes[off]) != 0x06) {
      uint64_t len = 0;
      std::memcpy(&len, bytes.data() + off + 1, 8);
      off += 9 + len;
    }
    ASSERT_LT(off + 9 + 24, bytes.size()) << compression;
    const uint64_t lie = uint64_t{3} << 30;
    std::memcpy(bytes.data() + off + 9 + 16, &lie, 8);  // start, end time, then the size
    {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    Reader r;
    ASSERT_TRUE(r.open(path.string()).ok()) << compression;
    RecordCursor c(r);
    ScanEvent e;
    while (c.next(&e)) {
    }
    // (An uncompressed chunk is refused earlier: its size must be its records'.)
    EXPECT_NE(
        c.error().message().find(compression.empty() ? "uncompressed_size 3221225472 differs"
                                                     : "uncompressed size 3221225472 is more than"),
        std::string::npos)
        << compression << ": " << c.error().message();
  }
}
