// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The closed-loop servers: celestim's protocol (hil/protocol.h) over TCP, and CORTO's
// (UDP pose packets in, TCP length + PNG out). Both run on the calling thread (a GLFW display
// must be driven from the main thread) and stop when `stop` becomes true (checked every 0.1 s).
//
// Client policy (celestim protocol): one client at a time, served in order of connection.
// Further connections wait in the listen queue (`backlog`) until the current client disconnects
// or is idle for `idle_timeout_s`. Requests of a client are served in order, one reply each.
// A bad request never stops the server:
//   - malformed JSON or fields, unknown type, rate limit → error reply, the connection stays;
//   - bad magic or version, a length above max_request_bytes, a message cut short or stalled
//     for read_timeout_s → error reply (best effort), then that connection is closed (its byte
//     stream cannot be trusted), and the next client is served;
//   - a client that disconnects mid-reply: the write fails (no SIGPIPE), the connection closes.
// Listening on a non-loopback address needs allow_remote (the default is 127.0.0.1).

#include <atomic>
#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "hil/bench.h"
#include "hil/net.h"
#include "hil/protocol.h"

namespace celestim {

using RequestHandler = std::function<RenderReply(const RenderRequest&)>;

struct ServerOptions {
  Endpoint listen{"127.0.0.1", 0};
  bool allow_remote = false;
  std::size_t max_request_bytes = 64 * 1024;
  double max_requests_per_s = 100;  // token bucket per client
  double burst_requests = 20;
  double read_timeout_s = 5;   // a started message must arrive completely within this
  double idle_timeout_s = 60;  // a client without requests for this long is closed
  double write_timeout_s = 30;
  int backlog = 16;
  std::size_t stop_after_requests = 0;  // 0: serve until stopped
};

struct ServerStats {
  std::size_t clients = 0;
  std::size_t requests = 0;
  std::size_t ok = 0;
  std::size_t errors = 0;
  std::size_t write_failures = 0;  // clients gone mid-reply
  nlohmann::json ToJson() const;
};

class HilServer {
 public:
  // Binds now (so that port() is known); throws InputError for a bad or remote address.
  HilServer(const ServerOptions& options,
            RequestHandler handler,
            std::size_t num_bodies,
            nlohmann::json description);
  int port() const { return port_; }
  void Serve(const std::atomic<bool>& stop);
  const ServerStats& stats() const { return stats_; }

 private:
  void ServeClient(Fd client, const std::atomic<bool>& stop);
  bool Reply(int fd, const RenderReply& reply);
  bool Done() const;

  ServerOptions options_;
  RequestHandler handler_;
  std::size_t num_bodies_;
  nlohmann::json description_;
  Fd listen_;
  int port_ = 0;
  ServerStats stats_;
};

struct CortoServerOptions {
  Endpoint udp{"127.0.0.1", 51001};  // pose packets in
  Endpoint tcp{"127.0.0.1", 30001};  // images out (the GNC client connects here)
  bool allow_remote = false;
  double unit_m = 1.0;           // metres per Blender unit of the packets
  int bit_depth = 8;             // of the PNG
  double wait_for_client_s = 5;  // a pose before any TCP client: wait this long for one
  std::size_t stop_after_requests = 0;
};

// CORTO's closed loop: each UDP datagram of 17 big-endian doubles is rendered and answered on
// the connected TCP client with an 8-byte little-endian length and the PNG. A malformed packet is
// answered with length 0 (no image), so a waiting client does not hang. The newest TCP
// connection receives the images.
class CortoServer {
 public:
  CortoServer(const CortoServerOptions& options, RequestHandler handler);
  int udp_port() const { return udp_port_; }
  int tcp_port() const { return tcp_port_; }
  void Serve(const std::atomic<bool>& stop);
  const ServerStats& stats() const { return stats_; }

 private:
  void Send(const std::vector<std::uint8_t>& bytes);

  CortoServerOptions options_;
  RequestHandler handler_;
  Fd udp_, listen_, client_;
  int udp_port_ = 0, tcp_port_ = 0;
  ServerStats stats_;
};

// Serves requests with a bench: render → bench path, one frame at a time (the next pose depends
// on this image). Replies carry the L1 labels and per-stage timings when asked.
RequestHandler MakeBenchHandler(Bench& bench);

}  // namespace celestim
