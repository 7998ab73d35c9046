// sgd's status sample (rt/sg/<cell>/status) as JSON: what sg status --format
// json prints and sg web serves.
#pragma once

#include <cstring>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "sg_msgs.h"

namespace sg::tools {

// A bounded string field of a received sample, up to its NUL or its bound
// (Cyclone checks the bound; the NUL is not trusted here).
template <std::size_t N>
std::string_view bounded(const char (&s)[N]) {
  return {s, strnlen(s, N)};
}

nlohmann::json status_json(const std::string& cell, const sg_msgs_msg_dds__Status_& s);

}  // namespace sg::tools
