// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The wire formats against their byte-by-byte definitions (docs/hil.md): header layouts, JSON
// fields, raw/PNG images, CORTO's big-endian pose packet and its camera-axis conversion.

#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "core/corto_import.h"
#include "hil/protocol.h"

namespace celestim {
namespace {

GeometrySample SomeSample() {
  GeometrySample s;
  s.camera.position_m = {1.5, -2.25, 1e7 + 0.125};
  s.camera.orientation = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  Pose body;
  body.position_m = {3.0, 4.0, 5.0};
  body.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  s.bodies.push_back(body);
  s.sun.direction = Eigen::Vector3d(1, 2, 2).normalized();
  return s;
}

TEST(Protocol, RequestHeaderBytes) {
  RequestHeader h;
  h.type = 1;
  h.request_id = 0x01020304;
  h.json_bytes = 0x0a0b0c0d;
  const std::vector<std::uint8_t> bytes = EncodeRequestHeader(h);
  const std::vector<std::uint8_t> expected = {
      'C', 'E', 'L', 'Q', 1, 0, 1, 0, 4, 3, 2, 1, 0x0d, 0x0c, 0x0b, 0x0a};
  EXPECT_EQ(bytes, expected);
  const RequestHeader back = DecodeRequestHeader(bytes);
  EXPECT_EQ(back.request_id, h.request_id);
  EXPECT_EQ(back.json_bytes, h.json_bytes);
}

TEST(Protocol, ReplyHeaderBytes) {
  ReplyHeader h;
  h.status = ReplyStatus::kTooLarge;
  h.request_id = 7;
  h.json_bytes = 300;
  h.image_bytes = 0x0102030405060708ull;
  const std::vector<std::uint8_t> bytes = EncodeReplyHeader(h);
  ASSERT_EQ(bytes.size(), kReplyHeaderBytes);
  const std::vector<std::uint8_t> expected = {'C', 'E', 'L', 'R', 1, 0, 3, 0, 7, 0, 0, 0,
                                              44,  1,   0,   0,   8, 7, 6, 5, 4, 3, 2, 1};
  EXPECT_EQ(bytes, expected);
  const ReplyHeader back = DecodeReplyHeader(bytes);
  EXPECT_EQ(back.status, ReplyStatus::kTooLarge);
  EXPECT_EQ(back.image_bytes, h.image_bytes);
}

TEST(Protocol, BadMagicAndVersionAreRefused) {
  std::vector<std::uint8_t> bytes = EncodeRequestHeader({});
  bytes[0] = 'X';
  try {
    DecodeRequestHeader(bytes);
    FAIL() << "bad magic accepted";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.status(), ReplyStatus::kMalformed);
  }
  bytes = EncodeRequestHeader({});
  bytes[4] = 9;
  try {
    DecodeRequestHeader(bytes);
    FAIL() << "version 9 accepted";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.status(), ReplyStatus::kUnsupportedVersion);
    EXPECT_NE(std::string(e.what()).find("version 9"), std::string::npos);
  }
}

TEST(Protocol, RenderRequestRoundTripsExactly) {
  RenderRequest request;
  request.request_id = 42;
  request.sample = SomeSample();
  request.options.bit_depth = 16;
  request.options.encoding = ImageEncoding::kPng;
  request.options.labels = false;
  const std::vector<std::uint8_t> bytes = EncodeRenderRequest(request);
  const RequestHeader header = DecodeRequestHeader(bytes);
  ASSERT_EQ(header.json_bytes, bytes.size() - kRequestHeaderBytes);
  const std::string json(bytes.begin() + kRequestHeaderBytes, bytes.end());
  const RenderRequest back = ParseRenderRequest(json, header.request_id, 1);
  // Doubles survive JSON exactly (shortest round-trip representation).
  EXPECT_EQ(back.sample.camera.position_m, request.sample.camera.position_m);
  EXPECT_EQ(back.sample.bodies[0].position_m, request.sample.bodies[0].position_m);
  EXPECT_NEAR(back.sample.camera.orientation.angularDistance(request.sample.camera.orientation),
              0.0,
              1e-15);
  EXPECT_NEAR((*back.sample.sun.direction - *request.sample.sun.direction).norm(), 0.0, 1e-15);
  EXPECT_EQ(back.options.bit_depth, 16);
  EXPECT_EQ(back.options.encoding, ImageEncoding::kPng);
  EXPECT_FALSE(back.options.labels);
}

TEST(Protocol, MalformedRequestsNameTheField) {
  const auto status_and_message = [](const std::string& json) {
    try {
      ParseRenderRequest(json, 1, 1);
    } catch (const ProtocolError& e) {
      return std::make_pair(e.status(), std::string(e.what()));
    }
    return std::make_pair(ReplyStatus::kOk, std::string());
  };
  const std::string pose = R"({"position_m": [0, 0, 0], "orientation_wxyz": [1, 0, 0, 0]})";
  const std::string good = R"({"camera": )" + pose + R"(, "bodies": [)" + pose +
                           R"(], "sun": {"direction": [1, 0, 0]}})";
  EXPECT_EQ(status_and_message(good).first, ReplyStatus::kOk);
  auto [status, message] = status_and_message("{not json");
  EXPECT_EQ(status, ReplyStatus::kMalformed);
  std::tie(status, message) = status_and_message(R"({"camera": )" + pose + R"(, "bodies": [], )" +
                                                 R"("sun": {"direction": [1, 0, 0]}})");
  EXPECT_EQ(status, ReplyStatus::kMalformed);
  EXPECT_NE(message.find("/bodies"), std::string::npos) << message;
  std::string bad_depth = good;
  bad_depth.insert(bad_depth.size() - 1, R"(, "options": {"bit_depth": 12})");
  std::tie(status, message) = status_and_message(bad_depth);
  EXPECT_NE(message.find("/options/bit_depth"), std::string::npos) << message;
  std::string unknown = good;
  unknown.insert(unknown.size() - 1, R"(, "colour": 1)");
  std::tie(status, message) = status_and_message(unknown);
  EXPECT_NE(message.find("colour"), std::string::npos) << message;
}

// Poses are spelled as in scene files; the v1 clients' "orientation_wxyz" still reads, and a pose
// that names its quaternion twice is refused.
TEST(Protocol, PosesReadInTheSceneSpellingAndTheV1One) {
  const auto request_with = [](const std::string& camera_pose) {
    const std::string body = R"({"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]})";
    return R"({"camera": )" + camera_pose + R"(, "bodies": [)" + body +
           R"(], "sun": {"direction": [1, 0, 0]}})";
  };
  const double h = std::sqrt(0.5);
  for (const char* key : {"orientation", "orientation_wxyz"}) {
    const std::string pose = std::string(R"({"position_m": [1, 2, 3], ")") + key +
                             R"(": [0.7071067811865476, 0, 0.7071067811865476, 0]})";
    const RenderRequest request = ParseRenderRequest(request_with(pose), 1, 1);
    EXPECT_EQ(request.sample.camera.position_m, Eigen::Vector3d(1, 2, 3)) << key;
    EXPECT_NEAR(request.sample.camera.orientation.angularDistance(Eigen::Quaterniond(h, 0, h, 0)),
                0.0,
                1e-12)
        << key;
  }
  const std::string both =
      R"({"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0], "orientation_wxyz": [1, 0, 0, 0]})";
  try {
    ParseRenderRequest(request_with(both), 1, 1);
    ADD_FAILURE() << "a pose with two quaternions was accepted";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.status(), ReplyStatus::kMalformed);
    EXPECT_NE(std::string(e.what()).find("/camera/orientation_wxyz"), std::string::npos)
        << e.what();
  }
  // What RequestToJson writes is the scene spelling.
  const std::string scene_spelling = R"({"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]})";
  const nlohmann::json written =
      RequestToJson(ParseRenderRequest(request_with(scene_spelling), 1, 1));
  EXPECT_TRUE(written["camera"].contains("orientation"));
  EXPECT_FALSE(written["camera"].contains("orientation_wxyz"));
}

TEST(Protocol, RawAndPngRepliesDecodeToTheSamePixels) {
  cv::Mat image(3, 5, CV_16UC1);
  for (int i = 0; i < 15; ++i)
    image.at<std::uint16_t>(i / 5, i % 5) = static_cast<std::uint16_t>(i * 4001);
  for (ImageEncoding encoding : {ImageEncoding::kRaw, ImageEncoding::kPng}) {
    RenderReply reply;
    reply.request_id = 9;
    reply.image = image;
    reply.encoding = encoding;
    reply.labels = {{"range_m", 12.5}};
    const std::vector<std::uint8_t> bytes = EncodeReply(reply);
    const ReplyHeader header = DecodeReplyHeader(bytes);
    if (encoding == ImageEncoding::kRaw) {
      ASSERT_EQ(header.image_bytes, 30u);
      // Little-endian sample 1 = 4001 = 0x0fa1 at the image's offset + 2.
      const std::size_t image_offset = kReplyHeaderBytes + header.json_bytes;
      EXPECT_EQ(bytes[image_offset + 2], 0xa1);
      EXPECT_EQ(bytes[image_offset + 3], 0x0f);
    }
    const std::span<const std::uint8_t> all(bytes);
    const RenderReply back = DecodeReply(header,
                                         all.subspan(kReplyHeaderBytes, header.json_bytes),
                                         all.subspan(kReplyHeaderBytes + header.json_bytes));
    ASSERT_EQ(back.image.type(), CV_16UC1);
    EXPECT_EQ(cv::norm(back.image, image, cv::NORM_INF), 0.0);
    EXPECT_EQ(back.labels["range_m"], 12.5);
  }
}

TEST(Protocol, ErrorReplyCarriesCodeAndMessage) {
  RenderReply reply;
  reply.status = ReplyStatus::kRateLimited;
  reply.error = "slow down";
  const std::vector<std::uint8_t> bytes = EncodeReply(reply);
  const ReplyHeader header = DecodeReplyHeader(bytes);
  EXPECT_EQ(header.image_bytes, 0u);
  const nlohmann::json json = nlohmann::json::parse(bytes.begin() + kReplyHeaderBytes, bytes.end());
  EXPECT_EQ(json["error"]["code"], 4);
  EXPECT_EQ(json["error"]["name"], "rate_limited");
  EXPECT_EQ(json["error"]["message"], "slow down");
}

TEST(Protocol, CortoPacketIsSeventeenBigEndianDoubles) {
  // Hand-built packet: Sun (0, 0, 10), camera at (0, 0, 5) looking down −Z in Blender axes
  // (identity quaternion), body at the origin.
  const double values[17] = {0, 0, 10, 0, 0, 5, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0};
  std::vector<std::uint8_t> packet;
  for (double v : values) {
    const auto bits = std::bit_cast<std::uint64_t>(v);
    for (int i = 7; i >= 0; --i) packet.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
  }
  // 5.0 big-endian is 40 14 00 00 00 00 00 00: the camera z at doubles index 5.
  EXPECT_EQ(packet[40], 0x40);
  EXPECT_EQ(packet[41], 0x14);
  const GeometrySample s = DecodeCortoPosePacket(packet, 1000.0);
  EXPECT_EQ(s.camera.position_m, Eigen::Vector3d(0, 0, 5000));
  EXPECT_EQ(*s.sun.direction, Eigen::Vector3d(0, 0, 1));
  // Blender camera looks along its −Z: celestim's boresight (+Z) must point to inertial −Z.
  const Eigen::Vector3d boresight = s.camera.orientation * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR((boresight - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-15);
  // Blender camera +Y is image up: celestim's +Y (down) must point to inertial −Y.
  EXPECT_NEAR((s.camera.orientation * Eigen::Vector3d::UnitY() - Eigen::Vector3d(0, -1, 0)).norm(),
              0.0,
              1e-15);
  // Encoding is the inverse (the Sun becomes its unit direction).
  const GeometrySample back = DecodeCortoPosePacket(EncodeCortoPosePacket(s, 1000.0), 1000.0);
  EXPECT_EQ(back.camera.position_m, s.camera.position_m);
  EXPECT_NEAR(back.camera.orientation.angularDistance(s.camera.orientation), 0.0, 1e-15);
  EXPECT_EQ(*back.sun.direction, *s.sun.direction);
  EXPECT_THROW(DecodeCortoPosePacket(std::span(packet).first(21 * 8 - 40), 1.0), ProtocolError);
}

TEST(Protocol, CortoImageReplyIsLittleEndianLengthThenPng) {
  const std::vector<std::uint8_t> png = EncodePng(cv::Mat(2, 2, CV_8UC1, cv::Scalar(7)));
  const std::vector<std::uint8_t> reply = EncodeCortoImageReply(png);
  ASSERT_EQ(reply.size(), png.size() + 8);
  std::uint64_t length = 0;
  for (int i = 7; i >= 0; --i) length = (length << 8) | reply[static_cast<std::size_t>(i)];
  EXPECT_EQ(length, png.size());
  EXPECT_EQ(std::memcmp(reply.data() + 8, "\x89PNG", 4), 0);
}

}  // namespace
}  // namespace celestim
