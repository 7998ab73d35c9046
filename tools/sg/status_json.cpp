#include "status_json.hpp"

#include "sg/dds/dds_edge.hpp"

namespace sg::tools {
namespace {

double seconds_of(const builtin_interfaces_msg_dds__Time_& stamp) {
  return static_cast<double>(dds::from_stamp(stamp)) / 1e9;
}

}  // namespace

nlohmann::json status_json(const std::string& cell, const sg_msgs_msg_dds__Status_& s) {
  nlohmann::json j = {{"cell", cell},
                      {"stamp", seconds_of(s.header_.stamp_)},
                      {"run_id", s.run_id_},
                      {"host", bounded(s.host_)},
                      {"pid", s.pid_},
                      {"uptime_s", s.uptime_s_},
                      {"cycles", s.cycles_},
                      {"overruns", s.overruns_},
                      {"period_us", s.period_us_},
                      {"compute_p50_us", s.compute_p50_us_},
                      {"compute_p99_us", s.compute_p99_us_},
                      {"compute_max_us", s.compute_max_us_},
                      {"frames_received", s.frames_received_},
                      {"frames_lost", s.frames_lost_},
                      {"frames_rejected", s.frames_rejected_},
                      {"input_errors", s.input_errors_},
                      {"changes_dropped", s.changes_dropped_},
                      {"objects", s.objects_},
                      {"objects_removed", s.objects_removed_},
                      {"objects_retired", s.objects_retired_},
                      {"pool_used", s.pool_used_},
                      {"pool_capacity", s.pool_capacity_},
                      {"pool_full", s.pool_full_},
                      {"plugin_errors", s.plugin_errors_},
                      {"first_plugin_error", bounded(s.first_plugin_error_)},
                      {"incompatible_qos", s.incompatible_qos_},
                      {"realtime", bounded(s.realtime_)}};
  nlohmann::json by_reason = nlohmann::json::array();
  for (std::uint32_t i = 0; i < s.input_errors_by_reason_._length; ++i) {
    const sg_msgs_msg_dds__InputErrorCount_& e = s.input_errors_by_reason_._buffer[i];
    by_reason.push_back(nlohmann::json::object({{"reason", bounded(e.reason_)}, {"count", e.count_}}));
  }
  j["input_errors_by_reason"] = std::move(by_reason);
  nlohmann::json sources = nlohmann::json::array();
  for (std::uint32_t i = 0; i < s.sources_._length; ++i) {
    const sg_msgs_msg_dds__SourceStatus_& src = s.sources_._buffer[i];
    sources.push_back(nlohmann::json::object({{"name", bounded(src.name_)},
                       {"frames", src.frames_},
                       {"frames_lost", src.frames_lost_},
                       {"frames_refused", src.frames_refused_},
                       {"objects_refused", src.objects_refused_},
                       {"last_sequence_number", src.last_sequence_number_},
                       {"last_stamp", seconds_of(src.last_stamp_)},
                       {"age_s", src.age_s_}}));
  }
  j["sources"] = std::move(sources);
  nlohmann::json stale = nlohmann::json::array();
  for (std::uint32_t i = 0; i < s.stale_objects_._length; ++i) stale.push_back(bounded(s.stale_objects_._buffer[i]));
  j["stale_objects"] = std::move(stale);
  return j;
}

}  // namespace sg::tools
