// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Jobs, the renderer, its frames, images on disk and generated models.

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>

#include "core/config_io.h"
#include "core/corto_import.h"
#include "core/default_scene.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/model_config.h"
#include "core/model_generator.h"
#include "core/model_io.h"
#include "core/render_job.h"
#include "python/py_support.h"
#include "render/job_runner.h"
#include "render/scene_builder.h"

namespace celestim::python {
namespace {

// pybind11 holders are of non-const types; a Job is never changed after it is made.
using JobPtr = std::shared_ptr<RenderJob>;

// ---- jobs -----------------------------------------------------------------------------------

JobPtr LoadJob(const py::object& scene,
               const py::object& geometry,
               const py::sequence& bodies,
               double corto_unit_m) {
  RenderJobInputs inputs;
  inputs.scene = InputOf(scene, "scene (dict)");
  if (!geometry.is_none()) inputs.geometry = InputOf(geometry, "geometry (dict)");
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    inputs.bodies.push_back(InputOf(bodies[b], "bodies[" + std::to_string(b) + "] (dict)"));
  }
  inputs.corto_unit_m = corto_unit_m;
  py::gil_scoped_release release;
  return std::make_shared<RenderJob>(MakeRenderJob(inputs));
}

// A scene in either format, as LoadRenderJob reads it (a CORTO scene's warnings appended).
SceneDesc SceneOf(const py::object& object, std::vector<std::string>* warnings) {
  std::string source;
  const nlohmann::json json = JsonOfInput(object, &source, "scene (dict)");
  if (IsCortoScene(json)) {
    CortoScene corto = ImportCortoScene(json, source);
    if (warnings) warnings->insert(warnings->end(), corto.warnings.begin(), corto.warnings.end());
    return corto.scene;
  }
  return ReadScene(json, source);
}

JobPtr WithScene(const RenderJob& job, const py::object& scene) {
  auto copy = std::make_shared<RenderJob>(job);
  copy->scene = SceneOf(scene, &copy->warnings);
  return copy;
}

py::list BodiesJson(const RenderJob& job) {
  py::list bodies;
  for (const BodyDesc& body : job.bodies) bodies.append(FromJson(BodyToJson(body)));
  return bodies;
}

// ---- frames ---------------------------------------------------------------------------------

// A rendered frame; the electrons and the digital image are developed on first use.
class Frame {
 public:
  Frame(RenderedFrame frame, SceneDesc scene, std::optional<std::size_t> index)
      : frame_(std::move(frame)), scene_(std::move(scene)), index_(index) {}

  py::array Radiance() const { return ToArray(frame_.radiance); }
  py::array Image() { return ToArray(Developed().digital); }
  py::object Electrons() {
    const cv::Mat& electrons = Developed().electrons;
    return electrons.empty() ? py::object(py::none()) : py::object(ToArray(electrons));
  }
  py::dict Labels() const {
    py::dict labels;
    for (const auto& [key, map] : frame_.labels) labels[py::str(key)] = ToArray(map);
    return labels;
  }
  py::object L1() const {
    if (frame_.l1.is_null()) return py::none();
    return FromJson(index_ ? L1RecordOfSample(frame_.l1, *index_) : frame_.l1);
  }
  py::dict Stats() const {
    const RenderStats& s = frame_.stats;
    py::dict stats;
    stats["seconds"] = s.seconds;
    stats["primary_rays"] = s.primary_rays;
    stats["shadow_rays"] = s.shadow_rays;
    stats["bounce_rays"] = s.bounce_rays;
    stats["hit_pixels"] = s.hit_pixels;
    stats["point_bodies"] = s.point_bodies;
    stats["refined_pixels"] = s.refined_pixels;
    stats["unconverged_pixels"] = s.unconverged_pixels;
    stats["amplified_triangles"] = s.amplified_triangles;
    stats["amplify_seconds"] = s.amplify_seconds;
    return stats;
  }
  py::object Index() const { return index_ ? py::cast(*index_) : py::none(); }

 private:
  const DevelopedFrame& Developed() {
    std::call_once(developed_once_, [this] {
      py::gil_scoped_release release;
      developed_ = DevelopFrame(scene_, frame_.radiance);
    });
    return developed_;
  }

  RenderedFrame frame_;
  SceneDesc scene_;
  std::optional<std::size_t> index_;
  std::once_flag developed_once_;
  DevelopedFrame developed_;
};

// ---- the renderer -----------------------------------------------------------------------------

class PyRenderer {
 public:
  PyRenderer(JobPtr job, int threads) : job_(std::move(job)) {
    py::gil_scoped_release release;
    renderer_ = BuildRenderer(*job_, threads);
  }

  std::unique_ptr<Frame> Render(const py::object& sample, const py::object& scene_override) const {
    std::optional<std::size_t> index;
    GeometrySample pose_set;
    if (py::isinstance<py::int_>(sample)) {
      const auto i = py::cast<long long>(sample);
      const std::size_t n = job_->geometry.samples.size();
      if (i < 0 || static_cast<std::size_t>(i) >= n) {
        throw py::index_error("sample " + std::to_string(i) + " out of the " + std::to_string(n) +
                              " samples of " +
                              (job_->geometry.source_file.empty() ? std::string("the job")
                                                                  : job_->geometry.source_file));
      }
      index = static_cast<std::size_t>(i);
      pose_set = job_->geometry.samples[*index];
    } else if (IsMapping(sample)) {
      pose_set = GeometrySampleOf(sample);
    } else {
      throw py::type_error("sample: expected an index or a dict of one geometry sample");
    }
    SceneDesc scene = scene_override.is_none() ? job_->scene : SceneOf(scene_override, nullptr);
    RenderedFrame frame;
    {
      py::gil_scoped_release release;
      try {
        frame = renderer_->Render(scene, pose_set);
      } catch (const InputError& e) {
        if (!index) throw;
        throw InputError(job_->geometry.source_file + ": sample " + std::to_string(*index) + ": " +
                         e.what());
      }
    }
    return std::make_unique<Frame>(std::move(frame), std::move(scene), index);
  }

  const RenderJob& job() const { return *job_; }
  int NumBodies() const { return renderer_->NumBodies(); }
  int NumMeshes() const { return renderer_->NumMeshes(); }

 private:
  JobPtr job_;
  std::unique_ptr<Renderer> renderer_;
};

// ---- runs written to disk -----------------------------------------------------------------------

py::dict RunJob(const RenderJob& job,
                const py::object& output_dir,
                bool resume,
                int threads,
                const py::object& progress) {
  JobRunOptions options;
  options.output_dir = PathOf(output_dir);
  options.resume = resume;
  options.num_threads = threads;
  options.progress = false;
  options.on_sample = ProgressCallback(progress);
  JobRunResult result;
  {
    py::gil_scoped_release release;
    result = RunRenderJob(job, options);
  }
  py::list samples;
  for (const SampleResult& s : result.samples) {
    py::dict sample;
    sample["index"] = s.index;
    sample["skipped"] = s.skipped;
    sample["seconds"] = s.stats.seconds;
    sample["hit_pixels"] = s.stats.hit_pixels;
    sample["max_radiance"] = s.max_radiance;
    sample["files"] = s.files.All();
    samples.append(sample);
  }
  py::dict out;
  out["samples"] = samples;
  out["stopped"] = result.stopped;
  out["build_seconds"] = result.build_seconds;
  out["total_faces"] = result.total_faces;
  return out;
}

// ---- generated models
// -----------------------------------------------------------------------------

struct Model {
  std::shared_ptr<const GeneratedBody> body;
  ModelConfig config;
};

Model GenerateModel(const py::object& config_input) {
  std::string source;
  const nlohmann::json json = JsonOfInput(config_input, &source, "model (dict)");
  Model model;
  model.config = ReadModelConfig(json, source);
  py::gil_scoped_release release;
  model.body = std::make_shared<const GeneratedBody>(GenerateBody(model.config));
  return model;
}

py::array Vertices(const TriangleMesh& mesh) {
  py::array_t<double> out({static_cast<py::ssize_t>(mesh.NumVertices()), py::ssize_t{3}});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < mesh.NumVertices(); ++i) {
    for (int k = 0; k < 3; ++k) view(static_cast<py::ssize_t>(i), k) = mesh.vertices_m[i][k];
  }
  return out;
}

py::array Faces(const TriangleMesh& mesh) {
  py::array_t<std::int32_t> out({static_cast<py::ssize_t>(mesh.NumFaces()), py::ssize_t{3}});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) view(static_cast<py::ssize_t>(f), k) = mesh.faces[f][k];
  }
  return out;
}

}  // namespace

void BindRender(py::module_& m) {
  py::class_<RenderJob, JobPtr>(m,
                                "Job",
                                "A scene, a geometry of N samples and the bodies, read and checked "
                                "as `celestim render` reads them (load_job, load_scenario, "
                                "demo_job).")
      .def_property_readonly(
          "scene",
          [](const RenderJob& job) { return FromJson(SceneToJson(job.scene)); },
          "The scene as native Scene JSON (a dict load_job accepts back).")
      .def_property_readonly(
          "geometry",
          [](const RenderJob& job) { return FromJson(GeometryToJson(job.geometry)); },
          "The geometry as native Geometry JSON.")
      .def_property_readonly("bodies", &BodiesJson, "The bodies as native Body JSON dicts.")
      .def_property_readonly("num_samples",
                             [](const RenderJob& job) { return job.geometry.samples.size(); })
      .def_property_readonly(
          "warnings",
          [](const RenderJob& job) { return job.warnings; },
          "Settings read but not reproduced (e.g. from CORTO files).")
      .def_property_readonly(
          "label_keys",
          [](const RenderJob& job) { return LabelOutputKeys(job); },
          "The label maps a frame holds, as Frame.labels keys.")
      .def("with_scene",
           &WithScene,
           py::arg("scene"),
           "The same geometry and bodies with another scene (a path or a dict).")
      .def("__repr__", [](const RenderJob& job) {
        return "<celestim.Job: " + std::to_string(job.scene.camera.width()) + "×" +
               std::to_string(job.scene.camera.height()) + ", " +
               std::to_string(job.geometry.samples.size()) + " samples, " +
               std::to_string(job.bodies.size()) + " bodies>";
      });

  m.def("load_job",
        &LoadJob,
        py::arg("scene"),
        py::arg("geometry") = py::none(),
        py::arg("bodies") = py::list(),
        py::arg("corto_unit_m") = 1.0,
        "A job from a Scene, a Geometry and Body inputs, each a path or a dict (native or CORTO "
        "JSON; a body may also be a shape file). Raises the CLI's errors: ConfigError, "
        "MissingFileError, InputError.");
  m.def(
      "load_scenario",
      [](const py::object& folder, double corto_unit_m) {
        const std::string dir = PathOf(folder);
        py::gil_scoped_release release;
        return std::make_shared<RenderJob>(LoadRenderJob(FindScenarioFiles(dir, corto_unit_m)));
      },
      py::arg("folder"),
      py::arg("corto_unit_m") = 1.0,
      "A job from a scenario folder: celestim's (scene.json, geometry.json, body*.json) or "
      "CORTO's (scene/, geometry/, body/).");
  m.def(
      "label_names",
      [] { return KnownLabels(); },
      "Every label a scene may ask for in outputs.labels (`celestim labels`).");
  m.def(
      "demo_job",
      [](bool stars) {
        py::gil_scoped_release release;
        return std::make_shared<RenderJob>(stars ? MakeStarTrackerDemoJob() : MakeDemoJob());
      },
      py::arg("stars") = false,
      "The embedded demo of `celestim demo`: a generated 1 km asteroid, 1024² camera; with "
      "stars=True the star-tracker scene of `celestim demo --stars` (docs/stars.md).");

  py::class_<Frame>(m, "Frame", "One rendered sample. Arrays share the frame's memory (no copy).")
      .def_property_readonly("radiance", &Frame::Radiance, "float32 H×W, W m⁻² sr⁻¹.")
      .def_property_readonly(
          "image", &Frame::Image, "The digital image (uint8 or uint16): img/NNNNNN.png's pixels.")
      .def_property_readonly(
          "electrons", &Frame::Electrons, "float32 electrons per pixel, or None without a sensor.")
      .def_property_readonly(
          "labels", &Frame::Labels, "The label maps asked for, by output key (labels/KEY).")
      .def_property_readonly(
          "l1", &Frame::L1, "The L1 record (dict) when \"l1\" is asked, else None.")
      .def_property_readonly(
          "stats", &Frame::Stats, "Rays, body pixels and wall time of the render.")
      .def_property_readonly("sample", &Frame::Index, "The sample index, None for a dict sample.");

  py::class_<PyRenderer>(m,
                         "Renderer",
                         "Embree renderer of a job's bodies: meshes and BVHs are built once, then "
                         "every render() reuses them. render() releases the GIL; several threads "
                         "may render on one Renderer at once.")
      .def(py::init<JobPtr, int>(), py::arg("job"), py::arg("threads") = 0)
      .def(
          "render",
          &PyRenderer::Render,
          py::arg("sample") = 0,
          py::arg("scene") = py::none(),
          "Renders a sample: an index into the job's geometry or a dict of one geometry sample "
          "({\"camera\": ..., \"bodies\": [...], \"sun\": ...}); `scene` (a path or dict) replaces "
          "the job's scene for this call.")
      .def_property_readonly("job", [](const PyRenderer& r) { return r.job(); })
      .def_property_readonly("num_bodies", &PyRenderer::NumBodies)
      .def_property_readonly("num_meshes", &PyRenderer::NumMeshes);

  m.def("render_job",
        &RunJob,
        py::arg("job"),
        py::arg("output_dir"),
        py::arg("resume") = false,
        py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        "Renders every sample into a folder as `celestim render` does (img/, labels/, l1/, "
        "manifest.jsonl); progress(done, total) after each sample.");

  m.def(
      "read_image",
      [](const py::object& path) {
        const std::string file = PathOf(path);
        cv::Mat image;
        {
          py::gil_scoped_release release;
          image = ReadImage(file);
        }
        return ToArray(image);
      },
      py::arg("path"),
      "An image file as it is stored (8/16-bit PNG, float TIFF, and what OpenCV reads).");
  m.def(
      "write_image",
      [](const py::object& path, const py::object& array) {
        py::object keep;
        const cv::Mat image = ViewOf(array, keep, "write_image");
        const std::string file = PathOf(path);
        py::gil_scoped_release release;
        if (image.depth() == CV_32F) {
          WriteFloatTiff(file, image);
        } else {
          WritePng(file, image);
        }
      },
      py::arg("path"),
      py::arg("image"),
      "Writes atomically: float32 as TIFF, 8/16-bit as PNG.");

  py::class_<Model>(m, "Model", "A generated body (Model JSON, docs/model.md).")
      .def_property_readonly(
          "vertices",
          [](const Model& model) { return Vertices(model.body->surface); },
          "N×3 float64, body frame, metres.")
      .def_property_readonly(
          "faces", [](const Model& model) { return Faces(model.body->surface); }, "M×3 int32.")
      .def_property_readonly("num_craters",
                             [](const Model& model) { return model.body->craters.size(); })
      .def_property_readonly(
          "num_boulders", [](const Model& model) { return model.body->boulders.boulders.size(); })
      .def_property_readonly(
          "craters",
          [](const Model& model) { return FromJson(CraterCatalogueToJson(model.body->craters)); })
      .def_property_readonly(
          "report",
          [](const Model& model) { return FromJson(ModelReportToJson(model.body->report)); })
      .def(
          "save",
          [](const Model& model, const py::object& folder, const std::string& surface_format) {
            const std::string dir = PathOf(folder);
            py::gil_scoped_release release;
            return WriteGeneratedBody(*model.body, model.config, dir, surface_format);
          },
          py::arg("folder"),
          py::arg("surface_format") = "obj",
          "Writes the files of `celestim model generate` into a folder; returns their paths.");
  m.def("generate_model",
        &GenerateModel,
        py::arg("config"),
        "A procedural body from a Model JSON (a path or a dict).");
}

}  // namespace celestim::python
