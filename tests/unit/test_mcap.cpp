// The MCAP writer and reader (sg/io/mcap.hpp): a round trip through
// several chunks, zstd-compressed and not; the summary; seeking by time
// through the chunk and message indexes (reading only the chunks in the
// range); a file cut short at every length; and every kind of bad input,
// each an error naming the file and the offset.

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "sg/io/mcap.hpp"

namespace sg::io::mcap {
namespace {

namespace fs = std::filesystem;

struct Sent {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  std::vector<std::uint8_t> data;
  bool operator==(const Sent&) const = default;
};

Sent from_view(const MessageView& m) {
  return {m.channel_id, m.sequence, m.log_time, m.publish_time, {m.data.begin(), m.data.end()}};
}

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sg_test_mcap_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::vector<std::uint8_t> file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Two schemas, three channels, `n` messages of a few hundred bytes at 10 ms
// steps of log time (publish time 1 ms before), in chunks of ~4 KiB.
std::vector<Sent> write_sample(const fs::path& file, Compression compression, int n = 300,
                               std::size_t chunk_size = 4096) {
  WriterOptions options;
  options.chunk_size = chunk_size;
  options.compression = compression;
  options.chunk_age = std::chrono::hours(1);  // only size cuts chunks here
  auto w = Writer::create(file, options);
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  const std::uint16_t s1 = *(*w)->add_schema("pkg/msg/A", "ros2msg", "int32 a\n");
  const std::uint16_t s2 = *(*w)->add_schema("pkg/msg/B", "ros2msg", "string b\n");
  const std::uint16_t c1 = *(*w)->add_channel(s1, "/a", "cdr", {{"offered_qos_profiles", ""}});
  const std::uint16_t c2 = *(*w)->add_channel(s2, "/b", "cdr");
  const std::uint16_t c3 = *(*w)->add_channel(s1, "/c", "cdr");
  std::vector<Sent> sent;
  for (int i = 0; i < n; ++i) {
    const std::uint16_t ch = i % 5 == 0 ? c2 : (i % 7 == 0 ? c3 : c1);
    Sent s{ch, static_cast<std::uint32_t>(i + 1), 1'000'000'000ULL + 10'000'000ULL * i,
           1'000'000'000ULL + 10'000'000ULL * i - 1'000'000, {}};
    for (int k = 0; k < 100 + i % 200; ++k) s.data.push_back(static_cast<std::uint8_t>((i * 31 + k) % 7));
    EXPECT_TRUE((*w)->write(s.channel, s.sequence, s.log_time, s.publish_time, s.data));
    sent.push_back(std::move(s));
  }
  EXPECT_TRUE((*w)->close());
  return sent;
}

std::vector<Sent> read_all(Reader& r) {
  std::vector<Sent> got;
  const Expected<Ok> ok = r.read_all([&](const MessageView& m) { got.push_back(from_view(m)); });
  EXPECT_TRUE(ok) << (ok ? "" : ok.error().message);
  return got;
}

// The error opening or reading `bytes`; "" when there is none.
std::string error_of(std::vector<std::uint8_t> bytes, const std::string& name = "bad.mcap") {
  Expected<Reader> r = Reader::from_bytes(std::move(bytes), name);
  if (!r) return r.error().message;
  const Expected<Ok> ok = r->read_all([](const MessageView&) {});
  return ok ? std::string() : ok.error().message;
}

std::uint64_t le64(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t{b[at + i]} << (8 * i);
  return v;
}
void put_le(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

TEST(Mcap, Crc32IsTheIeeeOne) {
  const std::string text = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}), 0xCBF43926U);
  Crc32 c;
  c.update({reinterpret_cast<const std::uint8_t*>(text.data()), 4});
  c.update({reinterpret_cast<const std::uint8_t*>(text.data()) + 4, 5});
  EXPECT_EQ(c.value(), 0xCBF43926U) << "fed in pieces";
}

TEST(Mcap, RoundTripThroughZstdChunksWithSummary) {
  const fs::path file = temp_file("round_trip.mcap");
  const std::vector<Sent> sent = write_sample(file, Compression::kZstd);
  Expected<Reader> r = Reader::open(file);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->profile(), "ros2");
  EXPECT_EQ(r->library(), "sg");
  EXPECT_TRUE(r->cut().empty());
  ASSERT_TRUE(r->has_summary());
  ASSERT_EQ(r->schemas().size(), 2u);
  EXPECT_EQ(r->schemas().at(2).name, "pkg/msg/B");
  EXPECT_EQ(r->schemas().at(2).data, "string b\n");
  ASSERT_EQ(r->channels().size(), 3u);
  EXPECT_EQ(r->channels().at(1).topic, "/a");
  EXPECT_EQ(r->channels().at(1).metadata.at("offered_qos_profiles"), "");
  EXPECT_EQ(r->channels().at(3).schema_id, 1);
  ASSERT_TRUE(r->statistics());
  EXPECT_EQ(r->statistics()->message_count, sent.size());
  EXPECT_EQ(r->statistics()->channel_count, 3u);
  EXPECT_EQ(r->statistics()->message_start_time, sent.front().log_time);
  EXPECT_EQ(r->statistics()->message_end_time, sent.back().log_time);
  EXPECT_GT(r->chunk_indexes().size(), 10u) << "~60 KiB of messages in 4 KiB chunks";
  EXPECT_EQ(r->statistics()->chunk_count, r->chunk_indexes().size());
  std::uint64_t counted = 0;
  for (const auto& [channel, count] : r->statistics()->channel_message_counts) counted += count;
  EXPECT_EQ(counted, sent.size());
  for (const ChunkIndex& c : r->chunk_indexes()) {
    EXPECT_EQ(c.compression, "zstd");
    EXPECT_LT(c.compressed_size, c.uncompressed_size) << "the sample compresses";
  }
  EXPECT_EQ(read_all(*r), sent);
}

TEST(Mcap, RoundTripUncompressed) {
  const fs::path file = temp_file("plain.mcap");
  const std::vector<Sent> sent = write_sample(file, Compression::kNone);
  Expected<Reader> r = Reader::open(file);
  ASSERT_TRUE(r) << r.error().message;
  for (const ChunkIndex& c : r->chunk_indexes()) EXPECT_EQ(c.compressed_size, c.uncompressed_size);
  EXPECT_EQ(read_all(*r), sent);
}

TEST(Mcap, AnEmptyRecordingIsWhole) {
  const fs::path file = temp_file("empty.mcap");
  auto w = Writer::create(file);
  ASSERT_TRUE(w);
  ASSERT_TRUE((*w)->add_channel(0, "/x", "cdr"));
  ASSERT_TRUE((*w)->close());
  Expected<Reader> r = Reader::open(file);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->cut().empty());
  EXPECT_TRUE(read_all(*r).empty());
  EXPECT_EQ(r->statistics()->message_count, 0u);
  EXPECT_EQ(r->channels().size(), 1u);
}

TEST(Mcap, SeeksByTimeThroughTheIndexes) {
  const fs::path file = temp_file("seek.mcap");
  const std::vector<Sent> sent = write_sample(file, Compression::kZstd);
  Expected<Reader> r = Reader::open(file);
  ASSERT_TRUE(r) << r.error().message;
  const std::uint64_t start = sent[120].log_time, end = sent[140].log_time;
  std::vector<Sent> want;
  for (const Sent& s : sent) {
    if (s.channel == 1 && s.log_time >= start && s.log_time <= end) want.push_back(s);
  }
  std::vector<Sent> got;
  const Expected<Ok> ok = r->read_indexed(start, end, {1}, [&](const MessageView& m) { got.push_back(from_view(m)); });
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(got, want);
  EXPECT_FALSE(r->chunks_read().empty());
  EXPECT_LT(r->chunks_read().size(), r->chunk_indexes().size() / 3)
      << "a window of 20 messages reads a few chunks, not all " << r->chunk_indexes().size();
  // Every channel, the whole range: all of them, in log-time order.
  got.clear();
  ASSERT_TRUE(r->read_indexed(0, UINT64_MAX, {}, [&](const MessageView& m) { got.push_back(from_view(m)); }));
  EXPECT_EQ(got, sent);
}

TEST(Mcap, ACutFileIsReadUpToItsLastWholeChunk) {
  const fs::path file = temp_file("cut.mcap");
  const std::vector<Sent> sent = write_sample(file, Compression::kZstd);
  const std::vector<std::uint8_t> whole = file_bytes(file);
  Expected<Reader> full = Reader::open(file);
  ASSERT_TRUE(full);
  const std::vector<ChunkIndex> chunks = full->chunk_indexes();
  // Cut at every 97th byte (every kind of place: in the magic, the header,
  // a schema, a chunk, a message index, the summary, the footer).
  for (std::size_t len = 0; len < whole.size(); len += 97) {
    SCOPED_TRACE("cut at " + std::to_string(len));
    std::vector<std::uint8_t> part(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(len));
    Expected<Reader> r = Reader::from_bytes(part, "cut.mcap");
    if (len < 8) {
      ASSERT_FALSE(r);
      EXPECT_NE(r.error().message.find("cut.mcap: not an MCAP file"), std::string::npos) << r.error().message;
      continue;
    }
    ASSERT_TRUE(r) << r.error().message;
    std::vector<Sent> got;
    const Expected<Ok> ok = r->read_all([&](const MessageView& m) { got.push_back(from_view(m)); });
    ASSERT_TRUE(ok) << ok.error().message;
    EXPECT_NE(r->cut().find("cut.mcap: offset "), std::string::npos) << r->cut();
    EXPECT_NE(r->cut().find("cut short"), std::string::npos) << r->cut();
    // The messages of the chunks that end within it: exactly those.
    std::size_t whole_chunks = 0;
    for (const ChunkIndex& c : chunks) {
      if (c.chunk_start_offset + c.chunk_length <= len) ++whole_chunks;
    }
    // Log times rise: the messages up to the last whole chunk's end.
    std::size_t expected = 0;
    for (const Sent& s : sent) {
      if (whole_chunks > 0 && s.log_time <= chunks[whole_chunks - 1].message_end_time) ++expected;
    }
    ASSERT_EQ(got.size(), expected);
    EXPECT_TRUE(std::equal(got.begin(), got.end(), sent.begin())) << "a prefix of what was written";
  }
}

TEST(Mcap, SaysWhatIsNotAnMcapFile) {
  EXPECT_NE(error_of({}).find("bad.mcap: not an MCAP file"), std::string::npos);
  const std::string json = "{\"t\": 0.0, \"objects\": []}\n";
  EXPECT_NE(error_of({json.begin(), json.end()}).find("bad.mcap: not an MCAP file"), std::string::npos);
  std::vector<std::uint8_t> v1(kMagic.begin(), kMagic.end());
  v1[5] = '1';
  EXPECT_NE(error_of(v1).find("bad.mcap: offset 5: MCAP major version '1'"), std::string::npos) << error_of(v1);
}

TEST(Mcap, SaysWhereAChunkCrcIsBad) {
  const fs::path file = temp_file("crc.mcap");
  write_sample(file, Compression::kNone);
  std::vector<std::uint8_t> b = file_bytes(file);
  Expected<Reader> r = Reader::open(file);
  ASSERT_TRUE(r);
  const ChunkIndex& c = r->chunk_indexes().at(2);
  // A byte of a message's data in the third chunk, past the chunk's header
  // fields (8+8+8+4+4+8 bytes after opcode and length).
  b[c.chunk_start_offset + 9 + 40 + 30] ^= 0x55;
  const std::string e = error_of(b, "crc.mcap");
  EXPECT_NE(e.find("crc.mcap: offset " + std::to_string(c.chunk_start_offset) + ": Chunk record: the CRC"),
            std::string::npos)
      << e;
}

TEST(Mcap, SaysWhereTheDataSectionCrcIsBad) {
  const fs::path file = temp_file("data_crc.mcap");
  write_sample(file, Compression::kZstd);
  std::vector<std::uint8_t> b = file_bytes(file);
  // The Header's library string "sg" is at 8 + 9 + 4 + 4 ("ros2") + 4.
  b[8 + 9 + 4 + 4 + 4] = 'S';
  const std::string e = error_of(b, "data_crc.mcap");
  EXPECT_NE(e.find("data_crc.mcap: offset "), std::string::npos) << e;
  EXPECT_NE(e.find("Data End record: the data section's CRC"), std::string::npos) << e;
}

TEST(Mcap, SaysWhereTheSummaryCrcIsBad) {
  const fs::path file = temp_file("summary_crc.mcap");
  write_sample(file, Compression::kZstd);
  std::vector<std::uint8_t> b = file_bytes(file);
  const std::size_t footer = b.size() - 8 - 29;
  const std::uint64_t summary_start = le64(b, footer + 9);
  b[summary_start + 12] ^= 1;  // in the first summary Schema's name
  const std::string e = error_of(b, "summary_crc.mcap");
  EXPECT_NE(e.find("summary_crc.mcap: offset " + std::to_string(footer) + ": the summary's CRC"), std::string::npos)
      << e;
}

TEST(Mcap, SaysWhereALengthIsBad) {
  const fs::path file = temp_file("length.mcap");
  write_sample(file, Compression::kZstd);
  const std::vector<std::uint8_t> whole = file_bytes(file);
  // The first Schema record, right after the Header: its length beyond the
  // file, in a file that has its footer (so not a file cut short).
  const std::size_t header_len = le64(whole, 9);
  const std::size_t schema = 8 + 9 + header_len;
  ASSERT_EQ(whole[schema], 0x03);
  std::vector<std::uint8_t> b = whole;
  put_le(b, schema + 1, 1ULL << 40, 8);
  std::string e = error_of(b, "length.mcap");
  EXPECT_NE(e.find("length.mcap: offset " + std::to_string(schema) + ": a Schema record (opcode 0x03) of " +
                   std::to_string(1ULL << 40) + " bytes"),
            std::string::npos)
      << e;
  // Its name's length beyond the record.
  b = whole;
  put_le(b, schema + 9 + 2, 1000, 4);
  e = error_of(b, "length.mcap");
  EXPECT_NE(e.find("length.mcap: offset " + std::to_string(schema) + ": Schema record: name of 1000 bytes runs past "
                   "the record's end"),
            std::string::npos)
      << e;
}

// A file built record by record, for the cases no writer makes.
struct Builder {
  std::vector<std::uint8_t> b{kMagic.begin(), kMagic.end()};
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  std::size_t begin(std::uint8_t op) {
    const std::size_t at = b.size();
    b.push_back(op);
    u64(0);
    return at;
  }
  void end(std::size_t at) { put_le(b, at + 1, b.size() - at - 9, 8); }
  void header() {
    const std::size_t at = begin(0x01);
    str("");
    str("test");
    end(at);
  }
  void channel(std::uint16_t id, std::uint16_t schema) {
    const std::size_t at = begin(0x04);
    u16(id);
    u16(schema);
    str("/t");
    str("cdr");
    u32(0);
    end(at);
  }
  void message(std::uint16_t channel) {
    const std::size_t at = begin(0x05);
    u16(channel);
    u32(1);
    u64(5);
    u64(5);
    b.push_back(42);
    end(at);
  }
  void chunk(const std::string& compression, const std::vector<std::uint8_t>& records, std::uint64_t size) {
    const std::size_t at = begin(0x06);
    u64(5);
    u64(5);
    u64(size);
    u32(0);
    str(compression);
    u64(records.size());
    b.insert(b.end(), records.begin(), records.end());
    end(at);
  }
};

TEST(Mcap, SaysWhatAChunkCannotBe) {
  // Its records, for the chunks below: a channel and a message.
  Builder inner;
  inner.b.clear();
  inner.channel(1, 0);
  inner.message(1);
  {
    Builder f;
    f.header();
    const std::size_t at = f.b.size();
    f.chunk("lz4", inner.b, inner.b.size());
    const std::string e = error_of(f.b);
    EXPECT_NE(e.find("bad.mcap: offset " + std::to_string(at) + ": Chunk record: compression 'lz4' is not supported"),
              std::string::npos)
        << e;
  }
  {
    Builder f;
    f.header();
    const std::size_t at = f.b.size();
    f.chunk("", inner.b, inner.b.size() + 1);
    const std::string e = error_of(f.b);
    EXPECT_NE(e.find("bad.mcap: offset " + std::to_string(at) + ": Chunk record: uncompressed_size"),
              std::string::npos)
        << e;
  }
  {
    Builder f;
    f.header();
    const std::size_t at = f.b.size();
    f.chunk("zstd", inner.b, inner.b.size());  // not zstd data
    const std::string e = error_of(f.b);
    EXPECT_NE(e.find("bad.mcap: offset " + std::to_string(at) + ": Chunk record: its zstd data cannot be decompressed"),
              std::string::npos)
        << e;
  }
  {
    // Real zstd data, but a size that is not theirs.
    const fs::path file = temp_file("zstd_size.mcap");
    write_sample(file, Compression::kZstd, 20);
    std::vector<std::uint8_t> b = file_bytes(file);
    Expected<Reader> r = Reader::open(file);
    ASSERT_TRUE(r);
    const std::uint64_t at = r->chunk_indexes().at(0).chunk_start_offset;
    const std::uint64_t size = le64(b, at + 9 + 16);
    put_le(b, at + 9 + 16, size - 1, 8);
    std::string e = error_of(b, "zstd_size.mcap");
    EXPECT_NE(e.find("zstd_size.mcap: offset " + std::to_string(at) +
                     ": Chunk record: its zstd data decompress to more than its uncompressed_size"),
              std::string::npos)
        << e;
    put_le(b, at + 9 + 16, size + 1, 8);
    e = error_of(b, "zstd_size.mcap");
    EXPECT_NE(e.find("zstd_size.mcap: offset " + std::to_string(at) + ": Chunk record: its zstd data decompress to " +
                     std::to_string(size) + " bytes"),
              std::string::npos)
        << e;
    put_le(b, at + 9 + 16, 1ULL << 40, 8);
    e = error_of(b, "zstd_size.mcap");
    EXPECT_NE(e.find("is more than this reader takes"), std::string::npos) << e;
  }
}

TEST(Mcap, SaysWhatAMessageLacks) {
  {
    Builder f;
    f.header();
    const std::size_t at = f.b.size();
    f.message(3);
    const std::string e = error_of(f.b);
    EXPECT_NE(e.find("bad.mcap: offset " + std::to_string(at) + ": Message record: a message on channel 3, which no "
                     "Channel record defines"),
              std::string::npos)
        << e;
  }
  {
    Builder f;
    f.header();
    const std::size_t at = f.b.size();
    f.channel(1, 9);
    const std::string e = error_of(f.b);
    EXPECT_NE(e.find("bad.mcap: offset " + std::to_string(at) + ": Channel record: channel 1 ('/t') names schema 9"),
              std::string::npos)
        << e;
  }
  {
    Builder f;
    f.header();
    f.channel(1, 0);
    const std::size_t at = f.b.size();
    const std::size_t rec = f.begin(0x05);
    f.u16(1);
    f.u32(1);  // then the record ends: no log_time
    f.end(rec);
    const std::string e = error_of(f.b);
    EXPECT_NE(e.find("bad.mcap: offset " + std::to_string(at) + ": Message record: log_time needs 8 bytes"),
              std::string::npos)
        << e;
  }
  {
    Builder f;
    f.header();
    const std::size_t at = f.b.size();
    f.b.push_back(0x01);  // a second Header
    f.u64(8);
    f.u32(0);
    f.u32(0);
    const std::string e = error_of(f.b);
    EXPECT_NE(e.find("bad.mcap: offset " + std::to_string(at) + ": Header record: not a record of the data section"),
              std::string::npos)
        << e;
  }
  {
    Builder f;
    const std::size_t at = f.b.size();
    f.channel(1, 0);
    const std::string e = error_of(f.b);
    EXPECT_NE(e.find("bad.mcap: offset " + std::to_string(at) + ": the first record is a Channel record, not the Header"),
              std::string::npos)
        << e;
  }
}

TEST(Mcap, SaysWhereABadFooterOrIndexPoints) {
  const fs::path file = temp_file("index.mcap");
  write_sample(file, Compression::kZstd, 50);
  const std::vector<std::uint8_t> whole = file_bytes(file);
  const std::size_t footer = whole.size() - 8 - 29;
  {
    std::vector<std::uint8_t> b = whole;
    put_le(b, footer + 9, whole.size() * 2, 8);  // summary_start past the end
    const std::string e = error_of(b, "index.mcap");
    EXPECT_NE(e.find("index.mcap: offset " + std::to_string(footer) + ": the Footer's summary_start"), std::string::npos)
        << e;
  }
  {
    // A message index offset that points into a chunk: found when seeking.
    std::vector<std::uint8_t> b = whole;
    Expected<Reader> r = Reader::open(file);
    ASSERT_TRUE(r);
    const ChunkIndex& c = r->chunk_indexes().at(0);
    const std::uint64_t mi = c.message_index_offsets.begin()->second;
    // Its entry's offset (after opcode, length, channel id, array length, time).
    put_le(b, mi + 9 + 2 + 4 + 8, 3, 8);
    Expected<Reader> bad = Reader::from_bytes(b, "index.mcap");
    ASSERT_TRUE(bad) << bad.error().message;
    const Expected<Ok> ok = bad->read_indexed(0, UINT64_MAX, {}, [](const MessageView&) {});
    ASSERT_FALSE(ok);
    EXPECT_NE(ok.error().message.find("index.mcap: offset " + std::to_string(c.chunk_start_offset) +
                                      ": in the Chunk record, at 3 of its records: a message index points there"),
              std::string::npos)
        << ok.error().message;
  }
  {
    Builder f;
    f.header();
    Expected<Reader> r = Reader::from_bytes(f.b, "noindex.mcap");
    ASSERT_TRUE(r);
    const Expected<Ok> ok = r->read_indexed(0, UINT64_MAX, {}, [](const MessageView&) {});
    ASSERT_FALSE(ok);
    EXPECT_NE(ok.error().message.find("noindex.mcap: no chunk index to seek by"), std::string::npos)
        << ok.error().message;
  }
}

TEST(Mcap, WritesAChunkOnceItIsOld) {
  const fs::path file = temp_file("age.mcap");
  WriterOptions options;
  options.chunk_age = std::chrono::milliseconds(0);
  auto w = Writer::create(file, options);
  ASSERT_TRUE(w);
  const std::uint16_t c = *(*w)->add_channel(0, "/x", "cdr");
  const std::vector<std::uint8_t> data{1, 2, 3};
  ASSERT_TRUE((*w)->write(c, 1, 10, 10, data));
  EXPECT_EQ((*w)->totals().chunks, 1u) << "a chunk of age 0 is written at once";
  const std::size_t on_disk = fs::file_size(file);
  EXPECT_EQ(on_disk, (*w)->totals().file_bytes) << "and is on disk, not in a buffer";
  ASSERT_TRUE((*w)->close());
}

}  // namespace
}  // namespace sg::io::mcap
