// MCAP files (https://mcap.dev, the specification's major version 0): a
// writer of chunked, zstd-compressed recordings with a summary, chunk
// indexes and message indexes, and a reader of any MCAP file whose chunks
// are zstd-compressed or not compressed. Written against the specification
// (docs/MCAP.md says how sg lays its recordings out); it knows the
// container only, not what the messages hold (sg/dds/recording.hpp decodes
// sg's). Not real-time code.
//
// The reader holds the whole file in memory and checks every length, CRC
// and reference it reads; a problem is an Error naming the file and the
// byte offset. A file cut short (a recorder killed before it closed the
// file) is no error: the reader reads the records that are whole and says
// where the file ends (Reader::cut()).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "sg/expected.hpp"

namespace sg::io::mcap {

// The 8 bytes that begin and end every MCAP file ('0': major version 0).
inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// CRC-32 as MCAP uses it (IEEE 802.3, the one of zlib and PNG), fed in
// pieces: Crc32 c; c.update(a); c.update(b); c.value().
class Crc32 {
 public:
  void update(std::span<const std::uint8_t> bytes) noexcept;
  [[nodiscard]] std::uint32_t value() const noexcept { return ~state_; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFU;
};
std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept;

struct Schema {
  std::uint16_t id = 0;
  std::string name;      // "sg_msgs/msg/PoseArray"
  std::string encoding;  // "ros2msg"
  std::string data;      // the .msg text, with its dependencies
  bool operator==(const Schema&) const = default;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: no schema
  std::string topic;            // "/sg/thesis_cell/poses"
  std::string message_encoding; // "cdr"
  std::map<std::string, std::string> metadata;
  bool operator==(const Channel&) const = default;
};

// One message as the reader hands it over: `data` points into the reader's
// buffers and lives only for the callback.
struct MessageView {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      // ns
  std::uint64_t publish_time = 0;  // ns
  std::span<const std::uint8_t> data;
  // Where it is: the file offset of its record, or of its chunk's record
  // (then `in_chunk` is its offset in the chunk's uncompressed records).
  std::uint64_t offset = 0;
  std::optional<std::uint64_t> in_chunk;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;  // the whole record, opcode and length included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

enum class Compression : std::uint8_t { kNone, kZstd };

struct WriterOptions {
  std::string profile = "ros2";  // the Header's profile
  std::string library = "sg";    // the Header's library
  // A chunk is written once its records (uncompressed) reach this size...
  std::size_t chunk_size = std::size_t{1} << 20;
  // ... or, at the next write() or flush_if_older(), once its first message
  // is this old (steady clock): what a recorder killed at any moment loses.
  std::chrono::nanoseconds chunk_age = std::chrono::seconds(1);
  Compression compression = Compression::kZstd;
  int zstd_level = 3;  // zstd's default
};

// What a writer has written so far.
struct WriterTotals {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::uint64_t message_bytes = 0;       // the messages' data
  std::uint64_t uncompressed_bytes = 0;  // the chunks' records
  std::uint64_t compressed_bytes = 0;    // the same as written
  std::uint64_t file_bytes = 0;
};

// Writes an MCAP file: the magic and Header at once; the Schema and Channel
// records in the data section as they are added (outside chunks, flushed at
// once, so that a file cut short still names every channel); the messages
// in chunks, each chunk followed by its Message Index records (one per
// channel) and flushed to the file as a whole; on close() the Data End, the
// summary (Schemas, Channels, Statistics, Chunk Indexes, in that order, each
// group listed by a Summary Offset) and the Footer with the summary's CRC.
class Writer {
 public:
  // Truncates or creates `file`. Fails when it cannot be written.
  static Expected<std::unique_ptr<Writer>> create(const std::filesystem::path& file, WriterOptions options = {});
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer();  // without close(), the file is left as a recorder killed then would leave it

  // Ids 1, 2, 3, ... in the order added.
  Expected<std::uint16_t> add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  Expected<std::uint16_t> add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata = {});
  // Appends a message to the open chunk (on a channel added before), and
  // writes the chunk when it is full or old.
  Expected<Ok> write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                     std::uint64_t publish_time, std::span<const std::uint8_t> data);
  // Writes the open chunk if its first message is chunk_age old or older.
  Expected<Ok> flush_if_older();
  // Writes the open chunk now (if it holds a message).
  Expected<Ok> flush();
  // The last chunk, the Data End, the summary and the Footer. After it,
  // only totals() may be called.
  Expected<Ok> close();

  [[nodiscard]] const WriterTotals& totals() const noexcept { return totals_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  Writer(std::filesystem::path path, WriterOptions options);
  Expected<Ok> write_bytes(std::span<const std::uint8_t> bytes);
  Expected<Ok> write_chunk();

  std::filesystem::path path_;
  WriterOptions options_;
  std::ofstream out_;
  bool closed_ = false;
  std::uint64_t position_ = 0;
  Crc32 data_crc_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  Statistics statistics_;
  // The open chunk.
  std::vector<std::uint8_t> chunk_;
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  std::uint64_t chunk_messages_ = 0;
  std::chrono::steady_clock::time_point chunk_opened_{};
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_message_index_;
  WriterTotals totals_;
};

// Reads an MCAP file.
class Reader {
 public:
  // Reads `file` whole and checks its structure: the magic, the Header,
  // and, if the file ends with a Footer and the magic, the summary (its
  // CRC, its Schema, Channel, Statistics and Chunk Index records). A file
  // that does not end so was cut short: no error, see cut().
  static Expected<Reader> open(const std::filesystem::path& file);
  // The same from bytes; `name` stands for the file in messages.
  static Expected<Reader> from_bytes(std::vector<std::uint8_t> bytes, std::string name);

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const std::string& profile() const noexcept { return profile_; }
  [[nodiscard]] const std::string& library() const noexcept { return library_; }
  // "" for a whole file; else where and how it ends early: "FILE: cut short
  // at offset N: ...".
  [[nodiscard]] const std::string& cut() const noexcept { return cut_; }
  // From the summary (empty for a file without one, e.g. one cut short).
  [[nodiscard]] bool has_summary() const noexcept { return has_summary_; }
  [[nodiscard]] const std::optional<Statistics>& statistics() const noexcept { return statistics_; }
  [[nodiscard]] const std::vector<ChunkIndex>& chunk_indexes() const noexcept { return chunk_indexes_; }
  // The summary's, then, after read_all(), those the data section adds.
  [[nodiscard]] const std::map<std::uint16_t, Schema>& schemas() const noexcept { return schemas_; }
  [[nodiscard]] const std::map<std::uint16_t, Channel>& channels() const noexcept { return channels_; }

  using OnMessage = std::function<void(const MessageView&)>;
  // Every message of the data section in file order, in chunks or not,
  // read from the start: each chunk's CRC, and the data section's CRC at
  // the Data End, checked. A file cut short is read up to its last whole
  // record (its last whole chunk) and cut() says so.
  Expected<Ok> read_all(const OnMessage& on_message);
  // Through the summary's chunk indexes and the chunks' message indexes
  // (without reading the chunks outside the range): the messages of
  // `channels` (all when empty) whose log_time is in [start, end], in
  // log_time order (ties in file order). Fails for a file without chunk
  // indexes.
  Expected<Ok> read_indexed(std::uint64_t start, std::uint64_t end, const std::vector<std::uint16_t>& channels,
                            const OnMessage& on_message);
  // Whether the chunk at `chunk_start_offset` was read (decompressed) by
  // the last read_indexed(): what a test of seeking looks at.
  [[nodiscard]] const std::vector<std::uint64_t>& chunks_read() const noexcept { return chunks_read_; }

 private:
  Reader() = default;
  std::vector<std::uint8_t> bytes_;
  std::string name_;
  std::string profile_, library_;
  std::string cut_;
  bool complete_ = false;        // ends with a Footer and the magic
  bool header_cut_ = false;      // ends within the Header
  std::uint64_t data_start_ = 0; // after the Header
  std::uint64_t data_limit_ = 0; // where the data section must end
  bool has_summary_ = false;
  std::optional<Statistics> statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<std::uint64_t> chunks_read_;
  friend struct ReaderAccess;
};

}  // namespace sg::io::mcap
