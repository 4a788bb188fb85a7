// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "validation/template_sources.h"

#include <glob.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/reflectance_catalog.h"
#include "core/sample_layout.h"
#include "render/renderer.h"
#include "render/scene_builder.h"

namespace celestim {
namespace {

bool IsImageFile(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(
      ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".jpg" || ext == ".jpeg" ||
         ext == ".pgm" || ext == ".exr";
}

TemplateSource FileTemplate(const std::string& path) {
  return {path, [path] {
            cv::Mat image = ReadImage(path);
            if (image.channels() != 1)
              throw InputError(path + ": templates must be single-channel");
            return image;
          }};
}

}  // namespace

std::vector<TemplateSource> TemplatesFromFiles(const std::string& folder_or_glob) {
  std::vector<std::string> paths;
  if (HasManifest(folder_or_glob)) {
    // A dataset (`celestim render`, `hil run`, `dataset generate`, `celestim postproc`): its
    // samples' images in sample order, wherever the layout keeps them.
    std::vector<TemplateSource> templates;
    for (const ManifestSample& sample : ReadManifest(folder_or_glob)) {
      templates.push_back(FileTemplate(sample.Image()));
    }
    if (templates.empty())
      throw InputError(folder_or_glob + ": the dataset's manifest lists no sample");
    return templates;
  }
  if (std::filesystem::is_directory(folder_or_glob)) {
    for (const auto& entry : std::filesystem::directory_iterator(folder_or_glob)) {
      if (entry.is_regular_file() && IsImageFile(entry.path()))
        paths.push_back(entry.path().string());
    }
  } else {
    glob_t matches{};
    if (::glob(folder_or_glob.c_str(), 0, nullptr, &matches) == 0) {
      for (std::size_t i = 0; i < matches.gl_pathc; ++i) paths.push_back(matches.gl_pathv[i]);
    }
    ::globfree(&matches);
  }
  std::sort(paths.begin(), paths.end());
  if (paths.empty()) throw InputError(folder_or_glob + ": no template images found");
  std::vector<TemplateSource> templates;
  for (const std::string& path : paths) templates.push_back(FileTemplate(path));
  return templates;
}

TemplateSweep ReadTemplateSweep(const std::string& path) {
  const nlohmann::json json = ParseJsonFile(path);
  const JsonReader root(json, path);
  TemplateSweep sweep;
  const JsonReader models = root.Child("models");
  for (std::size_t i = 0; i < models.ArraySize(); ++i) {
    const JsonReader entry = models.Element(i);
    ReflectanceDesc model;
    model.model = entry.String("model");
    const auto& catalog = KnownReflectanceModels();
    const auto known = catalog.find(model.model);
    if (known == catalog.end()) entry.FailMember("model", "unknown reflectance model");
    model.parameters.clear();
    for (const auto& [name, value] : entry.value().items()) {
      if (name == "model") continue;
      model.parameters[name] = entry.Number(name);
      (void)value;
    }
    entry.CheckAllKeysRead();
    sweep.models.push_back(model);
  }
  auto numbers = [&](const char* key) {
    std::vector<double> values;
    const JsonReader list = root.Child(key);
    for (std::size_t i = 0; i < list.ArraySize(); ++i)
      values.push_back(list.Element(i).AsFiniteNumber());
    if (values.empty()) list.Fail("needs at least one value");
    return values;
  };
  sweep.albedos = numbers("albedo");
  sweep.irradiances_W_m2 = numbers("irradiance_W_m2");
  if (sweep.models.empty()) models.Fail("needs at least one model");
  root.CheckAllKeysRead();
  return sweep;
}

std::vector<TemplateSource> TemplatesFromSweep(const RenderJob& job, const TemplateSweep& sweep) {
  if (job.bodies.size() != 1)
    throw InputError("template sweep: the job must have exactly one body");
  CheckRenderJob(job);
  // One mesh for every template, built on first use; renders are serialised on one renderer
  // per template because materials differ (the BVH is shared through the mesh).
  auto meshes = std::make_shared<BodyGeometryCache>();
  std::vector<TemplateSource> templates;
  for (const ReflectanceDesc& base : sweep.models) {
    for (double albedo : sweep.albedos) {
      for (double irradiance : sweep.irradiances_W_m2) {
        ReflectanceDesc material = base;
        if (material.model == "hapke") {
          material.parameters["w"] = albedo;
        } else if (material.model != "rolo") {
          material.parameters["albedo"] = albedo;
        }
        char id[160];
        std::snprintf(
            id, sizeof(id), "%s_albedo%g_E%g", material.model.c_str(), albedo, irradiance);
        templates.push_back({id, [job, material, irradiance, meshes] {
                               BodyDesc body = job.bodies[0];
                               body.material = material;
                               SceneDesc scene = job.scene;
                               scene.sun.irradiance_W_m2 = irradiance;
                               scene.outputs.labels.clear();
                               Renderer renderer(1);  // the pipeline runs templates in parallel
                               AddBody(renderer, meshes->Get(job.bodies[0]), body);
                               cv::Mat radiance =
                                   renderer.Render(scene, job.geometry.samples[0]).radiance;
                               cv::Mat unit = radiance / job.scene.RadianceFullScale();
                               return cv::Mat(cv::min(cv::max(unit, 0.0f), 1.0f));
                             }});
      }
    }
  }
  return templates;
}

}  // namespace celestim
