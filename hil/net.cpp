// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/net.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "core/errors.h"

namespace celestim {
namespace {

double NowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

sockaddr_in ToSockaddr(const Endpoint& endpoint) {
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(endpoint.port));
  const std::string host = endpoint.host == "localhost" ? "127.0.0.1" : endpoint.host;
  if (inet_pton(AF_INET, host.c_str(), &address.sin_addr) != 1) {
    throw InputError("address '" + endpoint.host + "' is not a numeric IPv4 address");
  }
  return address;
}

std::string Errno() { return std::strerror(errno); }

// Milliseconds left before `deadline_s`, at least 0.
int MillisecondsLeft(double deadline_s) {
  const double left = deadline_s - NowS();
  return left <= 0 ? 0 : static_cast<int>(left * 1e3) + 1;
}

}  // namespace

bool Endpoint::IsLoopback() const {
  if (host == "localhost") return true;
  in_addr address{};
  if (inet_pton(AF_INET, host.c_str(), &address) != 1) return false;
  return (ntohl(address.s_addr) >> 24) == 127;
}

Endpoint ParseEndpoint(const std::string& text, const std::string& what) {
  Endpoint endpoint;
  const auto colon = text.rfind(':');
  std::string port_text = text;
  if (colon != std::string::npos) {
    if (colon > 0) endpoint.host = text.substr(0, colon);
    port_text = text.substr(colon + 1);
  }
  char* end = nullptr;
  const long port = std::strtol(port_text.c_str(), &end, 10);
  if (port_text.empty() || *end != '\0' || port < 0 || port > 65535) {
    throw InputError(what + ": '" + text + "' is not HOST:PORT (port 0 … 65535)");
  }
  endpoint.port = static_cast<int>(port);
  try {
    ToSockaddr(endpoint);
  } catch (const InputError& e) {
    throw InputError(what + ": " + e.what());
  }
  return endpoint;
}

void Fd::Reset() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Fd ListenTcp(const Endpoint& endpoint, int backlog) {
  const sockaddr_in address = ToSockaddr(endpoint);
  Fd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!fd.valid()) throw InputError("socket(): " + Errno());
  const int one = 1;
  ::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    throw InputError("cannot listen on " + endpoint.ToString() + ": " + Errno());
  }
  if (::listen(fd.get(), backlog) != 0) {
    throw InputError("listen on " + endpoint.ToString() + ": " + Errno());
  }
  return fd;
}

Fd BindUdp(const Endpoint& endpoint) {
  const sockaddr_in address = ToSockaddr(endpoint);
  Fd fd(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!fd.valid()) throw InputError("socket(): " + Errno());
  const int one = 1;
  ::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    throw InputError("cannot bind UDP " + endpoint.ToString() + ": " + Errno());
  }
  return fd;
}

int LocalPort(const Fd& fd) {
  sockaddr_in address{};
  socklen_t length = sizeof(address);
  if (::getsockname(fd.get(), reinterpret_cast<sockaddr*>(&address), &length) != 0) return 0;
  return ntohs(address.sin_port);
}

Fd ConnectTcp(const Endpoint& endpoint, double timeout_s) {
  const sockaddr_in address = ToSockaddr(endpoint);
  Fd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!fd.valid()) throw InputError("socket(): " + Errno());
  int rc = ::connect(fd.get(), reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  if (rc != 0 && errno == EINPROGRESS) {
    pollfd p{fd.get(), POLLOUT, 0};
    rc = ::poll(&p, 1, static_cast<int>(timeout_s * 1e3));
    int error = ETIMEDOUT;
    if (rc == 1) {
      socklen_t length = sizeof(error);
      ::getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &error, &length);
    }
    if (error != 0) {
      throw InputError("cannot connect to " + endpoint.ToString() + ": " + std::strerror(error));
    }
  } else if (rc != 0) {
    throw InputError("cannot connect to " + endpoint.ToString() + ": " + Errno());
  }
  const int one = 1;
  ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  return fd;
}

bool WaitReadable(int fd, double timeout_s) {
  pollfd p{fd, POLLIN, 0};
  const int rc = ::poll(&p, 1, timeout_s < 0 ? -1 : static_cast<int>(timeout_s * 1e3));
  return rc == 1;
}

IoStatus ReadExact(int fd, void* buffer, std::size_t n, double timeout_s, std::size_t* done) {
  const double deadline_s = NowS() + timeout_s;
  auto* out = static_cast<std::uint8_t*>(buffer);
  std::size_t got = 0;
  IoStatus status = IoStatus::kOk;
  while (got < n) {
    pollfd p{fd, POLLIN, 0};
    const int rc = ::poll(&p, 1, MillisecondsLeft(deadline_s));
    if (rc == 0) {
      status = IoStatus::kTimeout;
      break;
    }
    if (rc < 0) {
      if (errno == EINTR) continue;
      status = IoStatus::kError;
      break;
    }
    const ssize_t r = ::recv(fd, out + got, n - got, MSG_DONTWAIT);
    if (r == 0) {
      status = IoStatus::kEof;
      break;
    }
    if (r < 0) {
      if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
      status = IoStatus::kError;
      break;
    }
    got += static_cast<std::size_t>(r);
  }
  if (done) *done = got;
  return status;
}

IoStatus WriteAll(int fd, const void* data, std::size_t n, double timeout_s) {
  const double deadline_s = NowS() + timeout_s;
  const auto* in = static_cast<const std::uint8_t*>(data);
  std::size_t sent = 0;
  while (sent < n) {
    pollfd p{fd, POLLOUT, 0};
    const int rc = ::poll(&p, 1, MillisecondsLeft(deadline_s));
    if (rc == 0) return IoStatus::kTimeout;
    if (rc < 0) {
      if (errno == EINTR) continue;
      return IoStatus::kError;
    }
    if (p.revents & (POLLERR | POLLHUP)) return IoStatus::kError;
    const ssize_t w = ::send(fd, in + sent, n - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (w < 0) {
      if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
      return IoStatus::kError;
    }
    sent += static_cast<std::size_t>(w);
  }
  return IoStatus::kOk;
}

std::string IoStatusName(IoStatus status) {
  switch (status) {
    case IoStatus::kOk:
      return "ok";
    case IoStatus::kEof:
      return "connection closed";
    case IoStatus::kTimeout:
      return "timed out";
    case IoStatus::kError:
      return "socket error";
  }
  return "?";
}

}  // namespace celestim
