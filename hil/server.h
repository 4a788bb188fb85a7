// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The closed-loop servers: celestim's protocol (hil/protocol.h) over TCP, and CORTO's
// (UDP pose packets in, TCP length + PNG out). Both run on the calling thread (a GLFW display
// must be driven from the main thread) and stop when `stop` becomes true (checked every 0.1 s).
//
// Client policy (celestim protocol): up to `max_clients` connections at once, multiplexed with
// poll(2) on the calling thread; no client can hold up another. Each loop serves at most one
// complete request per client, starting from a rotating client, so clients take turns. Requests
// of a client are served in order, one reply each, and the next request of a client is not read
// until its previous reply is delivered (at most one reply is buffered per client).
//   - bytes are taken as they arrive (never allocated ahead from a header's announced length);
//   - a client that sends nothing for `idle_timeout_s`, or does not take its reply within
//     `write_timeout_s`, is closed; while it waits it costs the others nothing;
//   - a connection beyond max_clients gets a kBusy error reply and is closed.
// A bad request never stops the server; every request is handled inside a catch-all, and replies
// are valid UTF-8 whatever bytes the request held:
//   - malformed JSON or fields, unknown type, rate limit → error reply, the connection stays;
//   - bad magic or version, a length above max_request_bytes, a message cut short or stalled
//     for read_timeout_s → error reply (best effort), then that connection is closed (its byte
//     stream cannot be trusted);
//   - a client that disconnects mid-reply: the write fails (no SIGPIPE), the connection closes.
// Listening on a non-loopback address needs allow_remote (the default is 127.0.0.1).

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hil/bench.h"
#include "hil/net.h"
#include "hil/protocol.h"
#include "hil/run_monitor.h"

namespace celestim {

using RequestHandler = std::function<RenderReply(const RenderRequest&)>;

struct ServerOptions {
  Endpoint listen{"127.0.0.1", 0};
  bool allow_remote = false;
  std::size_t max_request_bytes = 64 * 1024;  // at most kMaxRequestBytesLimit
  double max_requests_per_s = 100;            // token bucket per client
  double burst_requests = 20;
  double read_timeout_s = 5;    // a started message must arrive completely within this
  double idle_timeout_s = 60;   // a client without requests for this long is closed
  double write_timeout_s = 30;  // a reply must be taken by the client within this
  int backlog = 16;
  std::size_t max_clients = 16;
  std::size_t stop_after_requests = 0;  // 0: serve until stopped
};

// The largest max_request_bytes a server accepts (a render request is a few hundred bytes).
inline constexpr std::size_t kMaxRequestBytesLimit = 16u << 20;

struct ServerStats {
  std::size_t clients = 0;
  std::size_t clients_dropped = 0;  // closed for idling, stalling or not reading replies
  std::size_t clients_refused = 0;  // beyond max_clients
  std::size_t requests = 0;
  std::size_t ok = 0;
  std::size_t errors = 0;
  std::size_t write_failures = 0;  // clients gone mid-reply
  nlohmann::json ToJson() const;
};

class HilServer {
 public:
  // Binds now (so that port() is known); throws InputError for a bad or remote address or
  // options out of range.
  HilServer(const ServerOptions& options,
            RequestHandler handler,
            std::size_t num_bodies,
            nlohmann::json description);
  int port() const { return port_; }
  void Serve(const std::atomic<bool>& stop);
  ServerStats stats() const;

 private:
  struct Client;
  void Accept(std::vector<std::unique_ptr<Client>>& clients);
  void ReadFrom(Client& client);
  void HandleRequest(Client& client);
  void Queue(Client& client, const RenderReply& reply, bool close_after);
  void WriteTo(Client& client);
  void CheckDeadlines(Client& client, double now_s);
  RenderReply Answer(const RequestHeader& header, const std::string& body, Client& client);
  bool Done() const;

  ServerOptions options_;
  RequestHandler handler_;
  std::size_t num_bodies_;
  nlohmann::json description_;
  Fd listen_;
  int port_ = 0;
  mutable std::mutex stats_mutex_;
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
// answered with length 0 (no image), so a waiting client does not hang. One TCP client receives
// the images; a second connection while it is connected is refused (closed at once, with a
// warning), never silently given the stream.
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
// With a monitor (the operator console): each frame is published to it, its stage timings and
// counters kept for it, and a request waits while the monitor's control is paused (a stop while
// paused answers it with an error).
RequestHandler MakeBenchHandler(Bench& bench, RunMonitor* monitor = nullptr);

// What `ping` answers about a bench: the camera of the replies (ImagePath::OutputCamera: its size,
// intrinsics where a calibration gives them, the frame marker's region to mask) as "camera" and,
// for clients of earlier versions, as top-level "width", "height", "fx_px", "fy_px", "cx_px",
// "cy_px" (null when not known); the render camera the scene is rendered with as
// "render_camera"; the bench's description and its number of bodies.
nlohmann::json BenchDescription(const Bench& bench, const CameraModel& render_camera);

}  // namespace celestim
