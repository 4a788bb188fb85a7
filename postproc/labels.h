// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The labels that travel with an image through the pipeline (CORTO paper, Appendix A):
//   point labels from the L1 record (CoB, CoF, δ = CoF − CoB, range ρ, the body's position in the
//   camera frame and the camera's position in the body frame [X, Y, Z], their angles [Φ1, Φ2],
//   the phase angle Ψ, bounding boxes, and the camera itself), moved by A1–A14 both ways;
//   L2 maps, resampled per map (MapPolicyFor).
//
// CoB is the one the pipeline measured in S0 (PostprocTransform::cob_s0_px), because that is the
// CoB an on-board implementation has at inference (A17); δ is taken against it. The renderer's
// radiance-weighted centroid over the whole image is carried too, as cob_render.

#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "postproc/pipeline.h"
#include "postproc/recovery.h"
#include "postproc/transform.h"

namespace celestim {

// A box in continuous pixels, [u, v, width, height] (an integer PixelBox once moved to S2).
using BoxPx = Eigen::Vector4d;

struct BodyPointLabels {
  std::string name;
  int pass_index = 0;
  std::optional<Eigen::Vector2d> cof_px;    // null when the centre is behind the camera
  std::optional<Eigen::Vector2d> delta_px;  // CoF − CoB
  double range = 0;                         // ρ: metres in S0, metres × M/γ in S2 (A11)
  Eigen::Vector3d position_in_camera = Eigen::Vector3d::Zero();       // A5, A12
  Eigen::Vector3d camera_position_in_body = Eigen::Vector3d::Zero();  // [X, Y, Z], A5, A12
  double phi1_rad = 0;  // Φ1, Φ2 of camera_position_in_body (postproc/recovery.h), A6, A13
  double phi2_rad = 0;
  double phase_angle_rad = 0;  // Ψ, A7, A14
  std::optional<BoxPx> bbox_silhouette_px, bbox_lit_px;
  bool resolved = true;
};

struct PointLabels {
  bool in_s2 = false;
  Eigen::Vector2d cob_px = Eigen::Vector2d::Zero();  // the pipeline's CoB (the Transform's)
  std::optional<Eigen::Vector2d> cob_render_px;      // L1 centre_of_brightness_px
  std::optional<CameraModel> camera;                 // the camera of this space
  std::vector<BodyPointLabels> bodies;
};

// The S0 point labels of an L1 record, with δ against `cob_s0_px`. Throws ConfigError naming the
// file and the field.
PointLabels ReadL1PointLabels(const nlohmann::json& l1,
                              const std::string& file,
                              const Eigen::Vector2d& cob_s0_px);
// A1–A14 and their inverses; the camera moves with CameraInS2 (postproc/recovery.h).
PointLabels PointLabelsS0ToS2(const PointLabels& s0, const PostprocTransform& transform);
PointLabels PointLabelsS2ToS0(const PointLabels& s2, const PostprocTransform& transform);
// "format": "celestim.postproc.labels/1"; the space is "S0" or "S2". Every angle is in radians.
nlohmann::json PointLabelsToJson(const PointLabels& labels);

// ---- L2 maps --------------------------------------------------------------------------------

struct MapPolicy {
  Interpolation interpolation = Interpolation::kNearest;
  bool body_pixels_only = false;  // float maps: average only pixels on a body (ResizeValid)
  ValueKind kind = ValueKind::kScalar;
};

// The policy of a label map by its output key (docs/postproc.md, table "L2 maps"):
//   integer maps (8/16-bit: mask_lit/*, mask_silhouette/*, instance, class_texture, class_group,
//     terminator, and any other integer map): nearest, values copied;
//   float maps: `float_interpolation` (area or bilinear) over body pixels only; longitude as a
//     circular mean; normal_camera and normal_body renormalised to unit length.
MapPolicy MapPolicyFor(const std::string& key,
                       const cv::Mat& map,
                       Interpolation float_interpolation);
std::string DescribeMapPolicy(const MapPolicy& policy);

// Pixels on a body (255) in S0: the union of the mask_silhouette/* maps, else instance > 0, else
// depth_range > 0, else depth_z > 0. Empty when the sample has none of them; each float map then
// counts its own nonzero pixels as body pixels.
cv::Mat BodyCoverage(const std::map<std::string, cv::Mat>& maps_s0);

// One map S0 → S2 (padding with 0, the background of every celestim map). Throws InputError when
// the map's size differs from the transform's source image.
void TransformLabelMap(const cv::Mat& map_s0,
                       const cv::Mat& coverage_s0,
                       const PostprocTransform& transform,
                       const MapPolicy& policy,
                       PipelineWorkspace& workspace,
                       cv::Mat& map_s2);

}  // namespace celestim
