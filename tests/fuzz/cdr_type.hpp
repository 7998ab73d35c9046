// The CDR form of rt/sg/<cell>/poses samples outside a DDS participant: the same
// Cyclone marshalling (dds_stream_*) a reader runs on every sample it
// receives, driven by the IDL's generated descriptor. For the fuzz target of
// the DDS input path and for writing its seed corpus. Not product code.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "sg_msgs.h"

namespace sg::fuzz {

// A sertype for PoseArray_ as Cyclone builds one for a topic: the ops of the
// generated descriptor, no memcpy optimisation (every field is read).
class PoseArrayCdr {
 public:
  PoseArrayCdr() {
    const dds_topic_descriptor_t& d = sg_msgs_msg_dds__PoseArray__desc;
    std::memset(&type_, 0, sizeof type_);
    type_.encoding_format = 0;  // plain CDR (final/appendable types alike here)
    type_.write_encoding_version = 1;
    type_.type.size = d.m_size;
    type_.type.align = d.m_align;
    type_.type.flagset = d.m_flagset;
    keys_.resize(d.m_nkeys);
    for (std::uint32_t i = 0; i < d.m_nkeys; ++i) keys_[i] = {d.m_keys[i].m_offset, d.m_keys[i].m_idx};
    type_.type.keys = {d.m_nkeys, keys_.data()};
    const std::uint32_t nops = dds_stream_countops(d.m_ops, d.m_nkeys, d.m_keys);
    ops_.assign(d.m_ops, d.m_ops + nops);
    type_.type.ops = {nops, ops_.data()};
  }
  PoseArrayCdr(const PoseArrayCdr&) = delete;
  PoseArrayCdr& operator=(const PoseArrayCdr&) = delete;

  // Serialises a sample (native byte order, XCDR `version`).
  std::vector<std::uint8_t> write(const sg_msgs_msg_dds__PoseArray_& sample, std::uint32_t version) const {
    dds_ostream_t os;
    dds_ostream_init(&os, 0, version);
    const bool ok = dds_stream_write_sample(&os, &sample, &type_);
    std::vector<std::uint8_t> out;
    if (ok) out.assign(os.m_buffer, os.m_buffer + os.m_index);
    dds_ostream_fini(&os);
    return out;
  }

  // What a reader does with received bytes: validate and byte-swap them in
  // place (dds_stream_normalize), and only then read them into a sample.
  // False if Cyclone refuses the bytes. `sample` must be zeroed; free it
  // with free_sample() whatever the result.
  bool read(std::vector<std::uint8_t>& bytes, bool bswap, std::uint32_t version,
            sg_msgs_msg_dds__PoseArray_& sample) const {
    std::uint32_t actual = 0;
    // Cyclone takes no sample without a payload (its data pointers are
    // declared non-null): an empty one never reaches normalize.
    if (bytes.empty() || bytes.size() > UINT32_MAX) return false;
    if (!dds_stream_normalize(bytes.data(), static_cast<std::uint32_t>(bytes.size()), bswap, version, &type_, false,
                              &actual)) {
      return false;
    }
    dds_istream_t is;
    dds_istream_init(&is, actual, bytes.data(), version);
    dds_stream_read_sample(&is, &sample, &type_);
    dds_istream_fini(&is);
    return true;
  }

  static void free_sample(sg_msgs_msg_dds__PoseArray_& sample) {
    dds_sample_free(&sample, &sg_msgs_msg_dds__PoseArray__desc, DDS_FREE_CONTENTS);
  }

 private:
  ddsi_sertype_default type_{};
  std::vector<ddsi_sertype_default_desc_key_t> keys_;
  std::vector<std::uint32_t> ops_;
};

}  // namespace sg::fuzz
