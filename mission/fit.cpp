// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mission/fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/reflectance_catalog.h"
#include "render/photometry.h"
#include "render/psf.h"
#include "render/renderer.h"
#include "render/scene_builder.h"
#include "validation/metrics.h"

namespace celestim {
namespace {

// The camera at k × the resolution: the same rays through k² sub-pixels of each pixel.
CameraModel Supersampled(const CameraModel& c, int k) {
  return CameraModel(c.width() * k,
                     c.height() * k,
                     c.fx() * k,
                     c.fy() * k,
                     c.cx() * k,
                     c.cy() * k,
                     c.distortion());
}

cv::Mat AreaBinned(const cv::Mat& image, int factor) {
  if (factor == 1) return image;
  cv::Mat out;
  cv::resize(image, out, cv::Size(image.cols / factor, image.rows / factor), 0, 0, cv::INTER_AREA);
  return out;
}

// The viewing geometry of every fine pixel: cos i, cos e, cos g where the body is seen and lit.
struct AngleMaps {
  std::vector<int> index;  // fine-pixel index of each lit sample
  std::vector<double> mu0, mu, cos_phase;
  cv::Size size;
};

AngleMaps RenderAngles(const RenderJob& job, int supersampling, int num_threads) {
  if (job.bodies.empty() || job.geometry.samples.empty()) {
    throw InputError("fit: the scene has no body or no sample");
  }
  RenderJob one = job;
  one.bodies.resize(1);
  one.geometry.samples.resize(1);
  one.geometry.samples[0].bodies.resize(1);
  SceneDesc& scene = one.scene;
  scene.camera = Supersampled(job.scene.camera, supersampling);
  scene.outputs.labels = {"incidence", "emission", "phase", "mask_lit"};
  scene.render.samples_per_pixel = 1;
  scene.render.min_resolved_diameter_px = 0;
  scene.optics = OpticsDesc{};
  // "auto" normals decide by facet size in pixels: the same facets at k × the resolution.
  one.bodies[0].shape.smooth_above_facet_px *= supersampling;
  const std::unique_ptr<Renderer> renderer = BuildRenderer(one, num_threads);
  const RenderedFrame frame = renderer->Render(scene, one.geometry.samples[0]);
  const cv::Mat& incidence = frame.labels.at("incidence");
  const cv::Mat& emission = frame.labels.at("emission");
  const cv::Mat& phase = frame.labels.at("phase");
  const cv::Mat& lit = frame.labels.at("mask_lit/" + one.bodies[0].name);
  AngleMaps maps;
  maps.size = incidence.size();
  for (int r = 0; r < incidence.rows; ++r) {
    for (int c = 0; c < incidence.cols; ++c) {
      if (lit.at<std::uint8_t>(r, c) == 0) continue;
      maps.index.push_back(r * incidence.cols + c);
      maps.mu0.push_back(std::cos(incidence.at<float>(r, c)));
      maps.mu.push_back(std::cos(emission.at<float>(r, c)));
      maps.cos_phase.push_back(std::cos(phase.at<float>(r, c)));
    }
  }
  if (maps.index.empty()) throw InputError("fit: no sunlit point of the body is in view");
  return maps;
}

// Keys' cubic convolution weights (a = −0.5) of the 4 samples around a point at fraction t.
std::array<double, 4> CubicWeights(double t) {
  const auto w = [](double x) {
    x = std::abs(x);
    if (x < 1) return (1.5 * x - 2.5) * x * x + 1;
    if (x < 2) return ((-0.5 * x + 2.5) * x - 4) * x + 2;
    return 0.0;
  };
  return {w(t + 1), w(t), w(1 - t), w(2 - t)};
}

// `image` moved by (dx, dy) pixels: out(x, y) = in(x − dx, y − dy), cubic in double precision
// and continuous in the shift (OpenCV's warpAffine quantises positions to 1/32 px, which would
// leave LM a zero derivative), borders replicated.
cv::Mat Shifted(const cv::Mat& image, double dx, double dy) {
  const auto shift_rows = [](const cv::Mat& in, double d) {
    cv::Mat out(in.size(), CV_64F);
    const double source = -d;
    const int base = static_cast<int>(std::floor(source));
    const std::array<double, 4> w = CubicWeights(source - base);
    for (int r = 0; r < in.rows; ++r) {
      const double* src = in.ptr<double>(r);
      double* dst = out.ptr<double>(r);
      for (int c = 0; c < in.cols; ++c) {
        double sum = 0;
        for (int k = 0; k < 4; ++k) {
          sum += w[static_cast<std::size_t>(k)] * src[std::clamp(c + base + k - 1, 0, in.cols - 1)];
        }
        dst[c] = sum;
      }
    }
    return out;
  };
  const cv::Mat along_x = dx != 0 ? shift_rows(image, dx) : image;
  if (dy == 0) return along_x;
  cv::Mat transposed = along_x.t();
  return shift_rows(transposed, dy).t();
}

struct FreeParameter {
  std::string name;
  double min_value, max_value, default_value;
};

// The forward model and its residuals against the real frame, for Eigen's LM.
class FitProblem {
 public:
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  FitProblem(AngleMaps maps,
             const cv::Mat& real_compared,
             const FitOptions& options,
             std::vector<FreeParameter> model_parameters)
      : maps_(std::move(maps)),
        real_(real_compared),
        options_(options),
        model_parameters_(std::move(model_parameters)) {
    const int k = options.supersampling;
    // A fixed kernel radius keeps the model continuous in σ (a radius that grew with σ would
    // step); it covers 5σ up to twice the start (and at least 2 px).
    const double sigma_cover = std::max(2.0 * options.psf_sigma_start_px, 2.0);
    kernel_radius_ = static_cast<int>(std::ceil(5.0 * sigma_cover * k));
    const int border = options.border_px / options.bin_factor + 1;
    for (int r = border; r + border < real_.rows; ++r) {
      for (int c = border; c + border < real_.cols; ++c) {
        if (std::isfinite(real_.at<double>(r, c))) mask_.emplace_back(r, c);
      }
    }
    if (mask_.size() < 16) throw InputError("fit: fewer than 16 usable pixels");
  }

  int inputs() const { return num_inputs_; }
  int values() const { return static_cast<int>(mask_.size()); }
  void set_inputs(int n) { num_inputs_ = n; }

  // Layout of x: scale, offset, [σ], [dx, dy], model parameters.
  int psf_index() const { return options_.fit_psf ? 2 : -1; }
  int shift_index() const { return options_.fit_shift ? 2 + (options_.fit_psf ? 1 : 0) : -1; }
  int model_index() const { return 2 + (options_.fit_psf ? 1 : 0) + (options_.fit_shift ? 2 : 0); }

  ReflectanceDesc ModelAt(const Eigen::VectorXd& x) const {
    ReflectanceDesc model = options_.model;
    for (std::size_t i = 0; i < model_parameters_.size(); ++i) {
      const FreeParameter& p = model_parameters_[i];
      model.parameters[p.name] =
          std::clamp(x[model_index() + static_cast<int>(i)], p.min_value, p.max_value);
    }
    return model;
  }

  double Sigma(const Eigen::VectorXd& x) const {
    return options_.fit_psf ? std::abs(x[psf_index()]) : options_.psf_sigma_start_px;
  }

  // The predicted frame at the comparison resolution.
  cv::Mat Predict(const Eigen::VectorXd& x) const {
    const int k = options_.supersampling;
    cv::Mat radiance_factor = RadianceFactorImage(ModelAt(x));
    const double sigma_fine = Sigma(x) * k;
    if (sigma_fine > 0) {
      const cv::Mat kernel = PixelIntegratedGaussian(sigma_fine, kernel_radius_);
      cv::sepFilter2D(radiance_factor,
                      radiance_factor,
                      CV_64F,
                      kernel,
                      kernel,
                      cv::Point(-1, -1),
                      0,
                      cv::BORDER_REFLECT_101);
    }
    cv::Mat compared = AreaBinned(radiance_factor, k * options_.bin_factor);
    const double dx = options_.fit_shift ? x[shift_index()] : options_.shift_start_x_px;
    const double dy = options_.fit_shift ? x[shift_index() + 1] : options_.shift_start_y_px;
    if (dx != 0 || dy != 0) {
      compared = Shifted(compared, dx / options_.bin_factor, dy / options_.bin_factor);
    }
    return compared * x[0] + x[1];
  }

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& residuals) const {
    const cv::Mat predicted = Predict(x);
    for (std::size_t i = 0; i < mask_.size(); ++i) {
      const auto [r, c] = mask_[i];
      residuals[static_cast<Eigen::Index>(i)] = predicted.at<double>(r, c) - real_.at<double>(r, c);
    }
    ++evaluations_;
    return 0;
  }

  int evaluations() const { return evaluations_; }
  const std::vector<std::pair<int, int>>& mask() const { return mask_; }

 private:
  // I/F of the model on the fine grid (0 where unlit or unseen); cached for the last model,
  // since most LM steps change only the scale, offset, σ or shift.
  cv::Mat RadianceFactorImage(const ReflectanceDesc& model) const {
    if (!cached_.empty() && model.model == cached_model_.model &&
        model.parameters == cached_model_.parameters) {
      return cached_.clone();
    }
    const std::unique_ptr<ReflectanceModel> brdf = CreateReflectanceModel(model);
    cv::Mat image = cv::Mat::zeros(maps_.size, CV_64F);
    auto* out = image.ptr<double>();
    for (std::size_t i = 0; i < maps_.index.size(); ++i) {
      out[maps_.index[i]] = brdf->RadianceFactor(maps_.mu0[i], maps_.mu[i], maps_.cos_phase[i]);
    }
    cached_ = image;
    cached_model_ = model;
    return image.clone();
  }

  AngleMaps maps_;
  cv::Mat real_;
  FitOptions options_;
  std::vector<FreeParameter> model_parameters_;
  int kernel_radius_ = 1;
  int num_inputs_ = 0;
  std::vector<std::pair<int, int>> mask_;
  mutable cv::Mat cached_;
  mutable ReflectanceDesc cached_model_;
  mutable int evaluations_ = 0;
};

std::vector<FreeParameter> ModelParameters(const FitOptions& options) {
  const auto& known = KnownReflectanceModels();
  const auto spec = known.find(options.model.model);
  if (spec == known.end())
    throw InputError("fit: unknown reflectance model " + options.model.model);
  for (const std::string& fixed : options.fixed_parameters) {
    const bool exists = std::any_of(
        spec->second.begin(), spec->second.end(), [&](const auto& p) { return p.name == fixed; });
    if (!exists) {
      throw InputError("fit: model " + options.model.model + " has no parameter '" + fixed + "'");
    }
  }
  std::vector<FreeParameter> free;
  for (const ReflectanceParameterSpec& p : spec->second) {
    if (p.name == "albedo") continue;
    if (std::find(options.fixed_parameters.begin(), options.fixed_parameters.end(), p.name) !=
        options.fixed_parameters.end()) {
      continue;
    }
    free.push_back({p.name, p.min_value, p.max_value, p.default_value.value_or(p.min_value)});
  }
  return free;
}

std::string StatusText(int status) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (status) {
    case RelativeReductionTooSmall:
      return "converged: relative reduction of the residual below ftol";
    case RelativeErrorTooSmall:
      return "converged: relative change of the parameters below xtol";
    case RelativeErrorAndReductionTooSmall:
      return "converged: parameters and residual both settled";
    case CosinusTooSmall:
      return "converged: residual orthogonal to the Jacobian";
    case TooManyFunctionEvaluation:
      return "stopped: too many evaluations";
    case FtolTooSmall:
      return "stopped: ftol too small, no further reduction possible";
    case XtolTooSmall:
      return "stopped: xtol too small, no further improvement possible";
    case GtolTooSmall:
      return "stopped: gtol too small, residual orthogonal to the Jacobian";
    case ImproperInputParameters:
      return "stopped: improper input parameters";
    default:
      return "stopped: status " + std::to_string(status);
  }
}

double Rms(const Eigen::VectorXd& residuals) {
  return std::sqrt(residuals.squaredNorm() / static_cast<double>(residuals.size()));
}

}  // namespace

const FittedParameter& FitResult::Parameter(const std::string& name) const {
  for (const FittedParameter& p : parameters) {
    if (p.name == name) return p;
  }
  throw InputError("fit result: no parameter " + name);
}

FitResult FitPhotometry(const RenderJob& job, const cv::Mat& real, const FitOptions& options) {
  if (job.scene.line_scan) {
    throw InputError(
        "fit: line-scan (push-broom) frames are not supported; mission reproduce and realism "
        "render them");
  }
  const CameraModel& camera = job.scene.camera;
  if (real.cols != camera.width() || real.rows != camera.height()) {
    throw InputError("fit: the frame is " + std::to_string(real.cols) + " × " +
                     std::to_string(real.rows) + " px but the camera is " +
                     std::to_string(camera.width()) + " × " + std::to_string(camera.height()));
  }
  if (options.supersampling < 1 || options.supersampling > 8) {
    throw InputError("fit: supersampling " + std::to_string(options.supersampling) +
                     " not in 1..8");
  }
  if (options.bin_factor < 1 || options.bin_factor > std::min(real.cols, real.rows) / 8) {
    throw InputError("fit: bin factor " + std::to_string(options.bin_factor) +
                     " (expected 1 … 1/8 of the frame's smaller side)");
  }
  if (!(options.psf_sigma_start_px >= 0)) throw InputError("fit: negative PSF σ start");
  cv::Mat real_unit = ToUnitRange(real);
  const cv::Mat real_compared = AreaBinned(real_unit, options.bin_factor);
  const std::vector<FreeParameter> model_parameters = ModelParameters(options);
  // The model must be valid at its start (CreateReflectanceModel checks the ranges).
  CreateReflectanceModel(options.model);

  FitProblem problem(RenderAngles(job, options.supersampling, options.num_threads),
                     real_compared,
                     options,
                     model_parameters);
  std::vector<std::string> names = {"scale", "offset"};
  std::vector<double> start = {options.scale_start, options.offset_start};
  if (options.fit_psf) {
    names.push_back("psf_sigma_px");
    start.push_back(options.psf_sigma_start_px);
  }
  if (options.fit_shift) {
    names.insert(names.end(), {"shift_x_px", "shift_y_px"});
    start.insert(start.end(), {options.shift_start_x_px, options.shift_start_y_px});
  }
  for (const FreeParameter& p : model_parameters) {
    names.push_back(p.name);
    const auto given = options.model.parameters.find(p.name);
    start.push_back(given != options.model.parameters.end() ? given->second : p.default_value);
  }
  problem.set_inputs(static_cast<int>(start.size()));
  Eigen::VectorXd x =
      Eigen::Map<const Eigen::VectorXd>(start.data(), static_cast<Eigen::Index>(start.size()));
  if (options.scale_start == 0) {
    // Brightness from the means over the usable pixels, so that LM starts in the right decade.
    Eigen::VectorXd unit_scale = x;
    unit_scale[0] = 1;
    unit_scale[1] = 0;
    const cv::Mat predicted = problem.Predict(unit_scale);
    double sum_predicted = 0, sum_real = 0;
    for (const auto& [r, c] : problem.mask()) {
      sum_predicted += predicted.at<double>(r, c);
      sum_real += real_compared.at<double>(r, c);
    }
    if (!(sum_predicted > 0)) throw InputError("fit: the body is dark in every compared pixel");
    x[0] = sum_real / sum_predicted;
    start[0] = x[0];
  }

  FitResult result;
  Eigen::VectorXd residuals(problem.values());
  problem(x, residuals);
  result.rms_start = Rms(residuals);

  Eigen::NumericalDiff<FitProblem, Eigen::Central> numeric(problem, 1e-12);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<FitProblem, Eigen::Central>> lm(numeric);
  lm.parameters.maxfev = options.max_evaluations;
  lm.parameters.xtol = 1e-12;
  lm.parameters.ftol = 1e-14;
  const int status = lm.minimize(x);
  result.status = StatusText(status);
  result.converged = status >= 1 && status <= 4;

  numeric(x, residuals);
  result.rms = Rms(residuals);
  result.evaluations = numeric.evaluations();
  // Covariance s² (JᵀJ)⁻¹ with s² the residual variance per degree of freedom.
  Eigen::MatrixXd jacobian(problem.values(), problem.inputs());
  numeric.df(x, jacobian);
  const double dof = std::max(1.0, static_cast<double>(problem.values() - problem.inputs()));
  const double s2 = residuals.squaredNorm() / dof;
  const Eigen::MatrixXd covariance =
      (jacobian.transpose() * jacobian).completeOrthogonalDecomposition().pseudoInverse() * s2;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto j = static_cast<Eigen::Index>(i);
    double value = x[j];
    if (names[i] == "psf_sigma_px") value = std::abs(value);
    for (const FreeParameter& p : model_parameters) {
      if (p.name == names[i]) value = std::clamp(value, p.min_value, p.max_value);
    }
    result.parameters.push_back(
        {names[i], value, std::sqrt(std::max(0.0, covariance(j, j))), start[i]});
  }
  result.model = problem.ModelAt(x);
  result.scale = x[0];
  result.offset = x[1];
  result.psf_sigma_px = problem.Sigma(x);
  result.shift_x_px = options.fit_shift ? x[problem.shift_index()] : options.shift_start_x_px;
  result.shift_y_px = options.fit_shift ? x[problem.shift_index() + 1] : options.shift_start_y_px;
  result.predicted = problem.Predict(x);
  return result;
}

void WriteFit(const FitResult& fit,
              const RenderJob& job,
              const cv::Mat& real,
              const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  nlohmann::json parameters = nlohmann::json::array();
  for (const FittedParameter& p : fit.parameters) {
    parameters.push_back(
        {{"name", p.name}, {"value", p.value}, {"uncertainty", p.uncertainty}, {"start", p.start}});
  }
  const nlohmann::json summary = {{"model", fit.model.model},
                                  {"parameters", parameters},
                                  {"rms_start", fit.rms_start},
                                  {"rms", fit.rms},
                                  {"evaluations", fit.evaluations},
                                  {"converged", fit.converged},
                                  {"status", fit.status}};
  WriteTextAtomically((fs::path(dir) / "fit.json").string(), summary.dump(2) + "\n");
  BodyDesc body = job.bodies.at(0);
  body.material = fit.model;
  WriteTextAtomically((fs::path(dir) / "body.json").string(), BodyToJson(body).dump(2) + "\n");
  SceneDesc scene = job.scene;
  scene.optics = GaussianOptics(fit.psf_sigma_px);
  WriteTextAtomically((fs::path(dir) / "scene.json").string(), SceneToJson(scene).dump(2) + "\n");
  // real | fitted | |difference| at the comparison resolution.
  const cv::Mat real_compared = AreaBinned(ToUnitRange(real), real.cols / fit.predicted.cols);
  cv::Mat difference, mosaic;
  cv::absdiff(real_compared, fit.predicted, difference);
  cv::hconcat(std::vector<cv::Mat>{real_compared, fit.predicted, difference}, mosaic);
  cv::Mat eight;
  const cv::Mat clipped = cv::min(cv::max(mosaic, 0.0), 1.0);
  clipped.convertTo(eight, CV_8U, 255.0);
  WritePng((fs::path(dir) / "fit.png").string(), eight);
}

}  // namespace celestim
