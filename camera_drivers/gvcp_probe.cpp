// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/gvcp_probe.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr std::uint16_t kGvcpPort = 3956;
constexpr std::uint8_t kGvcpKey = 0x42;
constexpr std::uint8_t kFlagAcknowledge = 0x01;
constexpr std::uint16_t kReadRegisterCommand = 0x0080;
constexpr std::uint16_t kReadRegisterAck = 0x0081;

class Socket {
 public:
  Socket() : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {}
  ~Socket() {
    if (fd_ >= 0) ::close(fd_);
  }
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_;
};

void PutU16(std::uint8_t* out, std::uint16_t value) {
  out[0] = static_cast<std::uint8_t>(value >> 8);
  out[1] = static_cast<std::uint8_t>(value & 0xff);
}

std::uint16_t GetU16(const std::uint8_t* in) {
  return static_cast<std::uint16_t>((in[0] << 8) | in[1]);
}

}  // namespace

GvcpProbeResult ProbeGvcp(const std::string& ipv4, double timeout_s) {
  sockaddr_in device{};
  device.sin_family = AF_INET;
  device.sin_port = htons(kGvcpPort);
  if (inet_pton(AF_INET, ipv4.c_str(), &device.sin_addr) != 1) {
    throw InputError("not an IPv4 address: '" + ipv4 + "'");
  }
  Socket socket;
  // A connected UDP socket receives the ICMP "port unreachable" of a host with nothing on the
  // port as ECONNREFUSED: a dead camera process on loopback is known at once.
  if (socket.fd() < 0 ||
      ::connect(socket.fd(), reinterpret_cast<const sockaddr*>(&device), sizeof(device)) != 0) {
    return GvcpProbeResult::kNoAnswer;
  }
  static std::atomic<std::uint16_t> next_request_id{0x7100};
  const std::uint16_t request_id = next_request_id++;
  std::array<std::uint8_t, 12> command{};
  command[0] = kGvcpKey;
  command[1] = kFlagAcknowledge;
  PutU16(&command[2], kReadRegisterCommand);
  PutU16(&command[4], 4);  // payload length: one register address (0: Version)
  PutU16(&command[6], request_id);
  if (::send(socket.fd(), command.data(), command.size(), 0) < 0) {
    return errno == ECONNREFUSED ? GvcpProbeResult::kRefused : GvcpProbeResult::kNoAnswer;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return GvcpProbeResult::kNoAnswer;
    pollfd descriptor{socket.fd(), POLLIN, 0};
    const int ready = ::poll(&descriptor, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) return GvcpProbeResult::kNoAnswer;
    std::array<std::uint8_t, 64> ack{};
    const ssize_t received = ::recv(socket.fd(), ack.data(), ack.size(), 0);
    if (received < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return errno == ECONNREFUSED ? GvcpProbeResult::kRefused : GvcpProbeResult::kNoAnswer;
    }
    if (received >= 8 && GetU16(&ack[2]) == kReadRegisterAck && GetU16(&ack[6]) == request_id) {
      return GvcpProbeResult::kAlive;
    }
  }
}

}  // namespace celestim
