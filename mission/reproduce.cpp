// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mission/reproduce.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/progress.h"
#include "render/line_scan.h"
#include "render/psf.h"
#include "render/renderer.h"
#include "render/scene_builder.h"

namespace celestim {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

cv::Mat Clip01(const cv::Mat& image) { return cv::min(cv::max(image, 0.0), 1.0); }

// The irradiance that makes `radiance_unit` (rendered at `irradiance`) match the real frame's
// mean over the pixels the render lights.
double MatchingIrradiance(const cv::Mat& radiance_unit,
                          const cv::Mat& real_unit,
                          double irradiance) {
  const cv::Mat lit = radiance_unit > 1e-6;
  const double rendered = cv::mean(radiance_unit, lit)[0];
  const double real = cv::mean(real_unit, lit)[0];
  if (rendered <= 0 || real <= 0)
    throw InputError(
        "reproduce: the rendered target does not overlap the lit part of the real "
        "frame (wrong geometry or shape?)");
  return irradiance * real / rendered;
}

std::string TemplateId(const std::string& model, double albedo, double intensity) {
  char id[160];
  std::snprintf(id, sizeof id, "%s_albedo%g_E%.4g", model.c_str(), albedo, intensity);
  return id;
}

cv::Mat CentralWindow(const cv::Mat& image, double margin_fraction) {
  const int mx = static_cast<int>(std::round(image.cols * margin_fraction));
  const int my = static_cast<int>(std::round(image.rows * margin_fraction));
  return image(cv::Rect(mx, my, image.cols - 2 * mx, image.rows - 2 * my)).clone();
}

cv::Mat Binned(const cv::Mat& image, int factor) {
  if (factor <= 1) return image;
  cv::Mat binned;
  cv::resize(
      image, binned, cv::Size(image.cols / factor, image.rows / factor), 0, 0, cv::INTER_AREA);
  return binned;
}

cv::Mat ToSixteenBit(const cv::Mat& unit) {
  cv::Mat out;
  Clip01(unit).convertTo(out, CV_16U, 65535.0);
  return out;
}

nlohmann::json RealismToJson(const RealismComparison& r) {
  return {{"ssim", r.ssim},
          {"ssim_matlab", r.ssim_matlab},
          {"psd_slope_real", r.psd_slope_real},
          {"psd_slope_synthetic", r.psd_slope_synthetic},
          {"psd_slope_relative_error", r.psd_slope_relative_error},
          {"gradient_distance", r.gradient_distance},
          {"shadow_fraction_real", r.shadow_fraction_real},
          {"shadow_fraction_synthetic", r.shadow_fraction_synthetic},
          {"brightness_distance", r.brightness_distance}};
}

// real | synthetic shifted onto the real frame | |difference|, 8-bit, with 4-px separators.
cv::Mat FullFrameMosaic(const cv::Mat& real_unit,
                        const cv::Mat& synthetic_unit,
                        double dx,
                        double dy) {
  cv::Mat shifted;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::warpAffine(synthetic_unit,
                 shifted,
                 shift,
                 synthetic_unit.size(),
                 cv::INTER_LINEAR,
                 cv::BORDER_CONSTANT,
                 0);
  cv::Mat real_f, diff;
  real_unit.convertTo(real_f, CV_32F);
  shifted.convertTo(shifted, CV_32F);
  cv::absdiff(real_f, shifted, diff);
  const int gap = 4;
  cv::Mat mosaic(real_f.rows, real_f.cols * 3 + 2 * gap, CV_32F, cv::Scalar(1.0));
  real_f.copyTo(mosaic(cv::Rect(0, 0, real_f.cols, real_f.rows)));
  shifted.copyTo(mosaic(cv::Rect(real_f.cols + gap, 0, real_f.cols, real_f.rows)));
  diff.copyTo(mosaic(cv::Rect(2 * (real_f.cols + gap), 0, real_f.cols, real_f.rows)));
  cv::Mat eight;
  Clip01(mosaic).convertTo(eight, CV_8U, 255.0);
  return eight;
}

// The match's top-left can range over [0, real − crop] on each axis; the best match at either
// end of an axis (with room to slide on it) is the search range's limit, not an NCC peak.
bool MatchOnSearchEdge(const TemplateScore& score, const cv::Size& real_size) {
  const int max_x = real_size.width - score.real_crop.width;
  const int max_y = real_size.height - score.real_crop.height;
  const bool edge_x = max_x > 0 && (score.real_crop.x <= 0 || score.real_crop.x >= max_x);
  const bool edge_y = max_y > 0 && (score.real_crop.y <= 0 || score.real_crop.y >= max_y);
  return edge_x || edge_y;
}

}  // namespace

std::vector<ReflectanceDesc> ReproduceOptions::DefaultSweepModels() {
  return {{"lambert", {{"albedo", 0.05}}},
          {"lommel_seeliger", {{"albedo", 0.05}}},
          {"akimov", {{"albedo", 0.05}}},
          {"lunar_lambert", {{"albedo", 0.05}}},
          {"minnaert", {{"albedo", 0.05}}}};
}

std::string PaperRow::MarkdownHeader() {
  return "| body | image | model | albedo | Sun intensity (W/m²) | noise: mean, variance, blur σ "
         "(px), gain | SSIM | NRMSE | NCC peak | NCC offset (px) | bin |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string PaperRow::Markdown() const {
  char text[512];
  std::snprintf(text,
                sizeof text,
                "| %s | %s | %s | %.3g | %.4g | %.2f, %.0e, %.1f, %.2f | %.3f | %.3g | %.3f | "
                "(%+.2f, %+.2f)%s | %d |\n",
                body.c_str(),
                image.c_str(),
                model.c_str(),
                albedo,
                sun_intensity_W_m2,
                noise.gaussian_mean,
                noise.gaussian_variance,
                noise.blur_sigma_px,
                noise.brightness_gain,
                ssim,
                nrmse,
                ncc_peak,
                offset_x_px,
                offset_y_px,
                offset_at_search_limit ? " at the search limit: not aligned" : "",
                bin_factor);
  return text;
}

SweepTemplates RenderSweep(const RenderJob& job,
                           const cv::Mat& reference_unit,
                           const ReproduceOptions& options) {
  if (job.bodies.size() != 1)
    throw InputError("reproduce: the scene needs exactly one body (--shape)");
  if (options.models.empty() || options.albedos.empty() || options.num_intensities < 1)
    throw InputError("reproduce: the sweep needs at least one model, albedo and intensity");
  const double nominal_irradiance = job.scene.NominalIrradiance();
  // One render per model and pose (per albedo too for models not linear in it), at the nominal
  // irradiance; every template is one of them scaled.
  const auto renders = std::make_shared<const SweepRenders>(
      job, options.models, options.pose_jitter, options.num_threads);
  SweepTemplates sweep;
  const double middle_albedo = options.albedos[options.albedos.size() / 2];
  const double matched = MatchingIrradiance(
      renders->Unit(0, middle_albedo, 0, nominal_irradiance), reference_unit, nominal_irradiance);
  std::vector<double> intensities;
  for (int i = 0; i < options.num_intensities; ++i) {
    const double t = options.num_intensities == 1 ? 0.5 : double(i) / (options.num_intensities - 1);
    intensities.push_back(matched * std::pow(options.intensity_span, t - 0.5));
  }
  renders->RenderAll(options.albedos, options.progress);
  sweep.renders = renders->NumRenders(options.albedos);
  const bool jittered = options.pose_jitter.count > 0;
  for (std::size_t m = 0; m < options.models.size(); ++m) {
    for (int pose = 0; pose < options.pose_jitter.NumPoses(); ++pose) {
      for (double albedo : options.albedos) {
        for (double intensity : intensities) {
          const double margin = options.margin_fraction;
          const int bin = options.bin_factor;
          std::string id = TemplateId(options.models[m].model, albedo, intensity);
          if (jittered) id += "_pose" + std::to_string(pose);
          const auto finish = [margin, bin](const cv::Mat& image) {
            return CentralWindow(Binned(image, bin), margin);
          };
          sweep.sources.emplace_back(
              id,
              [renders, m, albedo, pose, intensity, finish] {
                return finish(Clip01(renders->Unit(m, albedo, pose, intensity)));
              },
              renders->Family(m, albedo, pose, intensity, finish));
          sweep.models.push_back(options.models[m].model);
          sweep.albedos.push_back(albedo);
          sweep.intensities_W_m2.push_back(intensity);
          sweep.poses.push_back(pose);
        }
      }
    }
  }
  return sweep;
}

ReproduceResult Reproduce(const std::string& image_path,
                          const ReproduceOptions& options,
                          const std::string& output_dir) {
  namespace fs = std::filesystem;
  ReproduceResult result;
  auto start = std::chrono::steady_clock::now();
  const MissionImage image = ReadMissionImageWithGeometry(image_path, options.geometry);
  if (options.import.shape_file.empty())
    throw InputError(image_path + ": reproduce needs the target's shape model (--shape)");
  result.scene = ImportScene(image, options.import);
  result.scene.job.scene.optics = options.optics;
  // Compared as the camera sees it (the stored frame may be mirrored: CameraViewImage).
  const cv::Mat real_unit = CameraViewImage(image, UnitImage(image));
  if (!output_dir.empty())
    WriteImportedScene(result.scene, image, (fs::path(output_dir) / "import").string());
  result.import_seconds = SecondsSince(start);

  start = std::chrono::steady_clock::now();
  const SweepTemplates sweep = RenderSweep(result.scene.job, real_unit, options);
  result.num_templates = sweep.sources.size();
  result.num_renders = sweep.renders;
  result.render_seconds = SecondsSince(start);

  if (options.bin_factor < 1 || options.bin_factor > std::min(real_unit.cols, real_unit.rows) / 8)
    throw InputError("reproduce: bin factor " + std::to_string(options.bin_factor) +
                     " (expected 1 … 1/8 of the frame's smaller side)");
  const cv::Mat compared = Binned(real_unit, options.bin_factor);
  start = std::chrono::steady_clock::now();
  ValidationOptions validation = options.validation;
  validation.progress = options.progress;
  result.report = RunValidation(compared, sweep.sources, validation);
  result.validate_seconds = SecondsSince(start);
  if (result.report.best.empty())
    throw InputError(image_path +
                     ": no usable template (the target is not in the rendered frame?)");

  const CandidateScore& best = result.report.best.front();
  const auto index = static_cast<std::size_t>(
      std::find_if(sweep.sources.begin(),
                   sweep.sources.end(),
                   [&](const TemplateSource& s) { return s.id == best.id; }) -
      sweep.sources.begin());
  const TemplateScore& score = result.report.templates[index];
  const int mx = static_cast<int>(std::round(compared.cols * options.margin_fraction));
  const int my = static_cast<int>(std::round(compared.rows * options.margin_fraction));
  PaperRow& row = result.best;
  row.body = image.metadata.target;
  row.image = fs::path(image_path).filename().string();
  row.model = sweep.models[index];
  row.albedo = sweep.albedos[index];
  row.sun_intensity_W_m2 = sweep.intensities_W_m2[index];
  row.pose = sweep.poses[index];
  row.noise = best.noise;
  row.ssim = best.ssim;
  row.nrmse = best.nrmse;
  row.ncc_peak = score.ncc_peak;
  row.offset_x_px = (score.subpixel_x - (score.template_crop.x + mx)) * options.bin_factor;
  row.offset_y_px = (score.subpixel_y - (score.template_crop.y + my)) * options.bin_factor;
  row.bin_factor = options.bin_factor;
  row.search_limit_x_px = mx * options.bin_factor;
  row.search_limit_y_px = my * options.bin_factor;
  row.offset_at_search_limit = MatchOnSearchEdge(score, compared.size());
  const ComparedPair pair = CandidatePair(result.report, best, compared, sweep.sources, validation);
  result.realism = CompareRealism(pair.real, pair.synthetic);

  if (!output_dir.empty()) {
    const fs::path dir(output_dir);
    WriteValidationReport(
        result.report, compared, sweep.sources, options.validation, (dir / "report").string());
    // The best template as a full frame (the sweep matched its central window).
    ReflectanceDesc material = options.models[0];
    for (const ReflectanceDesc& m : options.models)
      if (m.model == row.model) material = m;
    const RenderJob& job = result.scene.job;
    Renderer renderer(options.num_threads);
    BodyDesc body = job.bodies[0];
    body.material = WithAlbedo(material, row.albedo);
    AddBody(renderer, BodyGeometryCache().Get(body), body);
    const cv::Mat synthetic =
        Clip01(RenderRadiance(renderer,
                              job.scene,
                              JitteredSamples(job.geometry.samples, options.pose_jitter, row.pose),
                              row.sun_intensity_W_m2) /
               job.scene.RadianceFullScale());
    WritePng((dir / "real.png").string(), ToSixteenBit(real_unit));
    WritePng((dir / "synthetic.png").string(), ToSixteenBit(synthetic));
    WritePng((dir / "mosaic.png").string(),
             FullFrameMosaic(real_unit, synthetic, row.offset_x_px, row.offset_y_px));
    WriteTextAtomically((dir / "row.md").string(), PaperRow::MarkdownHeader() + row.Markdown());
    const DerivedGeometry& d = result.scene.derived;
    nlohmann::json summary = {
        {"image", fs::absolute(image_path).string()},
        {"body", row.body},
        {"model", row.model},
        {"albedo", row.albedo},
        {"sun_intensity_W_m2", row.sun_intensity_W_m2},
        {"pose",
         {{"index", row.pose},
          {"attitude_deg",
           JitterOffset(options.pose_jitter, row.pose).rotation.angle() * 180.0 /
               3.14159265358979323846},
          {"range_factor", JitterOffset(options.pose_jitter, row.pose).range_factor}}},
        {"noise",
         {{"gaussian_mean", row.noise.gaussian_mean},
          {"gaussian_variance", row.noise.gaussian_variance},
          {"blur_sigma_px", row.noise.blur_sigma_px},
          {"brightness_gain", row.noise.brightness_gain}}},
        {"ssim", row.ssim},
        {"nrmse", row.nrmse},
        {"ncc_peak", row.ncc_peak},
        {"ncc_offset_px", {row.offset_x_px, row.offset_y_px}},
        {"ncc_search_limit_px", {row.search_limit_x_px, row.search_limit_y_px}},
        {"ncc_offset_at_search_limit", row.offset_at_search_limit},
        {"realism", RealismToJson(result.realism)},
        {"margin_fraction", options.margin_fraction},
        {"bin_factor", row.bin_factor},
        {"templates", result.num_templates},
        {"renders", result.num_renders},
        {"seconds",
         {{"import", result.import_seconds},
          {"render", result.render_seconds},
          {"validate", result.validate_seconds}}},
        {"derived",
         {{"range_km", d.range_km},
          {"phase_deg", d.phase_deg},
          {"sub_spacecraft_lat_deg", d.sub_spacecraft_lat_deg},
          {"sub_spacecraft_lon_deg", d.sub_spacecraft_lon_deg}}}};
    WriteTextAtomically((dir / "summary.json").string(), summary.dump(2) + "\n");
  }
  return result;
}

std::vector<RealismVariant> DefaultRealismVariants() {
  RealismVariant flat{"flat facets", false, false, 0.0, std::nullopt};
  RealismVariant smooth{"smooth normals", false, true, 0.0, std::nullopt};
  RealismVariant automatic{"auto normals", true, false, 0.0, std::nullopt};
  RealismVariant psf{"auto + PSF 1 px", true, false, 1.0, std::nullopt};
  return {flat, smooth, automatic, psf};
}

std::string RealismRow::MarkdownHeader() {
  return "| image | bin | variant | SSIM | SSIM (MATLAB) | NCC peak | NCC offset px | PSD slope "
         "real | PSD slope synthetic | slope error | gradient distance | shadow real | shadow "
         "synthetic | brightness distance | seconds |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string RealismRow::Markdown() const {
  const RealismComparison& q = realism;
  const auto number = [](double v, const char* format) {
    if (!std::isfinite(v)) return std::string("—");
    char text[32];
    std::snprintf(text, sizeof(text), format, v);
    return std::string(text);
  };
  char offset[64];
  std::snprintf(offset,
                sizeof(offset),
                "(%+.1f, %+.1f)%s",
                best.offset_x_px,
                best.offset_y_px,
                best.offset_at_search_limit ? " at the limit" : "");
  return "| " + image + " | " + std::to_string(bin_factor) + " | " + variant.name + " | " +
         number(q.ssim, "%.3f") + " | " + number(q.ssim_matlab, "%.3f") + " | " +
         number(best.ncc_peak, "%.3f") + " | " + offset + " | " + number(q.psd_slope_real, "%.2f") +
         " | " + number(q.psd_slope_synthetic, "%.2f") + " | " +
         number(100.0 * q.psd_slope_relative_error, "%.0f %%") + " | " +
         number(q.gradient_distance, "%.3f") + " | " + number(q.shadow_fraction_real, "%.3f") +
         " | " + number(q.shadow_fraction_synthetic, "%.3f") + " | " +
         number(q.brightness_distance, "%.4f") + " | " + number(seconds, "%.1f") + " |\n";
}

std::vector<RealismRow> RealismReport(const std::string& image_path,
                                      const ReproduceOptions& base,
                                      const std::vector<int>& bin_factors,
                                      const std::vector<RealismVariant>& variants,
                                      const std::string& output_dir) {
  namespace fs = std::filesystem;
  if (bin_factors.empty() || variants.empty()) {
    throw InputError("realism report: no bin factor or no variant");
  }
  std::vector<RealismRow> rows;
  for (const int bin : bin_factors) {
    for (const RealismVariant& variant : variants) {
      ReproduceOptions options = base;
      options.bin_factor = bin;
      options.import.auto_smooth_normals = variant.auto_normals;
      options.import.smooth_normals = variant.smooth_normals;
      options.optics = GaussianOptics(variant.psf_sigma_px);
      options.import.detail = variant.detail;
      std::string dir;
      if (!output_dir.empty()) {
        std::string tag = variant.name;
        for (char& c : tag) {
          if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
        }
        dir = (fs::path(output_dir) / ("bin" + std::to_string(bin) + "_" + tag)).string();
      }
      const auto start = std::chrono::steady_clock::now();
      const ReproduceResult result = Reproduce(image_path, options, dir);
      RealismRow row;
      row.image = fs::path(image_path).filename().string();
      row.bin_factor = bin;
      row.variant = variant;
      row.best = result.best;
      row.realism = result.realism;
      row.seconds = SecondsSince(start);
      rows.push_back(row);
    }
  }
  if (!output_dir.empty()) {
    std::string table = RealismRow::MarkdownHeader();
    for (const RealismRow& row : rows) table += row.Markdown();
    WriteTextAtomically((fs::path(output_dir) / "realism.md").string(), table);
  }
  return rows;
}

}  // namespace celestim
