// A DDS participant whose topics, readers and writers are made the way a
// ROS 2 node on rmw_cyclonedds makes its own, for the tests of sg's ROS 2 wire
// compatibility (no ROS 2 distribution installs here). It uses only Cyclone's
// C API and the types idlc generated from sg's .msg files, never sg's DDS
// layer (sg/dds/dds_edge.hpp), so that it checks that layer instead of
// sharing its choices.
//
// What it mirrors (ros2/rmw_cyclonedds, rmw_cyclonedds_cpp/src, 3.2.0):
// - serdata.cpp create_sertype(): rmw makes its own sertype, keyless
//   (DDSI_SERTYPE_FLAG_TOPICKIND_NO_KEY), named by create_type_name() as
//   "<pkg>::msg::dds_::<Name>_", allowed_data_representation XCDR1 only, and
//   with no XTypes type information (its sertype ops have no type_id,
//   type_map or type_info). Here: a copy of idlc's topic descriptor with
//   m_nkeys 0, DDS_TOPIC_XTYPES_METADATA cleared and no type information or
//   mapping, the same type name, and the data representation restricted to
//   XCDR1 (DDS_TOPIC_RESTRICT_DATA_REPRESENTATION), so Cyclone serialises
//   with idlc's ops but announces the topic as rmw does.
// - rmw_node.cpp create_topic(): dds_create_topic_sertype() with no QoS and
//   no SEDP type description; make_fqtopic(): ROS topic "/a/b" is DDS topic
//   "rt/a/b".
// - rmw_node.cpp create_readwrite_qos(): the ROS 2 QoS profile mapped to DDS
//   (see QosProfile below); one participant per context with one publisher
//   and one subscriber that every writer and reader goes under
//   (rmw_context_impl_s::init: ppant, dds_pub, dds_sub).
// - rmw_node.cpp rmw_take_ser_int(): dds_takecdr, then ddsi_serdata_size and
//   ddsi_serdata_to_ser give the serialised message (with its 4-byte
//   encapsulation header), as rclcpp's take_serialized gets it.
// - rmw_node.cpp rmw_publish_serialized_message(): a serdata holding the raw
//   bytes (serdata.cpp serdata_rmw) written with dds_forwardcdr; here one of
//   a raw-bytes carrier type, written with dds_writecdr, which Cyclone turns
//   into the writer's own type through its from_ser_iov (and so refuses
//   bytes its CDR reader cannot read).
// Not mirrored: the type hash rmw puts in USER_DATA ("typehash=RIHS01_...;",
// read by ROS 2 tools only, not by DDS matching), the participant's
// "enclave=" user data, and rmw's own (de)serialiser of C/C++ message
// structs: Cyclone's idlc ops stand in for it.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace sg::test::ros2 {

// The ROS 2 QoS profile fields that rmw_cyclonedds maps (create_readwrite_qos):
// keep-last N (N = depth) or keep-all; RELIABLE with max blocking time
// infinite or BEST_EFFORT; VOLATILE or TRANSIENT_LOCAL (with a durability
// service history equal to the history); liveliness AUTOMATIC with an
// infinite lease; autodispose off; deadline and lifespan unset.
struct QosProfile {
  bool keep_all = false;
  std::int32_t depth = 10;
  bool reliable = true;
  bool transient_local = false;
  // USER_DATA: rmw puts "clientid=<id>;" on a service client's request
  // writer and reply reader (rmw_node.cpp rmw_init_cs, create_readwrite_qos).
  std::string user_data;

  // rmw_qos_profile_default (rmw/qos_profiles.h): keep-last 10, reliable, volatile.
  static QosProfile ros_default() { return {}; }
  // What a ROS 2 user asks for to get the last sample of a latched topic
  // (rclcpp::QoS(1).reliable().transient_local()).
  static QosProfile latched(std::int32_t depth = 1) { return {false, depth, true, true, {}}; }
  // rmw_qos_profile_services_default: keep-last 10, reliable, volatile.
  static QosProfile services_default(std::string user_data) { return {false, 10, true, false, std::move(user_data)}; }
};

class RmwStyleEndpoint {
 public:
  // A participant on domain 0 of the Cyclone XML config `dds_config` (as rmw
  // creates its domain from CYCLONEDDS_URI; if this process has domain 0
  // already, on that one, the config unread). Throws std::runtime_error.
  explicit RmwStyleEndpoint(const std::filesystem::path& dds_config);
  ~RmwStyleEndpoint();
  RmwStyleEndpoint(const RmwStyleEndpoint&) = delete;
  RmwStyleEndpoint& operator=(const RmwStyleEndpoint&) = delete;

  [[nodiscard]] dds_entity_t participant() const noexcept { return participant_; }

  // The DDS topic of ROS 2 topic `ros_topic` ("/sg/cell/poses" -> "rt/sg/cell/poses")
  // for the type idlc generated as `idlc_descriptor`, made as rmw makes it.
  dds_entity_t topic(const std::string& ros_topic, const dds_topic_descriptor_t& idlc_descriptor);
  // The two topics of ROS 2 service `ros_service` ("/sg/cell/check"), as
  // rmw_init_cs() names them: "rq" + service + "Request" of the request
  // type and "rr" + service + "Reply" of the response type. The types
  // idlc made from sg's .srv begin with rmw's request header (guid, seq),
  // which rmw's own service sertype (is_request_header) writes and reads
  // before the message's fields.
  std::pair<dds_entity_t, dds_entity_t> service_topics(const std::string& ros_service,
                                                       const dds_topic_descriptor_t& request,
                                                       const dds_topic_descriptor_t& response);
  // A client id as rmw's get_unique_csid() makes one (the participant's
  // GUID prefix, then a counter of the context, big-endian), in USER_DATA
  // form: "clientid=" + csid_to_string() + ";".
  std::string client_user_data();
  dds_entity_t writer(dds_entity_t topic, const QosProfile& profile);
  dds_entity_t reader(dds_entity_t topic, const QosProfile& profile);

  // The QoS of a reader or writer made from `profile` (caller deletes it).
  static dds_qos_t* qos_of(const QosProfile& profile);
  // The copy of `idlc_descriptor` that topic() registers: what a test may
  // inspect (flags, keys, type information).
  const dds_topic_descriptor_t& descriptor_of(dds_entity_t topic) const;

  // Every valid sample `reader` holds, each as its serialised bytes: the
  // 4-byte encapsulation header (CDR_LE is 00 01 00 00), then the CDR.
  static std::vector<std::vector<std::uint8_t>> take_serialized(dds_entity_t reader);
  // Writes one serialised message (header included). Throws
  // std::runtime_error if Cyclone refuses it (e.g. bytes its CDR reader of
  // the writer's type cannot read).
  static void write_serialized(dds_entity_t writer, std::span<const std::uint8_t> bytes);

 private:
  struct Topic {
    dds_entity_t handle;
    std::unique_ptr<dds_topic_descriptor_t> descriptor;
  };
  dds_entity_t make_topic(const std::string& dds_name, const dds_topic_descriptor_t& idlc_descriptor);
  std::uint32_t client_service_id_ = 0;
  dds_entity_t domain_ = 0;  // 0: not ours
  dds_entity_t participant_ = 0;
  dds_entity_t publisher_ = 0;
  dds_entity_t subscriber_ = 0;
  std::deque<Topic> topics_;  // the descriptors live as long as the participant
};

// Matched-endpoint counts: how many remote readers a writer has matched, and
// remote writers a reader has (DDS's publication/subscription matched status).
std::int32_t matched_readers(dds_entity_t writer);
std::int32_t matched_writers(dds_entity_t reader);

// The data representations in an entity's QoS (empty if none is set).
std::vector<dds_data_representation_id_t> data_representations(dds_entity_t entity);

}  // namespace sg::test::ros2
