// ROS 2 services over plain DDS, as rmw_cyclonedds makes them (docs/DDS.md
// "Conditions and watches"), for sgd's check and watch services and their
// clients (sg watch). What rmw_cyclonedds does (rmw_cyclonedds_cpp 3.2.0,
// src/rmw_node.cpp, serdata.hpp, Serialization.cpp):
//   - service /a/b is the request topic rq/a/bRequest and the reply topic
//     rr/a/bReply, of types pkg::srv::dds_::Name_Request_ and
//     Name_Response_, keyless, XCDR1, QoS rmw_qos_profile_services_default
//     (reliable, volatile, keep-last 10);
//   - every request and every reply starts with cdds_request_header_t
//     {uint64 guid; int64 seq} before the message's own fields: a client
//     writes guid = its request writer's instance handle and seq = a
//     process-wide counter (1, 2, ...); the service copies both into the
//     reply; a client takes only the replies whose guid is its own, and
//     matches them to its requests by seq. In sg's types (generated from the
//     .srv files, idl/msg_to_dds_idl.py) the header is the members
//     rmw_client_guid_ and rmw_sequence_number_;
//   - a client's request writer and reply reader carry the same USER_DATA
//     "clientid=<id>;" (the participant's GUID prefix and a counter); before
//     replying the service waits (rmw: up to 100 ms) until its reply writer
//     has matched a reader with the requester's clientid, so that the reply
//     is not written before the client can receive it.
#pragma once

#include <dds/dds.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "sg/dds/dds_edge.hpp"

namespace sg::dds {

// cdds_request_header_t.
struct RequestHeader {
  std::uint64_t client_guid = 0;
  std::int64_t sequence_number = 0;
};

template <typename Sample>
RequestHeader header_of(const Sample& s) noexcept {
  return {s.rmw_client_guid_, s.rmw_sequence_number_};
}
// The reply to a request carries the request's header, unchanged.
template <typename Sample>
void set_header(Sample& s, const RequestHeader& h) noexcept {
  s.rmw_client_guid_ = h.client_guid;
  s.rmw_sequence_number_ = h.sequence_number;
}

// rmw's csid_to_string(): the 16 bytes in hex, the first two wide, the
// others as they are, parted by '.' ("01.f.0.0.a...").
std::string client_id_text(const std::array<std::uint8_t, 16>& id);
// "clientid=<id>;" for a client of `participant`: its GUID prefix (12
// bytes) and `counter`, big-endian (rmw get_unique_csid()).
std::string client_user_data(dds_entity_t participant, std::uint32_t counter);
// The value of `key` in USER_DATA of the form "k1=v1;k2=v2;" (rmw
// get_user_data_key()); nullopt when absent.
std::optional<std::string> user_data_value(std::string_view user_data, std::string_view key);

// Whether the client whose request writer is `request_writer` (the
// sample's publication handle) can take a reply from `reply_writer`: kYes
// when the reply writer has matched a reader with the request writer's
// clientid (or the request writer has none: an old client, assumed ready);
// kMaybe while it has not (yet); kGone when the request writer is gone.
enum class ClientPresence { kYes, kMaybe, kGone };
ClientPresence client_presence(dds_entity_t request_reader, dds_entity_t reply_writer,
                               dds_instance_handle_t request_writer);

// A FIFO of at most `capacity` items: push() refuses (false) and counts
// what does not fit. sgd's requests wait in one between the DDS reader and
// the evaluation, so that a flood is refused and counted, never unbounded.
template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {}
  bool push(T item) {
    if (items_.size() >= capacity_) {
      ++refused_;
      return false;
    }
    items_.push_back(std::move(item));
    return true;
  }
  std::optional<T> pop() {
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    return item;
  }
  [[nodiscard]] std::size_t size() const noexcept { return items_.size(); }
  [[nodiscard]] bool empty() const noexcept { return items_.empty(); }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::uint64_t refused() const noexcept { return refused_; }

 private:
  std::size_t capacity_;
  std::deque<T> items_;
  std::uint64_t refused_ = 0;
};

// A client of one service of the cell, as rmw_cyclonedds makes one: a
// request writer and a reply reader with the same clientid.
class ServiceClient {
 public:
  // `request`, `reply`: the service's two topics (kCheckRequest and
  // kCheckReply, or kWatchRequest and kWatchReply).
  static Expected<ServiceClient> create(const Participant& p, Topic request, Topic reply);
  ServiceClient(ServiceClient&& other) noexcept;
  ServiceClient& operator=(ServiceClient&&) = delete;
  ServiceClient(const ServiceClient&) = delete;
  ~ServiceClient();

  // Whether a service is there: the request writer matched a reader and the
  // reply reader a writer (rmw_service_server_is_available). Waits up to
  // `timeout`.
  [[nodiscard]] bool wait_for_service(std::chrono::milliseconds timeout) const;
  // Sets the request's header (this client's guid, the next sequence
  // number) and writes it; the sequence number, or an error.
  template <typename Request>
  Expected<std::int64_t> send(Request& request) {
    const RequestHeader h{guid_, ++sequence_};
    set_header(request, h);
    if (const dds_return_t rc = dds_write(writer_, &request); rc < 0) {
      return Error{std::string("cannot write a request: ") + dds_strretcode(rc)};
    }
    return h.sequence_number;
  }
  // Waits up to `timeout` for the reply to request `sequence_number` and
  // calls `fn` on it; false at the timeout. Replies to other clients, and
  // to this client's other requests, are dropped.
  template <typename Reply>
  bool take_reply(std::int64_t sequence_number, std::chrono::milliseconds timeout,
                  const std::function<void(const Reply&)>& fn) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    bool got = false;
    while (!got) {
      take_each<Reply>(reader_, [&](const Reply& r) {
        const RequestHeader h = header_of(r);
        if (got || h.client_guid != guid_ || h.sequence_number != sequence_number) return;
        got = true;
        fn(r);
      });
      if (got) break;
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return false;
      dds_waitset_wait(waitset_, nullptr, 0,
                       std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count());
    }
    return true;
  }
  [[nodiscard]] std::uint64_t guid() const noexcept { return guid_; }

 private:
  ServiceClient() = default;
  dds_entity_t writer_ = 0, reader_ = 0, waitset_ = 0, condition_ = 0;
  std::uint64_t guid_ = 0;
  std::int64_t sequence_ = 0;
};

}  // namespace sg::dds
