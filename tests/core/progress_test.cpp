// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Progress with output redirected (as in CI and logs): a line for the first step, one per 10 %,
// and one at least every quiet period, so a long run shows it is alive from its first sample.

#include "core/progress.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>

namespace celestim {
namespace {

int CountLines(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines;
}

TEST(ProgressBar, RedirectedOutputShowsTheFirstStepDecilesAndQuietPeriods) {
  ::testing::internal::CaptureStderr();  // not a terminal
  {
    ProgressBar progress("render", 1000, true, std::chrono::milliseconds(50));
    progress.Advance();  // first step: a line
    progress.Advance();  // nothing new to say
    std::this_thread::sleep_for(std::chrono::milliseconds(80));
    progress.Advance();                               // quiet for longer than the period: a line
    for (int i = 0; i < 97; ++i) progress.Advance();  // 100/1000: the first decile
  }
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(CountLines(out), 3) << out;
  EXPECT_NE(out.find("render ["), std::string::npos) << out;
  EXPECT_NE(out.find("1/1000"), std::string::npos) << out;
  EXPECT_NE(out.find("3/1000"), std::string::npos) << out;
  EXPECT_NE(out.find("100/1000"), std::string::npos) << out;
}

}  // namespace
}  // namespace celestim
