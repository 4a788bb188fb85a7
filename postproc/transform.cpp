// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "postproc/transform.h"

#include <cmath>
#include <limits>

#include "core/errors.h"
#include "core/json_reader.h"

namespace celestim {
namespace {

constexpr const char* kTransformFormat = "celestim.postproc.transform/1";

[[noreturn]] void FailField(const std::string& field, const std::string& problem) {
  throw InputError("postproc transform: " + field + ": " + problem);
}

std::pair<int, int> ReadIntPair(const JsonReader& reader, const std::string& key) {
  const JsonReader pair = reader.Child(key);
  if (pair.ArraySize() != 2) pair.Fail("expected an array of 2 integers");
  return {pair.Element(0).AsInt(), pair.Element(1).AsInt()};
}

std::uint64_t ReadUnsigned(const JsonReader& reader, const std::string& key) {
  const JsonReader child = reader.Child(key);
  if (!child.value().is_number_unsigned()) child.Fail("expected an unsigned integer");
  return child.value().get<std::uint64_t>();
}

}  // namespace

std::string InterpolationName(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::kNearest:
      return "nearest";
    case Interpolation::kBilinear:
      return "bilinear";
    case Interpolation::kArea:
      return "area";
    case Interpolation::kCubic:
      return "cubic";
  }
  return "area";
}

Interpolation ParseInterpolation(const std::string& name, const std::string& field) {
  for (Interpolation i : {Interpolation::kNearest,
                          Interpolation::kBilinear,
                          Interpolation::kArea,
                          Interpolation::kCubic}) {
    if (InterpolationName(i) == name) return i;
  }
  throw InputError(field + ": unknown interpolation '" + name +
                   "' (expected nearest, bilinear, area or cubic)");
}

// A1, A2: the window's corner o = Γ − α becomes the origin of S1.
Eigen::Vector2d PostprocTransform::S0ToS1(const Eigen::Vector2d& p0_px) const {
  return {p0_px.x() - OriginUPx(), p0_px.y() - OriginVPx()};
}

Eigen::Vector2d PostprocTransform::S1ToS0(const Eigen::Vector2d& p1_px) const {
  return {p1_px.x() + OriginUPx(), p1_px.y() + OriginVPx()};
}

// A8, A9. Multiplying by M before dividing by γ keeps both directions correctly rounded products
// of exact integers, so a round trip S0 → S2 → S0 loses only a few ulp.
Eigen::Vector2d PostprocTransform::S1ToS2(const Eigen::Vector2d& p1_px) const {
  return p1_px * static_cast<double>(output_width_px) / static_cast<double>(gamma_u_px);
}

Eigen::Vector2d PostprocTransform::S2ToS1(const Eigen::Vector2d& p2_px) const {
  return p2_px * static_cast<double>(gamma_u_px) / static_cast<double>(output_width_px);
}

// A3, A10.
Eigen::Vector2d PostprocTransform::OffsetS0ToS2(const Eigen::Vector2d& delta_s0_px) const {
  return S1ToS2(delta_s0_px);
}

// The δ part of A17.
Eigen::Vector2d PostprocTransform::OffsetS2ToS0(const Eigen::Vector2d& delta_s2_px) const {
  return S2ToS1(delta_s2_px);
}

// A4, A11.
double PostprocTransform::LengthS0ToS2(double length_s0) const {
  return length_s0 * static_cast<double>(output_width_px) / static_cast<double>(gamma_u_px);
}

// A18.
double PostprocTransform::LengthS2ToS0(double length_s2) const {
  return length_s2 * static_cast<double>(gamma_u_px) / static_cast<double>(output_width_px);
}

// A5, A12.
Eigen::Vector3d PostprocTransform::PositionS0ToS2(const Eigen::Vector3d& xyz_s0) const {
  return xyz_s0 * static_cast<double>(output_width_px) / static_cast<double>(gamma_u_px);
}

// A15.
Eigen::Vector3d PostprocTransform::PositionS2ToS0(const Eigen::Vector3d& xyz_s2) const {
  return xyz_s2 * static_cast<double>(gamma_u_px) / static_cast<double>(output_width_px);
}

void PostprocTransform::Check() const {
  if (source_width_px < 1 || source_height_px < 1) FailField("source_size_px", "must be ≥ 1");
  if (box.width_px < 1 || box.height_px < 1) FailField("box_px", "width and height must be ≥ 1");
  if (box.u_px < 0 || box.v_px < 0 || box.u_px + box.width_px > source_width_px ||
      box.v_px + box.height_px > source_height_px) {
    FailField("box_px", "must lie inside the source image");
  }
  if (output_width_px < 1 || output_height_px < 1) FailField("output_size_px", "must be ≥ 1");
  if (gamma_u_px < box.width_px || gamma_v_px < box.height_px) {
    FailField("gamma_px", "must be at least the box size");
  }
  // One isotropic scale: γ_u / γ_v = M_u / M_v exactly (64-bit products of ints cannot overflow).
  if (static_cast<std::int64_t>(gamma_u_px) * output_height_px !=
      static_cast<std::int64_t>(gamma_v_px) * output_width_px) {
    FailField("gamma_px", "must have the aspect ratio of output_size_px");
  }
  if (alpha_u_px < 0 || alpha_u_px > gamma_u_px - box.width_px || alpha_v_px < 0 ||
      alpha_v_px > gamma_v_px - box.height_px) {
    FailField("alpha_px", "must lie in [0, γ − box size]");
  }
  if (!cob_s0_px.allFinite()) FailField("cob_s0_px", "must be finite");
  if (!std::isfinite(background_value)) FailField("background_value", "must be finite");
  if (!std::isfinite(threshold)) FailField("threshold", "must be finite");
  if (repeat < 0) FailField("repeat", "must be ≥ 0");
}

nlohmann::json TransformToJson(const PostprocTransform& t) {
  return {
      {"format", kTransformFormat},
      {"source_size_px", {t.source_width_px, t.source_height_px}},
      {"box_px", {t.box.u_px, t.box.v_px, t.box.width_px, t.box.height_px}},
      {"gamma_px", {t.gamma_u_px, t.gamma_v_px}},
      {"alpha_px", {t.alpha_u_px, t.alpha_v_px}},
      {"origin_px", {t.OriginUPx(), t.OriginVPx()}},
      {"output_size_px", {t.output_width_px, t.output_height_px}},
      {"scale", t.Scale()},
      {"cob_s0_px", {t.cob_s0_px.x(), t.cob_s0_px.y()}},
      {"background_value", t.background_value},
      {"padded", t.padded},
      {"interpolation", InterpolationName(t.interpolation)},
      {"threshold", t.threshold},
      {"seed", t.seed},
      {"sample", t.sample},
      {"repeat", t.repeat},
  };
}

PostprocTransform TransformFromJson(const JsonReader& reader) {
  const std::string format = reader.String("format");
  if (format != kTransformFormat) {
    reader.FailMember("format", std::string("expected \"") + kTransformFormat + "\"");
  }
  PostprocTransform t;
  std::tie(t.source_width_px, t.source_height_px) = ReadIntPair(reader, "source_size_px");
  const JsonReader box = reader.Child("box_px");
  if (box.ArraySize() != 4) box.Fail("expected [u, v, width, height]");
  t.box = {box.Element(0).AsInt(),
           box.Element(1).AsInt(),
           box.Element(2).AsInt(),
           box.Element(3).AsInt()};
  std::tie(t.gamma_u_px, t.gamma_v_px) = ReadIntPair(reader, "gamma_px");
  std::tie(t.alpha_u_px, t.alpha_v_px) = ReadIntPair(reader, "alpha_px");
  std::tie(t.output_width_px, t.output_height_px) = ReadIntPair(reader, "output_size_px");
  const auto cob = reader.Child("cob_s0_px").AsNumbers(2);
  t.cob_s0_px = {cob[0], cob[1]};
  t.background_value = reader.Number("background_value");
  t.padded = reader.Child("padded").AsBool();
  t.interpolation =
      ParseInterpolation(reader.String("interpolation"), reader.ChildPath("interpolation"));
  t.threshold = reader.Number("threshold");
  t.seed = ReadUnsigned(reader, "seed");
  t.sample = ReadUnsigned(reader, "sample");
  t.repeat = reader.Int("repeat");
  // Derived values are written for readers of the file; they must agree with the record.
  const auto origin = ReadIntPair(reader, "origin_px");
  const double scale = reader.Number("scale");
  try {
    t.Check();
  } catch (const InputError& e) {
    reader.Fail(e.what());
  }
  if (origin != std::pair{t.OriginUPx(), t.OriginVPx()}) {
    reader.FailMember("origin_px", "must equal box_px − alpha_px");
  }
  if (scale != t.Scale()) reader.FailMember("scale", "must equal output_size_px / gamma_px");
  reader.CheckAllKeysRead();
  return t;
}

PostprocTransform ReadTransformFile(const std::string& path) {
  const nlohmann::json json = ParseJsonFile(path);
  return TransformFromJson(JsonReader(json, path));
}

}  // namespace celestim
