// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A client of the closed-loop server (hil/server.h), used by tests and tools. Blocking, one
// request at a time. The raw calls let tests send malformed bytes.

#include <cstdint>
#include <span>
#include <string>

#include "hil/net.h"
#include "hil/protocol.h"

namespace celestim {

class HilClient {
 public:
  // Connects; throws InputError.
  explicit HilClient(const Endpoint& server, double timeout_s = 30);

  // Sends a render request and waits for its reply (errors are replies with a status).
  RenderReply Render(const GeometrySample& sample, const RequestOptions& options = {});
  RenderReply Ping();

  // Raw access: bytes as they are, and the next reply. ReadReply throws ProtocolError with
  // kTruncated when the connection ends before a whole reply.
  void SendRaw(std::span<const std::uint8_t> bytes);
  RenderReply ReadReply();
  void Close() { fd_.Reset(); }
  int fd() const { return fd_.get(); }

 private:
  Fd fd_;
  double timeout_s_;
  std::uint32_t next_id_ = 1;
};

}  // namespace celestim
