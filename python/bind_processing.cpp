// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Image processing on arrays: the noise chain and the sensor, S0 → S2 post-processing with its
// transform record, and the validation metrics and pipeline.

#include <pybind11/stl.h>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "noise/noise_config.h"
#include "noise/noise_pipeline.h"
#include "noise/sensor_model.h"
#include "postproc/labels.h"
#include "postproc/pipeline.h"
#include "postproc/runner.h"
#include "postproc/transform.h"
#include "python/py_support.h"
#include "validation/metrics.h"
#include "validation/pipeline.h"

namespace celestim::python {
namespace {

// ---- noise ----------------------------------------------------------------------------------

NoiseConfig NoiseConfigOf(const py::object& config) {
  if (IsMapping(config)) return ReadNoiseConfig(ToJson(config), "noise (dict)");
  return LoadNoiseConfig(PathOf(config));
}

py::tuple ApplyNoiseTo(const py::object& image_in,
                       const py::object& config_in,
                       std::uint64_t seed,
                       const py::object& name) {
  const NoiseConfig config = NoiseConfigOf(config_in);
  // As `celestim noise`: the image seed comes from the run seed and the file name.
  const std::uint64_t image_seed = name.is_none() ? seed : ImageSeed(seed, PathOf(name));
  py::object keep;
  const cv::Mat image = ViewOf(image_in, keep, "apply_noise: image");
  SampledNoiseOptions sampled;
  NoiseOutput noisy;
  {
    py::gil_scoped_release release;
    sampled = SampleNoiseOptions(config, image_seed);
    noisy = ApplyNoise(image, sampled.options, image_seed);
  }
  nlohmann::json drawn = nlohmann::json::object();
  for (const SampledParameter& p : sampled.sampled) drawn[p.path] = p.value;
  nlohmann::json record = {{"run_seed", seed},
                           {"image_seed", image_seed},
                           {"noise", NoiseOptionsToJson(sampled.options)},
                           {"sampled", drawn},
                           {"full_scale", noisy.full_scale}};
  record.update(NoiseRecordToJson(noisy.record));
  return py::make_tuple(ToArray(noisy.image), FromJson(record));
}

py::array SimulateSensor(const py::object& electrons_in,
                         const py::object& sensor,
                         std::uint64_t frame_seed) {
  // The "sensor" block of a Noise JSON, read and checked by the Noise reader.
  const nlohmann::json json = {{"sensor", ToJson(sensor)}};
  const NoiseOptions options = ReadNoiseOptions(JsonReader(json, "sensor (dict)"));
  py::object keep;
  const cv::Mat electrons = ViewOf(electrons_in, keep, "simulate_sensor: electrons");
  cv::Mat frame;
  {
    py::gil_scoped_release release;
    frame = SimulateSensorFrame(electrons, *options.sensor, frame_seed);
  }
  return ToArray(frame);
}

// ---- post-processing --------------------------------------------------------------------------

PipelineOptions PipelineOptionsOf(const py::object& size,
                                  const std::string& threshold,
                                  double fixed_threshold,
                                  int num_blobs,
                                  const std::string& gamma,
                                  double box_margin,
                                  const std::string& padding,
                                  const std::string& background,
                                  double background_value,
                                  const std::string& interpolation) {
  PipelineOptions options;
  if (py::isinstance<py::int_>(size)) {
    options.output_width_px = options.output_height_px = py::cast<int>(size);
  } else {
    const auto [width, height] = py::cast<std::pair<int, int>>(size);
    options.output_width_px = width;
    options.output_height_px = height;
  }
  options.blobs.threshold_method = ParseThresholdMethod(threshold, "threshold");
  options.blobs.fixed_threshold = fixed_threshold;
  options.blobs.num_blobs = num_blobs;
  options.gamma_policy = ParseGammaPolicy(gamma, "gamma");
  options.box_margin = box_margin;
  options.padding = ParsePaddingPolicy(padding, "padding");
  options.background = ParseBackgroundMode(background, "background");
  options.background_value = background_value;
  options.image_interpolation = ParseInterpolation(interpolation, "interpolation");
  options.Check();
  return options;
}

Eigen::Vector2d Vector2Of(const py::handle& xy) {
  const auto v = py::cast<std::vector<double>>(xy);
  if (v.size() != 2)
    throw py::value_error("expected 2 numbers (x, y), got " + std::to_string(v.size()));
  return {v[0], v[1]};
}

Eigen::Vector3d Vector3Of(const py::handle& xyz) {
  const auto v = py::cast<std::vector<double>>(xyz);
  if (v.size() != 3) throw py::value_error("expected 3 numbers, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

py::tuple Postprocess(const py::object& image_in,
                      const PipelineOptions& options,
                      std::uint64_t seed,
                      std::uint64_t sample,
                      int repeat,
                      const py::object& detect_in) {
  py::object keep, keep_detect;
  const cv::Mat image = ViewOf(image_in, keep, "postprocess: image");
  if (detect_in.is_none()) {
    ProcessedImage processed;
    {
      py::gil_scoped_release release;
      processed = ProcessImage(image, options, PaddingKey{seed, sample, repeat});
    }
    return py::make_tuple(ToArray(processed.image_s2), processed.transform);
  }
  // The box from another image of the same view (a clean render or a mask, as CORTO's scripts
  // take it from mask_ID_1), the crop from this one.
  const cv::Mat detect = ViewOf(detect_in, keep_detect, "postprocess: detect_on");
  if (detect.size() != image.size()) {
    throw InputError("postprocess: detect_on is " + std::to_string(detect.cols) + "×" +
                     std::to_string(detect.rows) + ", the image " + std::to_string(image.cols) +
                     "×" + std::to_string(image.rows) + ": they must be images of one view");
  }
  PostprocTransform transform;
  cv::Mat image_s2;
  {
    py::gil_scoped_release release;
    PipelineWorkspace workspace;
    const BodyDetection detection = DetectBody(detect, options, workspace);
    transform = PlanTransform(detection, options, PaddingKey{seed, sample, repeat});
    TransformImage(image, transform, workspace, image_s2);
  }
  return py::make_tuple(ToArray(image_s2), transform);
}

py::dict PostprocessLabels(const py::dict& maps_in,
                           const PostprocTransform& transform,
                           const std::string& float_interpolation) {
  const Interpolation interpolation =
      ParseInterpolation(float_interpolation, "float_interpolation");
  std::vector<py::object> keep(maps_in.size());
  std::map<std::string, cv::Mat> maps_s0;
  std::size_t k = 0;
  for (const auto& [key, value] : maps_in) {
    const std::string name = py::cast<std::string>(key);
    maps_s0[name] = ViewOf(value, keep[k++], "postprocess_labels: " + name);
  }
  std::map<std::string, cv::Mat> maps_s2;
  {
    py::gil_scoped_release release;
    const cv::Mat coverage = BodyCoverage(maps_s0);
    PipelineWorkspace workspace;
    for (const auto& [name, map] : maps_s0) {
      TransformLabelMap(map,
                        coverage,
                        transform,
                        MapPolicyFor(name, map, interpolation),
                        workspace,
                        maps_s2[name]);
    }
  }
  py::dict out;
  for (auto& [name, map] : maps_s2) out[py::str(name)] = ToArray(map);
  return out;
}

py::object TransformL1(const py::object& l1, const PostprocTransform& transform) {
  const PointLabels s0 = ReadL1PointLabels(ToJson(l1), "l1 (dict)", transform.cob_s0_px);
  return FromJson(PointLabelsToJson(PointLabelsS0ToS2(s0, transform)));
}

void BindTransform(py::module_& m) {
  py::class_<PostprocTransform>(m,
                                "Transform",
                                "The record of one S0 → S1 → S2 step (paper Section 2.5, "
                                "Appendix A) and its exact point, length and position maps.")
      .def_property_readonly("source_size",
                             [](const PostprocTransform& t) {
                               return py::make_tuple(t.source_width_px, t.source_height_px);
                             })
      .def_property_readonly(
          "box",
          [](const PostprocTransform& t) {
            return py::make_tuple(t.box.u_px, t.box.v_px, t.box.width_px, t.box.height_px);
          },
          "Γ = (u, v, width, height) in S0 pixels.")
      .def_property_readonly(
          "gamma",
          [](const PostprocTransform& t) { return py::make_tuple(t.gamma_u_px, t.gamma_v_px); })
      .def_property_readonly(
          "alpha",
          [](const PostprocTransform& t) { return py::make_tuple(t.alpha_u_px, t.alpha_v_px); })
      .def_property_readonly("output_size",
                             [](const PostprocTransform& t) {
                               return py::make_tuple(t.output_width_px, t.output_height_px);
                             })
      .def_property_readonly("scale", &PostprocTransform::Scale, "s = M / γ.")
      .def_property_readonly("cob_s0_px",
                             [](const PostprocTransform& t) { return VectorArray(t.cob_s0_px); })
      .def_property_readonly("threshold", [](const PostprocTransform& t) { return t.threshold; })
      .def_property_readonly("padded", [](const PostprocTransform& t) { return t.padded; })
      .def(
          "to_dict",
          [](const PostprocTransform& t) { return FromJson(TransformToJson(t)); },
          "The record as transform/NNNNNN.json holds it.")
      .def_static(
          "from_dict",
          [](const py::object& record) {
            const nlohmann::json json = ToJson(record);
            return TransformFromJson(JsonReader(json, "transform (dict)"));
          },
          py::arg("record"))
      .def_static(
          "from_file",
          [](const py::object& path) { return ReadTransformFile(PathOf(path)); },
          py::arg("path"))
      .def("s0_to_s2",
           [](const PostprocTransform& t, const py::object& p) {
             return VectorArray(t.S0ToS2(Vector2Of(p)));
           })
      .def("s2_to_s0",
           [](const PostprocTransform& t, const py::object& p) {
             return VectorArray(t.S2ToS0(Vector2Of(p)));
           })
      .def("offset_s0_to_s2",
           [](const PostprocTransform& t, const py::object& d) {
             return VectorArray(t.OffsetS0ToS2(Vector2Of(d)));
           })
      .def("offset_s2_to_s0",
           [](const PostprocTransform& t, const py::object& d) {
             return VectorArray(t.OffsetS2ToS0(Vector2Of(d)));
           })
      .def("length_s0_to_s2", &PostprocTransform::LengthS0ToS2)
      .def("length_s2_to_s0", &PostprocTransform::LengthS2ToS0)
      .def("position_s0_to_s2",
           [](const PostprocTransform& t, const py::object& p) {
             return VectorArray(t.PositionS0ToS2(Vector3Of(p)));
           })
      .def("position_s2_to_s0", [](const PostprocTransform& t, const py::object& p) {
        return VectorArray(t.PositionS2ToS0(Vector3Of(p)));
      });
}

py::dict RunPostprocOn(const py::object& input_dir,
                       const py::object& output_dir,
                       const PipelineOptions& pipeline,
                       int repeat,
                       std::uint64_t seed,
                       const py::object& image_dir,
                       bool resume) {
  PostprocOptions options;
  options.input_dir = PathOf(input_dir);
  options.output_dir = PathOf(output_dir);
  if (!image_dir.is_none()) options.image_dir = PathOf(image_dir);
  options.pipeline = pipeline;
  options.repeat = repeat;
  options.seed = seed;
  options.resume = resume;
  options.progress = false;
  PostprocRunResult result;
  {
    py::gil_scoped_release release;
    result = RunPostproc(options);
  }
  py::list skipped;
  for (const SkippedInput& s : result.skipped) {
    skipped.append(py::dict(py::arg("sample") = s.source_sample,
                            py::arg("image") = s.image,
                            py::arg("reason") = s.reason));
  }
  py::dict out;
  out["inputs"] = result.inputs;
  out["outputs"] = result.samples.size();
  out["skipped"] = skipped;
  out["map_policies"] = result.map_policies;
  out["seconds"] = result.seconds;
  return out;
}

// ---- validation -------------------------------------------------------------------------------

// An image argument: an array (viewed) or a path (read).
cv::Mat ImageOf(const py::handle& object, py::object& keep, const std::string& what) {
  if (py::isinstance<py::array>(object)) return ViewOf(object, keep, what);
  return ReadImage(PathOf(object));
}

py::dict ScoreToDict(const CandidateScore& c) {
  py::dict d;
  d["id"] = c.id;
  d["ssim"] = c.ssim;
  d["nrmse"] = c.nrmse;
  d["noise_sigma"] = c.noise_sigma;
  d["gaussian_mean"] = c.noise.gaussian_mean;
  d["gaussian_variance"] = c.noise.gaussian_variance;
  d["blur_sigma_px"] = c.noise.blur_sigma_px;
  d["brightness_gain"] = c.noise.brightness_gain;
  return d;
}

py::dict Validate(const py::object& real_in,
                  const py::sequence& templates_in,
                  const py::object& report_dir,
                  int top_m,
                  int top_l,
                  std::uint64_t seed,
                  bool match_noise_level) {
  py::object keep;
  const cv::Mat real = ImageOf(real_in, keep, "validate: real").clone();
  // Templates are loaded on worker threads without the GIL: arrays are copied here, files are
  // read there (on demand, as the pipeline wants).
  std::vector<TemplateSource> templates;
  for (std::size_t i = 0; i < templates_in.size(); ++i) {
    const py::handle t = templates_in[i];
    if (py::isinstance<py::array>(t)) {
      py::object held;
      const cv::Mat image =
          ViewOf(t, held, "validate: templates[" + std::to_string(i) + "]").clone();
      templates.push_back({"template_" + std::to_string(i), [image] { return image; }});
    } else {
      const std::string path = PathOf(t);
      templates.push_back({path, [path] { return ReadImage(path); }});
    }
  }
  ValidationOptions options;
  options.top_m = top_m;
  options.top_l = top_l;
  options.seed = seed;
  options.match_noise_level = match_noise_level;
  const std::string dir = report_dir.is_none() ? std::string() : PathOf(report_dir);
  ValidationReport report;
  {
    py::gil_scoped_release release;
    report = RunValidation(real, templates, options);
    if (!dir.empty()) WriteValidationReport(report, real, templates, options, dir);
  }
  py::list scores;
  for (const TemplateScore& s : report.templates) {
    py::dict d;
    d["id"] = s.id;
    d["usable"] = s.usable;
    d["problem"] = s.problem;
    d["ncc_peak"] = s.ncc_peak;
    d["offset"] = py::make_tuple(s.subpixel_x, s.subpixel_y);
    d["nrmse"] = s.nrmse;
    scores.append(d);
  }
  py::list best;
  for (const CandidateScore& c : report.best) best.append(ScoreToDict(c));
  py::dict out;
  out["templates"] = scores;
  out["best"] = best;
  out["candidates"] = report.candidates.size();
  return out;
}

}  // namespace

void BindProcessing(py::module_& m) {
  m.def("apply_noise",
        &ApplyNoiseTo,
        py::arg("image"),
        py::arg("config"),
        py::arg("seed") = 0,
        py::arg("name") = py::none(),
        "The Noise JSON's chain (a path or a dict; celestim blocks or CORTO's flat parameters) on "
        "an image. `seed` is the run seed; with `name` (the image's file name) the image seed is "
        "`celestim noise`'s, so the result is that command's output. Returns (image, record).");
  m.def("simulate_sensor",
        &SimulateSensor,
        py::arg("electrons"),
        py::arg("sensor"),
        py::arg("frame_seed") = 0,
        "EMVA 1288 sensor frame from mean electrons (float32); `sensor` is a Noise JSON \"sensor\" "
        "block as a dict.");

  BindTransform(m);
  m.def(
      "postprocess",
      [](const py::object& image,
         const py::object& size,
         std::uint64_t seed,
         std::uint64_t sample,
         int repeat,
         const std::string& threshold,
         double fixed_threshold,
         int num_blobs,
         const std::string& gamma,
         double box_margin,
         const std::string& padding,
         const std::string& background,
         double background_value,
         const std::string& interpolation,
         const py::object& detect_on) {
        return Postprocess(image,
                           PipelineOptionsOf(size,
                                             threshold,
                                             fixed_threshold,
                                             num_blobs,
                                             gamma,
                                             box_margin,
                                             padding,
                                             background,
                                             background_value,
                                             interpolation),
                           seed,
                           sample,
                           repeat,
                           detect_on);
      },
      py::arg("image"),
      py::arg("size") = 128,
      py::arg("seed") = 0,
      py::arg("sample") = 0,
      py::arg("repeat") = 0,
      py::arg("threshold") = "otsu",
      py::arg("fixed_threshold") = 0.0,
      py::arg("num_blobs") = 1,
      py::arg("gamma") = "tight",
      py::arg("box_margin") = 1.0,
      py::arg("padding") = "within_image",
      py::arg("background") = "fixed",
      py::arg("background_value") = 0.0,
      py::arg("interpolation") = "area",
      py::arg("detect_on") = py::none(),
      "S0 → S1 → S2 (paper Section 2.5): the body's box, a padding drawn from (seed, sample, "
      "repeat), the crop and the resize to `size` (M or (M_u, M_v)). Returns (image_s2, "
      "Transform); the same arguments give `celestim postproc`'s output. `detect_on`: find the "
      "box on this image of the same view instead (a clean render or a mask).");
  m.def("postprocess_labels",
        &PostprocessLabels,
        py::arg("labels"),
        py::arg("transform"),
        py::arg("float_interpolation") = "area",
        "Label maps (Frame.labels) moved to S2 with the policies of `celestim postproc`.");
  m.def("transform_l1",
        &TransformL1,
        py::arg("l1"),
        py::arg("transform"),
        "The L1 point labels of a frame moved to S2 (A1–A14): l1_s2/NNNNNN.json's record.");
  m.def(
      "run_postproc",
      [](const py::object& input_dir,
         const py::object& output_dir,
         const py::object& size,
         int repeat,
         std::uint64_t seed,
         const py::object& image_dir,
         bool resume,
         const std::string& threshold,
         const std::string& padding) {
        return RunPostprocOn(
            input_dir,
            output_dir,
            PipelineOptionsOf(size, threshold, 0.0, 1, "tight", 1.0, padding, "fixed", 0.0, "area"),
            repeat,
            seed,
            image_dir,
            resume);
      },
      py::arg("input_dir"),
      py::arg("output_dir"),
      py::arg("size") = 128,
      py::arg("repeat") = 1,
      py::arg("seed") = 0,
      py::arg("image_dir") = py::none(),
      py::arg("resume") = false,
      py::arg("threshold") = "otsu",
      py::arg("padding") = "within_image",
      "`celestim postproc` on a rendered dataset folder.");

  m.def(
      "ssim",
      [](const py::object& a, const py::object& b, bool matlab) {
        py::object ka, kb;
        const cv::Mat ma = ViewOf(a, ka, "ssim: a"), mb = ViewOf(b, kb, "ssim: b");
        py::gil_scoped_release release;
        return Ssim(ma, mb, matlab ? SsimOptions::Matlab() : SsimOptions{});
      },
      py::arg("a"),
      py::arg("b"),
      py::arg("matlab") = false,
      "Mean SSIM (Wang et al. 2004) on [0, 1] images; matlab=True: MATLAB's ssim (replicated "
      "border), as the CORTO paper used.");
  m.def(
      "nrmse",
      [](const py::object& t, const py::object& r) {
        py::object kt, kr;
        const cv::Mat mt = ViewOf(t, kt, "nrmse: template"), mr = ViewOf(r, kr, "nrmse: real");
        return Nrmse(mt, mr);
      },
      py::arg("template"),
      py::arg("real"),
      "NRMSE as the paper's eq. 2.");
  m.def(
      "match_ncc",
      [](const py::object& image, const py::object& templ) {
        py::object ki, kt;
        const cv::Mat mi = ViewOf(image, ki, "match_ncc: image"),
                      mt = ViewOf(templ, kt, "match_ncc: template");
        NccMatch match;
        {
          py::gil_scoped_release release;
          match = MatchNcc(mi, mt);
        }
        py::dict d;
        d["peak"] = match.peak;
        d["offset"] = py::make_tuple(match.offset_x, match.offset_y);
        d["subpixel"] = py::make_tuple(match.subpixel_x, match.subpixel_y);
        return d;
      },
      py::arg("image"),
      py::arg("template"),
      "Best normalised cross-correlation match (eq. 1) of a template in an image.");
  m.def(
      "noise_sigma",
      [](const py::object& image) {
        py::object keep;
        return EstimateNoiseSigma(ViewOf(image, keep, "noise_sigma: image"));
      },
      py::arg("image"),
      "Robust standard deviation of white noise in an image (Immerkær).");
  m.def("validate",
        &Validate,
        py::arg("real"),
        py::arg("templates"),
        py::arg("report_dir") = py::none(),
        py::arg("top_m") = 10,
        py::arg("top_l") = 5,
        py::arg("seed") = 0,
        py::arg("match_noise_level") = true,
        "The validation pipeline (paper Section 3.1): NCC alignment, NRMSE ranking, Table 1's "
        "noise grid and SSIM. Templates are arrays or image paths; with report_dir the report "
        "files of `celestim validate` are written there.");
}

}  // namespace celestim::python
