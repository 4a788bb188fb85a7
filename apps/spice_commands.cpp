// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim spice state | frame | geometry | time`: states, rotations and times from SPICE kernels,
// printed to compare with other tools (docs/spice.md).
#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/command_registry.h"
#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "spice/kernel_geometry.h"
#include "spice/kernel_set.h"

namespace celestim {
namespace {

struct SpiceArgs {
  std::vector<std::string> kernels;
  std::string target, observer, abcorr = "NONE", frame = "J2000", from = "J2000", to;
  std::vector<std::string> times;
  bool json = false;
};

spice::KernelSet LoadKernels(const SpiceArgs& args) {
  if (args.kernels.empty())
    throw InputError("spice: give the kernels with --kernels (files or meta-kernels)");
  spice::KernelSet kernels;
  for (const std::string& path : args.kernels) kernels.Load(path);
  for (const std::string& note : kernels.notes()) spdlog::warn("{}", note);
  return kernels;
}

int RunState(const SpiceArgs& args, const CommonOptions& common) {
  const spice::KernelSet kernels = LoadKernels(args);
  const int frame = kernels.FrameId(args.frame, "--frame");
  const int target = kernels.BodyId(args.target, "--target");
  const int observer = kernels.BodyId(args.observer, "--observer");
  const spice::Aberration correction = spice::ParseAberration(args.abcorr, "--abcorr");
  nlohmann::json out = nlohmann::json::array();
  for (const std::string& time : args.times) {
    const double et = kernels.EtFromText(time, "--time");
    double light_time_s = 0;
    const spice::StateVector s =
        kernels.StateInFrame(target, observer, frame, et, correction, &light_time_s);
    if (args.json) {
      out.push_back(
          {{"et", et},
           {"position_km", {s.position_km.x(), s.position_km.y(), s.position_km.z()}},
           {"velocity_km_s", {s.velocity_km_s.x(), s.velocity_km_s.y(), s.velocity_km_s.z()}},
           {"light_time_s", light_time_s}});
      continue;
    }
    if (common.quiet) continue;
    std::printf("%s (%d) seen from %s (%d), frame %s, %s, ET %.6f\n",
                kernels.BodyName(target).c_str(),
                target,
                kernels.BodyName(observer).c_str(),
                observer,
                args.frame.c_str(),
                spice::AberrationName(correction),
                et);
    std::printf("  position_km    % .15e % .15e % .15e\n",
                s.position_km.x(),
                s.position_km.y(),
                s.position_km.z());
    std::printf("  velocity_km_s  % .15e % .15e % .15e\n",
                s.velocity_km_s.x(),
                s.velocity_km_s.y(),
                s.velocity_km_s.z());
    std::printf("  range_km %.15e  light_time_s %.15e\n", s.position_km.norm(), light_time_s);
  }
  if (args.json) std::printf("%s\n", out.dump(1).c_str());
  return kExitOk;
}

int RunFrame(const SpiceArgs& args, const CommonOptions& common) {
  const spice::KernelSet kernels = LoadKernels(args);
  const int from = kernels.FrameId(args.from, "--from"), to = kernels.FrameId(args.to, "--to");
  nlohmann::json out = nlohmann::json::array();
  for (const std::string& time : args.times) {
    const double et = kernels.EtFromText(time, "--time");
    // v_to = R · v_from.
    const Eigen::Matrix3d r =
        kernels.FrameFromJ2000(to, et) * kernels.FrameFromJ2000(from, et).transpose();
    // SPICE's m2q convention: scalar first, q2m(q) = R.
    const Eigen::Quaterniond q(r);
    const double sign = q.w() < 0 ? -1.0 : 1.0;
    nlohmann::json matrix = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) matrix.push_back({r(i, 0), r(i, 1), r(i, 2)});
    out.push_back({{"et", et},
                   {"matrix", matrix},
                   {"quaternion_wxyz", {sign * q.w(), sign * q.x(), sign * q.y(), sign * q.z()}}});
    if (args.json || common.quiet) continue;
    std::printf("%s → %s at ET %.6f (v_to = R · v_from)\n", args.from.c_str(), args.to.c_str(), et);
    for (int i = 0; i < 3; ++i) std::printf("  % .15e % .15e % .15e\n", r(i, 0), r(i, 1), r(i, 2));
    std::printf("  quaternion (w, x, y, z) % .15e % .15e % .15e % .15e\n",
                sign * q.w(),
                sign * q.x(),
                sign * q.y(),
                sign * q.z());
  }
  if (args.json) std::printf("%s\n", out.dump(1).c_str());
  return kExitOk;
}

struct GeometryArgs {
  std::string input, output;
};

int RunGeometry(const GeometryArgs& args, const CommonOptions& common) {
  const nlohmann::json json = ParseJsonFile(args.input);
  if (!spice::IsKernelGeometry(json)) {
    throw InputError(args.input + ": names no \"kernels\": not a kernel geometry (docs/spice.md)");
  }
  const GeometryDesc geometry = spice::GeometryFromKernels(json, args.input);
  WriteTextAtomically(args.output, GeometryToJson(geometry).dump(2) + "\n");
  if (!common.quiet) {
    std::printf("celestim: %zu samples from the kernels into %s\n",
                geometry.samples.size(),
                args.output.c_str());
  }
  return kExitOk;
}

int RunTime(const SpiceArgs& args, const CommonOptions& common) {
  const spice::KernelSet kernels = LoadKernels(args);
  for (const std::string& time : args.times) {
    const double et = kernels.EtFromText(time, "--time");
    if (common.quiet) continue;
    std::printf("%s  ET %.9f  UTC %s  TDB-TT %.9f s\n",
                time.c_str(),
                et,
                kernels.leap_seconds().UtcFromEt(et, 6).c_str(),
                kernels.leap_seconds().TdbMinusTt(et));
  }
  return kExitOk;
}

void AddSpiceCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  CLI::App* spice =
      app.add_subcommand("spice", "States and times from SPICE kernels (docs/spice.md)");
  spice->require_subcommand(1);
  auto args = std::make_shared<SpiceArgs>();
  CLI::App* state = spice->add_subcommand(
      "state",
      "State of a target seen from an observer (km, km/s, J2000), as SPICE's spkezr gives it");
  state->add_option("--kernels,-k", args->kernels, "SPK, LSK, text or meta-kernels")->required();
  state->add_option("--target", args->target, "NAIF id or name")->required();
  state->add_option("--observer", args->observer, "NAIF id or name")->required();
  state->add_option("--abcorr", args->abcorr, "NONE, LT, LT+S, CN or CN+S")->capture_default_str();
  state
      ->add_option("--frame",
                   args->frame,
                   "frame of the state: J2000, ECLIPJ2000, IAU_MARS, a kernel's frame name or id")
      ->capture_default_str();
  state->add_option("--time,-t", args->times, "UTC (e.g. 2015-06-19T16:15:47.245) or 'ET seconds'")
      ->required();
  state->add_flag("--json", args->json, "print JSON");
  table.Add(state, [args, &common] { return RunState(*args, common); });
  auto frame_args = std::make_shared<SpiceArgs>();
  CLI::App* frame = spice->add_subcommand(
      "frame", "Rotation between two frames (v_to = R · v_from), as SPICE's pxform");
  frame->add_option("--kernels,-k", frame_args->kernels, "kernels or meta-kernels")->required();
  frame->add_option("--from", frame_args->from, "frame name or id")->capture_default_str();
  frame->add_option("--to", frame_args->to, "frame name or id")->required();
  frame->add_option("--time,-t", frame_args->times, "UTC or 'ET seconds'")->required();
  frame->add_flag("--json", frame_args->json, "print JSON");
  table.Add(frame, [frame_args, &common] { return RunFrame(*frame_args, common); });
  auto geometry_args = std::make_shared<GeometryArgs>();
  CLI::App* geometry = spice->add_subcommand(
      "geometry",
      "Write the Geometry JSON that a kernel geometry file gives (render takes the file itself)");
  geometry->add_option("input", geometry_args->input, "kernel geometry JSON")->required();
  geometry->add_option("-o,--output", geometry_args->output, "Geometry JSON to write")->required();
  table.Add(geometry, [geometry_args, &common] { return RunGeometry(*geometry_args, common); });
  auto time_args = std::make_shared<SpiceArgs>();
  CLI::App* time =
      spice->add_subcommand("time", "UTC ↔ ET (TDB seconds past J2000) with a leap-seconds kernel");
  time->add_option("--kernels,-k", time_args->kernels, "an LSK (or a meta-kernel)")->required();
  time->add_option("--time,-t", time_args->times, "UTC or 'ET seconds'")->required();
  table.Add(time, [time_args, &common] { return RunTime(*time_args, common); });
}

CELESTIM_REGISTER_COMMANDS(AddSpiceCommands);

}  // namespace
}  // namespace celestim
