// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// The system calls of the V4L2 backend behind one small interface, so that the backend runs
// unchanged against a real device (through libv4l2, which converts webcam formats) and against a
// userspace fake of the ioctl contract (mocks/fake_v4l2_device.h) on machines without V4L2.
//
// Every call follows its POSIX / libv4l2 counterpart: on failure it returns -1 (MAP_FAILED for
// Mmap) and sets errno. `request` and `arg` of Ioctl are those of <linux/videodev2.h>.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace celestim {

class V4l2System {
 public:
  virtual ~V4l2System() = default;
  virtual int Open(const std::string& path, int flags) = 0;
  virtual int Close(int fd) = 0;
  virtual int Ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* Mmap(std::size_t length, int prot, int flags, int fd, std::int64_t offset) = 0;
  virtual int Munmap(void* address, std::size_t length) = 0;
  // poll(2) on one descriptor: returns 1 with the returned events in *revents, 0 on time-out.
  virtual int Poll(int fd, short events, short* revents, int timeout_ms) = 0;
  // Paths of the candidate devices (/dev/video*), sorted.
  virtual std::vector<std::string> DevicePaths() = 0;
};

// The real system calls: v4l2_open, v4l2_ioctl, v4l2_mmap ... of libv4l2, poll(2).
std::shared_ptr<V4l2System> LibV4l2System();

}  // namespace celestim
