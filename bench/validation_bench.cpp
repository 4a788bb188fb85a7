// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Wall time of the validation pipeline: 1 real image × N templates (default 1000) × top-M = 10
// × the 192 noise combinations of Table 1, at 512×512.
//
//   celestim_validation_bench [--templates N]
//
// Templates are gain- and shift-perturbed copies of 8 renders of the demo asteroid, held in
// memory, so the number measures the pipeline and not the renderer.
//
//   celestim_validation_bench --paper-scale [SHARED_DIR [OUT_DIR]]
//
// The paper's scale on real frames, renders included: 2000 templates (5 reflectance models ×
// 5 poses (the imported one and 4 jittered by ±0.5° and ±1 % in range) × 10 albedos × 8 Sun
// intensities), the 192 noise combinations on the best 5, SSIM. Frames: the TAGCAMS NavCam frame
// of Bennu (259×194, geometry from its label) and the Hayabusa2 ONC-T frame of Ryugu binned to
// 512×512 (geometry from the rough viewing-condition table: camera 20 km out along the Earth
// direction, north up, so the match is a speed measurement more than a pose). OUT_DIR receives
// real | best template PNGs.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/default_scene.h"
#include "core/errors.h"
#include "core/frames.h"
#include "core/image_io.h"
#include "core/render_job.h"
#include "mission/reproduce.h"
#include "render/renderer.h"
#include "validation/metrics.h"
#include "validation/pipeline.h"

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

namespace celestim {
namespace {

int Run(int num_templates) {
  RenderJob job = MakeDemoJob();
  job.scene.camera = CameraModel::FromFieldOfView(512, 512, 28.0 * 3.14159265358979 / 180.0);
  const auto mesh = BuildBodyMesh(job.bodies[0]);
  std::vector<cv::Mat> renders;
  for (int k = 0; k < 8; ++k) {
    BodyDesc body = job.bodies[0];
    body.material.parameters["albedo"] = 0.08 + 0.02 * k;
    Renderer renderer;
    renderer.AddBody(mesh, body);
    GeometrySample sample = job.geometry.samples[0];
    sample.bodies[0].orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitZ()));
    cv::Mat unit = renderer.Render(job.scene, sample).radiance / job.scene.RadianceFullScale();
    renders.push_back(cv::min(cv::max(unit, 0.0f), 1.0f));
  }
  std::vector<TemplateSource> templates;
  for (int i = 0; i < num_templates; ++i) {
    const cv::Mat& base = renders[static_cast<std::size_t>(i % 8)];
    const double gain = 0.8 + 0.4 * (i % 97) / 96.0;
    templates.push_back({"t" + std::to_string(i), [&base, gain] { return cv::Mat(base * gain); }});
  }
  const cv::Mat real = renders[3] * 1.05;
  ValidationOptions options;
  options.top_m = 10;
  options.top_l = 5;
  const auto start = std::chrono::steady_clock::now();
  const ValidationReport report = RunValidation(real, templates, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "validation: 1 real × %d templates × top-M %d × %zu noise combinations at 512×512: "
      "%.1f s (%zu SSIM evaluations); best %s SSIM %.4f\n",
      num_templates,
      options.top_m,
      NoiseGrid(options).size(),
      seconds,
      report.candidates.size(),
      report.best[0].id.c_str(),
      report.best[0].ssim);
  return 0;
}

constexpr double kPi = 3.14159265358979323846;

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct RealFrame {
  std::string name;
  cv::Mat real_unit;  // as compared
  RenderJob job;
};

// The row of the viewing-condition table at `utc` ("2018-07-10T00:00:00").
std::vector<double> ViewingRow(const std::string& csv, const std::string& utc) {
  std::ifstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(utc, 0) != 0) continue;
    std::vector<double> values;
    std::stringstream fields(line.substr(utc.size() + 1));
    std::string field;
    while (std::getline(fields, field, ',')) values.push_back(std::stod(field));
    return values;
  }
  throw InputError(csv + ": no row for " + utc);
}

// Hayabusa2 ONC-T, 2018-07-10T06:05:08 UTC, from the Home Position. The table gives the Sun and
// Earth directions in Ryugu's body frame every 12 h; between rows the body turns about its +z
// axis with its 7.6326-h period (the directions' longitudes decrease: 00:00 → 12:00 turns
// them by −566°, i.e. +154° modulo 360°, as the table's sub-solar longitudes do).
RealFrame RyuguOncFrame(const std::string& data) {
  const std::string csv = data + "/ryugu/RyuguViewingConditionRoughEstimate.csv";
  const std::vector<double> row = ViewingRow(csv, "2018-07-10T00:00:00");
  const double hours = 6 + 5 / 60.0 + 8 / 3600.0;
  const double turn = -2 * kPi * hours / 7.6326;
  const Eigen::AngleAxisd spin(turn, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d sun = spin * Eigen::Vector3d(row[0], row[1], row[2]).normalized();
  const Eigen::Vector3d earth = spin * Eigen::Vector3d(row[6], row[7], row[8]).normalized();
  RealFrame frame;
  frame.name = "Ryugu ONC-T 20180710T060508 (binned 2)";
  const cv::Mat full =
      ToUnitRange(ReadImage(data + "/ryugu/onc/hyb2_onc_20180710_060508_tvf_l2a.tif"));
  cv::resize(full, frame.real_unit, cv::Size(512, 512), 0, 0, cv::INTER_AREA);
  // f = 120.5 mm, 13 µm pixels at 1024²: 9269 px; 4635 at 512².
  const double focal_px = 120.5e-3 / 13e-6 / 2;
  frame.job.scene.camera = CameraModel(512, 512, focal_px, focal_px, 256, 256);
  frame.job.scene.sun.irradiance_W_m2 = 1361.0 / (row[4] * row[4]);
  BodyDesc body;
  body.shape.kind = ShapeDesc::Kind::kFile;
  body.shape.file = data + "/ryugu/ryugu_test.obj";
  body.shape.scale_to_m = 1000;
  frame.job.bodies = {body};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = earth * 20e3;
  sample.camera.orientation =
      LookAt(sample.camera.position_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  sample.sun.direction = sun;
  frame.job.geometry.samples = {sample};
  return frame;
}

RealFrame NavCamFrame(const std::string& data) {
  const std::string path = data + "/bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub";
  const MissionImage image = ReadMissionImage(path);
  ImportOptions import;
  import.shape_file = data + "/bennu/bennu-osiris2019.ply";
  RealFrame frame;
  frame.name = "Bennu NavCam 20200303T213031";
  frame.job = ImportScene(image, import).job;
  frame.real_unit = CameraViewImage(image, UnitImage(image));
  return frame;
}

// real | best template (central window, at the match), 8-bit.
void WriteBestPair(const RealFrame& frame,
                   const SweepTemplates& sweep,
                   const ValidationReport& report,
                   const std::string& path) {
  std::size_t index = 0;
  while (sweep.sources[index].id != report.best.front().id) ++index;
  const TemplateScore& score = report.templates[index];
  const cv::Mat templ = ToUnitRange(sweep.sources[index].load());
  cv::Mat synthetic(frame.real_unit.size(), CV_64F, cv::Scalar(0));
  templ(score.template_crop).copyTo(synthetic(score.real_crop));
  cv::Mat pair;
  cv::hconcat(ToUnitRange(frame.real_unit), synthetic, pair);
  cv::Mat eight;
  pair.convertTo(eight, CV_8U, 255.0);
  WritePng(path, eight);
}

int PaperScale(const std::string& shared, const std::string& out_dir) {
  const std::string data = shared + "/data";
  if (!std::filesystem::exists(data + "/ryugu/onc")) {
    std::fprintf(stderr, "%s: no Ryugu ONC frame (give the shared data directory)\n", data.c_str());
    return 2;
  }
  std::printf(
      "| frame | px | templates | renders | NCC runs | renders s | NCC + NRMSE s | noise grid + "
      "SSIM s | total s | best model | pose | SSIM | NCC peak |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const RealFrame& frame : {NavCamFrame(data), RyuguOncFrame(data)}) {
    ReproduceOptions options;
    options.num_intensities = 8;
    options.pose_jitter.count = 4;
    options.pose_jitter.attitude_rad = 0.5 * kPi / 180;
    options.pose_jitter.range_fraction = 0.01;
    options.validation.top_m = 5;
    options.validation.top_l = 5;
    options.progress = false;
    const auto start = std::chrono::steady_clock::now();
    const SweepTemplates sweep = RenderSweep(frame.job, frame.real_unit, options);
    const double render_s = SecondsSince(start);
    const ValidationReport report =
        RunValidation(frame.real_unit, sweep.sources, options.validation);
    const double total_s = SecondsSince(start);
    std::size_t index = 0;
    while (sweep.sources[index].id != report.best.front().id) ++index;
    // Templates matched on their own, plus one match per render for the rest (LinearFamily).
    const std::size_t own_matches = static_cast<std::size_t>(
        std::count_if(report.templates.begin(), report.templates.end(), [](const auto& t) {
          return !t.shared_match;
        }));
    std::printf(
        "| %s | %d×%d | %zu | %zu | %zu | %.2f | %.2f | %.2f | %.2f | %s | %d | %.3f | %.3f |\n",
        frame.name.c_str(),
        frame.real_unit.cols,
        frame.real_unit.rows,
        sweep.sources.size(),
        sweep.renders,
        own_matches + sweep.renders,
        render_s,
        report.templates_seconds,
        report.noise_grid_seconds,
        total_s,
        sweep.models[index].c_str(),
        sweep.poses[index],
        report.best.front().ssim,
        report.templates[index].ncc_peak);
    std::fflush(stdout);
    if (!out_dir.empty()) {
      std::filesystem::create_directories(out_dir);
      std::string file = frame.name.substr(0, frame.name.find(' ', frame.name.find(' ') + 1));
      std::replace(file.begin(), file.end(), ' ', '_');
      WriteBestPair(frame, sweep, report, out_dir + "/paper_scale_" + file + ".png");
    }
  }
  return 0;
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--paper-scale") {
    const std::string shared = argc > 2 ? argv[2] : CELESTIM_SHARED_DIR;
    return celestim::PaperScale(shared, argc > 3 ? argv[3] : "");
  }
  int templates = 1000;
  if (argc == 3 && std::string(argv[1]) == "--templates") templates = std::atoi(argv[2]);
  return celestim::Run(templates);
}
