// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Small POSIX socket functions for the closed-loop server and clients: numeric IPv4 endpoints only
// (no name lookup, so nothing is resolved over the network), reads and writes with deadlines,
// and writes that never raise SIGPIPE (a client that goes away mid-reply is an error return).

#include <cstddef>
#include <cstdint>
#include <string>

namespace celestim {

struct Endpoint {
  std::string host = "127.0.0.1";  // numeric IPv4 ("localhost" is taken as 127.0.0.1)
  int port = 0;                    // 0 when listening: the system picks one
  std::string ToString() const { return host + ":" + std::to_string(port); }
  bool IsLoopback() const;
};

// "HOST:PORT" or ":PORT"/"PORT" (loopback). Throws InputError naming `what` and the value.
Endpoint ParseEndpoint(const std::string& text, const std::string& what);

// An owned file descriptor.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() { Reset(); }
  Fd(Fd&& other) noexcept : fd_(other.Release()) {}
  Fd& operator=(Fd&& other) noexcept {
    if (this != &other) {
      Reset();
      fd_ = other.Release();
    }
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int Release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }
  void Reset();

 private:
  int fd_ = -1;
};

// Listening TCP socket (SO_REUSEADDR). Throws InputError when the address cannot be bound.
Fd ListenTcp(const Endpoint& endpoint, int backlog);
// Bound UDP socket.
Fd BindUdp(const Endpoint& endpoint);
// The local port of a bound socket.
int LocalPort(const Fd& fd);
// Connects within `timeout_s`. Throws InputError.
Fd ConnectTcp(const Endpoint& endpoint, double timeout_s);

enum class IoStatus { kOk, kEof, kTimeout, kError };

// Reads exactly `n` bytes before `timeout_s` elapses. `done` receives how many arrived.
IoStatus ReadExact(int fd, void* buffer, std::size_t n, double timeout_s, std::size_t* done);
// Writes every byte within `timeout_s` (MSG_NOSIGNAL: a closed peer is kError, not SIGPIPE).
IoStatus WriteAll(int fd, const void* data, std::size_t n, double timeout_s);
// Waits until `fd` is readable; false on timeout.
bool WaitReadable(int fd, double timeout_s);

std::string IoStatusName(IoStatus status);

}  // namespace celestim
