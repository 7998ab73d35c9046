// A TCP client connection for the bridge: connect to one address (no
// discovery), read with a short poll so that a stop request is seen within
// a slice. Not real-time code.
#pragma once

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace sg::bridge {

struct Endpoint {
  std::string host;  // a name or a numeric address (IPv6 without brackets)
  std::string port;
  [[nodiscard]] std::string str() const;
};

// "HOST:PORT" or "[IPV6]:PORT"; nullopt (and `why`) if malformed.
std::optional<Endpoint> parse_endpoint(std::string_view text, std::string& why);

class TcpConnection {
 public:
  TcpConnection() = default;
  TcpConnection(TcpConnection&& other) noexcept;
  TcpConnection& operator=(TcpConnection&& other) noexcept;
  TcpConnection(const TcpConnection&) = delete;
  TcpConnection& operator=(const TcpConnection&) = delete;
  ~TcpConnection();

  // Connects to the first address of `endpoint` that accepts, waiting at most
  // `timeout` for each; returns "" or the reason ("connection refused", ...).
  // Gives up early, with "stopped", when `stop()` turns true.
  template <typename Stop>
  std::string connect(const Endpoint& endpoint, std::chrono::milliseconds timeout, Stop&& stop) {
    return connect_impl(endpoint, timeout, [](void* s) { return (*static_cast<Stop*>(s))(); }, &stop);
  }

  enum class Read { kData, kNothing, kClosed, kError };
  // Waits up to `wait` for data and reads what is there into `buffer`.
  // kData: `got` bytes; kNothing: none came (or a signal interrupted);
  // kClosed: the peer closed the connection; kError: `why` says what.
  Read read(char* buffer, std::size_t size, std::chrono::milliseconds wait, std::size_t& got, std::string& why);

  void close() noexcept;
  [[nodiscard]] bool open() const noexcept { return fd_ >= 0; }

 private:
  std::string connect_impl(const Endpoint& endpoint, std::chrono::milliseconds timeout, bool (*stop)(void*),
                           void* state);
  int fd_ = -1;
};

}  // namespace sg::bridge
