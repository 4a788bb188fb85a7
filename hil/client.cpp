// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/client.h"

#include <vector>

#include "core/errors.h"

namespace celestim {

HilClient::HilClient(const Endpoint& server, double timeout_s)
    : fd_(ConnectTcp(server, timeout_s)), timeout_s_(timeout_s) {}

void HilClient::SendRaw(std::span<const std::uint8_t> bytes) {
  const IoStatus status = WriteAll(fd_.get(), bytes.data(), bytes.size(), timeout_s_);
  if (status != IoStatus::kOk) throw InputError("sending to the server: " + IoStatusName(status));
}

RenderReply HilClient::ReadReply() {
  std::vector<std::uint8_t> header_bytes(kReplyHeaderBytes);
  std::size_t done = 0;
  IoStatus status =
      ReadExact(fd_.get(), header_bytes.data(), header_bytes.size(), timeout_s_, &done);
  if (status != IoStatus::kOk) {
    throw ProtocolError(ReplyStatus::kTruncated, "reply header: " + IoStatusName(status));
  }
  const ReplyHeader header = DecodeReplyHeader(header_bytes);
  std::vector<std::uint8_t> json(header.json_bytes), image(header.image_bytes);
  status = ReadExact(fd_.get(), json.data(), json.size(), timeout_s_, &done);
  if (status == IoStatus::kOk) {
    status = ReadExact(fd_.get(), image.data(), image.size(), timeout_s_, &done);
  }
  if (status != IoStatus::kOk) {
    throw ProtocolError(ReplyStatus::kTruncated, "reply body: " + IoStatusName(status));
  }
  return DecodeReply(header, json, image);
}

RenderReply HilClient::Render(const GeometrySample& sample, const RequestOptions& options) {
  RenderRequest request;
  request.request_id = next_id_++;
  request.sample = sample;
  request.options = options;
  SendRaw(EncodeRenderRequest(request));
  return ReadReply();
}

RenderReply HilClient::Ping() {
  RequestHeader header;
  header.type = static_cast<std::uint16_t>(RequestType::kPing);
  header.request_id = next_id_++;
  header.json_bytes = 2;
  std::vector<std::uint8_t> bytes = EncodeRequestHeader(header);
  bytes.push_back('{');
  bytes.push_back('}');
  SendRaw(bytes);
  return ReadReply();
}

}  // namespace celestim
