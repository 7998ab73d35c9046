#include "rmw_style_endpoint.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <cstring>
#include <iomanip>
#include <sstream>
#include <new>
#include <stdexcept>

namespace sg::test::ros2 {
namespace {

[[noreturn]] void fail(const std::string& what, dds_return_t rc) {
  throw std::runtime_error(what + ": " + dds_strretcode(rc));
}

// --- A carrier for raw bytes, to hand serialised messages to dds_writecdr.
//
// rmw_cyclonedds's serdata (serdata.cpp, serdata_rmw) is nothing but the
// serialised message; rmw_publish_serialized_message() fills one with the
// user's bytes and writes it. Cyclone 0.10 has no public way to get the
// sertype a descriptor-made topic uses, so the bytes travel in a serdata of
// this carrier type; dds_writecdr converts a serdata of another type into
// the writer's (ddsi_serdata_ref_as_type: our to_ser_ref, then the writer
// type's from_ser_iov, which checks the CDR against idlc's ops and keeps the
// bytes as they are). Only those conversion hooks are ever called.
struct RawSerdata {
  ddsi_serdata c;  // first: Cyclone sees a RawSerdata* as a ddsi_serdata*
  std::vector<std::uint8_t> bytes;
};

RawSerdata* raw_of(const ddsi_serdata* d) {
  return reinterpret_cast<RawSerdata*>(const_cast<ddsi_serdata*>(d));
}

uint32_t raw_size(const ddsi_serdata* d) { return static_cast<uint32_t>(raw_of(d)->bytes.size()); }
void raw_free(ddsi_serdata* d) { delete raw_of(d); }
bool raw_eqkey(const ddsi_serdata*, const ddsi_serdata*) { return true; }  // keyless
void raw_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  std::memcpy(buf, raw_of(d)->bytes.data() + off, sz);
}
ddsi_serdata* raw_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = raw_of(d)->bytes.data() + off;
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}
void raw_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }
size_t raw_print(const ddsi_sertype*, const ddsi_serdata*, char* buf, size_t size) {
  if (size > 0) buf[0] = '\0';
  return 0;
}
void raw_get_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) { std::memset(buf, 0, sizeof(*buf)); }

const ddsi_serdata_ops kRawSerdataOps = [] {
  ddsi_serdata_ops ops{};
  ops.eqkey = raw_eqkey;
  ops.get_size = raw_size;
  ops.to_ser = raw_to_ser;
  ops.to_ser_ref = raw_to_ser_ref;
  ops.to_ser_unref = raw_to_ser_unref;
  ops.free = raw_free;
  ops.print = raw_print;
  ops.get_keyhash = raw_get_keyhash;
  return ops;
}();

void raw_type_free(ddsi_sertype*) {}  // the carrier type lives as long as the process
void raw_zero_samples(const ddsi_sertype*, void*, size_t) {}
void raw_realloc_samples(void** ptrs, const ddsi_sertype*, void*, size_t, size_t count) {
  for (size_t i = 0; i < count; ++i) ptrs[i] = nullptr;
}
void raw_free_samples(const ddsi_sertype*, void**, size_t, dds_free_op_t) {}
bool raw_type_equal(const ddsi_sertype* a, const ddsi_sertype* b) { return a == b; }
uint32_t raw_type_hash(const ddsi_sertype*) { return 0; }

const ddsi_sertype_ops kRawSertypeOps = [] {
  ddsi_sertype_ops ops{};
  ops.version = ddsi_sertype_v0;
  ops.free = raw_type_free;
  ops.zero_samples = raw_zero_samples;
  ops.realloc_samples = raw_realloc_samples;
  ops.free_samples = raw_free_samples;
  ops.equal = raw_type_equal;
  ops.hash = raw_type_hash;
  return ops;
}();

const ddsi_sertype* raw_type() {
  static ddsi_sertype* const type = [] {
    auto* t = new ddsi_sertype{};
    ddsi_sertype_init_flags(t, "sg_test::raw_cdr", &kRawSertypeOps, &kRawSerdataOps,
                            DDSI_SERTYPE_FLAG_TOPICKIND_NO_KEY);
    return t;
  }();
  return type;
}

}  // namespace

RmwStyleEndpoint::RmwStyleEndpoint(const std::filesystem::path& dds_config) {
  const std::string uri = "file://" + std::filesystem::absolute(dds_config).string();
  domain_ = dds_create_domain(0, uri.c_str());
  // Another endpoint of this process made domain 0 already: a second
  // participant on it (as a second ROS 2 context of the process would be).
  if (domain_ == DDS_RETCODE_PRECONDITION_NOT_MET) domain_ = 0;
  if (domain_ < 0) fail("cannot create DDS domain 0 from " + dds_config.string(), domain_);
  participant_ = dds_create_participant(0, nullptr, nullptr);
  if (participant_ < 0) {
    if (domain_ > 0) dds_delete(domain_);
    fail("cannot create a participant", participant_);
  }
  publisher_ = dds_create_publisher(participant_, nullptr, nullptr);
  subscriber_ = dds_create_subscriber(participant_, nullptr, nullptr);
  if (publisher_ < 0 || subscriber_ < 0) {
    dds_delete(participant_);
    if (domain_ > 0) dds_delete(domain_);
    fail("cannot create a publisher or subscriber", publisher_ < 0 ? publisher_ : subscriber_);
  }
}

RmwStyleEndpoint::~RmwStyleEndpoint() {
  dds_delete(participant_);  // and with it every topic, reader and writer
  if (domain_ > 0) dds_delete(domain_);
}

dds_entity_t RmwStyleEndpoint::topic(const std::string& ros_topic, const dds_topic_descriptor_t& idl) {
  if (ros_topic.empty() || ros_topic[0] != '/') throw std::runtime_error("a ROS 2 topic name starts with '/': " + ros_topic);
  return make_topic("rt" + ros_topic, idl);  // make_fqtopic(ROS_TOPIC_PREFIX, ...)
}

std::pair<dds_entity_t, dds_entity_t> RmwStyleEndpoint::service_topics(const std::string& ros_service,
                                                                       const dds_topic_descriptor_t& request,
                                                                       const dds_topic_descriptor_t& response) {
  if (ros_service.empty() || ros_service[0] != '/') {
    throw std::runtime_error("a ROS 2 service name starts with '/': " + ros_service);
  }
  // make_fqtopic(ROS_SERVICE_REQUESTER_PREFIX, name, "Request"), (ROS_SERVICE_RESPONSE_PREFIX, name, "Reply")
  return {make_topic("rq" + ros_service + "Request", request), make_topic("rr" + ros_service + "Reply", response)};
}

std::string RmwStyleEndpoint::client_user_data() {
  dds_guid_t guid{};
  dds_get_guid(participant_, &guid);
  std::uint8_t id[16];
  std::memcpy(id, guid.v, 12);
  const std::uint32_t x = ++client_service_id_;
  for (std::size_t i = 0, shift = 24; i < 4; i++, shift -= 8) id[12 + i] = static_cast<std::uint8_t>(x >> shift);
  std::ostringstream os;  // csid_to_string()
  os << std::hex;
  os << std::setw(2) << static_cast<int>(id[0]);
  for (std::size_t i = 1; i < sizeof(id); i++) os << "." << static_cast<int>(id[i]);
  return "clientid=" + os.str() + ";";
}

dds_entity_t RmwStyleEndpoint::make_topic(const std::string& dds_name, const dds_topic_descriptor_t& idl) {
  if (idl.m_nkeys != 0) throw std::runtime_error(std::string(idl.m_typename) + " has keys: not a ROS 2 message type");
  // rmw's sertype: keyless, XCDR1 only, no type information, same name.
  auto copy = std::unique_ptr<dds_topic_descriptor_t>(new dds_topic_descriptor_t{
      idl.m_size,
      idl.m_align,
      (idl.m_flagset & ~(DDS_TOPIC_XTYPES_METADATA | DDS_TOPIC_FIXED_KEY | DDS_TOPIC_FIXED_KEY_XCDR2)) |
          DDS_TOPIC_RESTRICT_DATA_REPRESENTATION,
      0,        // m_nkeys
      idl.m_typename,
      nullptr,  // m_keys
      idl.m_nops,
      idl.m_ops,
      nullptr,  // m_meta: no XML type description in SEDP (rmw sends none)
      {nullptr, 0},  // type_information
      {nullptr, 0},  // type_mapping
      DDS_DATA_REPRESENTATION_FLAG_XCDR1,
  });
  const dds_entity_t t = dds_create_topic(participant_, copy.get(), dds_name.c_str(), nullptr, nullptr);
  if (t < 0) fail("cannot create topic " + dds_name + " of type " + idl.m_typename, t);
  topics_.push_back({t, std::move(copy)});
  return t;
}

const dds_topic_descriptor_t& RmwStyleEndpoint::descriptor_of(dds_entity_t topic) const {
  for (const Topic& t : topics_) {
    if (t.handle == topic) return *t.descriptor;
  }
  throw std::runtime_error("not a topic of this endpoint");
}

dds_qos_t* RmwStyleEndpoint::qos_of(const QosProfile& p) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_writer_data_lifecycle(q, false);  // rmw: "disable autodispose"
  if (p.keep_all) {
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, p.depth);
  }
  if (p.reliable) {
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  } else {
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  if (p.transient_local) {
    // rmw: the durability service keeps what the history keeps.
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_durability_service(q, DDS_SECS(0), p.keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
                                p.keep_all ? DDS_LENGTH_UNLIMITED : p.depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  }
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  if (!p.user_data.empty()) dds_qset_userdata(q, p.user_data.data(), p.user_data.size());
  return q;
}

dds_entity_t RmwStyleEndpoint::writer(dds_entity_t topic, const QosProfile& profile) {
  dds_qos_t* q = qos_of(profile);
  const dds_entity_t w = dds_create_writer(publisher_, topic, q, nullptr);
  dds_delete_qos(q);
  if (w < 0) fail("cannot create a writer", w);
  return w;
}

dds_entity_t RmwStyleEndpoint::reader(dds_entity_t topic, const QosProfile& profile) {
  dds_qos_t* q = qos_of(profile);
  const dds_entity_t r = dds_create_reader(subscriber_, topic, q, nullptr);
  dds_delete_qos(q);
  if (r < 0) fail("cannot create a reader", r);
  return r;
}

std::vector<std::vector<std::uint8_t>> RmwStyleEndpoint::take_serialized(dds_entity_t reader) {
  std::vector<std::vector<std::uint8_t>> out;
  ddsi_serdata* d = nullptr;
  dds_sample_info_t info;
  while (dds_takecdr(reader, &d, 1, &info, DDS_ANY_STATE) == 1) {
    if (info.valid_data) {
      std::vector<std::uint8_t> bytes(ddsi_serdata_size(d));
      ddsi_serdata_to_ser(d, 0, bytes.size(), bytes.data());
      out.push_back(std::move(bytes));
    }
    ddsi_serdata_unref(d);
  }
  return out;
}

void RmwStyleEndpoint::write_serialized(dds_entity_t writer, std::span<const std::uint8_t> bytes) {
  auto* d = new RawSerdata{};
  ddsi_serdata_init(&d->c, raw_type(), SDK_DATA);
  d->bytes.assign(bytes.begin(), bytes.end());
  // As serdata_rmw's resize() does: the CDR stream padded to a multiple of 4.
  d->bytes.resize((d->bytes.size() + 3) / 4 * 4, 0);
  const dds_return_t rc = dds_writecdr(writer, &d->c);  // takes our reference in all cases
  if (rc < 0) fail("dds_writecdr refused " + std::to_string(bytes.size()) + " bytes", rc);
}

std::int32_t matched_readers(dds_entity_t writer) {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(writer, &st) != DDS_RETCODE_OK) return -1;
  return static_cast<std::int32_t>(st.current_count);
}

std::int32_t matched_writers(dds_entity_t reader) {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(reader, &st) != DDS_RETCODE_OK) return -1;
  return static_cast<std::int32_t>(st.current_count);
}

std::vector<dds_data_representation_id_t> data_representations(dds_entity_t entity) {
  dds_qos_t* q = dds_create_qos();
  std::vector<dds_data_representation_id_t> out;
  uint32_t n = 0;
  dds_data_representation_id_t* ids = nullptr;
  if (dds_get_qos(entity, q) == DDS_RETCODE_OK && dds_qget_data_representation(q, &n, &ids)) {
    out.assign(ids, ids + n);
    dds_free(ids);
  }
  dds_delete_qos(q);
  return out;
}

}  // namespace sg::test::ros2
