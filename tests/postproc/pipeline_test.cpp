// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The S0 → S1 → S2 image pipeline: content lands where the point transforms say (checked on
// coordinate ramps, an independent truth), the random padding, γ, and degenerate inputs.

#include "postproc/pipeline.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <set>

#include "core/errors.h"

namespace celestim {
namespace {

// Pixel value = the u (or v) coordinate of the pixel centre.
cv::Mat Ramp(int width, int height, bool along_u) {
  cv::Mat ramp(height, width, CV_32FC1);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c)
      ramp.at<float>(r, c) = static_cast<float>((along_u ? c : r) + 0.5);
  }
  return ramp;
}

PostprocTransform HandMadeTransform(int width,
                                    int height,
                                    PixelBox box,
                                    int gamma_u,
                                    int gamma_v,
                                    int alpha_u,
                                    int alpha_v,
                                    int m_u,
                                    int m_v,
                                    Interpolation interpolation) {
  PostprocTransform t;
  t.source_width_px = width;
  t.source_height_px = height;
  t.box = box;
  t.gamma_u_px = gamma_u;
  t.gamma_v_px = gamma_v;
  t.alpha_u_px = alpha_u;
  t.alpha_v_px = alpha_v;
  t.output_width_px = m_u;
  t.output_height_px = m_v;
  t.interpolation = interpolation;
  t.background_value = -1000;
  t.Check();
  return t;
}

struct RampError {
  double max_abs = 0;
  double mean = 0;
};

// |S2 value − S2ToS0(S2 pixel centre)| over the S2 pixels whose centre maps at least `margin` S0
// pixels inside S0 and inside the S1 window.
RampError CompareWithRamp(const PostprocTransform& t, double margin) {
  RampError error;
  int n = 0;
  PipelineWorkspace ws;
  for (bool along_u : {true, false}) {
    cv::Mat s2;
    TransformImage(Ramp(t.source_width_px, t.source_height_px, along_u), t, ws, s2);
    for (int r = 0; r < s2.rows; ++r) {
      for (int c = 0; c < s2.cols; ++c) {
        const Eigen::Vector2d p1 = t.S2ToS1({c + 0.5, r + 0.5});
        const Eigen::Vector2d p0 = t.S1ToS0(p1);
        const bool inside = p0.minCoeff() >= margin && p0.x() <= t.source_width_px - margin &&
                            p0.y() <= t.source_height_px - margin && p1.minCoeff() >= margin &&
                            p1.x() <= t.gamma_u_px - margin && p1.y() <= t.gamma_v_px - margin;
        if (!inside) continue;
        const double e = s2.at<float>(r, c) - (along_u ? p0.x() : p0.y());
        error.max_abs = std::max(error.max_abs, std::abs(e));
        error.mean += e;
        ++n;
      }
    }
  }
  EXPECT_GT(n, 100);
  error.mean /= n;
  return error;
}

TEST(ContentPlacement, IntegerAreaAndBilinearPutEveryPixelExactlyWhereTheTransformSays) {
  // γ = 4 M: an integer box filter; the window is inside the image.
  for (Interpolation i : {Interpolation::kArea, Interpolation::kBilinear}) {
    const auto t = HandMadeTransform(700, 500, {200, 150, 100, 120}, 256, 256, 37, 101, 64, 64, i);
    const RampError e = CompareWithRamp(t, 0.0);
    EXPECT_LT(e.max_abs, 1e-3) << InterpolationName(i);
  }
  // Non-integer downscale: bilinear still samples the exact point.
  const auto t = HandMadeTransform(
      700, 500, {200, 150, 100, 120}, 203, 203, 50, 60, 64, 64, Interpolation::kBilinear);
  EXPECT_LT(CompareWithRamp(t, 0.0).max_abs, 1e-3);
}

TEST(ContentPlacement, CubicIsCentredAwayFromTheWindowEdge) {
  // OpenCV's cubic kernel (a = −0.75) reproduces a ramp only to a few hundredths of a pixel,
  // symmetrically: no shift.
  const auto t = HandMadeTransform(
      700, 500, {200, 150, 100, 120}, 203, 203, 50, 60, 64, 64, Interpolation::kCubic);
  const RampError e = CompareWithRamp(t, 2.0 * 203 / 64);
  EXPECT_LT(e.max_abs, 0.1);
  EXPECT_LT(std::abs(e.mean), 0.01);
}

TEST(ContentPlacement, NonIntegerAreaAndNearestAreUnbiased) {
  // Partial-pixel area weights and nearest sampling are within half an S0 pixel, with no
  // systematic shift (a half-pixel convention error would show up as a mean of ±0.5).
  const auto area = HandMadeTransform(
      700, 500, {200, 150, 100, 120}, 203, 203, 50, 60, 64, 64, Interpolation::kArea);
  const RampError e_area = CompareWithRamp(area, 0.0);
  EXPECT_LE(e_area.max_abs, 0.5 + 1e-3);
  EXPECT_LT(std::abs(e_area.mean), 0.02);
  const auto nearest = HandMadeTransform(
      700, 500, {200, 150, 100, 120}, 192, 192, 50, 60, 64, 64, Interpolation::kNearest);
  const RampError e_nearest = CompareWithRamp(nearest, 0.0);
  EXPECT_LT(e_nearest.max_abs, 1e-3);  // odd factor 3: every S2 centre is an S1 pixel centre
  const auto upscale = HandMadeTransform(
      700, 500, {200, 150, 20, 20}, 40, 40, 5, 9, 64, 64, Interpolation::kNearest);
  const RampError e_up = CompareWithRamp(upscale, 0.0);
  EXPECT_LE(e_up.max_abs, 0.5 + 1e-6);
  EXPECT_LT(std::abs(e_up.mean), 0.05);
}

TEST(ContentPlacement, RectangularOutputAndPaddedWindow) {
  // 3:2 output, window hanging over the top-left corner of a rectangular image.
  const auto t = HandMadeTransform(
      300, 200, {0, 0, 60, 30}, 150, 100, 80, 50, 96, 64, Interpolation::kBilinear);
  EXPECT_LT(t.OriginUPx(), 0);
  EXPECT_LT(CompareWithRamp(t, 1.0).max_abs, 1e-3);
  PipelineWorkspace ws;
  cv::Mat s2;
  TransformImage(Ramp(300, 200, true), t, ws, s2);
  ASSERT_EQ(s2.size(), cv::Size(96, 64));
  // S2 pixels whose footprint lies entirely outside S0 hold the background value.
  EXPECT_EQ(s2.at<float>(0, 0), -1000.0f);
  EXPECT_EQ(s2.at<float>(63, 0), -1000.0f);
}

cv::Mat Disc(int width, int height, cv::Point centre, int radius, int depth = CV_16U) {
  cv::Mat image(height, width, CV_MAKETYPE(depth, 1), cv::Scalar(0));
  cv::circle(image, centre, radius, cv::Scalar(depth == CV_8U ? 200 : 30000), cv::FILLED);
  return image;
}

bool HasNan(const cv::Mat& image) {
  cv::Mat f;
  image.convertTo(f, CV_32F);
  return !cv::checkRange(f, true);
}

TEST(Padding, IsReproduciblePerKeyAndCoversItsRange) {
  const cv::Mat image = Disc(400, 300, {200, 150}, 30);
  PipelineOptions options;
  options.output_width_px = options.output_height_px = 32;
  options.gamma_policy = GammaPolicy::kMultipleOfOutput;
  PipelineWorkspace ws;
  const BodyDetection detection = DetectBody(image, options, ws);
  ASSERT_FALSE(detection.Empty());
  EXPECT_EQ(detection.blobs.box, (PixelBox{170, 120, 61, 61}));
  const PostprocTransform a = PlanTransform(detection, options, {5, 7, 0});
  const PostprocTransform b = PlanTransform(detection, options, {5, 7, 0});
  EXPECT_EQ(TransformToJson(a), TransformToJson(b));
  EXPECT_EQ(a.gamma_u_px, 64);
  std::set<int> alphas;
  for (int k = 0; k < 400; ++k) {
    const PostprocTransform t = PlanTransform(detection, options, {5, 7, k});
    EXPECT_GE(t.alpha_u_px, 0);
    EXPECT_LE(t.alpha_u_px, 3);
    EXPECT_FALSE(t.padded);
    alphas.insert(t.alpha_u_px);
  }
  EXPECT_EQ(alphas, (std::set<int>{0, 1, 2, 3}));  // every padding of γ − Γ3 = 3 occurs
  EXPECT_NE(TransformToJson(PlanTransform(detection, options, {6, 7, 0})), TransformToJson(a));
}

TEST(Padding, WithinImageStaysInsideNearABorderWhileUniformPadsWithTheBackground) {
  const cv::Mat image = Disc(300, 200, {20, 100}, 15);  // 5 px from the left edge
  PipelineOptions options;
  options.output_width_px = options.output_height_px = 64;
  options.box_margin = 3.0;  // γ = 93 > the distance to the edge
  options.background_value = 7;
  PipelineWorkspace ws;
  const BodyDetection detection = DetectBody(image, options, ws);
  bool any_padded = false;
  for (int k = 0; k < 50; ++k) {
    const PostprocTransform inside = PlanTransform(detection, options, {1, 0, k});
    EXPECT_FALSE(inside.padded);
    EXPECT_GE(inside.OriginUPx(), 0);
  }
  options.padding = PaddingPolicy::kUniform;
  for (int k = 0; k < 50; ++k) {
    const PostprocTransform t = PlanTransform(detection, options, {1, 0, k});
    any_padded |= t.padded;
    cv::Mat s2;
    TransformImage(image, t, ws, s2);
    EXPECT_FALSE(HasNan(s2));
    if (t.OriginUPx() < -5) {
      EXPECT_EQ(s2.at<uint16_t>(32, 0), 7);  // left of S0: background
    }
  }
  EXPECT_TRUE(any_padded);
}

TEST(Gamma, TightMarginMultipleAndRectangularOutputs) {
  PipelineOptions options;
  options.output_width_px = options.output_height_px = 128;
  EXPECT_EQ(WindowSize({0, 0, 37, 90}, options), (std::pair{90, 90}));
  options.box_margin = 1.5;
  EXPECT_EQ(WindowSize({0, 0, 37, 90}, options), (std::pair{135, 135}));
  options.gamma_policy = GammaPolicy::kMultipleOfOutput;
  EXPECT_EQ(WindowSize({0, 0, 37, 90}, options), (std::pair{256, 256}));
  options = {};
  options.output_width_px = 96;
  options.output_height_px = 64;  // 3:2, g = 32
  EXPECT_EQ(WindowSize({0, 0, 37, 90}, options), (std::pair{135, 90}));
  EXPECT_EQ(WindowSize({0, 0, 100, 10}, options), (std::pair{102, 68}));
  options.gamma_policy = GammaPolicy::kMultipleOfOutput;
  EXPECT_EQ(WindowSize({0, 0, 100, 10}, options), (std::pair{192, 128}));
  options.box_margin = 100;
  EXPECT_THROW(WindowSize({0, 0, 20000, 10}, options), InputError);
}

TEST(Degenerate, EmptyImageIsAClearError) {
  PipelineOptions options;
  for (const cv::Mat& image : {cv::Mat(64, 48, CV_16UC1, cv::Scalar(0)),
                               cv::Mat(64, 48, CV_8UC1, cv::Scalar(90)),
                               cv::Mat(64, 48, CV_32FC1, cv::Scalar(0.5))}) {
    PipelineWorkspace ws;
    const BodyDetection detection = DetectBody(image, options, ws);
    EXPECT_TRUE(detection.Empty());
    try {
      PlanTransform(detection, options, {});
      FAIL() << "expected InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("all background"), std::string::npos);
    }
  }
  EXPECT_THROW(ProcessImage(cv::Mat(), options, {}), InputError);
}

TEST(Degenerate, SingleBrightPixel) {
  cv::Mat image(50, 70, CV_8UC1, cv::Scalar(0));
  image.at<uint8_t>(20, 30) = 255;
  PipelineOptions options;
  const ProcessedImage tight = ProcessImage(image, options, {});
  EXPECT_EQ(tight.transform.box, (PixelBox{30, 20, 1, 1}));
  EXPECT_EQ(tight.transform.gamma_u_px, 1);
  EXPECT_EQ(tight.transform.S0ToS2(tight.transform.cob_s0_px), Eigen::Vector2d(64, 64));
  double lo = 0, hi = 0;
  cv::minMaxLoc(tight.image_s2, &lo, &hi);
  EXPECT_EQ(lo, 255.0);  // one pixel stretched over S2
  options.gamma_policy = GammaPolicy::kMultipleOfOutput;
  for (int k = 0; k < 10; ++k) {
    const ProcessedImage p = ProcessImage(image, options, {0, 0, k});
    EXPECT_EQ(p.transform.gamma_u_px, 128);
    EXPECT_TRUE(p.transform.padded);  // a 128 px window cannot fit in 70 × 50
    const Eigen::Vector2d cob = p.transform.S0ToS2(p.transform.cob_s0_px);
    EXPECT_EQ(p.image_s2.at<uint8_t>(static_cast<int>(cob.y()), static_cast<int>(cob.x())), 255);
    EXPECT_EQ(cv::countNonZero(p.image_s2), 1);
  }
}

TEST(Degenerate, BodyLargerThanTheImageAndTouchingTheBorder) {
  PipelineOptions options;
  options.output_width_px = options.output_height_px = 64;
  // The disc covers the whole rectangular image: with no background left, a fixed threshold
  // finds all of it, and Otsu splits the body's own shading (a defined, smaller box).
  const cv::Mat full = Disc(120, 80, {60, 40}, 500);
  options.blobs.threshold_method = ThresholdMethod::kFixed;
  options.blobs.fixed_threshold = 100;
  for (int k = 0; k < 10; ++k) {
    const ProcessedImage p = ProcessImage(full, options, {3, 1, k});
    EXPECT_EQ(p.transform.box, (PixelBox{0, 0, 120, 80}));
    EXPECT_EQ(p.transform.gamma_u_px, 120);
    EXPECT_TRUE(p.transform.padded);
    EXPECT_EQ(p.transform.OriginUPx(), 0);
    EXPECT_GE(p.transform.OriginVPx(), -40);
    EXPECT_FALSE(HasNan(p.image_s2));
  }
  options.blobs = {};
  cv::Mat shaded(80, 120, CV_16UC1);
  for (int r = 0; r < 80; ++r) {
    for (int c = 0; c < 120; ++c) shaded.at<uint16_t>(r, c) = static_cast<uint16_t>(5000 + 200 * c);
  }
  const ProcessedImage otsu = ProcessImage(shaded, options, {});
  EXPECT_GT(otsu.transform.box.width_px, 10);
  EXPECT_EQ(otsu.transform.box.u_px + otsu.transform.box.width_px, 120);
  EXPECT_FALSE(HasNan(otsu.image_s2));
  // A disc cut by the right and bottom edges.
  const cv::Mat corner = Disc(200, 150, {190, 140}, 40);
  for (PaddingPolicy policy : {PaddingPolicy::kWithinImage, PaddingPolicy::kUniform}) {
    options.padding = policy;
    for (int k = 0; k < 10; ++k) {
      const ProcessedImage p = ProcessImage(corner, options, {3, 2, k});
      EXPECT_EQ(p.transform.box.u_px + p.transform.box.width_px, 200);
      EXPECT_EQ(p.transform.box.v_px + p.transform.box.height_px, 150);
      EXPECT_FALSE(HasNan(p.image_s2));
      EXPECT_GT(cv::countNonZero(p.image_s2), 0);
    }
  }
}

TEST(Options, NamesRoundTripAndUnknownNamesAreErrors) {
  for (GammaPolicy g : {GammaPolicy::kTight, GammaPolicy::kMultipleOfOutput}) {
    EXPECT_EQ(ParseGammaPolicy(GammaPolicyName(g), "--gamma"), g);
  }
  for (PaddingPolicy p : {PaddingPolicy::kWithinImage, PaddingPolicy::kUniform}) {
    EXPECT_EQ(ParsePaddingPolicy(PaddingPolicyName(p), "--padding"), p);
  }
  for (BackgroundMode b : {BackgroundMode::kFixed, BackgroundMode::kMedianBelowThreshold}) {
    EXPECT_EQ(ParseBackgroundMode(BackgroundModeName(b), "--background"), b);
  }
  EXPECT_EQ(ParseThresholdMethod("otsu", "--threshold"), ThresholdMethod::kOtsu);
  try {
    ParsePaddingPolicy("inside", "--padding");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--padding: unknown value 'inside' (expected within_image, uniform)");
  }
}

TEST(Options, CheckNamesTheBadField) {
  PipelineOptions options;
  options.output_width_px = 0;
  try {
    options.Check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output_width_px"), std::string::npos);
  }
  options = {};
  options.box_margin = 0.5;
  EXPECT_THROW(options.Check(), InputError);
  options = {};
  options.background_value = std::numeric_limits<double>::infinity();
  EXPECT_THROW(options.Check(), InputError);
}

}  // namespace
}  // namespace celestim
