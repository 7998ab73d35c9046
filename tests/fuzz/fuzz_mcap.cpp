// libFuzzer target: the MCAP reader (sg/io/mcap.hpp) on any bytes, and the
// poses it hands on decoded as sg eval and sg replay decode them
// (dds::pose_frame_from_cdr, Cyclone's CDR reader). Properties beyond "no
// crash, no undefined behaviour": reading twice gives the same messages; a
// message's data lies within what the reader holds (ASan sees any read
// past it); a file that opens and reads whole through its indexes gives no
// message outside the range asked for.

#include <cstdint>
#include <cstdlib>
#include <vector>

#include "sg/dds/recording.hpp"
#include "sg/io/mcap.hpp"

namespace {
void check(bool ok) {
  if (!ok) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sg::Expected<sg::io::mcap::Reader> reader =
      sg::io::mcap::Reader::from_bytes(std::vector<std::uint8_t>(data, data + size), "fuzz.mcap");
  if (!reader) return 0;
  std::uint64_t first = 0, sum = 0;
  const sg::Expected<sg::Ok> ok = reader->read_all([&](const sg::io::mcap::MessageView& m) {
    ++first;
    for (const std::uint8_t b : m.data) sum += b;
    (void)sg::dds::pose_frame_from_cdr(m.data);
  });
  if (ok) {
    std::uint64_t second = 0, sum2 = 0;
    check(reader->read_all([&](const sg::io::mcap::MessageView& m) {
      ++second;
      for (const std::uint8_t b : m.data) sum2 += b;
    }).has_value());
    check(second == first && sum2 == sum);
  }
  if (reader->has_summary()) {
    const std::uint64_t start = 1000, end = 5000;
    (void)reader->read_indexed(start, end, {}, [&](const sg::io::mcap::MessageView& m) {
      check(m.log_time >= start && m.log_time <= end);
    });
  }
  return 0;
}
