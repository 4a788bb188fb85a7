// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "postproc/labels.h"

#include <opencv2/core.hpp>

#include "core/errors.h"
#include "core/json_reader.h"
#include "core/label_catalog.h"
#include "core/record_json.h"
#include "postproc/resample.h"

namespace celestim {
namespace {

constexpr const char* kLabelsFormat = "celestim.postproc.labels/1";

std::optional<Eigen::Vector2d> OptionalPoint(const JsonReader& parent, const std::string& key) {
  if (!parent.Has(key) || parent.value().at(key).is_null()) return std::nullopt;
  const auto p = parent.Child(key).AsNumbers(2);
  return Eigen::Vector2d(p[0], p[1]);
}

std::optional<BoxPx> OptionalBox(const JsonReader& parent, const std::string& key) {
  if (!parent.Has(key) || parent.value().at(key).is_null()) return std::nullopt;
  const auto b = parent.Child(key).AsNumbers(4);
  return BoxPx(b[0], b[1], b[2], b[3]);
}

BodyPointLabels ReadBody(const JsonReader& body, const Eigen::Vector2d& cob_s0_px) {
  BodyPointLabels labels;
  labels.name = body.StringOr("name", "body");
  labels.pass_index = body.IntOr("pass_index", 0);
  labels.cof_px = OptionalPoint(body, "centre_of_figure_px");
  if (labels.cof_px) labels.delta_px = *labels.cof_px - cob_s0_px;
  labels.range = body.Number("range_m");
  labels.position_in_camera = body.Child("position_in_camera_m").AsVector3();
  labels.camera_position_in_body = body.Child("camera_position_in_body_m").AsVector3();
  const SphericalPosition angles = CartesianToSpherical(labels.camera_position_in_body);
  labels.phi1_rad = angles.phi1_rad;
  labels.phi2_rad = angles.phi2_rad;
  labels.phase_angle_rad = body.Child("phase_angle").Number("rad");
  labels.bbox_silhouette_px = OptionalBox(body, "bbox_silhouette_px");
  labels.bbox_lit_px = OptionalBox(body, "bbox_lit_px");
  labels.resolved = body.BoolOr("resolved", true);
  return labels;
}

// The affine pixel map of a point or a box, forwards (S0 → S2) or back.
Eigen::Vector2d MovePoint(const PostprocTransform& t, const Eigen::Vector2d& p, bool to_s2) {
  return to_s2 ? t.S0ToS2(p) : t.S2ToS0(p);
}

BoxPx MoveBox(const PostprocTransform& t, const BoxPx& box, bool to_s2) {
  const Eigen::Vector2d corner = MovePoint(t, box.head<2>(), to_s2);
  const Eigen::Vector2d size =
      to_s2 ? t.OffsetS0ToS2(box.tail<2>()) : t.OffsetS2ToS0(box.tail<2>());
  return {corner.x(), corner.y(), size.x(), size.y()};
}

template <typename T>
std::optional<T> MoveOptional(const std::optional<T>& value, auto&& move) {
  if (!value) return std::nullopt;
  return move(*value);
}

PointLabels MovePointLabels(const PointLabels& in, const PostprocTransform& t, bool to_s2) {
  if (in.in_s2 == to_s2) {
    throw InputError(std::string("postproc: point labels are already in ") + (to_s2 ? "S2" : "S0"));
  }
  const auto point = [&](const Eigen::Vector2d& p) { return MovePoint(t, p, to_s2); };
  const auto offset = [&](const Eigen::Vector2d& d) {
    return to_s2 ? t.OffsetS0ToS2(d) : t.OffsetS2ToS0(d);  // A3, A10
  };
  const auto position = [&](const Eigen::Vector3d& p) {
    return to_s2 ? t.PositionS0ToS2(p) : t.PositionS2ToS0(p);  // A5, A12 / A15
  };
  const auto box = [&](const BoxPx& b) { return MoveBox(t, b, to_s2); };
  PointLabels out;
  out.in_s2 = to_s2;
  out.cob_px = point(in.cob_px);  // A1, A8
  out.cob_render_px = MoveOptional(in.cob_render_px, point);
  if (in.camera) out.camera = to_s2 ? CameraInS2(*in.camera, t) : CameraInS0(*in.camera, t);
  out.bodies.reserve(in.bodies.size());
  for (const BodyPointLabels& b : in.bodies) {
    BodyPointLabels m = b;  // name, pass index, angles (A6, A13) and phase (A7, A14) unchanged
    m.cof_px = MoveOptional(b.cof_px, point);  // A2, A9
    m.delta_px = MoveOptional(b.delta_px, offset);
    m.range = to_s2 ? t.LengthS0ToS2(b.range) : t.LengthS2ToS0(b.range);  // A4, A11 / A18
    m.position_in_camera = position(b.position_in_camera);
    m.camera_position_in_body = position(b.camera_position_in_body);
    m.bbox_silhouette_px = MoveOptional(b.bbox_silhouette_px, box);
    m.bbox_lit_px = MoveOptional(b.bbox_lit_px, box);
    out.bodies.push_back(std::move(m));
  }
  return out;
}

nlohmann::json PointJson(const std::optional<Eigen::Vector2d>& p) {
  return p ? nlohmann::json{p->x(), p->y()} : nlohmann::json(nullptr);
}

nlohmann::json BoxJson(const std::optional<BoxPx>& b) {
  return b ? nlohmann::json{(*b)[0], (*b)[1], (*b)[2], (*b)[3]} : nlohmann::json(nullptr);
}

nlohmann::json VectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// 255 where any channel is nonzero.
void NonzeroPixels(const cv::Mat& map, cv::Mat& mask) {
  mask.create(map.size(), CV_8UC1);
  const int cn = map.channels();
  for (int row = 0; row < map.rows; ++row) {
    const float* in = map.ptr<float>(row);
    unsigned char* out = mask.ptr<unsigned char>(row);
    for (int col = 0; col < map.cols; ++col, in += cn) {
      bool any = false;
      for (int c = 0; c < cn; ++c) any |= in[c] != 0.0f;
      out[col] = any ? 255 : 0;
    }
  }
}

}  // namespace

PointLabels ReadL1PointLabels(const nlohmann::json& l1,
                              const std::string& file,
                              const Eigen::Vector2d& cob_s0_px) {
  const JsonReader root(l1, file);
  PointLabels labels;
  labels.cob_px = cob_s0_px;
  labels.cob_render_px = OptionalPoint(root, "centre_of_brightness_px");
  if (root.Has("camera")) labels.camera = CameraFromL1(l1, file);
  const JsonReader bodies = root.Child("bodies");
  for (std::size_t i = 0; i < bodies.ArraySize(); ++i) {
    labels.bodies.push_back(ReadBody(bodies.Element(i), cob_s0_px));
  }
  return labels;
}

PointLabels PointLabelsS0ToS2(const PointLabels& s0, const PostprocTransform& transform) {
  return MovePointLabels(s0, transform, true);
}

PointLabels PointLabelsS2ToS0(const PointLabels& s2, const PostprocTransform& transform) {
  return MovePointLabels(s2, transform, false);
}

nlohmann::json PointLabelsToJson(const PointLabels& labels) {
  nlohmann::json bodies = nlohmann::json::array();
  const double width = labels.camera ? labels.camera->width() : 0;
  const double height = labels.camera ? labels.camera->height() : 0;
  for (const BodyPointLabels& b : labels.bodies) {
    nlohmann::json body = {
        {"name", b.name},
        {"pass_index", b.pass_index},
        {"cof_px", PointJson(b.cof_px)},
        {"delta_px", PointJson(b.delta_px)},
        {"range", b.range},
        {"position_in_camera", VectorJson(b.position_in_camera)},
        {"camera_position_in_body", VectorJson(b.camera_position_in_body)},
        {"angles_rad", {b.phi1_rad, b.phi2_rad}},
        {"phase_angle_rad", b.phase_angle_rad},
        {"bbox_silhouette_px", BoxJson(b.bbox_silhouette_px)},
        {"bbox_lit_px", BoxJson(b.bbox_lit_px)},
        {"resolved", b.resolved},
    };
    if (labels.camera) {
      body["cof_in_image"] = b.cof_px && b.cof_px->x() >= 0 && b.cof_px->y() >= 0 &&
                             b.cof_px->x() <= width && b.cof_px->y() <= height;
    }
    bodies.push_back(std::move(body));
  }
  return {
      {"format", kLabelsFormat},
      {"space", labels.in_s2 ? "S2" : "S0"},
      {"cob_px", PointJson(labels.cob_px)},
      {"cob_render_px", PointJson(labels.cob_render_px)},
      {"camera", labels.camera ? CameraIntrinsicsToJson(*labels.camera) : nlohmann::json(nullptr)},
      {"bodies", bodies}};
}

MapPolicy MapPolicyFor(const std::string& key,
                       const cv::Mat& map,
                       Interpolation float_interpolation) {
  if (map.depth() != CV_32F) return {Interpolation::kNearest, false, ValueKind::kScalar};
  MapPolicy policy{float_interpolation, true, ValueKind::kScalar};
  // How a float map resamples is the label catalogue's (core/label_catalog.h).
  const LabelMapSpec* spec = FindLabelMap(key);
  if (spec && spec->value_kind == LabelValueKind::kAngle && map.channels() == 1) {
    policy.kind = ValueKind::kAngle;
  }
  if (spec && spec->value_kind == LabelValueKind::kUnitVector && map.channels() == 3) {
    policy.kind = ValueKind::kUnitVector;
  }
  return policy;
}

std::string DescribeMapPolicy(const MapPolicy& policy) {
  std::string text = InterpolationName(policy.interpolation);
  if (policy.interpolation == Interpolation::kNearest || !policy.body_pixels_only) return text;
  text += " over body pixels";
  if (policy.kind == ValueKind::kAngle) text += ", circular mean";
  if (policy.kind == ValueKind::kUnitVector) text += ", renormalised";
  return text;
}

cv::Mat BodyCoverage(const std::map<std::string, cv::Mat>& maps) {
  cv::Mat coverage;
  for (const auto& [key, map] : maps) {
    if (!key.starts_with("mask_silhouette/")) continue;
    cv::Mat on_body;
    cv::compare(map, cv::Scalar(0), on_body, cv::CMP_GT);
    if (coverage.empty()) {
      coverage = on_body;
    } else {
      cv::bitwise_or(coverage, on_body, coverage);
    }
  }
  if (!coverage.empty()) return coverage;
  for (const char* key : {"instance", "depth_range", "depth_z"}) {
    const auto it = maps.find(key);
    if (it == maps.end() || it->second.channels() != 1) continue;
    cv::compare(it->second, cv::Scalar(0), coverage, cv::CMP_GT);
    return coverage;
  }
  return coverage;
}

void TransformLabelMap(const cv::Mat& map_s0,
                       const cv::Mat& coverage_s0,
                       const PostprocTransform& transform,
                       const MapPolicy& policy,
                       PipelineWorkspace& ws,
                       cv::Mat& map_s2) {
  if (map_s0.cols != transform.source_width_px || map_s0.rows != transform.source_height_px) {
    throw InputError("postproc: label map is " + std::to_string(map_s0.cols) + " × " +
                     std::to_string(map_s0.rows) + " px, the image " +
                     std::to_string(transform.source_width_px) + " × " +
                     std::to_string(transform.source_height_px));
  }
  const cv::Size size(transform.output_width_px, transform.output_height_px);
  const cv::Mat s1 = CropS1(map_s0, transform, 0.0, ws.s1);
  if (!policy.body_pixels_only || map_s0.depth() != CV_32F) {
    ResizeS1ToS2(s1, size, policy.interpolation, map_s2);
    return;
  }
  cv::Mat valid_s1;
  if (coverage_s0.empty()) {
    NonzeroPixels(s1, ws.coverage_s1);
    valid_s1 = ws.coverage_s1;
  } else {
    if (coverage_s0.size() != map_s0.size() || coverage_s0.type() != CV_8UC1) {
      throw InputError("postproc: body coverage must be an 8-bit mask of the map's size");
    }
    valid_s1 = CropS1(coverage_s0, transform, 0.0, ws.coverage_s1);
  }
  ResizeValid(s1, valid_s1, size, policy.interpolation, policy.kind, map_s2, ws.resample);
}

}  // namespace celestim
