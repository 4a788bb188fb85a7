// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The Dataset JSON (docs/dataset.md): one body (file or generator), a Scene, how viewpoints are
// sampled (range, phase angle, direction on the sphere / along an orbit / from a trajectory file,
// camera roll, body rotation, Sun direction), domain randomisation, labels, noise,
// post-processing (M×M, repeats) and a master seed.
//
// Any value under "scene", "body" (except "shape", "name", "pass_index") and "viewpoint" may be a
// distribution object (noise/parameter_sampling.h); values under "noise" are distributions of the
// Noise JSON, drawn by the noise module. Every draw of sample i comes from counter-based streams
// keyed by (master seed, i) only (SampleSeed), so a sample can be regenerated alone and any split
// of the work gives the same files.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/scene_description.h"
#include "noise/noise_config.h"
#include "noise/parameter_sampling.h"
#include "postproc/pipeline.h"
#include "render/scene_builder.h"

namespace celestim {

struct GeneratedBody;  // core/model_generator.h

// Where the camera looks from, as seen from the body centre (inertial frame, body at the origin).
struct DirectionSampling {
  enum class Mode {
    kSphere,      // uniform on the unit sphere
    kOrbit,       // a circular orbit: inclination, ascending node, anomaly 2π·i/n or uniform
    kTrajectory,  // camera positions from a file, sample i takes position i mod count (or uniform)
  };
  Mode mode = Mode::kSphere;
  double inclination_rad = 0;     // orbit
  double ascending_node_rad = 0;  // orbit
  bool uniform_pick = false;      // orbit / trajectory: draw the anomaly / position at random
  std::vector<Eigen::Vector3d> trajectory_m;  // trajectory: positions relative to the body centre
  std::string trajectory_file;
};

struct BodyRotationSampling {
  enum class Mode { kUniform, kFixed, kAxis };
  Mode mode = Mode::kUniform;                                       // uniform on SO(3)
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // fixed; axis: at angle 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();                  // axis (inertial frame)
};

// The fixed structure of a dataset; the per-sample values (range, phase, roll, angles, every
// distribution) live in `document` and are drawn by SampleDataset.
struct DatasetConfig {
  std::string source_file;
  nlohmann::json document;  // as written, "scene"/"body"/"noise" files inlined
  std::size_t num_samples = 0;
  std::uint64_t seed = 0;
  std::vector<RandomParameter> random_parameters;  // under /scene, /body, /viewpoint
  std::set<std::string> labels;                    // KnownLabels() names, "l1" included
  DirectionSampling direction;
  BodyRotationSampling body_rotation;
  bool sun_from_phase = true;  // else a fixed Sun direction (viewpoint.sun.direction)
  std::optional<NoiseConfig> noise;
  std::optional<PipelineOptions> postproc;
  int postproc_repeat = 1;
  bool keep_s0 = true;    // write the S0 image and labels when post-processing
  std::string body_file;  // file the body's relative paths resolve against
  // What reading adapted and says (a CORTO scene imported, a shape file given as the body).
  std::vector<std::string> warnings;
  // The body's mesh (and a generated body's boulders and craters), built once by
  // LoadDatasetConfig(…, build_mesh) and added to every renderer (render/scene_builder.h).
  BodyGeometry geometry;

  // The canonical text of the whole config (what dataset.json in the output holds): two runs
  // write the same dataset exactly when their canonical texts are equal.
  std::string CanonicalText() const;
};

// Reads and checks a Dataset JSON; every distribution is tried at its bounds here, so a bad
// range fails before any image. Throws InputError / ConfigError naming file, field and value.
// `body_file`: the file the body block's relative paths resolve against when the body is given
// inline ("": the dataset file); used to reread a config saved in an output directory.
DatasetConfig LoadDatasetConfig(const std::string& path, bool build_mesh = true);
DatasetConfig ReadDatasetConfig(const nlohmann::json& json,
                                const std::string& source_file,
                                bool build_mesh = true,
                                const std::string& body_file = "");

// The seed of sample `index`: every stream of that sample is keyed by it.
std::uint64_t SampleSeed(std::uint64_t master_seed, std::uint64_t index);

// Everything that makes sample `index`.
struct DatasetSample {
  std::size_t index = 0;
  std::uint64_t seed = 0;
  SceneDesc scene;  // labels set, render seed derived from the sample seed
  BodyDesc body;
  GeometrySample geometry;
  std::optional<SampledNoiseOptions> noise;
  std::uint64_t noise_seed = 0;
  // Values drawn for the record: JSON path → value, and the viewpoint in plain units.
  std::vector<SampledParameter> sampled;
  double range_m = 0;
  double phase_rad = 0;
  double roll_rad = 0;
};

// Draws sample `index`. Throws ConfigError when a drawn document is invalid.
DatasetSample SampleDataset(const DatasetConfig& config, std::size_t index);

}  // namespace celestim
