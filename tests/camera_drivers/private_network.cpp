// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "private_network.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace celestim::testing {
namespace {

std::string& Problem() {
  static std::string problem = "not entered yet";
  return problem;
}

class Socket {
 public:
  Socket() : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {}
  ~Socket() {
    if (fd_ >= 0) ::close(fd_);
  }
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_;
};

std::string Errno(const std::string& what) { return what + ": " + std::strerror(errno); }

std::string BringLoopbackUp() {
  Socket socket;
  ifreq request{};
  std::memcpy(request.ifr_name, "lo", 3);
  if (::ioctl(socket.fd(), SIOCGIFFLAGS, &request) != 0) return Errno("SIOCGIFFLAGS lo");
  request.ifr_flags = static_cast<short>(request.ifr_flags | IFF_UP);
  if (::ioctl(socket.fd(), SIOCSIFFLAGS, &request) != 0) return Errno("SIOCSIFFLAGS lo up");
  return "";
}

// Runs before the first test, on the main thread, before any library starts a thread: a
// namespace entered later would hold only the thread that entered it.
class PrivateNetworkEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    if (::unshare(CLONE_NEWNET) != 0) {
      Problem() = Errno("unshare(CLONE_NEWNET) (needs root or CAP_SYS_ADMIN)");
      return;
    }
    Problem() = BringLoopbackUp();
  }
};

const auto* const kEnvironment = ::testing::AddGlobalTestEnvironment(new PrivateNetworkEnvironment);

}  // namespace

const std::string& PrivateNetworkProblem() { return Problem(); }

std::string AddLoopbackAddress(const std::string& ipv4) {
  if (ipv4 == "127.0.0.1") return "";
  in_addr address{};
  if (inet_pton(AF_INET, ipv4.c_str(), &address) != 1 || ipv4.rfind("127.", 0) != 0) {
    return "not a loopback address: " + ipv4;
  }
  Socket socket;
  ifreq request{};
  // An alias label per address ("lo:<last byte>"), as ifconfig does.
  const std::string label = "lo:" + ipv4.substr(ipv4.rfind('.') + 1);
  std::memcpy(request.ifr_name, label.c_str(), std::min<std::size_t>(label.size(), IFNAMSIZ - 1));
  auto* socket_address = reinterpret_cast<sockaddr_in*>(&request.ifr_addr);
  socket_address->sin_family = AF_INET;
  socket_address->sin_addr = address;
  if (::ioctl(socket.fd(), SIOCSIFADDR, &request) != 0) return Errno("SIOCSIFADDR " + ipv4);
  auto* mask = reinterpret_cast<sockaddr_in*>(&request.ifr_netmask);
  mask->sin_family = AF_INET;
  mask->sin_addr.s_addr = 0xffffffffu;
  if (::ioctl(socket.fd(), SIOCSIFNETMASK, &request) != 0) return Errno("SIOCSIFNETMASK " + ipv4);
  return "";
}

}  // namespace celestim::testing
