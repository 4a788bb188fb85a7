// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A private Xvfb for tests that need an X server of their own (a given screen size, or one they
// stop mid-run).

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>

namespace celestim::testing {

// A private Xvfb (with a screen such as "2560x1440x30"), stopped on destruction.
class XvfbServer {
 public:
  explicit XvfbServer(const std::string& screen) {
    int fds[2];
    if (pipe(fds) != 0) return;
    const std::string fd_text = std::to_string(fds[1]);
    pid_ = fork();
    if (pid_ == 0) {
      const int null_fd = open("/dev/null", O_WRONLY);
      dup2(null_fd, STDOUT_FILENO);
      dup2(null_fd, STDERR_FILENO);
      close(fds[0]);
      // -displayfd: Xvfb picks a free display number and writes it when it is ready.
      execlp("Xvfb",
             "Xvfb",
             "-displayfd",
             fd_text.c_str(),
             "-screen",
             "0",
             screen.c_str(),
             "-nolisten",
             "tcp",
             "-noreset",
             static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    std::string number;
    pollfd p{fds[0], POLLIN, 0};
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline && number.find('\n') == std::string::npos) {
      if (poll(&p, 1, 200) <= 0) continue;
      char c[16];
      const ssize_t n = read(fds[0], c, sizeof(c));
      if (n <= 0) break;
      number.append(c, n);
    }
    close(fds[0]);
    if (number.find('\n') != std::string::npos)
      display_ = ":" + number.substr(0, number.find('\n'));
  }
  ~XvfbServer() { Stop(); }
  // Ends the server now (what a crashed or closed X session does to its clients).
  void Stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }
  XvfbServer(const XvfbServer&) = delete;
  XvfbServer& operator=(const XvfbServer&) = delete;

  const std::string& display() const { return display_; }  // empty when it did not start

 private:
  pid_t pid_ = -1;
  std::string display_;
};

}  // namespace celestim::testing
