// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The `celestim` command end to end: the demo, re-rendering the demo's inputs, and bad input
// (exit code 2, a message naming the field, no output left behind).

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

#include "cli_support.h"

namespace {

namespace fs = std::filesystem;

using celestim::cli_test::RunCelestim;
using celestim::cli_test::RunResult;

class CelestimCli : public celestim::cli_test::CliTest {};

TEST_F(CelestimCli, DemoWritesALitBody) {
  const RunResult run = Run("demo -o " + Path("demo"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("Mrays/s"), std::string::npos) << run.output;
  const cv::Mat image = cv::imread(Path("demo/img/000000.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image.empty());
  ASSERT_EQ(image.type(), CV_16UC1);
  ASSERT_EQ(image.cols, 1024);
  // The body is visible...
  EXPECT_GT(cv::countNonZero(image), 100000);
  double peak = 0;
  cv::minMaxLoc(image, nullptr, &peak);
  EXPECT_GT(peak, 20000);
  // ... and lit from the configured Sun direction (image left and up): the light's centroid lies
  // up and to the left of the body centre, which projects to the image centre.
  const cv::Moments m = cv::moments(image, false);
  EXPECT_LT(m.m10 / m.m00, 512 - 20);
  EXPECT_LT(m.m01 / m.m00, 512 - 20);
  // Its inputs re-render to the same image through `celestim render`.
  const RunResult again = Run("render --scene " + Path("demo/scene.json") + " --geometry " +
                              Path("demo/geometry.json") + " --body " + Path("demo/body.json") +
                              " -o " + Path("again"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const cv::Mat image2 = cv::imread(Path("again/img/000000.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image2.empty());
  EXPECT_LE(cv::norm(image, image2, cv::NORM_INF), 1.0);
}

TEST_F(CelestimCli, DisplayWithoutADisplayExitsWithCode2) {
  cv::imwrite(Path("image.png"), cv::Mat(8, 8, CV_8UC1, cv::Scalar(128)));
  const RunResult run =
      RunCelestim("display show " + Path("image.png"), dir_ / "log.txt", "env -u DISPLAY ");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("no display"), std::string::npos) << run.output;
}

TEST_F(CelestimCli, HelpAndUsage) {
  EXPECT_EQ(Run("--help").exit_code, 0);
  const RunResult render_help = Run("render --help");
  EXPECT_EQ(render_help.exit_code, 0);
  EXPECT_NE(render_help.output.find("--geometry"), std::string::npos);
  EXPECT_EQ(Run("render --scene x.json").exit_code, 2);
  EXPECT_EQ(Run("frobnicate").exit_code, 2);
}

constexpr const char* kScene = R"({"camera": {"resolution_px": [64, 48], "fov_deg": 20}})";
constexpr const char* kGeometry = R"({"samples": [
  {"camera": {"position_m": [0, 0, -10], "orientation": [1, 0, 0, 0]},
   "bodies": [{"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]}],
   "sun": {"direction": [0, 0, -1]}},
  {"camera": {"position_m": [0, 0, -12], "orientation": [1, 0, 0, 0]},
   "bodies": [{"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]}],
   "sun": {"direction": [1, 0, -1]}}]})";
constexpr const char* kBody =
    R"({"shape": {"file": "mesh.obj"}, "material": {"model": "lambert", "albedo": 0.5}})";
constexpr const char* kTetrahedron =
    "v 1 1 1\nv -1 -1 1\nv -1 1 -1\nv 1 -1 -1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

TEST_F(CelestimCli, ValidateRanksTemplatesFromAFolder) {
  Write("scene.json", R"({"camera": {"resolution_px": [96, 96], "fov_deg": 25},
                          "image": {"bit_depth": 8}})");
  Write("geometry.json", kGeometry);
  Write("body.json", kBody);
  Write("mesh.obj", kTetrahedron);
  const RunResult render =
      Run("render --scene " + Path("scene.json") + " --geometry " + Path("geometry.json") +
          " --body " + Path("body.json") + " -o " + Path("out"));
  ASSERT_EQ(render.exit_code, 0) << render.output;
  const RunResult run = Run("validate --real " + Path("out/img/000001.png") + " --templates " +
                            Path("out/img") + " --top-m 2 --top-l 1 -o " + Path("report"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("1. " + Path("out/img/000001.png")), std::string::npos) << run.output;
  EXPECT_TRUE(fs::exists(Path("report/best.md")));
  EXPECT_TRUE(fs::exists(Path("report/mosaic.png")));
  EXPECT_EQ(Run("validate --real " + Path("out/img/000001.png") + " -o " + Path("r2")).exit_code,
            2);
}

TEST_F(CelestimCli, ValidateReadsARealFrameInAMissionFormat) {
  Write("scene.json", R"({"camera": {"resolution_px": [96, 96], "fov_deg": 25},
                          "image": {"bit_depth": 8}})");
  Write("geometry.json", kGeometry);
  Write("body.json", kBody);
  Write("mesh.obj", kTetrahedron);
  ASSERT_EQ(Run("render --scene " + Path("scene.json") + " --geometry " + Path("geometry.json") +
                " --body " + Path("body.json") + " -o " + Path("out"))
                .exit_code,
            0);
  // Sample 1 as a PDS3 frame with an attached label: 6 records of 96 bytes, then the pixels.
  const cv::Mat pixels = cv::imread(Path("out/img/000001.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(pixels.type(), CV_8UC1);
  std::string label =
      "PDS_VERSION_ID = PDS3\r\nRECORD_TYPE = FIXED_LENGTH\r\nRECORD_BYTES = 96\r\n^IMAGE = 7\r\n"
      "INSTRUMENT_ID = \"TEST\"\r\nTARGET_NAME = \"TETRAHEDRON\"\r\nSTART_TIME = "
      "2020-01-01T00:00:00\r\n"
      "OBJECT = IMAGE\r\n  LINES = 96\r\n  LINE_SAMPLES = 96\r\n  SAMPLE_TYPE = "
      "UNSIGNED_INTEGER\r\n"
      "  SAMPLE_BITS = 8\r\nEND_OBJECT = IMAGE\r\nEND\r\n";
  ASSERT_LE(label.size(), 6u * 96);
  label.resize(6 * 96, ' ');
  Write("frame.img",
        label + std::string(reinterpret_cast<const char*>(pixels.data), pixels.total()));
  const RunResult run = Run("validate --real " + Path("frame.img") + " --templates " +
                            Path("out/img") + " --top-m 2 --top-l 1 -o " + Path("report"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("1. " + Path("out/img/000001.png")), std::string::npos) << run.output;
}

TEST_F(CelestimCli, NoiseAppliesAConfigToRenderedImages) {
  Write("scene.json", kScene);
  Write("geometry.json", kGeometry);
  Write("body.json", kBody);
  Write("mesh.obj", kTetrahedron);
  ASSERT_EQ(Run("render --scene " + Path("scene.json") + " --geometry " + Path("geometry.json") +
                " --body " + Path("body.json") + " -o " + Path("out"))
                .exit_code,
            0);
  Write("noise.json", R"({"gaussian_blur": {"sigma_px": 1.0},
                          "generic_noise": {"type": "gaussian", "mean": 0.01, "variance": 1e-4}})");
  const RunResult run = Run("noise " + Path("out/img") + " -c " + Path("noise.json") + " -o " +
                            Path("noisy") + " --seed 3");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const cv::Mat clean = cv::imread(Path("out/img/000000.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat noisy = cv::imread(Path("noisy/000000.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(noisy.empty());
  EXPECT_EQ(noisy.type(), clean.type());
  EXPECT_GT(cv::norm(clean, noisy, cv::NORM_INF), 0.0);
  EXPECT_TRUE(fs::exists(Path("noisy/000000.noise.json")));
  Write("bad.json", R"({"gaussian_blur": {"sigma": 1.0}})");
  const RunResult bad =
      Run("noise " + Path("out/img") + " -c " + Path("bad.json") + " -o " + Path("n2"));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("/gaussian_blur/sigma"), std::string::npos) << bad.output;
}

TEST_F(CelestimCli, PostprocMakesSquareSamplesWithTransforms) {
  Write("scene.json", kScene);
  Write("geometry.json", kGeometry);
  Write("body.json", kBody);
  Write("mesh.obj", kTetrahedron);
  ASSERT_EQ(Run("render --scene " + Path("scene.json") + " --geometry " + Path("geometry.json") +
                " --body " + Path("body.json") + " -o " + Path("out") + " --labels l1,mask_lit")
                .exit_code,
            0);
  const RunResult run =
      Run("postproc " + Path("out") + " -o " + Path("pp") + " --size 32 --repeat 2 --seed 4");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("4 samples from 2 inputs"), std::string::npos) << run.output;
  const cv::Mat sample = cv::imread(Path("pp/img/000003.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(sample.empty());
  EXPECT_EQ(sample.cols, 32);
  EXPECT_EQ(sample.rows, 32);
  EXPECT_TRUE(fs::exists(Path("pp/manifest.jsonl")));
  EXPECT_EQ(Run("postproc " + Path("missing") + " -o " + Path("pp2")).exit_code, 2);
}

TEST_F(CelestimCli, RendersEverySampleAndResumes) {
  Write("scene.json", kScene);
  Write("geometry.json", kGeometry);
  Write("body.json", kBody);
  Write("mesh.obj", std::string(kTetrahedron) + "f 1 1 2\n");  // plus one degenerate face
  const std::string args = "render --scene " + Path("scene.json") + " --geometry " +
                           Path("geometry.json") + " --body " + Path("body.json") + " -o " +
                           Path("out");
  const RunResult run = Run(args);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("dropped 1 degenerate"), std::string::npos) << run.output;
  EXPECT_TRUE(fs::exists(Path("out/img/000000.png")));
  EXPECT_TRUE(fs::exists(Path("out/img/000001.png")));
  // Lit faces (the tetrahedron winds counter-clockwise from outside).
  double peak = 0;
  cv::minMaxLoc(cv::imread(Path("out/img/000000.png"), cv::IMREAD_UNCHANGED), nullptr, &peak);
  EXPECT_GT(peak, 1000);
  fs::remove(Path("out/img/000001.png"));
  const RunResult resumed = Run(args + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("1 of 2 samples rendered (1 resumed)"), std::string::npos)
      << resumed.output;
  EXPECT_TRUE(fs::exists(Path("out/img/000001.png")));
}

TEST_F(CelestimCli, LabelsOptionWritesTheListedLabels) {
  Write("scene.json", kScene);
  Write("geometry.json", kGeometry);
  Write("body.json", kBody);
  Write("mesh.obj", kTetrahedron);
  const std::string args = "render --scene " + Path("scene.json") + " --geometry " +
                           Path("geometry.json") + " --body " + Path("body.json") + " -o " +
                           Path("out") + " --labels ";
  const RunResult run = Run(args + "l1,mask_lit,depth_range");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(Path("out/l1/000001.json")));
  EXPECT_TRUE(fs::exists(Path("out/labels/mask_lit/body/000000.png")));
  EXPECT_TRUE(fs::exists(Path("out/labels/depth_range/000001.tiff")));
  EXPECT_FALSE(fs::exists(Path("out/labels/instance")));
  EXPECT_TRUE(fs::exists(Path("out/manifest.jsonl")));
  const RunResult bad = Run(args + "l1,depth");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--labels: /1: unknown label"), std::string::npos) << bad.output;
}

struct BadInput {
  std::string name;
  std::string scene, geometry, body, mesh;
  std::string expected_in_message;
};

// Names the case in test output instead of dumping its bytes.
void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

class CelestimBadInput : public CelestimCli, public ::testing::WithParamInterface<BadInput> {};

TEST_P(CelestimBadInput, ExitsWithCode2NamingTheFieldAndWritesNothing) {
  const BadInput& c = GetParam();
  Write("scene.json", c.scene);
  Write("geometry.json", c.geometry);
  Write("body.json", c.body);
  if (!c.mesh.empty()) Write("mesh.obj", c.mesh);
  const RunResult run =
      Run("render --scene " + Path("scene.json") + " --geometry " + Path("geometry.json") +
          " --body " + Path("body.json") + " -o " + Path("out"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find(c.expected_in_message), std::string::npos)
      << "expected '" << c.expected_in_message << "' in:\n"
      << run.output;
  EXPECT_FALSE(fs::exists(Path("out"))) << "output left behind";
}

// Replaces the first `from`; a case whose edit does not apply would test nothing, so abort.
std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  if (pos == std::string::npos) {
    std::fprintf(stderr, "test case edit '%s' does not apply\n", from.c_str());
    std::abort();
  }
  text.replace(pos, from.size(), to);
  return text;
}

INSTANTIATE_TEST_SUITE_P(
    Cases,
    CelestimBadInput,
    ::testing::Values(BadInput{"MissingField",
                               R"({"image": {}})",
                               kGeometry,
                               kBody,
                               kTetrahedron,
                               "scene.json: /camera: missing required field"},
                      BadInput{"WrongType",
                               Replace(kScene, "20", "\"20\""),
                               kGeometry,
                               kBody,
                               kTetrahedron,
                               "scene.json: /camera/fov_deg: expected a number"},
                      BadInput{"NaN",
                               kScene,
                               Replace(kGeometry, "[0, 0, -12]", "[0, NaN, -12]"),
                               kBody,
                               kTetrahedron,
                               "geometry.json: /samples/1/camera/position_m/1"},
                      BadInput{"ZeroNormQuaternion",
                               kScene,
                               Replace(kGeometry,
                                       "\"orientation\": [1, 0, 0, 0]}]",
                                       "\"orientation\": [0, 0, 0, 0]}]"),
                               kBody,
                               kTetrahedron,
                               "geometry.json: /samples/0/bodies/0/orientation: quaternion [w, x, "
                               "y, z] has zero norm"},
                      BadInput{"UnknownModel",
                               kScene,
                               kGeometry,
                               Replace(kBody, "lambert", "lambertian"),
                               kTetrahedron,
                               "body.json: /material/model: unknown reflectance model"},
                      BadInput{"MissingMesh",
                               kScene,
                               kGeometry,
                               kBody,
                               "",
                               "body.json: /shape/file: mesh file not found"},
                      BadInput{"OutOfRangeIndex",
                               kScene,
                               kGeometry,
                               kBody,
                               std::string(kTetrahedron) + "f 1 2 9\n",
                               "mesh.obj: face 4 has vertex index 9 outside [1, 4]"},
                      BadInput{
                          "NaNVertex",
                          kScene,
                          kGeometry,
                          kBody,
                          Replace(kTetrahedron, "v -1 1 -1", "v -1 nan -1"),
                          "mesh.obj: line 3: vertex 2 (1-based 3) has a non-finite coordinate"},
                      BadInput{"UnknownKey",
                               Replace(kScene, "\"fov_deg\"", "\"fov_deg\": 20, \"fovdeg\""),
                               kGeometry,
                               kBody,
                               kTetrahedron,
                               "scene.json: /camera/fovdeg: unknown field"}),
    [](const auto& info) { return info.param.name; });

}  // namespace

namespace {

TEST_F(CelestimCli, SampleRangeMaxSamplesAndCommonFlagsAfterTheSubcommand) {
  Write("scene.json", kScene);
  Write("geometry.json", kGeometry);
  Write("body.json", kBody);
  Write("mesh.obj", kTetrahedron);
  const std::string args = "render --scene " + Path("scene.json") + " --geometry " +
                           Path("geometry.json") + " --body " + Path("body.json") + " -o " +
                           Path("out");
  // -q and -j after the subcommand: quiet (no summary on standard output).
  const RunResult one = Run(args + " --samples 1: -q -j 1");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_EQ(one.output.find("samples rendered"), std::string::npos) << one.output;
  EXPECT_FALSE(fs::exists(Path("out/img/000000.png")));
  EXPECT_TRUE(fs::exists(Path("out/img/000001.png")));
  const RunResult limited = Run(args + " --resume --max-samples 1");
  ASSERT_EQ(limited.exit_code, 0) << limited.output;
  EXPECT_TRUE(fs::exists(Path("out/img/000000.png")));
  std::ifstream manifest(Path("out/manifest.jsonl"));
  std::string line;
  int lines = 0;
  while (std::getline(manifest, line)) ++lines;
  EXPECT_EQ(lines, 2);
  for (const char* bad : {" --samples 5", " --samples 3:1", " --samples a:b"}) {
    const RunResult refused = Run(args + bad);
    EXPECT_EQ(refused.exit_code, 2) << bad << ": " << refused.output;
    EXPECT_NE(refused.output.find("--samples"), std::string::npos) << refused.output;
  }
}

}  // namespace

namespace {

TEST_F(CelestimCli, AFileSizeLimitIsAnErrorNamingTheFileNotASignal) {
  // 64 KiB: the demo's 16-bit 1024² image does not fit.
  const RunResult run = Run("demo -o " + Path("demo"), "ulimit -f 64; ");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("File too large"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find(Path("demo")), std::string::npos) << run.output;
  for (const auto& entry : fs::recursive_directory_iterator(Path("demo"))) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

}  // namespace

namespace {

TEST_F(CelestimCli, AShapeFileGivenAsTheBodyRendersWithADefaultMaterialAndANote) {
  Write("scene.json", kScene);
  Write("geometry.json", kGeometry);
  Write("mesh.obj", kTetrahedron);
  const RunResult run =
      Run("render --scene " + Path("scene.json") + " --geometry " + Path("geometry.json") +
          " --body " + Path("mesh.obj") + " -o " + Path("out"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("a shape file given as a body: Lambert albedo 0.1"), std::string::npos)
      << run.output;
  double peak = 0;
  cv::minMaxLoc(cv::imread(Path("out/img/000000.png"), cv::IMREAD_UNCHANGED), nullptr, &peak);
  EXPECT_GT(peak, 0);
}

}  // namespace
