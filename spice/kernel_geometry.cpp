// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

#include "spice/kernel_geometry.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>

#include "core/errors.h"
#include "core/json_reader.h"
#include "spice/kernel_set.h"

namespace celestim::spice {
namespace {

constexpr std::size_t kMaxSamples = 10'000'000;

// The quaternion (scalar first, frame → J2000) of R(frame ← J2000).
Eigen::Quaterniond FrameToInertial(const Eigen::Matrix3d& frame_from_j2000) {
  return Eigen::Quaterniond(Eigen::Matrix3d(frame_from_j2000.transpose())).normalized();
}

std::vector<double> Times(const JsonReader& root, const KernelSet& kernels) {
  std::vector<double> ets;
  if (root.Has("times") == root.Has("span")) root.Fail("give either \"times\" or \"span\"");
  if (const auto times = root.OptionalChild("times")) {
    for (std::size_t i = 0; i < times->ArraySize(); ++i) {
      const JsonReader t = times->Element(i);
      ets.push_back(kernels.EtFromText(t.AsString(), t.file() + ": " + t.path()));
    }
    if (ets.empty()) times->Fail("is empty");
    return ets;
  }
  const JsonReader span = root.Child("span");
  const double start =
      kernels.EtFromText(span.String("start"), span.file() + ": " + span.ChildPath("start"));
  const double stop =
      kernels.EtFromText(span.String("stop"), span.file() + ": " + span.ChildPath("stop"));
  const double step = span.Number("step_s");
  if (!(step > 0)) span.FailMember("step_s", "must be > 0");
  if (!(stop >= start)) span.FailMember("stop", "is before start");
  const double count = std::floor((stop - start) / step + 1e-9) + 1;
  if (count > kMaxSamples) span.FailMember("step_s", "gives more than 10⁷ samples");
  for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i)
    ets.push_back(start + static_cast<double>(i) * step);
  return ets;
}

}  // namespace

bool IsKernelGeometry(const nlohmann::json& json) {
  return json.is_object() && json.contains("kernels");
}

GeometryDesc GeometryFromKernels(const nlohmann::json& json, const std::string& file) {
  const JsonReader root(json, file);
  KernelSet kernels;
  const JsonReader list = root.Child("kernels");
  const std::filesystem::path folder = std::filesystem::path(file).parent_path();
  for (std::size_t i = 0; i < list.ArraySize(); ++i) {
    std::filesystem::path kernel = list.Element(i).AsString();
    if (kernel.is_relative()) kernel = folder / kernel;
    try {
      kernels.Load(kernel.string());
    } catch (const InputError& e) {
      list.Element(i).Fail(std::string("cannot load the kernel: ") + e.what());
    }
  }
  const std::vector<double> ets = Times(root, kernels);
  const int observer = kernels.BodyId(root.String("observer"), file + ": /observer");
  const int camera_frame = kernels.FrameId(root.String("camera_frame"), file + ": /camera_frame");
  const Aberration correction =
      ParseAberration(root.StringOr("abcorr", "LT+S"), file + ": /abcorr");
  struct BodyRef {
    int body, frame;
  };
  std::vector<BodyRef> bodies;
  const JsonReader body_list = root.Child("bodies");
  for (std::size_t i = 0; i < body_list.ArraySize(); ++i) {
    const JsonReader b = body_list.Element(i);
    bodies.push_back({kernels.BodyId(b.String("body"), file + ": " + b.ChildPath("body")),
                      kernels.FrameId(b.String("frame"), file + ": " + b.ChildPath("frame"))});
    b.CheckAllKeysRead();
  }
  if (bodies.empty()) body_list.Fail("is empty");
  root.CheckAllKeysRead();

  GeometryDesc geometry;
  geometry.source_file = file;
  for (const double et : ets) {
    GeometrySample sample;
    Eigen::Vector3d origin_km = Eigen::Vector3d::Zero();  // the first body's apparent position
    for (std::size_t k = 0; k < bodies.size(); ++k) {
      double light_time_s = 0;
      const StateVector seen =
          kernels.ephemeris().State(bodies[k].body, observer, et, correction, &light_time_s);
      if (k == 0) origin_km = seen.position_km;
      Pose pose;
      pose.position_m = 1000.0 * (seen.position_km - origin_km);
      const double emitted = correction == Aberration::kNone ? et : et - light_time_s;
      pose.orientation = FrameToInertial(kernels.FrameFromJ2000(bodies[k].frame, emitted));
      sample.bodies.push_back(pose);
    }
    sample.camera.position_m = -1000.0 * origin_km;
    sample.camera.orientation = FrameToInertial(kernels.FrameFromJ2000(camera_frame, et));
    const StateVector sun = kernels.ephemeris().State(10, bodies[0].body, et, correction);
    sample.sun.position_m = 1000.0 * sun.position_km;
    geometry.samples.push_back(std::move(sample));
  }
  return geometry;
}

}  // namespace celestim::spice

namespace celestim::spice {

std::optional<GeometryDesc> KernelGeometryIfAny(const nlohmann::json& json,
                                                const std::string& file) {
  if (!IsKernelGeometry(json)) return std::nullopt;
  return GeometryFromKernels(json, file);
}

}  // namespace celestim::spice
