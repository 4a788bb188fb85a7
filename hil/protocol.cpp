// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/protocol.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "core/corto_import.h"
#include "core/errors.h"
#include "core/json_reader.h"
#include "core/record_json.h"

namespace celestim {
namespace {

void PutU16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xff));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
void PutU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void PutU64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t GetLittleEndian(std::span<const std::uint8_t> bytes, std::size_t offset, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | bytes[offset + static_cast<std::size_t>(i)];
  return v;
}

void CheckMagic(std::span<const std::uint8_t> bytes,
                const std::array<char, 4>& magic,
                const char* what) {
  for (std::size_t i = 0; i < 4; ++i) {
    if (bytes[i] != static_cast<std::uint8_t>(magic[i])) {
      throw ProtocolError(ReplyStatus::kMalformed,
                          std::string(what) + ": bad magic (expected \"" +
                              std::string(magic.begin(), magic.end()) + "\")");
    }
  }
}

RequestOptions ReadOptions(const JsonReader& node) {
  RequestOptions options;
  options.bit_depth = node.IntOr("bit_depth", options.bit_depth);
  if (options.bit_depth != 8 && options.bit_depth != 16) {
    node.FailMember("bit_depth", "must be 8 or 16");
  }
  const std::string encoding = node.StringOr("encoding", "raw");
  if (encoding == "raw") {
    options.encoding = ImageEncoding::kRaw;
  } else if (encoding == "png") {
    options.encoding = ImageEncoding::kPng;
  } else {
    node.FailMember("encoding", "must be \"raw\" or \"png\"");
  }
  options.labels = node.BoolOr("labels", options.labels);
  options.timings = node.BoolOr("timings", options.timings);
  node.CheckAllKeysRead();
  return options;
}

std::string EncodingName(ImageEncoding encoding) {
  return encoding == ImageEncoding::kPng ? "png" : "raw";
}

double GetBigEndianDouble(std::span<const std::uint8_t> bytes, std::size_t index) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v = (v << 8) | bytes[8 * index + i];
  return std::bit_cast<double>(v);
}
void PutBigEndianDouble(std::vector<std::uint8_t>& out, double value) {
  const auto v = std::bit_cast<std::uint64_t>(value);
  for (int i = 7; i >= 0; --i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

}  // namespace

std::string ReplyStatusName(ReplyStatus status) {
  switch (status) {
    case ReplyStatus::kOk:
      return "ok";
    case ReplyStatus::kMalformed:
      return "malformed";
    case ReplyStatus::kUnsupportedVersion:
      return "unsupported_version";
    case ReplyStatus::kTooLarge:
      return "too_large";
    case ReplyStatus::kRateLimited:
      return "rate_limited";
    case ReplyStatus::kTruncated:
      return "truncated";
    case ReplyStatus::kRenderFailed:
      return "render_failed";
    case ReplyStatus::kInternalError:
      return "internal_error";
    case ReplyStatus::kUnknownType:
      return "unknown_type";
    case ReplyStatus::kBusy:
      return "busy";
  }
  return "status_" + std::to_string(static_cast<int>(status));
}

std::vector<std::uint8_t> EncodeRequestHeader(const RequestHeader& header) {
  std::vector<std::uint8_t> out(kRequestMagic.begin(), kRequestMagic.end());
  PutU16(out, header.version);
  PutU16(out, header.type);
  PutU32(out, header.request_id);
  PutU32(out, header.json_bytes);
  return out;
}

RequestHeader DecodeRequestHeader(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kRequestHeaderBytes) {
    throw ProtocolError(ReplyStatus::kTruncated, "request header: fewer than 16 bytes");
  }
  CheckMagic(bytes, kRequestMagic, "request header");
  RequestHeader header;
  header.version = static_cast<std::uint16_t>(GetLittleEndian(bytes, 4, 2));
  header.type = static_cast<std::uint16_t>(GetLittleEndian(bytes, 6, 2));
  header.request_id = static_cast<std::uint32_t>(GetLittleEndian(bytes, 8, 4));
  header.json_bytes = static_cast<std::uint32_t>(GetLittleEndian(bytes, 12, 4));
  if (header.version != kHilProtocolVersion) {
    throw ProtocolError(ReplyStatus::kUnsupportedVersion,
                        "request header: protocol version " + std::to_string(header.version) +
                            " is not supported (this server speaks version " +
                            std::to_string(kHilProtocolVersion) + ")");
  }
  return header;
}

std::vector<std::uint8_t> EncodeReplyHeader(const ReplyHeader& header) {
  std::vector<std::uint8_t> out(kReplyMagic.begin(), kReplyMagic.end());
  PutU16(out, header.version);
  PutU16(out, static_cast<std::uint16_t>(header.status));
  PutU32(out, header.request_id);
  PutU32(out, header.json_bytes);
  PutU64(out, header.image_bytes);
  return out;
}

ReplyHeader DecodeReplyHeader(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kReplyHeaderBytes) {
    throw ProtocolError(ReplyStatus::kTruncated, "reply header: fewer than 24 bytes");
  }
  CheckMagic(bytes, kReplyMagic, "reply header");
  ReplyHeader header;
  header.version = static_cast<std::uint16_t>(GetLittleEndian(bytes, 4, 2));
  header.status = static_cast<ReplyStatus>(GetLittleEndian(bytes, 6, 2));
  header.request_id = static_cast<std::uint32_t>(GetLittleEndian(bytes, 8, 4));
  header.json_bytes = static_cast<std::uint32_t>(GetLittleEndian(bytes, 12, 4));
  header.image_bytes = GetLittleEndian(bytes, 16, 8);
  if (header.version != kHilProtocolVersion) {
    throw ProtocolError(ReplyStatus::kUnsupportedVersion,
                        "reply header: protocol version " + std::to_string(header.version));
  }
  return header;
}

nlohmann::json RequestToJson(const RenderRequest& request) {
  const GeometrySample& s = request.sample;
  nlohmann::json bodies = nlohmann::json::array();
  for (const Pose& body : s.bodies) {
    bodies.push_back(PoseToJson(body));
  }
  nlohmann::json sun;
  if (s.sun.direction) sun["direction"] = Vector3ToJson(*s.sun.direction);
  if (s.sun.position_m) sun["position_m"] = Vector3ToJson(*s.sun.position_m);
  return {{"camera", PoseToJson(s.camera)},
          {"bodies", bodies},
          {"sun", sun},
          {"options",
           {{"bit_depth", request.options.bit_depth},
            {"encoding", EncodingName(request.options.encoding)},
            {"labels", request.options.labels},
            {"timings", request.options.timings}}}};
}

std::vector<std::uint8_t> EncodeRenderRequest(const RenderRequest& request) {
  const std::string text = RequestToJson(request).dump();
  RequestHeader header;
  header.type = static_cast<std::uint16_t>(RequestType::kRender);
  header.request_id = request.request_id;
  header.json_bytes = static_cast<std::uint32_t>(text.size());
  std::vector<std::uint8_t> out = EncodeRequestHeader(header);
  out.insert(out.end(), text.begin(), text.end());
  return out;
}

RenderRequest ParseRenderRequest(const std::string& json_text,
                                 std::uint32_t request_id,
                                 std::size_t num_bodies) {
  try {
    const nlohmann::json json = ParseJsonText(json_text, "request");
    const JsonReader root(json, "request");
    RenderRequest request;
    request.request_id = request_id;
    request.sample.camera = ReadPoseJson(root.Child("camera"));
    const JsonReader bodies = root.Child("bodies");
    if (bodies.ArraySize() != num_bodies) {
      bodies.Fail("has " + std::to_string(bodies.ArraySize()) + " poses; the bench has " +
                  std::to_string(num_bodies) + " bodies");
    }
    for (std::size_t i = 0; i < num_bodies; ++i) {
      request.sample.bodies.push_back(ReadPoseJson(bodies.Element(i)));
    }
    const JsonReader sun = root.Child("sun");
    if (sun.Has("direction")) request.sample.sun.direction = sun.Child("direction").AsDirection();
    if (sun.Has("position_m")) request.sample.sun.position_m = sun.Child("position_m").AsVector3();
    if (request.sample.sun.direction.has_value() == request.sample.sun.position_m.has_value()) {
      sun.Fail("needs exactly one of \"direction\" and \"position_m\"");
    }
    sun.CheckAllKeysRead();
    if (const auto options = root.OptionalChild("options")) {
      request.options = ReadOptions(*options);
    }
    root.CheckAllKeysRead();
    return request;
  } catch (const InputError& e) {
    throw ProtocolError(ReplyStatus::kMalformed, e.what());
  } catch (const nlohmann::json::exception& e) {
    throw ProtocolError(ReplyStatus::kMalformed, std::string("request: ") + e.what());
  }
}

std::vector<std::uint8_t> EncodePng(const cv::Mat& image, int compression) {
  std::vector<std::uint8_t> png;
  cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, compression});
  return png;
}

std::vector<std::uint8_t> EncodeReply(const RenderReply& reply) {
  nlohmann::json json = reply.extra.is_object() ? reply.extra : nlohmann::json::object();
  json["status"] = ReplyStatusName(reply.status);
  std::vector<std::uint8_t> image_bytes;
  if (reply.status != ReplyStatus::kOk) {
    json["error"] = {{"code", static_cast<int>(reply.status)},
                     {"name", ReplyStatusName(reply.status)},
                     {"message", reply.error}};
  } else if (!reply.image.empty()) {
    const cv::Mat image = reply.image.isContinuous() ? reply.image : reply.image.clone();
    json["width"] = image.cols;
    json["height"] = image.rows;
    json["bit_depth"] = image.depth() == CV_16U ? 16 : 8;
    json["encoding"] = EncodingName(reply.encoding);
    if (reply.encoding == ImageEncoding::kPng) {
      image_bytes = EncodePng(image);
    } else {
      // Raw: little-endian samples (this host is little-endian: checked at compile time).
      static_assert(std::endian::native == std::endian::little);
      const auto* data = image.ptr<std::uint8_t>();
      image_bytes.assign(data, data + image.total() * image.elemSize());
    }
  }
  if (!reply.labels.is_null()) json["labels"] = reply.labels;
  if (!reply.timings.is_null()) json["timings_s"] = reply.timings;
  // Replace, never throw: an error message may quote a request's bytes, valid UTF-8 or not.
  const std::string text = json.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  ReplyHeader header;
  header.status = reply.status;
  header.request_id = reply.request_id;
  header.json_bytes = static_cast<std::uint32_t>(text.size());
  header.image_bytes = image_bytes.size();
  std::vector<std::uint8_t> out = EncodeReplyHeader(header);
  out.reserve(out.size() + text.size() + image_bytes.size());
  out.insert(out.end(), text.begin(), text.end());
  out.insert(out.end(), image_bytes.begin(), image_bytes.end());
  return out;
}

namespace {

// A reply's PNG, refused when it does not decode to one 8- or 16-bit channel. Its dimensions are
// read from the IHDR chunk first: OpenCV asserts (rather than fails) on some huge ones.
cv::Mat DecodeReplyPng(std::span<const std::uint8_t> png) {
  constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (png.size() < 24 || !std::equal(kSignature, kSignature + 8, png.begin())) {
    throw ProtocolError(ReplyStatus::kMalformed, "reply: the image is not a PNG");
  }
  const auto be32 = [&](std::size_t at) {
    return std::uint32_t{png[at]} << 24 | std::uint32_t{png[at + 1]} << 16 |
           std::uint32_t{png[at + 2]} << 8 | std::uint32_t{png[at + 3]};
  };
  constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 26;  // 8192², far beyond any bench
  const std::uint64_t pixels = std::uint64_t{be32(16)} * be32(20);
  if (pixels == 0 || pixels > kMaxPixels) {
    throw ProtocolError(ReplyStatus::kMalformed,
                        "reply: PNG of " + std::to_string(be32(16)) + "x" +
                            std::to_string(be32(20)) + " px (at most 8192² pixels)");
  }
  cv::Mat image;
  try {
    const cv::Mat buffer(
        1, static_cast<int>(png.size()), CV_8UC1, const_cast<std::uint8_t*>(png.data()));
    image = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty() || image.channels() != 1 ||
      (image.depth() != CV_8U && image.depth() != CV_16U)) {
    throw ProtocolError(ReplyStatus::kMalformed, "reply: bad PNG (not one 8- or 16-bit channel)");
  }
  return image;
}

}  // namespace

RenderReply DecodeReply(const ReplyHeader& header,
                        std::span<const std::uint8_t> json_bytes,
                        std::span<const std::uint8_t> image_bytes) {
  RenderReply reply;
  reply.request_id = header.request_id;
  reply.status = header.status;
  nlohmann::json json;
  try {
    json = ParseJsonText(std::string(json_bytes.begin(), json_bytes.end()), "reply");
  } catch (const InputError& e) {
    throw ProtocolError(ReplyStatus::kMalformed, std::string("reply JSON: ") + e.what());
  }
  // A server's reply is outside input to the client: every field is type-checked, and a bad one
  // is a ProtocolError naming it, never a JSON library exception.
  try {
    const JsonReader root(json, "reply");
    if (!json.is_object()) root.Fail("is not an object");
    if (const auto error = root.OptionalChild("error")) {
      if (!error->value().is_object()) error->Fail("is not an object");
      reply.error = error->StringOr("message", "");
    }
    if (json.contains("labels")) reply.labels = json["labels"];
    if (json.contains("timings_s")) reply.timings = json["timings_s"];
    reply.extra = json;
    if (header.status != ReplyStatus::kOk || image_bytes.empty()) return reply;
    const std::string encoding = root.StringOr("encoding", "raw");
    if (encoding == "png") {
      reply.encoding = ImageEncoding::kPng;
      reply.image = DecodeReplyPng(image_bytes);
      return reply;
    }
    if (encoding != "raw") root.FailMember("encoding", "is neither \"raw\" nor \"png\"");
    const int width = root.Int("width"), height = root.Int("height");
    const int depth = root.IntOr("bit_depth", 8);
    if (depth != 8 && depth != 16) root.FailMember("bit_depth", "is neither 8 nor 16");
    const std::size_t expected = width > 0 && height > 0
                                     ? static_cast<std::size_t>(width) *
                                           static_cast<std::size_t>(height) * (depth == 16 ? 2 : 1)
                                     : 0;
    if (expected == 0 || expected != image_bytes.size()) {
      throw ProtocolError(ReplyStatus::kMalformed,
                          "reply: " + std::to_string(image_bytes.size()) +
                              " image bytes do not match " + std::to_string(width) + "x" +
                              std::to_string(height) + " at " + std::to_string(depth) + " bits");
    }
    reply.image = cv::Mat(height, width, depth == 16 ? CV_16UC1 : CV_8UC1);
    std::memcpy(reply.image.data, image_bytes.data(), expected);
    return reply;
  } catch (const InputError& e) {
    throw ProtocolError(ReplyStatus::kMalformed, e.what());
  }
}

GeometrySample DecodeCortoPosePacket(std::span<const std::uint8_t> packet, double unit_m) {
  if (packet.size() != kCortoPoseBytes) {
    throw ProtocolError(ReplyStatus::kMalformed,
                        "CORTO pose packet: " + std::to_string(packet.size()) +
                            " bytes; expected 136 (17 big-endian float64)");
  }
  std::array<double, kCortoPoseDoubles> v{};
  for (std::size_t i = 0; i < kCortoPoseDoubles; ++i) {
    v[i] = GetBigEndianDouble(packet, i);
    if (!std::isfinite(v[i])) {
      throw ProtocolError(ReplyStatus::kMalformed,
                          "CORTO pose packet: value " + std::to_string(i) + " is not finite");
    }
  }
  const auto quaternion = [&](std::size_t i) {
    Eigen::Quaterniond q(v[i], v[i + 1], v[i + 2], v[i + 3]);
    if (q.norm() < 1e-9) {
      throw ProtocolError(ReplyStatus::kMalformed,
                          "CORTO pose packet: zero quaternion at value " + std::to_string(i));
    }
    return q.normalized();
  };
  GeometrySample sample;
  const Eigen::Vector3d sun(v[0], v[1], v[2]);
  if (sun.norm() == 0) {
    throw ProtocolError(ReplyStatus::kMalformed, "CORTO pose packet: Sun position is the origin");
  }
  sample.sun.direction = sun.normalized();
  sample.camera.position_m = Eigen::Vector3d(v[3], v[4], v[5]) * unit_m;
  sample.camera.orientation = (quaternion(6) * CelestimCameraFromCortoCamera()).normalized();
  Pose body;
  body.position_m = Eigen::Vector3d(v[10], v[11], v[12]) * unit_m;
  body.orientation = quaternion(13);
  sample.bodies.push_back(body);
  return sample;
}

std::vector<std::uint8_t> EncodeCortoPosePacket(const GeometrySample& sample, double unit_m) {
  std::vector<std::uint8_t> out;
  const Eigen::Vector3d sun = sample.sun.direction
                                  ? *sample.sun.direction
                                  : sample.sun.position_m.value_or(Eigen::Vector3d::UnitX());
  const Eigen::Quaterniond camera =
      sample.camera.orientation * CelestimCameraFromCortoCamera().conjugate();
  const Pose body = sample.bodies.empty() ? Pose{} : sample.bodies.front();
  for (double x : {sun.x(), sun.y(), sun.z()}) PutBigEndianDouble(out, x);
  for (int i = 0; i < 3; ++i) PutBigEndianDouble(out, sample.camera.position_m[i] / unit_m);
  for (double x : {camera.w(), camera.x(), camera.y(), camera.z()}) PutBigEndianDouble(out, x);
  for (int i = 0; i < 3; ++i) PutBigEndianDouble(out, body.position_m[i] / unit_m);
  const Eigen::Quaterniond& q = body.orientation;
  for (double x : {q.w(), q.x(), q.y(), q.z()}) PutBigEndianDouble(out, x);
  return out;
}

std::vector<std::uint8_t> EncodeCortoImageReply(const std::vector<std::uint8_t>& png) {
  std::vector<std::uint8_t> out;
  out.reserve(8 + png.size());
  PutU64(out, png.size());
  out.insert(out.end(), png.begin(), png.end());
  return out;
}

}  // namespace celestim
