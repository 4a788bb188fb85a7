// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The dataset fixture's helpers by their short names, for the tests of generation and of Slurm
// submission, which both write datasets and compare the trees they produce.

#include <gmock/gmock.h>

#include <filesystem>

#include "dataset_fixture.h"

namespace celestim {

using celestim::testing::DatasetJson;
using celestim::testing::ExpectSameTrees;
using celestim::testing::GenerateShard;
using celestim::testing::ReadBytes;
using celestim::testing::SmallDataset;
using celestim::testing::TempDirTest;
using celestim::testing::TreeBytes;
using celestim::testing::WriteText;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

}  // namespace celestim
