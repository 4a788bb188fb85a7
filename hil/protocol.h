// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The closed-loop wire protocol, version 1 (docs/hil.md has it byte by byte), and CORTO's
// closed-loop packets.
//
// Every message is a fixed little-endian header followed by a length-prefixed body, so a reader
// always knows how many bytes to expect and can refuse a length before reading the body:
//   request  = "CELQ" | u16 version | u16 type | u32 request_id | u32 json_bytes | JSON
//   reply    = "CELR" | u16 version | u16 status | u32 request_id | u32 json_bytes
//              | u64 image_bytes | JSON | image
// The request JSON holds the pose set (camera, bodies, Sun; metres, scalar-first quaternions
// frame → inertial, core/frames.h) and options; the reply JSON holds the image's size, depth and
// encoding, the L1 labels, the per-stage timings, or the error.
//
// CORTO: a UDP datagram of 17 big-endian float64 (Sun xyz, camera xyz + q wxyz, body xyz +
// q wxyz, Blender camera axes) in; an 8-byte little-endian length + PNG out over TCP.

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/scene_description.h"

namespace celestim {

constexpr std::uint16_t kHilProtocolVersion = 1;
constexpr std::array<char, 4> kRequestMagic = {'C', 'E', 'L', 'Q'};
constexpr std::array<char, 4> kReplyMagic = {'C', 'E', 'L', 'R'};
constexpr std::size_t kRequestHeaderBytes = 16;
constexpr std::size_t kReplyHeaderBytes = 24;

enum class RequestType : std::uint16_t {
  kRender = 1,  // pose set → image + labels + timings
  kPing = 2,    // empty JSON allowed; reply has the server's description, no image
};

// Reply status codes (u16 on the wire). Anything but kOk carries {"error": {...}} in the JSON.
enum class ReplyStatus : std::uint16_t {
  kOk = 0,
  kMalformed = 1,           // bad magic, bad JSON, missing or wrong fields
  kUnsupportedVersion = 2,  // version field is not kHilProtocolVersion
  kTooLarge = 3,            // json_bytes above the server's limit
  kRateLimited = 4,         // more requests per second than the server allows
  kTruncated = 5,           // the connection ended or stalled inside a message
  kRenderFailed = 6,        // a valid request the bench could not serve (e.g. camera inside body)
  kInternalError = 7,
  kUnknownType = 8,
  kBusy = 9,  // the server has max_clients connections already
};
std::string ReplyStatusName(ReplyStatus status);

struct RequestHeader {
  std::uint16_t version = kHilProtocolVersion;
  std::uint16_t type = static_cast<std::uint16_t>(RequestType::kRender);
  std::uint32_t request_id = 0;
  std::uint32_t json_bytes = 0;
};

struct ReplyHeader {
  std::uint16_t version = kHilProtocolVersion;
  ReplyStatus status = ReplyStatus::kOk;
  std::uint32_t request_id = 0;
  std::uint32_t json_bytes = 0;
  std::uint64_t image_bytes = 0;
};

enum class ImageEncoding { kRaw, kPng };

// What a client may ask besides the poses.
struct RequestOptions {
  int bit_depth = 8;  // 8 or 16: depth of the returned image
  ImageEncoding encoding = ImageEncoding::kRaw;
  bool labels = true;   // L1 labels in the reply
  bool timings = true;  // per-stage timings in the reply
};

struct RenderRequest {
  std::uint32_t request_id = 0;
  GeometrySample sample;
  RequestOptions options;
};

struct RenderReply {
  std::uint32_t request_id = 0;
  ReplyStatus status = ReplyStatus::kOk;
  std::string error;  // message when status != kOk
  cv::Mat image;      // CV_8UC1 / CV_16UC1
  ImageEncoding encoding = ImageEncoding::kRaw;
  nlohmann::json labels;   // L1 record or null
  nlohmann::json timings;  // stage → seconds, or null
  nlohmann::json extra;    // further reply fields (frame id, server description)
};

// Raised by the decoders: the status to reply with and why.
class ProtocolError : public std::runtime_error {
 public:
  ProtocolError(ReplyStatus status, const std::string& message)
      : std::runtime_error(message), status_(status) {}
  ReplyStatus status() const { return status_; }

 private:
  ReplyStatus status_;
};

// ---- framing --------------------------------------------------------------------------------

std::vector<std::uint8_t> EncodeRequestHeader(const RequestHeader& header);
// Throws ProtocolError (kMalformed for bad magic, kUnsupportedVersion) for a bad header.
RequestHeader DecodeRequestHeader(std::span<const std::uint8_t> bytes);
std::vector<std::uint8_t> EncodeReplyHeader(const ReplyHeader& header);
ReplyHeader DecodeReplyHeader(std::span<const std::uint8_t> bytes);

// ---- request body ---------------------------------------------------------------------------

nlohmann::json RequestToJson(const RenderRequest& request);
// A full request message (header + JSON).
std::vector<std::uint8_t> EncodeRenderRequest(const RenderRequest& request);
// Reads the JSON body of a render request; `num_bodies` is the bench's. Throws ProtocolError
// (kMalformed) naming the JSON pointer of the bad field.
RenderRequest ParseRenderRequest(const std::string& json_text,
                                 std::uint32_t request_id,
                                 std::size_t num_bodies);

// ---- reply ----------------------------------------------------------------------------------

// A full reply message. Raw images are row-major, little-endian, without padding.
std::vector<std::uint8_t> EncodeReply(const RenderReply& reply);
// Decodes the JSON and image parts of a reply (the client side). Throws ProtocolError.
RenderReply DecodeReply(const ReplyHeader& header,
                        std::span<const std::uint8_t> json_bytes,
                        std::span<const std::uint8_t> image_bytes);

// ---- CORTO closed loop ----------------------------------------------------------------------

constexpr std::size_t kCortoPoseDoubles = 17;
constexpr std::size_t kCortoPoseBytes = kCortoPoseDoubles * 8;

// A CORTO pose packet: positions in Blender units (× unit_m), camera quaternion in Blender camera
// axes (boresight −Z), converted here to celestim's camera axes. The Sun position's direction
// from the origin lights the scene (as a Blender Sun lamp aimed at the origin). Throws
// ProtocolError (kMalformed) for a packet of the wrong size or non-finite values.
GeometrySample DecodeCortoPosePacket(std::span<const std::uint8_t> packet, double unit_m);
std::vector<std::uint8_t> EncodeCortoPosePacket(const GeometrySample& sample, double unit_m);
// 8-byte little-endian length, then the PNG.
std::vector<std::uint8_t> EncodeCortoImageReply(const std::vector<std::uint8_t>& png);

// PNG bytes of a CV_8UC1/CV_16UC1 image (`compression` 0 … 9).
std::vector<std::uint8_t> EncodePng(const cv::Mat& image, int compression = 1);

}  // namespace celestim
