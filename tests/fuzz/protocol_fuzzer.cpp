// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

// The closed-loop protocol's decoders, server side (request header and JSON body, CORTO pose
// packets) and client side (reply header, JSON and image). A decoder refuses bad bytes only with a
// ProtocolError, which the server turns into an error reply.

#include "hil/protocol.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace celestim;
  const fuzz::Choice choice = fuzz::Choose(data, size, 3);
  const std::span<const std::uint8_t> bytes = choice.rest;
  try {
    switch (choice.which) {
      case 0: {
        if (bytes.size() < kRequestHeaderBytes) return 0;
        const RequestHeader header = DecodeRequestHeader(bytes.first(kRequestHeaderBytes));
        const std::string json = fuzz::Text(bytes.subspan(kRequestHeaderBytes));
        // The request id says how many bodies the bench has (1 to 3).
        ParseRenderRequest(json, header.request_id, 1 + header.request_id % 3);
        break;
      }
      case 1:
        DecodeCortoPosePacket(bytes, 1000.0);
        break;
      default: {
        if (bytes.size() < kReplyHeaderBytes) return 0;
        ReplyHeader header = DecodeReplyHeader(bytes.first(kReplyHeaderBytes));
        const std::span<const std::uint8_t> body = bytes.subspan(kReplyHeaderBytes);
        const std::size_t json_bytes = std::min<std::size_t>(header.json_bytes, body.size());
        header.json_bytes = static_cast<std::uint32_t>(json_bytes);
        header.image_bytes = body.size() - json_bytes;
        const RenderReply reply =
            DecodeReply(header, body.first(json_bytes), body.subspan(json_bytes));
        EncodeReply(reply);  // what the server does with a reply must hold for any decoded one
        break;
      }
    }
  } catch (const ProtocolError& error) {
    fuzz::NoteRefusal(error);
  } catch (const InputError& error) {
    fuzz::NoteRefusal(error);
  }
  return 0;
}
