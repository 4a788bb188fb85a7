// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// What the open-loop acceptance tests share: writing the bench's scene files, the direct
// renders they are compared with, a `celestim hil run` killed (SIGKILL) part way and restarted,
// and the check of every sample against the direct render (complete, labels equal, SSIM).

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "core/config_io.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/render_job.h"
#include "core/sample_layout.h"
#include "hil/net.h"
#include "hil/open_loop.h"
#include "render/job_runner.h"
#include "validation/metrics.h"

namespace celestim::testing {

inline std::size_t CountSamples(const std::filesystem::path& dataset) {
  std::size_t n = 0;
  if (!std::filesystem::exists(dataset / "samples")) return 0;
  for (const auto& entry : std::filesystem::directory_iterator(dataset / "samples")) {
    n += entry.is_directory();
  }
  return n;
}

inline pid_t Spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// The exit status, or 128 + the signal that ended the process.
inline int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Ends a spawned process (SIGKILL) when a test leaves its scope early, at a failed assertion;
// set `pid` to 0 once the test has waited for it.
struct KillOnExit {
  pid_t pid;
  ~KillOnExit() {
    if (pid > 0 && kill(pid, 0) == 0) {
      kill(pid, SIGKILL);
      Wait(pid);
    }
  }
};

// Sends `bytes` to an HTTP server on loopback `port` as they are and returns the status code of
// the reply (0: none): for requests no client library would send.
inline int RawHttpStatus(int port, const std::string& bytes) {
  Fd fd = ConnectTcp({"127.0.0.1", port}, 2);
  if (WriteAll(fd.get(), bytes.data(), bytes.size(), 2) != IoStatus::kOk) return 0;
  std::string reply(12, '\0');
  std::size_t got = 0;
  ReadExact(fd.get(), reply.data(), reply.size(), 2, &got);
  return got == reply.size() ? std::stoi(reply.substr(9, 3)) : 0;
}

// Writes scene.json, body.json and trajectory.csv of `job` (one body) into `dir`.
inline void WriteSceneFiles(const RenderJob& job, const std::filesystem::path& dir) {
  std::ofstream(dir / "scene.json") << SceneToJson(job.scene).dump(2);
  std::ofstream(dir / "body.json") << BodyToJson(job.bodies[0]).dump(2);
  std::ofstream(dir / "trajectory.csv") << TrajectoryCsv(job.geometry);
}

// `celestim hil run` over dir/trajectory.csv on dir/bench.json into `dataset`, then `extra`.
inline std::vector<std::string> HilRunCommand(const std::filesystem::path& dir,
                                              const std::filesystem::path& dataset,
                                              const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {CELESTIM_BINARY,
                                   "--no-progress",
                                   "-q",
                                   "hil",
                                   "run",
                                   "--scenes",
                                   (dir / "trajectory.csv").string(),
                                   "--bench",
                                   (dir / "bench.json").string(),
                                   "-o",
                                   dataset.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// The "PORT TOKEN" of a --console-port-file (or --port-file: "PORT"), once the command wrote it
// (waiting up to 10 s); {0, ""} when it did not.
inline std::pair<int, std::string> ReadPortFile(const std::filesystem::path& file) {
  for (int i = 0; i < 400 && !std::filesystem::exists(file); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  int port = 0;
  std::string token;
  std::ifstream(file) >> port >> token;
  return {port, token};
}

// Writes scene.json, body.json and trajectory.csv of `job` into `dir`, and renders the poses as
// the CSV holds them with render/'s own job runner into dir/reference (img/, l1/). `job`'s
// geometry becomes the CSV's.
inline std::string WriteSceneAndReference(RenderJob& job, const std::filesystem::path& dir) {
  WriteSceneFiles(job, dir);
  job.geometry = LoadTrajectoryCsv((dir / "trajectory.csv").string(), 1);
  JobRunOptions reference;
  reference.output_dir = (dir / "reference").string();
  reference.progress = false;
  RunRenderJob(job, reference);
  return reference.output_dir;
}

// `celestim calibrate geometric` then `photometric` of dir/bench.json's devices into
// dir/calibration, as a user calibrates a bench before a run.
inline void CalibrateWithCli(const std::filesystem::path& dir) {
  for (const char* part : {"geometric", "photometric"}) {
    const auto start = std::chrono::steady_clock::now();
    const int status = Wait(Spawn({CELESTIM_BINARY,
                                   "--no-progress",
                                   "-q",
                                   "calibrate",
                                   part,
                                   "--bench",
                                   (dir / "bench.json").string(),
                                   "-o",
                                   (dir / "calibration").string()}));
    ASSERT_EQ(status, 0) << "celestim calibrate " << part;
    std::printf("calibrate %s: %.1f s\n",
                part,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
}

// `celestim hil run` over dir/trajectory.csv on dir/bench.json into `dataset`, killed once
// `kill_at` samples are in and run again to the end. Returns the samples there were after the
// kill.
inline std::size_t RunKilledAndRestarted(const std::filesystem::path& dir,
                                         const std::filesystem::path& dataset,
                                         std::size_t kill_at,
                                         std::size_t poses) {
  const std::vector<std::string> args = HilRunCommand(dir, dataset);
  const pid_t first = Spawn(args);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(240);
  while (CountSamples(dataset) < kill_at && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(first, SIGKILL);
  EXPECT_EQ(Wait(first), 128 + SIGKILL);
  const std::size_t after_kill = CountSamples(dataset);
  std::printf("killed with %zu samples in\n", after_kill);
  EXPECT_GE(after_kill, kill_at);
  EXPECT_LT(after_kill, poses) << "the run finished before it could be killed";
  EXPECT_EQ(Wait(Spawn(args)), 0);
  EXPECT_EQ(CountSamples(dataset), poses);
  EXPECT_TRUE(std::filesystem::is_empty(dataset / ".partial"));
  const nlohmann::json timing = ParseJsonFile((dataset / "timing.json").string());
  EXPECT_EQ(timing["skipped"].get<std::size_t>(), after_kill);
  EXPECT_EQ(timing["frames"].get<std::size_t>(), poses - after_kill);
  EXPECT_EQ(timing["dropped"], 0);
  return after_kill;
}

// Every sample complete, its labels equal to the renderer's, its frame id its index, and its
// image within SSIM `min_ssim` of the direct render; prints the mean and worst SSIM and writes
// the side by side (direct | bench) of sample `mosaic_sample` to `mosaic_png`.
inline void ExpectSamplesMatchReference(const std::filesystem::path& dataset,
                                        const std::string& reference_dir,
                                        std::size_t poses,
                                        double min_ssim,
                                        std::size_t mosaic_sample,
                                        const std::string& mosaic_png) {
  double worst_ssim = 1, sum_ssim = 0;
  for (std::size_t i = 0; i < poses; ++i) {
    const std::filesystem::path sample = dataset / "samples" / SampleName(i);
    for (const char* f : {"image.png", "l1.json", "transform.json"}) {
      ASSERT_TRUE(std::filesystem::exists(sample / f)) << sample / f;
    }
    EXPECT_EQ(ParseJsonFile((sample / "l1.json").string()),
              ParseJsonFile(reference_dir + "/l1/" + SampleName(i) + ".json"));
    const cv::Mat image = ReadImage((sample / "image.png").string());
    const cv::Mat expected = ReadImage(reference_dir + "/img/" + SampleName(i) + ".png");
    ASSERT_EQ(image.size(), expected.size());
    // SSIM over the body and a margin of 8 px, not over the whole frame: most of a frame is
    // black background, which any bench reproduces.
    const cv::Mat expected_unit = ToUnitRange(expected);
    double peak = 0;
    cv::minMaxLoc(expected_unit, nullptr, &peak);
    ASSERT_GT(peak, 0) << "sample " << i << ": the direct render is black";
    cv::Rect body = cv::boundingRect(expected_unit > 0.02 * peak);
    body = (body - cv::Point(8, 8) + cv::Size(16, 16)) & cv::Rect(cv::Point(), expected.size());
    const double ssim = Ssim(ToUnitRange(image)(body), expected_unit(body));
    worst_ssim = std::min(worst_ssim, ssim);
    sum_ssim += ssim;
    EXPECT_GE(ssim, min_ssim) << "sample " << i;
    EXPECT_EQ(ParseJsonFile((sample / "transform.json").string())["bench"]["marker"]["frame_id"],
              i);
  }
  std::printf("SSIM over the body vs direct render, %zu samples: mean %.4f, worst %.4f\n",
              poses,
              sum_ssim / static_cast<double>(poses),
              worst_ssim);
  cv::Mat mosaic;
  cv::hconcat(ReadImage(reference_dir + "/img/" + SampleName(mosaic_sample) + ".png"),
              ReadImage((dataset / "samples" / SampleName(mosaic_sample) / "image.png").string()),
              mosaic);
  WritePng(mosaic_png, mosaic);
}

}  // namespace celestim::testing
