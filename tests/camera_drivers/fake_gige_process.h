// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// celestim-fake-gige run as a child process, so that a test can kill the camera mid-stream.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

namespace celestim::testing {

class FakeGigeProcess {
 public:
  FakeGigeProcess() = default;
  ~FakeGigeProcess() { Stop(SIGTERM); }
  FakeGigeProcess(const FakeGigeProcess&) = delete;
  FakeGigeProcess& operator=(const FakeGigeProcess&) = delete;

  // Starts the fake on `address` (serving the images of `images_dir` in turn when given, else its
  // test pattern) and waits for its "ready" line. Returns "" or the problem.
  std::string Start(const std::string& address,
                    const std::string& serial,
                    const std::string& images_dir = "",
                    const std::vector<std::string>& more_arguments = {}) {
    int pipe_fds[2];
    if (::pipe(pipe_fds) != 0) return "pipe failed";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
    std::vector<std::string> arguments = {
        CELESTIM_FAKE_GIGE, "--address", address, "--serial", serial};
    if (!images_dir.empty()) {
      arguments.push_back("--images");
      arguments.push_back(images_dir);
    }
    arguments.insert(arguments.end(), more_arguments.begin(), more_arguments.end());
    std::vector<char*> argv;
    for (std::string& argument : arguments) argv.push_back(argument.data());
    argv.push_back(nullptr);
    const int spawned =
        posix_spawn(&pid_, CELESTIM_FAKE_GIGE, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(pipe_fds[1]);
    if (spawned != 0) {
      ::close(pipe_fds[0]);
      pid_ = -1;
      return "cannot start " + std::string(CELESTIM_FAKE_GIGE);
    }
    FILE* output = ::fdopen(pipe_fds[0], "r");
    char line[256] = {};
    const bool ready = std::fgets(line, sizeof(line), output) != nullptr &&
                       std::string(line).rfind("ready", 0) == 0;
    std::fclose(output);  // the child's later output goes to a closed pipe: it prints no more
    if (!ready) {
      Stop(SIGKILL);
      return "celestim-fake-gige did not become ready on " + address;
    }
    return "";
  }

  // SIGKILL: the camera vanishes without a word, as a power cut or a crash.
  void Kill() { Stop(SIGKILL); }

 private:
  void Stop(int signal_number) {
    if (pid_ <= 0) return;
    ::kill(pid_, signal_number);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  pid_t pid_ = -1;
};

}  // namespace celestim::testing
