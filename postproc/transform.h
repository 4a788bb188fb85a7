// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The record of one S0 → S1 → S2 post-processing step (CORTO paper, Section 2.5, Figure 12 and
// Appendix A), and the exact label transforms it defines.
//
// Spaces (every one uses celestim's continuous pixel coordinates, core/camera_model.h: pixel
// (col, row) covers [col, col + 1) × [row, row + 1) and has its centre at (col + 0.5, row + 0.5)):
//   S0  the rendered (and noisy) image, N_u × N_v pixels;
//   S1  a γ_u × γ_v window of S0 whose top-left corner is at the integer pixel corner
//       o = Γ_{1,2} − α, holding the bounding box Γ of the body shifted by the padding α;
//   S2  S1 resized to M_u × M_v (M × M in the paper) with the scale s = M/γ.
// So p1 = p0 − Γ + α (A1, A2) and p2 = s · p1 (A8, A9). Because α and Γ are integers, S1 copies
// S0 pixels unchanged ("no new pixel content"), and because every resize used here maps pixel
// edges to pixel edges (X_dst = s · X_src, i.e. OpenCV's x_dst + 0.5 = (x_src + 0.5) · s), the
// point transforms say exactly where image content lands in S2.
//
// Rectangular outputs keep one isotropic scale: γ_u / γ_v = M_u / M_v exactly, so s is the same on
// both axes and lengths (δ, ρ, [X, Y, Z]) scale by one number.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace celestim {

class JsonReader;

// How pixels are resampled from S1 to S2.
enum class Interpolation {
  kNearest,   // the S1 pixel whose area holds the S2 pixel centre (exact for class maps)
  kBilinear,  // OpenCV INTER_LINEAR, centre-aligned
  kArea,      // OpenCV INTER_AREA: mean over the S2 pixel's footprint (a box filter)
  kCubic,     // OpenCV INTER_CUBIC, centre-aligned
};

// "nearest", "bilinear", "area", "cubic".
std::string InterpolationName(Interpolation interpolation);
// Throws InputError naming `field` for an unknown name.
Interpolation ParseInterpolation(const std::string& name, const std::string& field);

// An axis-aligned box of whole pixels, [u, v, width, height] as in the L1 record: the pixels
// u ≤ col < u + width, v ≤ row < v + height. Γ = (Γ1, Γ2, Γ3, Γ4) of the paper.
struct PixelBox {
  int u_px = 0;
  int v_px = 0;
  int width_px = 0;
  int height_px = 0;
  bool operator==(const PixelBox&) const = default;
};

struct PostprocTransform {
  int source_width_px = 0;   // N_u of S0
  int source_height_px = 0;  // N_v of S0
  PixelBox box;              // Γ: the grouped blobs in S0
  int gamma_u_px = 0;        // γ: the S1 window, in S0 pixels (γ_u = γ_v for square outputs)
  int gamma_v_px = 0;
  int alpha_u_px = 0;  // α: the padding left of and above Γ in S1, 0 ≤ α ≤ γ − Γ3 (or Γ4)
  int alpha_v_px = 0;
  int output_width_px = 0;  // M_u, M_v of S2
  int output_height_px = 0;
  Eigen::Vector2d cob_s0_px = Eigen::Vector2d::Zero();  // centre of brightness measured in S0
  double background_value = 0;  // value of the image pixels of S1 that lie outside S0
  bool padded = false;          // the S1 window leaves S0 (some pixels are background_value)
  Interpolation interpolation = Interpolation::kArea;  // of the image
  double threshold = 0;  // binarisation threshold used to find Γ, image units
  // Counter-based random stream (core/random.h) that drew α: (seed, sample, repeat).
  std::uint64_t seed = 0;
  std::uint64_t sample = 0;
  int repeat = 0;

  // Top-left corner of the S1 window in S0, o = Γ − α (integers; may be negative).
  int OriginUPx() const { return box.u_px - alpha_u_px; }
  int OriginVPx() const { return box.v_px - alpha_v_px; }
  // s = M/γ (the paper's 128/γ): S2 length per S1 length.
  double Scale() const { return static_cast<double>(output_width_px) / gamma_u_px; }

  // Points (CoB, CoF, any pixel position), A1, A2, A8, A9 and their inverses.
  Eigen::Vector2d S0ToS1(const Eigen::Vector2d& p0_px) const;
  Eigen::Vector2d S1ToS2(const Eigen::Vector2d& p1_px) const;
  Eigen::Vector2d S0ToS2(const Eigen::Vector2d& p0_px) const { return S1ToS2(S0ToS1(p0_px)); }
  Eigen::Vector2d S2ToS1(const Eigen::Vector2d& p2_px) const;
  Eigen::Vector2d S1ToS0(const Eigen::Vector2d& p1_px) const;
  Eigen::Vector2d S2ToS0(const Eigen::Vector2d& p2_px) const { return S1ToS0(S2ToS1(p2_px)); }

  // Pixel offsets (δ = CoF − CoB): unchanged by the shift (A3), scaled by s (A10).
  Eigen::Vector2d OffsetS0ToS2(const Eigen::Vector2d& delta_s0_px) const;
  Eigen::Vector2d OffsetS2ToS0(const Eigen::Vector2d& delta_s2_px) const;
  // Range ρ and Cartesian positions [X, Y, Z]: unchanged by the shift (A4, A5), multiplied by s
  // (A11, A12); the inverses are A18 and A15. Angles and the phase angle are unchanged (A6, A7,
  // A13, A14) and need no function.
  double LengthS0ToS2(double length_s0) const;
  double LengthS2ToS0(double length_s2) const;
  Eigen::Vector3d PositionS0ToS2(const Eigen::Vector3d& xyz_s0) const;
  Eigen::Vector3d PositionS2ToS0(const Eigen::Vector3d& xyz_s2) const;

  // Throws InputError naming the first inconsistent field.
  void Check() const;
};

// JSON record saved beside every sample ("format": "celestim.postproc.transform/1"); every field
// is written with round-trip precision, so a record read back transforms labels bit for bit alike.
nlohmann::json TransformToJson(const PostprocTransform& transform);
// Reads and checks a record; throws ConfigError naming the file and field.
PostprocTransform TransformFromJson(const JsonReader& reader);
PostprocTransform ReadTransformFile(const std::string& path);

}  // namespace celestim
