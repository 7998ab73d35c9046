// MCAP writer and reader (sg/io/mcap.hpp), after the specification's
// records and serialization: little-endian integers, uint32-length strings
// and maps, records as <opcode><uint64 length><content>.

#include "sg/io/mcap.hpp"

#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iterator>
#include <limits>
#include <string_view>
#include <system_error>
#include <tuple>

namespace sg::io::mcap {

// --- CRC-32 -------------------------------------------------------------

namespace {
constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();
}  // namespace

void Crc32::update(std::span<const std::uint8_t> bytes) noexcept {
  std::uint32_t c = state_;
  for (const std::uint8_t b : bytes) c = kCrcTable[(c ^ b) & 0xFFU] ^ (c >> 8);
  state_ = c;
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept {
  Crc32 c;
  c.update(bytes);
  return c.value();
}

// --- Serialization --------------------------------------------------------

namespace {

constexpr std::size_t kRecordPrefix = 9;  // opcode + uint64 length
constexpr std::size_t kFooterContent = 20;
constexpr std::size_t kFooterRecord = kRecordPrefix + kFooterContent;
constexpr std::size_t kDataEndRecord = kRecordPrefix + 4;

// Appends MCAP's fields to a byte buffer.
struct Out {
  std::vector<std::uint8_t>& b;
  void u8(std::uint8_t v) { b.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  void raw(std::span<const std::uint8_t> s) { b.insert(b.end(), s.begin(), s.end()); }
  // A Map or Array: its uint32 byte length, written once `fill` is done.
  template <typename F>
  void sized(F&& fill) {
    const std::size_t at = b.size();
    u32(0);
    fill();
    const auto n = static_cast<std::uint32_t>(b.size() - at - 4);
    for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(n >> (8 * i));
  }
  // A record: opcode, uint64 length, content.
  template <typename F>
  void record(Opcode op, F&& fill) {
    u8(static_cast<std::uint8_t>(op));
    const std::size_t at = b.size();
    u64(0);
    fill();
    const std::uint64_t n = b.size() - at - 8;
    for (int i = 0; i < 8; ++i) b[at + i] = static_cast<std::uint8_t>(n >> (8 * i));
  }
};

void put_schema(Out& o, const Schema& s) {
  o.record(Opcode::kSchema, [&] {
    o.u16(s.id);
    o.str(s.name);
    o.str(s.encoding);
    o.str(s.data);  // uint32-length bytes
  });
}

void put_channel(Out& o, const Channel& c) {
  o.record(Opcode::kChannel, [&] {
    o.u16(c.id);
    o.u16(c.schema_id);
    o.str(c.topic);
    o.str(c.message_encoding);
    o.sized([&] {
      for (const auto& [k, v] : c.metadata) {
        o.str(k);
        o.str(v);
      }
    });
  });
}

std::string errno_text() { return std::generic_category().message(errno); }

}  // namespace

// --- Writer ----------------------------------------------------------------

Writer::Writer(std::filesystem::path path, WriterOptions options)
    : path_(std::move(path)), options_(std::move(options)) {}

Writer::~Writer() = default;

Expected<std::unique_ptr<Writer>> Writer::create(const std::filesystem::path& file, WriterOptions options) {
  std::unique_ptr<Writer> w(new Writer(file, std::move(options)));
  w->out_.open(file, std::ios::binary | std::ios::trunc);
  if (!w->out_) return Error{file.string() + ": cannot open for writing (" + errno_text() + ")"};
  std::vector<std::uint8_t> b;
  Out o{b};
  o.raw(kMagic);
  o.record(Opcode::kHeader, [&] {
    o.str(w->options_.profile);
    o.str(w->options_.library);
  });
  if (Expected<Ok> ok = w->write_bytes(b); !ok) return ok.error();
  return w;
}

Expected<Ok> Writer::write_bytes(std::span<const std::uint8_t> bytes) {
  out_.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out_.flush();
  if (!out_) return Error{path_.string() + ": write failed at offset " + std::to_string(position_) + " (" +
                          errno_text() + ")"};
  // Everything before the Data End is the data section (close() sets
  // closed_ before it writes the Data End).
  if (!closed_) data_crc_.update(bytes);
  position_ += bytes.size();
  totals_.file_bytes = position_;
  return Ok{};
}

Expected<std::uint16_t> Writer::add_schema(const std::string& name, const std::string& encoding,
                                           const std::string& data) {
  if (closed_) return Error{path_.string() + ": add_schema() after close()"};
  if (schemas_.size() >= 0xFFFF) return Error{path_.string() + ": more than 65535 schemas"};
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  std::vector<std::uint8_t> b;
  Out o{b};
  put_schema(o, s);
  if (Expected<Ok> ok = write_bytes(b); !ok) return ok.error();
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

Expected<std::uint16_t> Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                            const std::string& message_encoding,
                                            const std::map<std::string, std::string>& metadata) {
  if (closed_) return Error{path_.string() + ": add_channel() after close()"};
  if (schema_id > schemas_.size()) {
    return Error{path_.string() + ": channel '" + topic + "': no schema " + std::to_string(schema_id)};
  }
  if (channels_.size() >= 0xFFFF) return Error{path_.string() + ": more than 65535 channels"};
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding, metadata};
  std::vector<std::uint8_t> b;
  Out o{b};
  put_channel(o, c);
  if (Expected<Ok> ok = write_bytes(b); !ok) return ok.error();
  statistics_.channel_message_counts[c.id] = 0;
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

Expected<Ok> Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                           std::uint64_t publish_time, std::span<const std::uint8_t> data) {
  if (closed_) return Error{path_.string() + ": write() after close()"};
  if (channel_id == 0 || channel_id > channels_.size()) {
    return Error{path_.string() + ": no channel " + std::to_string(channel_id)};
  }
  if (chunk_messages_ == 0) {
    chunk_opened_ = std::chrono::steady_clock::now();
    chunk_start_time_ = chunk_end_time_ = log_time;
  }
  chunk_message_index_[channel_id].emplace_back(log_time, chunk_.size());
  Out o{chunk_};
  o.record(Opcode::kMessage, [&] {
    o.u16(channel_id);
    o.u32(sequence);
    o.u64(log_time);
    o.u64(publish_time);
    o.raw(data);
  });
  chunk_start_time_ = std::min(chunk_start_time_, log_time);
  chunk_end_time_ = std::max(chunk_end_time_, log_time);
  ++chunk_messages_;
  if (statistics_.message_count == 0) {
    statistics_.message_start_time = statistics_.message_end_time = log_time;
  }
  statistics_.message_start_time = std::min(statistics_.message_start_time, log_time);
  statistics_.message_end_time = std::max(statistics_.message_end_time, log_time);
  ++statistics_.message_count;
  ++statistics_.channel_message_counts[channel_id];
  ++totals_.messages;
  totals_.message_bytes += data.size();
  if (chunk_.size() >= options_.chunk_size) return write_chunk();
  return flush_if_older();
}

Expected<Ok> Writer::flush_if_older() {
  if (chunk_messages_ == 0 || closed_) return Ok{};
  if (std::chrono::steady_clock::now() - chunk_opened_ < options_.chunk_age) return Ok{};
  return write_chunk();
}

Expected<Ok> Writer::flush() {
  if (closed_) return Ok{};
  return write_chunk();
}

Expected<Ok> Writer::write_chunk() {
  if (chunk_messages_ == 0) return Ok{};
  std::vector<std::uint8_t> packed;
  std::string compression;
  if (options_.compression == Compression::kZstd) {
    compression = "zstd";
    packed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n) != 0) {
      return Error{path_.string() + ": zstd could not compress a chunk (" + ZSTD_getErrorName(n) + ")"};
    }
    packed.resize(n);
  }
  const std::span<const std::uint8_t> records = compression.empty() ? std::span<const std::uint8_t>(chunk_) : packed;
  ChunkIndex index;
  index.message_start_time = chunk_start_time_;
  index.message_end_time = chunk_end_time_;
  index.chunk_start_offset = position_;
  index.compression = compression;
  index.compressed_size = records.size();
  index.uncompressed_size = chunk_.size();
  std::vector<std::uint8_t> b;
  b.reserve(records.size() + 64);
  Out o{b};
  o.record(Opcode::kChunk, [&] {
    o.u64(chunk_start_time_);
    o.u64(chunk_end_time_);
    o.u64(chunk_.size());
    o.u32(crc32(chunk_));
    o.str(compression);
    o.u64(records.size());
    o.raw(records);
  });
  index.chunk_length = b.size();
  for (const auto& entry : chunk_message_index_) {
    const std::uint16_t channel = entry.first;
    const auto& entries = entry.second;
    index.message_index_offsets[channel] = position_ + b.size();
    o.record(Opcode::kMessageIndex, [&] {
      o.u16(channel);
      o.sized([&] {
        for (const auto& [time, offset] : entries) {
          o.u64(time);
          o.u64(offset);
        }
      });
    });
  }
  index.message_index_length = b.size() - index.chunk_length;
  if (Expected<Ok> ok = write_bytes(b); !ok) return ok.error();
  chunk_indexes_.push_back(std::move(index));
  ++statistics_.chunk_count;
  ++totals_.chunks;
  totals_.uncompressed_bytes += chunk_.size();
  totals_.compressed_bytes += records.size();
  chunk_.clear();
  chunk_message_index_.clear();
  chunk_messages_ = 0;
  return Ok{};
}

Expected<Ok> Writer::close() {
  if (closed_) return Ok{};
  if (Expected<Ok> ok = write_chunk(); !ok) return ok;
  closed_ = true;
  std::vector<std::uint8_t> b;
  Out o{b};
  o.record(Opcode::kDataEnd, [&] { o.u32(data_crc_.value()); });
  const std::uint64_t summary_start = position_ + b.size();
  const std::size_t summary_at = b.size();
  struct Group {
    Opcode op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Opcode op, auto&& fill) {
    const std::size_t at = b.size();
    fill();
    if (b.size() > at) groups.push_back({op, position_ + at, b.size() - at});
  };
  group(Opcode::kSchema, [&] {
    for (const Schema& s : schemas_) put_schema(o, s);
  });
  group(Opcode::kChannel, [&] {
    for (const Channel& c : channels_) put_channel(o, c);
  });
  statistics_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  statistics_.channel_count = static_cast<std::uint32_t>(channels_.size());
  group(Opcode::kStatistics, [&] {
    o.record(Opcode::kStatistics, [&] {
      const Statistics& s = statistics_;
      o.u64(s.message_count);
      o.u16(s.schema_count);
      o.u32(s.channel_count);
      o.u32(s.attachment_count);
      o.u32(s.metadata_count);
      o.u32(s.chunk_count);
      o.u64(s.message_start_time);
      o.u64(s.message_end_time);
      o.sized([&] {
        for (const auto& [channel, count] : s.channel_message_counts) {
          o.u16(channel);
          o.u64(count);
        }
      });
    });
  });
  group(Opcode::kChunkIndex, [&] {
    for (const ChunkIndex& c : chunk_indexes_) {
      o.record(Opcode::kChunkIndex, [&] {
        o.u64(c.message_start_time);
        o.u64(c.message_end_time);
        o.u64(c.chunk_start_offset);
        o.u64(c.chunk_length);
        o.sized([&] {
          for (const auto& [channel, offset] : c.message_index_offsets) {
            o.u16(channel);
            o.u64(offset);
          }
        });
        o.u64(c.message_index_length);
        o.str(c.compression);
        o.u64(c.compressed_size);
        o.u64(c.uncompressed_size);
      });
    }
  });
  const std::uint64_t summary_offset_start = position_ + b.size();
  for (const Group& g : groups) {
    o.record(Opcode::kSummaryOffset, [&] {
      o.u8(static_cast<std::uint8_t>(g.op));
      o.u64(g.start);
      o.u64(g.length);
    });
  }
  // The footer; its CRC covers the summary up to its own CRC field.
  o.u8(static_cast<std::uint8_t>(Opcode::kFooter));
  o.u64(kFooterContent);
  o.u64(summary_start);
  o.u64(summary_offset_start);
  o.u32(crc32(std::span<const std::uint8_t>(b).subspan(summary_at)));
  o.raw(kMagic);
  return write_bytes(b);
}

// --- Reader ----------------------------------------------------------------

namespace {

// A problem in the file, thrown inside the reader and returned as an Error
// at its surface.
struct Bad {
  std::string message;
};

// Reads fields from a record's content; `where` names it in messages
// ("FILE: offset N: Channel record").
struct In {
  std::span<const std::uint8_t> b;
  std::string where;
  std::size_t at = 0;

  [[nodiscard]] std::size_t left() const { return b.size() - at; }
  void need(std::size_t n, const char* field) const {
    if (left() < n) {
      throw Bad{where + ": " + field + " needs " + std::to_string(n) + " bytes, the record has " +
                std::to_string(left()) + " left"};
    }
  }
  std::uint64_t le(std::size_t n, const char* field) {
    need(n, field);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= std::uint64_t{b[at + i]} << (8 * i);
    at += n;
    return v;
  }
  std::uint8_t u8(const char* f) { return static_cast<std::uint8_t>(le(1, f)); }
  std::uint16_t u16(const char* f) { return static_cast<std::uint16_t>(le(2, f)); }
  std::uint32_t u32(const char* f) { return static_cast<std::uint32_t>(le(4, f)); }
  std::uint64_t u64(const char* f) { return le(8, f); }
  std::span<const std::uint8_t> bytes(std::uint64_t n, const char* field) {
    if (n > left()) {
      throw Bad{where + ": " + field + " of " + std::to_string(n) + " bytes runs past the record's end (" +
                std::to_string(left()) + " bytes left)"};
    }
    const auto s = b.subspan(at, static_cast<std::size_t>(n));
    at += static_cast<std::size_t>(n);
    return s;
  }
  std::string str(const char* field) {
    const auto s = bytes(u32(field), field);
    return {s.begin(), s.end()};
  }
  // A Map or Array: its contents as a cursor of their own.
  In sized(const char* field) { return In{bytes(u32(field), field), where}; }
};

std::string offset_text(const std::string& name, std::uint64_t offset) {
  return name + ": offset " + std::to_string(offset);
}

const char* opcode_name(std::uint8_t op) {
  switch (static_cast<Opcode>(op)) {
    case Opcode::kHeader: return "Header";
    case Opcode::kFooter: return "Footer";
    case Opcode::kSchema: return "Schema";
    case Opcode::kChannel: return "Channel";
    case Opcode::kMessage: return "Message";
    case Opcode::kChunk: return "Chunk";
    case Opcode::kMessageIndex: return "Message Index";
    case Opcode::kChunkIndex: return "Chunk Index";
    case Opcode::kAttachment: return "Attachment";
    case Opcode::kAttachmentIndex: return "Attachment Index";
    case Opcode::kStatistics: return "Statistics";
    case Opcode::kMetadata: return "Metadata";
    case Opcode::kMetadataIndex: return "Metadata Index";
    case Opcode::kSummaryOffset: return "Summary Offset";
    case Opcode::kDataEnd: return "Data End";
  }
  return "unknown";
}

// One record in a byte range: its opcode, content and where it is.
struct Record {
  std::uint8_t op = 0;
  std::span<const std::uint8_t> content;
  std::uint64_t offset = 0;  // of the opcode
  [[nodiscard]] std::uint64_t end() const { return offset + kRecordPrefix + content.size(); }
};

std::string hex_byte(std::uint8_t v) {
  static const char* const kHex = "0123456789abcdef";
  return std::string("0x") + kHex[v >> 4] + kHex[v & 15];
}

enum class Next : std::uint8_t { kRecord, kEnd, kCut };

// The record at `at` in `b` (whose first byte is at `base` in the file or
// chunk): kEnd at the end, kCut when the bytes end within it.
Next next_record(std::span<const std::uint8_t> b, std::uint64_t base, std::size_t at, Record& r, std::string& why) {
  if (at == b.size()) return Next::kEnd;
  if (b.size() - at < kRecordPrefix) {
    why = "the last " + std::to_string(b.size() - at) + " bytes are less than a record's 9-byte opcode and length";
    return Next::kCut;
  }
  r.op = b[at];
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= std::uint64_t{b[at + 1 + i]} << (8 * i);
  r.offset = base + at;
  const std::size_t left = b.size() - at - kRecordPrefix;
  if (n > left) {
    why = std::string("a ") + opcode_name(r.op) + " record (opcode " + hex_byte(r.op) + ") of " + std::to_string(n) +
          " bytes, with only " + std::to_string(left) + " left";
    return Next::kCut;
  }
  r.content = b.subspan(at + kRecordPrefix, static_cast<std::size_t>(n));
  return Next::kRecord;
}

Schema parse_schema(In in) {
  Schema s;
  s.id = in.u16("id");
  s.name = in.str("name");
  s.encoding = in.str("encoding");
  s.data = in.str("data");
  return s;
}

Channel parse_channel(In in) {
  Channel c;
  c.id = in.u16("id");
  c.schema_id = in.u16("schema_id");
  c.topic = in.str("topic");
  c.message_encoding = in.str("message_encoding");
  In m = in.sized("metadata");
  while (m.left() > 0) {
    std::string k = m.str("metadata key");
    c.metadata[k] = m.str("metadata value");
  }
  return c;
}

ChunkIndex parse_chunk_index(In in) {
  ChunkIndex c;
  c.message_start_time = in.u64("message_start_time");
  c.message_end_time = in.u64("message_end_time");
  c.chunk_start_offset = in.u64("chunk_start_offset");
  c.chunk_length = in.u64("chunk_length");
  In m = in.sized("message_index_offsets");
  while (m.left() > 0) {
    const std::uint16_t channel = m.u16("channel id");
    c.message_index_offsets[channel] = m.u64("message index offset");
  }
  c.message_index_length = in.u64("message_index_length");
  c.compression = in.str("compression");
  c.compressed_size = in.u64("compressed_size");
  c.uncompressed_size = in.u64("uncompressed_size");
  return c;
}

Statistics parse_statistics(In in) {
  Statistics s;
  s.message_count = in.u64("message_count");
  s.schema_count = in.u16("schema_count");
  s.channel_count = in.u32("channel_count");
  s.attachment_count = in.u32("attachment_count");
  s.metadata_count = in.u32("metadata_count");
  s.chunk_count = in.u32("chunk_count");
  s.message_start_time = in.u64("message_start_time");
  s.message_end_time = in.u64("message_end_time");
  In m = in.sized("channel_message_counts");
  while (m.left() > 0) {
    const std::uint16_t channel = m.u16("channel id");
    s.channel_message_counts[channel] = m.u64("message count");
  }
  return s;
}

// A chunk's header fields and its records, decompressed.
struct Chunk {
  std::uint64_t start_time = 0, end_time = 0;
  std::vector<std::uint8_t> records;
};

// At most this many bytes in a chunk's records, uncompressed: more is
// taken for a bad length rather than allocated.
constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;

Chunk read_chunk(const Record& r, const std::string& name) {
  const std::string where = offset_text(name, r.offset) + ": Chunk record";
  In in{r.content, where};
  Chunk c;
  c.start_time = in.u64("message_start_time");
  c.end_time = in.u64("message_end_time");
  const std::uint64_t size = in.u64("uncompressed_size");
  const std::uint32_t crc = in.u32("uncompressed_crc");
  const std::string compression = in.str("compression");
  const std::span<const std::uint8_t> packed = in.bytes(in.u64("records length"), "records");
  if (size > kMaxChunkBytes) {
    throw Bad{where + ": uncompressed_size " + std::to_string(size) + " is more than this reader takes (" +
              std::to_string(kMaxChunkBytes) + ")"};
  }
  if (compression.empty()) {
    if (packed.size() != size) {
      throw Bad{where + ": uncompressed_size " + std::to_string(size) + " but its records are " +
                std::to_string(packed.size()) + " bytes"};
    }
    c.records.assign(packed.begin(), packed.end());
  } else if (compression == "zstd") {
    // Streamed into a buffer that grows as the data come, so that a bad
    // uncompressed_size allocates nothing it does not fill; one byte of room
    // beyond it tells data that decompress to more.
    std::unique_ptr<ZSTD_DCtx, std::size_t (*)(ZSTD_DCtx*)> dctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
    if (!dctx) throw Bad{where + ": zstd could not start"};
    ZSTD_inBuffer input{packed.data(), packed.size(), 0};
    constexpr std::uint64_t kStep = std::uint64_t{1} << 20;
    std::size_t filled = 0;
    std::size_t status = 1;  // 0: a frame ended and nothing is pending
    while (input.pos != input.size || status != 0) {
      if (filled == c.records.size()) {
        c.records.resize(static_cast<std::size_t>(filled < size ? std::min(size, filled + kStep) : filled + 1));
      }
      ZSTD_outBuffer output{c.records.data(), c.records.size(), filled};
      const std::size_t taken = input.pos;
      status = ZSTD_decompressStream(dctx.get(), &output, &input);
      if (ZSTD_isError(status) != 0) {
        throw Bad{where + ": its zstd data cannot be decompressed (" + ZSTD_getErrorName(status) + ")"};
      }
      if (output.pos > size) {
        throw Bad{where + ": its zstd data decompress to more than its uncompressed_size " + std::to_string(size)};
      }
      if (input.pos == taken && output.pos == filled) {
        throw Bad{where + ": its zstd data end within a frame (" + std::to_string(filled) + " of " +
                  std::to_string(size) + " bytes)"};
      }
      filled = output.pos;
    }
    if (filled != size) {
      throw Bad{where + ": its zstd data decompress to " + std::to_string(filled) + " bytes, not its uncompressed_size " +
                std::to_string(size)};
    }
    c.records.resize(filled);
  } else {
    throw Bad{where + ": compression '" + compression + "' is not supported here (sg reads zstd and uncompressed chunks)"};
  }
  if (crc != 0 && crc32(c.records) != crc) {
    throw Bad{where + ": the CRC of its records is " + std::to_string(crc32(c.records)) + ", the chunk says " +
              std::to_string(crc)};
  }
  return c;
}

MessageView parse_message(const Record& r, const std::string& where) {
  In in{r.content, where};
  MessageView m;
  m.channel_id = in.u16("channel_id");
  m.sequence = in.u32("sequence");
  m.log_time = in.u64("log_time");
  m.publish_time = in.u64("publish_time");
  m.data = in.b.subspan(in.at);
  return m;
}

}  // namespace

struct ReaderAccess {
  // Registers a Schema or Channel record of the data section; one with the
  // id of another must be the same.
  static void add_schema(Reader& reader, const Schema& s, const std::string& where) {
    if (s.id == 0) return;  // "invalid and should be ignored"
    const auto [it, added] = reader.schemas_.emplace(s.id, s);
    if (!added && !(it->second == s)) {
      throw Bad{where + ": schema " + std::to_string(s.id) + " ('" + s.name + "') differs from an earlier one of that id"};
    }
  }
  static void add_channel(Reader& reader, const Channel& c, const std::string& where) {
    if (c.schema_id != 0 && reader.schemas_.count(c.schema_id) == 0) {
      throw Bad{where + ": channel " + std::to_string(c.id) + " ('" + c.topic + "') names schema " +
                std::to_string(c.schema_id) + ", which no Schema record defines before it"};
    }
    const auto [it, added] = reader.channels_.emplace(c.id, c);
    if (!added && !(it->second == c)) {
      throw Bad{where + ": channel " + std::to_string(c.id) + " ('" + c.topic + "') differs from an earlier one of that id"};
    }
  }
  static void check_channel(const Reader& reader, const MessageView& m, const std::string& where) {
    if (reader.channels_.count(m.channel_id) == 0) {
      throw Bad{where + ": a message on channel " + std::to_string(m.channel_id) +
                ", which no Channel record defines before it"};
    }
  }

  static void open(Reader& r) {
    const std::string& name = r.name_;
    const std::span<const std::uint8_t> b = r.bytes_;
    if (b.size() < kMagic.size() || !std::equal(kMagic.begin(), kMagic.begin() + 5, b.begin())) {
      throw Bad{name + ": not an MCAP file (it does not begin with the MCAP magic, 89 4D 43 41 50 30 0D 0A)"};
    }
    if (!std::equal(kMagic.begin() + 5, kMagic.end(), b.begin() + 5)) {
      throw Bad{name + ": offset 5: MCAP major version '" + std::string(1, static_cast<char>(b[5])) +
                "' (or a damaged magic); this reader reads version '0'"};
    }
    Record header;
    std::string why;
    const Next n = next_record(b.subspan(kMagic.size()), kMagic.size(), 0, header, why);
    if (n != Next::kRecord) {
      r.cut_ = offset_text(name, kMagic.size()) + ": the file is cut short within its Header (" +
               (n == Next::kEnd ? std::string("it ends after the magic") : why) + ")";
      r.data_start_ = r.data_limit_ = b.size();
      r.header_cut_ = true;
      return;
    }
    if (header.op != static_cast<std::uint8_t>(Opcode::kHeader)) {
      throw Bad{offset_text(name, kMagic.size()) + ": the first record is a " + opcode_name(header.op) +
                " record, not the Header"};
    }
    In in{header.content, offset_text(name, header.offset) + ": Header record"};
    r.profile_ = in.str("profile");
    r.library_ = in.str("library");
    r.data_start_ = header.end();
    r.data_limit_ = b.size();
    // The end: a Footer and the magic, or the file was cut short.
    if (b.size() < header.end() + kFooterRecord + kMagic.size() || !std::equal(kMagic.begin(), kMagic.end(), b.end() - kMagic.size()) ||
        b[b.size() - kMagic.size() - kFooterRecord] != static_cast<std::uint8_t>(Opcode::kFooter)) {
      return;  // cut short: read_all() finds where
    }
    const std::size_t footer_at = b.size() - kMagic.size() - kFooterRecord;
    In footer{b.subspan(footer_at + 1, kFooterRecord - 1), offset_text(name, footer_at) + ": Footer record"};
    if (footer.u64("length") != kFooterContent) {
      throw Bad{offset_text(name, footer_at) + ": the Footer record's length is not 20"};
    }
    const std::uint64_t summary_start = footer.u64("summary_start");
    const std::uint64_t summary_offset_start = footer.u64("summary_offset_start");
    const std::uint32_t summary_crc = footer.u32("summary_crc");
    r.complete_ = true;
    r.data_limit_ = footer_at;
    if (summary_start == 0) return;
    if (summary_start < r.data_start_ + kDataEndRecord || summary_start > footer_at ||
        (summary_offset_start != 0 && (summary_offset_start < summary_start || summary_offset_start > footer_at))) {
      throw Bad{offset_text(name, footer_at) + ": the Footer's summary_start " + std::to_string(summary_start) +
                " or summary_offset_start " + std::to_string(summary_offset_start) + " is outside the file's " +
                std::to_string(r.data_start_) + " to " + std::to_string(footer_at)};
    }
    if (summary_crc != 0) {
      Crc32 crc;
      crc.update(b.subspan(summary_start, footer_at + 1 + 8 + 16 - summary_start));
      if (crc.value() != summary_crc) {
        throw Bad{offset_text(name, footer_at) + ": the summary's CRC is " + std::to_string(crc.value()) +
                  ", the Footer says " + std::to_string(summary_crc)};
      }
    }
    r.data_limit_ = summary_start;
    const std::size_t summary_end = summary_offset_start != 0 ? summary_offset_start : footer_at;
    const auto summary = b.subspan(summary_start, summary_end - summary_start);
    std::size_t at = 0;
    Record rec;
    while (true) {
      const Next k = next_record(summary, summary_start, at, rec, why);
      if (k == Next::kEnd) break;
      if (k == Next::kCut) throw Bad{offset_text(name, summary_start + at) + ": in the summary, " + why};
      const std::string where = offset_text(name, rec.offset) + ": " + opcode_name(rec.op) + " record in the summary";
      switch (static_cast<Opcode>(rec.op)) {
        case Opcode::kSchema: add_schema(r, parse_schema({rec.content, where}), where); break;
        case Opcode::kChannel: add_channel(r, parse_channel({rec.content, where}), where); break;
        case Opcode::kStatistics: r.statistics_ = parse_statistics({rec.content, where}); break;
        case Opcode::kChunkIndex: {
          ChunkIndex c = parse_chunk_index({rec.content, where});
          if (c.chunk_start_offset < r.data_start_ || c.chunk_length > summary_start ||
              c.chunk_start_offset > summary_start - c.chunk_length) {
            throw Bad{where + ": its chunk at " + std::to_string(c.chunk_start_offset) + " (" +
                      std::to_string(c.chunk_length) + " bytes) is outside the data section"};
          }
          r.chunk_indexes_.push_back(std::move(c));
          break;
        }
        default: break;  // attachment and metadata indexes, records of later versions
      }
      at = static_cast<std::size_t>(rec.end() - summary_start);
    }
    r.has_summary_ = true;
  }

  static void read_all(Reader& r, const Reader::OnMessage& on_message) {
    const std::string& name = r.name_;
    if (r.header_cut_) return;  // nothing after the magic to read; cut() says so
    const auto data = std::span<const std::uint8_t>(r.bytes_).subspan(0, static_cast<std::size_t>(r.data_limit_));
    std::size_t at = static_cast<std::size_t>(r.data_start_);
    Record rec;
    std::string why;
    bool ended = false;
    while (!ended) {
      const Next k = next_record(data, 0, at, rec, why);
      if (k == Next::kEnd) break;
      if (k == Next::kCut) {
        if (r.complete_) throw Bad{offset_text(name, at) + ": " + why + " before the data section's end"};
        r.cut_ = offset_text(name, at) + ": the file is cut short: " + why +
                 "; the records before it are read (a recording that was not closed)";
        return;
      }
      const std::string where = offset_text(name, rec.offset) + ": " + opcode_name(rec.op) + " record";
      switch (static_cast<Opcode>(rec.op)) {
        case Opcode::kSchema: add_schema(r, parse_schema({rec.content, where}), where); break;
        case Opcode::kChannel: add_channel(r, parse_channel({rec.content, where}), where); break;
        case Opcode::kMessage: {
          MessageView m = parse_message(rec, where);
          check_channel(r, m, where);
          m.offset = rec.offset;
          on_message(m);
          break;
        }
        case Opcode::kChunk: read_chunk_records(r, rec, read_chunk(rec, name), 0, UINT64_MAX, {}, nullptr, on_message);
          break;
        case Opcode::kDataEnd: {
          In in{rec.content, where};
          const std::uint32_t crc = in.u32("data_section_crc");
          if (crc != 0 && crc32(data.subspan(0, static_cast<std::size_t>(rec.offset))) != crc) {
            throw Bad{where + ": the data section's CRC is " +
                      std::to_string(crc32(data.subspan(0, static_cast<std::size_t>(rec.offset)))) +
                      ", the Data End says " + std::to_string(crc)};
          }
          ended = true;
          break;
        }
        case Opcode::kHeader:
        case Opcode::kFooter:
        case Opcode::kChunkIndex:
        case Opcode::kAttachmentIndex:
        case Opcode::kStatistics:
        case Opcode::kMetadataIndex:
        case Opcode::kSummaryOffset:
          throw Bad{where + ": not a record of the data section"};
        default: break;  // message indexes, attachments, metadata, records of later versions
      }
      at = static_cast<std::size_t>(rec.end());
    }
    if (ended && !r.complete_) {
      r.cut_ = offset_text(name, r.bytes_.size()) + ": the file is cut short after its Data End record, within its "
                                                    "summary: every message is read, the summary is lost";
    } else if (!ended && !r.complete_) {
      r.cut_ = offset_text(name, at) + ": the file is cut short: it ends after its last whole record, before the Data "
                                       "End and the Footer (a recording that was not closed)";
    } else if (!ended) {
      throw Bad{offset_text(name, at) + ": the data section ends without a Data End record"};
    }
  }

  // The messages of a decompressed chunk: all of them (`wanted` null), or
  // those at the offsets `wanted` lists; with log_time in [start, end] and on
  // `channels` (empty: all).
  static void read_chunk_records(Reader& r, const Record& chunk_rec, const Chunk& chunk, std::uint64_t start,
                                 std::uint64_t end, const std::vector<std::uint16_t>& channels,
                                 const std::vector<std::uint64_t>* wanted, const Reader::OnMessage& on_message) {
    const std::string in_chunk = offset_text(r.name_, chunk_rec.offset) + ": in the Chunk record, at ";
    auto one = [&](const Record& rec) {
      const std::string where = in_chunk + std::to_string(rec.offset) + " of its records: " + opcode_name(rec.op) +
                                " record";
      switch (static_cast<Opcode>(rec.op)) {
        case Opcode::kSchema: add_schema(r, parse_schema({rec.content, where}), where); break;
        case Opcode::kChannel: add_channel(r, parse_channel({rec.content, where}), where); break;
        case Opcode::kMessage: {
          MessageView m = parse_message(rec, where);
          check_channel(r, m, where);
          if (m.log_time < start || m.log_time > end) break;
          if (!channels.empty() && std::find(channels.begin(), channels.end(), m.channel_id) == channels.end()) break;
          m.offset = chunk_rec.offset;
          m.in_chunk = rec.offset;
          on_message(m);
          break;
        }
        default: throw Bad{where + ": not a record a chunk may hold"};
      }
    };
    Record rec;
    std::string why;
    if (wanted != nullptr) {
      for (const std::uint64_t offset : *wanted) {
        if (offset >= chunk.records.size() ||
            next_record(chunk.records, 0, static_cast<std::size_t>(offset), rec, why) != Next::kRecord ||
            rec.op != static_cast<std::uint8_t>(Opcode::kMessage)) {
          throw Bad{in_chunk + std::to_string(offset) + " of its records: a message index points there, but no "
                                                        "Message record begins there"};
        }
        one(rec);
      }
      return;
    }
    std::size_t at = 0;
    while (true) {
      const Next k = next_record(chunk.records, 0, at, rec, why);
      if (k == Next::kEnd) break;
      if (k == Next::kCut) throw Bad{in_chunk + std::to_string(at) + " of its records: " + why};
      one(rec);
      at = static_cast<std::size_t>(rec.end());
    }
  }

  static void read_indexed(Reader& r, std::uint64_t start, std::uint64_t end, const std::vector<std::uint16_t>& channels,
                           const Reader::OnMessage& on_message) {
    const std::string& name = r.name_;
    if (!r.has_summary_ || r.chunk_indexes_.empty()) {
      throw Bad{name + ": no chunk index to seek by (" +
                (r.complete_ ? std::string("the file has no summary with Chunk Index records")
                             : std::string("the file was cut short: read it from the start")) +
                ")"};
    }
    r.chunks_read_.clear();
    // (log_time, chunk offset, offset in the chunk) of every message wanted,
    // sorted, then read chunk by chunk in that order.
    struct Wanted {
      std::uint64_t time, chunk, offset;
      std::size_t index;  // in chunk_indexes_
      auto operator<=>(const Wanted&) const = default;
    };
    std::vector<Wanted> wanted;
    const std::span<const std::uint8_t> b = r.bytes_;
    for (std::size_t i = 0; i < r.chunk_indexes_.size(); ++i) {
      const ChunkIndex& c = r.chunk_indexes_[i];
      if (c.message_end_time < start || c.message_start_time > end) continue;
      const std::string where = offset_text(name, c.chunk_start_offset) + ": chunk's message index";
      if (c.message_index_offsets.empty()) {
        wanted.push_back({c.message_start_time, c.chunk_start_offset, UINT64_MAX, i});  // the whole chunk
        continue;
      }
      for (const auto& [channel, offset] : c.message_index_offsets) {
        if (!channels.empty() && std::find(channels.begin(), channels.end(), channel) == channels.end()) continue;
        Record rec;
        std::string why;
        if (offset >= r.data_limit_ ||
            next_record(b.subspan(0, static_cast<std::size_t>(r.data_limit_)), 0, static_cast<std::size_t>(offset), rec,
                        why) != Next::kRecord ||
            rec.op != static_cast<std::uint8_t>(Opcode::kMessageIndex)) {
          throw Bad{offset_text(name, offset) + ": the Chunk Index of the chunk at " +
                    std::to_string(c.chunk_start_offset) + " points to a Message Index of channel " +
                    std::to_string(channel) + " there, but there is none"};
        }
        In in{rec.content, offset_text(name, offset) + ": Message Index record"};
        const std::uint16_t id = in.u16("channel_id");
        if (id != channel) {
          throw Bad{offset_text(name, offset) + ": Message Index record of channel " + std::to_string(id) +
                    ", where the Chunk Index says channel " + std::to_string(channel)};
        }
        In entries = in.sized("records");
        while (entries.left() > 0) {
          const std::uint64_t time = entries.u64("log_time");
          const std::uint64_t at = entries.u64("offset");
          if (time >= start && time <= end) wanted.push_back({time, c.chunk_start_offset, at, i});
        }
      }
    }
    std::sort(wanted.begin(), wanted.end());
    std::map<std::size_t, Chunk> chunks;  // decompressed, by index
    auto chunk_of = [&](std::size_t i) -> std::pair<Record, const Chunk*> {
      const ChunkIndex& c = r.chunk_indexes_[i];
      Record rec;
      std::string why;
      if (next_record(b.subspan(0, static_cast<std::size_t>(c.chunk_start_offset + c.chunk_length)), 0,
                      static_cast<std::size_t>(c.chunk_start_offset), rec, why) != Next::kRecord ||
          rec.op != static_cast<std::uint8_t>(Opcode::kChunk) || rec.end() != c.chunk_start_offset + c.chunk_length) {
        throw Bad{offset_text(name, c.chunk_start_offset) + ": a Chunk Index points to a chunk of " +
                  std::to_string(c.chunk_length) + " bytes there, but there is none"};
      }
      auto it = chunks.find(i);
      if (it == chunks.end()) {
        it = chunks.emplace(i, read_chunk(rec, name)).first;
        r.chunks_read_.push_back(c.chunk_start_offset);
      }
      return {rec, &it->second};
    };
    for (const Wanted& w : wanted) {
      const auto [rec, chunk] = chunk_of(w.index);
      if (w.offset == UINT64_MAX) {
        read_chunk_records(r, rec, *chunk, start, end, channels, nullptr, on_message);
      } else {
        const std::vector<std::uint64_t> one{w.offset};
        read_chunk_records(r, rec, *chunk, start, end, channels, &one, on_message);
      }
    }
  }
};

Expected<Reader> Reader::from_bytes(std::vector<std::uint8_t> bytes, std::string name) {
  Reader r;
  r.bytes_ = std::move(bytes);
  r.name_ = std::move(name);
  try {
    ReaderAccess::open(r);
  } catch (const Bad& bad) {
    return Error{bad.message};
  }
  return r;
}

Expected<Reader> Reader::open(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file.string() + ": cannot read (" + errno_text() + ")"};
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Error{file.string() + ": read error (" + errno_text() + ")"};
  return from_bytes(std::move(bytes), file.string());
}

Expected<Ok> Reader::read_all(const OnMessage& on_message) {
  try {
    ReaderAccess::read_all(*this, on_message);
  } catch (const Bad& bad) {
    return Error{bad.message};
  }
  return Ok{};
}

Expected<Ok> Reader::read_indexed(std::uint64_t start, std::uint64_t end, const std::vector<std::uint16_t>& channels,
                                  const OnMessage& on_message) {
  try {
    ReaderAccess::read_indexed(*this, start, end, channels, on_message);
  } catch (const Bad& bad) {
    return Error{bad.message};
  }
  return Ok{};
}

}  // namespace sg::io::mcap
