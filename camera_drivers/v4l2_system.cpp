// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/v4l2_system.h"

#include <libv4l2.h>
#include <poll.h>

#include <algorithm>
#include <filesystem>

namespace celestim {
namespace {

class LibV4l2 final : public V4l2System {
 public:
  int Open(const std::string& path, int flags) override { return v4l2_open(path.c_str(), flags); }
  int Close(int fd) override { return v4l2_close(fd); }
  int Ioctl(int fd, unsigned long request, void* arg) override {
    return v4l2_ioctl(fd, request, arg);
  }
  void* Mmap(std::size_t length, int prot, int flags, int fd, std::int64_t offset) override {
    return v4l2_mmap(nullptr, length, prot, flags, fd, offset);
  }
  int Munmap(void* address, std::size_t length) override { return v4l2_munmap(address, length); }
  int Poll(int fd, short events, short* revents, int timeout_ms) override {
    pollfd descriptor{fd, events, 0};
    const int ready = ::poll(&descriptor, 1, timeout_ms);
    *revents = descriptor.revents;
    return ready;
  }
  std::vector<std::string> DevicePaths() override {
    std::vector<std::string> paths;
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator("/dev", error)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("video", 0) == 0) paths.push_back(entry.path().string());
    }
    std::sort(paths.begin(), paths.end());
    return paths;
  }
};

}  // namespace

std::shared_ptr<V4l2System> LibV4l2System() { return std::make_shared<LibV4l2>(); }

}  // namespace celestim
