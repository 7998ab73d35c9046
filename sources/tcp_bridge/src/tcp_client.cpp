#include "tcp_client.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>
#include <utility>

namespace sg::bridge {

std::string Endpoint::str() const {
  return host.find(':') != std::string::npos ? "[" + host + "]:" + port : host + ":" + port;
}

std::optional<Endpoint> parse_endpoint(std::string_view text, std::string& why) {
  Endpoint e;
  std::string_view port;
  if (text.starts_with("[")) {
    const std::size_t close = text.find(']');
    if (close == std::string_view::npos || close + 1 >= text.size() || text[close + 1] != ':') {
      why = "expected [IPV6]:PORT, e.g. [::1]:5005";
      return std::nullopt;
    }
    e.host = std::string(text.substr(1, close - 1));
    port = text.substr(close + 2);
  } else {
    const std::size_t colon = text.rfind(':');
    if (colon == std::string_view::npos || text.find(':') != colon) {
      why = "expected HOST:PORT, e.g. 127.0.0.1:5005 (an IPv6 address in brackets: [::1]:5005)";
      return std::nullopt;
    }
    e.host = std::string(text.substr(0, colon));
    port = text.substr(colon + 1);
  }
  if (e.host.empty()) {
    why = "no host before the port";
    return std::nullopt;
  }
  unsigned long value = 0;
  const bool digits = !port.empty() && port.size() <= 5 &&
                      std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (digits) value = std::stoul(std::string(port));
  if (!digits || value == 0 || value > 65535) {
    why = "the port must be a number from 1 to 65535, not '" + std::string(port) + "'";
    return std::nullopt;
  }
  e.port = std::string(port);
  return e;
}

TcpConnection::TcpConnection(TcpConnection&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
TcpConnection& TcpConnection::operator=(TcpConnection&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}
TcpConnection::~TcpConnection() { close(); }

void TcpConnection::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

namespace {

// The slice a wait is cut into, so that a stop is seen quickly.
constexpr std::chrono::milliseconds kSlice{100};

std::string reason_of(int err) {
  switch (err) {
    case ECONNREFUSED:
      return "connection refused";
    case ECONNRESET:
      return "connection reset by the server";
    case ETIMEDOUT:
      return "timed out";
    case EHOSTUNREACH:
      return "host unreachable";
    case ENETUNREACH:
      return "network unreachable";
    default:
      return std::generic_category().message(err);
  }
}

}  // namespace

std::string TcpConnection::connect_impl(const Endpoint& endpoint, std::chrono::milliseconds timeout,
                                        bool (*stop)(void*), void* state) {
  close();
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const int rc = getaddrinfo(endpoint.host.c_str(), endpoint.port.c_str(), &hints, &found);
  if (rc != 0) return "cannot resolve '" + endpoint.host + "': " + gai_strerror(rc);
  std::string why = "no address";
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      why = reason_of(errno);
      continue;
    }
    int err = 0;
    if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
      err = errno;
      if (err == EINPROGRESS) {
        err = ETIMEDOUT;
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < deadline) {
          if (stop(state)) {
            ::close(fd);
            freeaddrinfo(found);
            return "stopped";
          }
          pollfd p{fd, POLLOUT, 0};
          const int n = ::poll(&p, 1, static_cast<int>(kSlice.count()));
          if (n > 0) {
            socklen_t len = sizeof(err);
            if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0) err = errno;
            break;
          }
        }
      }
    }
    if (err == 0) {
      const int one = 1;
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      fd_ = fd;
      freeaddrinfo(found);
      return "";
    }
    ::close(fd);
    why = reason_of(err);
  }
  freeaddrinfo(found);
  return why;
}

TcpConnection::Read TcpConnection::read(char* buffer, std::size_t size, std::chrono::milliseconds wait,
                                        std::size_t& got, std::string& why) {
  got = 0;
  pollfd p{fd_, POLLIN, 0};
  const int n = ::poll(&p, 1, static_cast<int>(wait.count()));
  if (n < 0) {
    if (errno == EINTR) return Read::kNothing;
    why = reason_of(errno);
    return Read::kError;
  }
  if (n == 0) return Read::kNothing;
  const ssize_t r = ::recv(fd_, buffer, size, 0);
  if (r > 0) {
    got = static_cast<std::size_t>(r);
    return Read::kData;
  }
  if (r == 0) return Read::kClosed;
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return Read::kNothing;
  why = reason_of(errno);
  return Read::kError;
}

}  // namespace sg::bridge
