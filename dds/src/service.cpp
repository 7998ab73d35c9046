#include "sg/dds/service.hpp"

#include <algorithm>
#include <array>
#include <thread>
#include <vector>

namespace sg::dds {

std::string client_id_text(const std::array<std::uint8_t, 16>& id) {
  static constexpr const char* kHex = "0123456789abcdef";
  auto hex = [](std::string& out, std::uint8_t b, bool wide) {
    if (wide || b >= 16) out += kHex[b >> 4];
    out += kHex[b & 0xF];
  };
  std::string out;
  // std::setw(2) pads with spaces, as rmw's ostringstream does.
  if (id[0] < 16) out += ' ';
  hex(out, id[0], false);
  for (std::size_t i = 1; i < id.size(); ++i) {
    out += '.';
    hex(out, id[i], false);
  }
  return out;
}

std::string client_user_data(dds_entity_t participant, std::uint32_t counter) {
  dds_guid_t guid{};
  dds_get_guid(participant, &guid);
  std::array<std::uint8_t, 16> id{};
  for (std::size_t i = 0; i < 12; ++i) id[i] = guid.v[i];
  for (std::size_t i = 0; i < 4; ++i) id[12 + i] = static_cast<std::uint8_t>(counter >> (24 - 8 * i));
  return "clientid=" + client_id_text(id) + ";";
}

std::optional<std::string> user_data_value(std::string_view data, std::string_view key) {
  std::size_t from = 0;
  while (from < data.size()) {
    std::size_t end = data.find(';', from);
    if (end == std::string_view::npos) break;  // rmw takes only pairs closed by ';'
    const std::string_view pair = data.substr(from, end - from);
    const std::size_t eq = pair.find('=');
    if (eq != std::string_view::npos && pair.substr(0, eq) == key) return std::string(pair.substr(eq + 1));
    from = end + 1;
  }
  return std::nullopt;
}

namespace {

std::optional<std::string> user_data_of(const dds_qos_t* qos) {
  void* value = nullptr;
  size_t size = 0;
  if (qos == nullptr || !dds_qget_userdata(qos, &value, &size) || value == nullptr) return std::nullopt;
  std::string out(static_cast<const char*>(value), size);
  dds_free(value);
  return out;
}

std::optional<std::string> client_id_of(const dds_builtintopic_endpoint_t* ep) {
  if (ep == nullptr) return std::nullopt;
  const std::optional<std::string> data = user_data_of(ep->qos);
  return data ? user_data_value(*data, "clientid") : std::nullopt;
}

}  // namespace

ClientPresence client_presence(dds_entity_t request_reader, dds_entity_t reply_writer,
                               dds_instance_handle_t request_writer) {
  dds_builtintopic_endpoint_t* writer = dds_get_matched_publication_data(request_reader, request_writer);
  if (writer == nullptr) return ClientPresence::kGone;
  const std::optional<std::string> id = client_id_of(writer);
  dds_builtintopic_free_endpoint(writer);
  if (!id) return ClientPresence::kYes;
  std::vector<dds_instance_handle_t> readers(64);
  dds_return_t n = dds_get_matched_subscriptions(reply_writer, readers.data(), readers.size());
  if (n > static_cast<dds_return_t>(readers.size())) {
    readers.resize(static_cast<std::size_t>(n));
    n = dds_get_matched_subscriptions(reply_writer, readers.data(), readers.size());
  }
  for (dds_return_t i = 0; i < std::min<dds_return_t>(n, static_cast<dds_return_t>(readers.size())); ++i) {
    dds_builtintopic_endpoint_t* r = dds_get_matched_subscription_data(reply_writer, readers[static_cast<std::size_t>(i)]);
    const bool same = client_id_of(r) == id;
    if (r != nullptr) dds_builtintopic_free_endpoint(r);
    if (same) return ClientPresence::kYes;
  }
  return ClientPresence::kMaybe;
}

Expected<ServiceClient> ServiceClient::create(const Participant& p, Topic request, Topic reply) {
  static std::uint32_t counter = 0;
  const std::string user_data = client_user_data(p.handle(), ++counter);
  ServiceClient c;
  const Expected<dds_entity_t> w = p.writer(request, 10, user_data);
  if (!w) return w.error();
  c.writer_ = *w;
  const Expected<dds_entity_t> r = p.reader(reply, 10, user_data);
  if (!r) {
    dds_delete(c.writer_);
    return r.error();
  }
  c.reader_ = *r;
  dds_instance_handle_t handle = 0;
  dds_get_instance_handle(c.writer_, &handle);
  c.guid_ = handle;
  c.waitset_ = dds_create_waitset(p.handle());
  c.condition_ = dds_create_readcondition(c.reader_, DDS_ANY_STATE);
  dds_waitset_attach(c.waitset_, c.condition_, c.reader_);
  return c;
}

ServiceClient::ServiceClient(ServiceClient&& o) noexcept
    : writer_(o.writer_), reader_(o.reader_), waitset_(o.waitset_), condition_(o.condition_), guid_(o.guid_),
      sequence_(o.sequence_) {
  o.writer_ = o.reader_ = o.waitset_ = o.condition_ = 0;
}

ServiceClient::~ServiceClient() {
  for (const dds_entity_t e : {condition_, waitset_, reader_, writer_}) {
    if (e > 0) dds_delete(e);
  }
}

bool ServiceClient::wait_for_service(std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    dds_publication_matched_status_t pub{};
    dds_subscription_matched_status_t sub{};
    if (dds_get_publication_matched_status(writer_, &pub) == DDS_RETCODE_OK &&
        dds_get_subscription_matched_status(reader_, &sub) == DDS_RETCODE_OK && pub.current_count > 0 &&
        sub.current_count > 0) {
      return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace sg::dds
