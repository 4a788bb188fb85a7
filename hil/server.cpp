// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/server.h"

#include "core/record_json.h"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>
#include <vector>

#include "core/errors.h"
#include "hil/timing.h"

namespace celestim {
namespace {

void CheckLocal(const Endpoint& endpoint, bool allow_remote, const std::string& what) {
  if (!endpoint.IsLoopback() && !allow_remote) {
    throw InputError(what + " " + endpoint.ToString() +
                     " is not a loopback address; pass --allow-remote to listen on it");
  }
}

// Requests per second with bursts: one token per request, refilled at `rate` up to `burst`.
class TokenBucket {
 public:
  TokenBucket(double rate, double burst) : rate_(rate), burst_(burst), tokens_(burst) {}
  bool Take() {
    const double now = SteadyNowS();
    tokens_ = std::min(burst_, tokens_ + (now - last_s_) * rate_);
    last_s_ = now;
    if (tokens_ < 1.0) return false;
    tokens_ -= 1.0;
    return true;
  }

 private:
  double rate_, burst_, tokens_;
  double last_s_ = SteadyNowS();
};

RenderReply ErrorReply(std::uint32_t request_id, ReplyStatus status, const std::string& message) {
  RenderReply reply;
  reply.request_id = request_id;
  reply.status = status;
  reply.error = message;
  return reply;
}

}  // namespace

nlohmann::json ServerStats::ToJson() const {
  return {{"clients", clients},
          {"clients_dropped", clients_dropped},
          {"clients_refused", clients_refused},
          {"requests", requests},
          {"ok", ok},
          {"errors", errors},
          {"write_failures", write_failures}};
}

// ---- celestim protocol ----------------------------------------------------------------------

// One connection: the message being read, the reply being written, and their deadlines.
struct HilServer::Client {
  Client(Fd socket, const ServerOptions& options, double now_s)
      : fd(std::move(socket)),
        bucket(options.max_requests_per_s, options.burst_requests),
        last_activity_s(now_s) {}

  Fd fd;
  TokenBucket bucket;
  std::vector<std::uint8_t> header_bytes;  // of the current message, up to kRequestHeaderBytes
  std::optional<RequestHeader> header;     // once decoded
  std::string body;                        // grows as bytes arrive, never ahead of them
  double message_start_s = 0;              // first byte of the current message; 0: none
  double last_activity_s;
  std::vector<std::uint8_t> out;  // the reply being written
  std::size_t out_done = 0;
  double out_since_s = 0;
  bool close_after_write = false;
  bool closed = false;

  bool Writing() const { return out_done < out.size(); }
  bool RequestComplete() const { return header && body.size() == header->json_bytes; }
  void StartNextMessage() {
    header_bytes.clear();
    header.reset();
    body.clear();
    body.shrink_to_fit();
    message_start_s = 0;
  }
};

HilServer::HilServer(const ServerOptions& options,
                     RequestHandler handler,
                     std::size_t num_bodies,
                     nlohmann::json description)
    : options_(options),
      handler_(std::move(handler)),
      num_bodies_(num_bodies),
      description_(std::move(description)) {
  CheckLocal(options_.listen, options_.allow_remote, "listen address");
  if (options_.max_request_bytes == 0 || options_.max_request_bytes > kMaxRequestBytesLimit) {
    throw InputError("max request bytes " + std::to_string(options_.max_request_bytes) +
                     " is not in 1.." + std::to_string(kMaxRequestBytesLimit));
  }
  if (options_.max_clients == 0) throw InputError("max clients must be at least 1");
  listen_ = ListenTcp(options_.listen, options_.backlog);
  port_ = LocalPort(listen_);
}

ServerStats HilServer::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

bool HilServer::Done() const {
  std::lock_guard lock(stats_mutex_);
  return options_.stop_after_requests > 0 && stats_.requests >= options_.stop_after_requests;
}

void HilServer::Serve(const std::atomic<bool>& stop) {
  spdlog::info("hil serve: listening on {}:{} (protocol v{}, up to {} clients)",
               options_.listen.host,
               port_,
               kHilProtocolVersion,
               options_.max_clients);
  std::vector<std::unique_ptr<Client>> clients;
  std::size_t turn = 0;  // the client served first in this round
  // After the last request (stop_after_requests) the loop runs on until every reply is out.
  const auto any_writing = [&] {
    return std::any_of(clients.begin(), clients.end(), [](const auto& c) { return c->Writing(); });
  };
  while (!stop && !(Done() && !any_writing())) {
    std::vector<pollfd> fds = {{listen_.get(), POLLIN, 0}};
    for (const auto& c : clients) {
      // A client is read only between replies: at most one reply is buffered per client.
      const short events =
          c->Writing() ? POLLOUT : (c->close_after_write || c->RequestComplete() ? 0 : POLLIN);
      fds.push_back({c->fd.get(), events, 0});
    }
    bool ready = false;
    for (const auto& c : clients) ready |= c->RequestComplete() && !c->Writing();
    if (::poll(fds.data(), fds.size(), ready ? 0 : 100) < 0 && errno != EINTR) {
      spdlog::warn("hil serve: poll failed: {}", std::strerror(errno));
    }
    if (fds[0].revents & POLLIN) Accept(clients);
    const double now_s = SteadyNowS();
    for (std::size_t i = 0; i < clients.size() && i + 1 < fds.size(); ++i) {
      Client& c = *clients[i];
      const short revents = fds[i + 1].revents;
      if (revents & POLLNVAL) c.closed = true;
      if (!c.closed && (revents & POLLOUT)) WriteTo(c);
      if (!c.closed && (revents & (POLLIN | POLLHUP | POLLERR)) && !c.Writing()) ReadFrom(c);
      if (!c.closed) CheckDeadlines(c, now_s);
    }
    // One request per client per round, starting from a rotating client: clients take turns.
    if (!clients.empty()) {
      for (std::size_t k = 0; k < clients.size() && !stop && !Done(); ++k) {
        Client& c = *clients[(turn + k) % clients.size()];
        if (!c.closed && !c.Writing() && c.RequestComplete()) HandleRequest(c);
      }
      turn = (turn + 1) % clients.size();
    }
    std::erase_if(clients, [](const std::unique_ptr<Client>& c) { return c->closed; });
  }
}

void HilServer::Accept(std::vector<std::unique_ptr<Client>>& clients) {
  Fd socket(::accept4(listen_.get(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK));
  if (!socket.valid()) return;
  const int one = 1;
  ::setsockopt(socket.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  if (clients.size() >= options_.max_clients) {
    {
      std::lock_guard lock(stats_mutex_);
      ++stats_.clients_refused;
    }
    spdlog::warn("hil serve: {} clients connected already; refusing another", options_.max_clients);
    const std::vector<std::uint8_t> bytes = EncodeReply(
        ErrorReply(0,
                   ReplyStatus::kBusy,
                   "the server has " + std::to_string(options_.max_clients) + " clients already"));
    // Best effort: a short reply fits the socket buffer of a new connection.
    [[maybe_unused]] const ssize_t sent =
        ::send(socket.get(), bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    return;
  }
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_.clients;
  }
  clients.push_back(std::make_unique<Client>(std::move(socket), options_, SteadyNowS()));
}

void HilServer::ReadFrom(Client& c) {
  std::uint8_t chunk[65536];
  for (;;) {
    // Read no further than the current message: a pipelined next request waits its turn.
    std::size_t want = 0;
    if (!c.header) {
      want = kRequestHeaderBytes - c.header_bytes.size();
    } else {
      want = c.header->json_bytes - c.body.size();
    }
    if (want == 0) return;
    const ssize_t got = ::recv(c.fd.get(), chunk, std::min(want, sizeof(chunk)), MSG_DONTWAIT);
    if (got < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;
      c.closed = true;  // reset by the peer
      return;
    }
    const double now_s = SteadyNowS();
    if (got == 0) {  // end of stream
      if (c.message_start_s > 0) {
        const bool in_header = !c.header;
        const std::size_t done = in_header ? c.header_bytes.size() : c.body.size();
        const std::size_t total = in_header ? kRequestHeaderBytes : c.header->json_bytes;
        Queue(c,
              ErrorReply(c.header ? c.header->request_id : 0,
                         ReplyStatus::kTruncated,
                         std::string(in_header ? "request header" : "request body") +
                             " cut short after " + std::to_string(done) + " of " +
                             std::to_string(total) + " bytes (eof)"),
              true);
      } else {
        c.closed = true;  // EOF between messages: the client is done
      }
      return;
    }
    if (c.message_start_s == 0) c.message_start_s = now_s;
    c.last_activity_s = now_s;
    const std::size_t n = static_cast<std::size_t>(got);
    if (!c.header) {
      c.header_bytes.insert(c.header_bytes.end(), chunk, chunk + n);
      if (c.header_bytes.size() < kRequestHeaderBytes) continue;
      try {
        c.header = DecodeRequestHeader(c.header_bytes);
      } catch (const ProtocolError& e) {
        Queue(c, ErrorReply(0, e.status(), e.what()), true);
        return;
      }
      if (c.header->json_bytes > options_.max_request_bytes) {
        Queue(c,
              ErrorReply(c.header->request_id,
                         ReplyStatus::kTooLarge,
                         "request of " + std::to_string(c.header->json_bytes) +
                             " bytes is above the limit of " +
                             std::to_string(options_.max_request_bytes)),
              true);
        return;
      }
    } else {
      c.body.append(reinterpret_cast<const char*>(chunk), n);
    }
  }
}

void HilServer::CheckDeadlines(Client& c, double now_s) {
  if (c.Writing()) {
    if (now_s - c.out_since_s > options_.write_timeout_s) {
      std::lock_guard lock(stats_mutex_);
      ++stats_.write_failures;
      ++stats_.clients_dropped;
      spdlog::warn("hil serve: a client did not take its reply within {} s; closing it",
                   options_.write_timeout_s);
      c.closed = true;
    }
    return;
  }
  if (c.close_after_write) {
    c.closed = true;  // its last reply is out
    return;
  }
  if (c.message_start_s > 0 && !c.RequestComplete() &&
      now_s - c.message_start_s > options_.read_timeout_s) {
    const bool in_header = !c.header;
    const std::size_t done = in_header ? c.header_bytes.size() : c.body.size();
    const std::size_t total = in_header ? kRequestHeaderBytes : c.header->json_bytes;
    {
      std::lock_guard lock(stats_mutex_);
      ++stats_.clients_dropped;
    }
    Queue(
        c,
        ErrorReply(c.header ? c.header->request_id : 0,
                   ReplyStatus::kTruncated,
                   std::string(in_header ? "request header" : "request body") +
                       " cut short after " + std::to_string(done) + " of " + std::to_string(total) +
                       " bytes (stalled for " + std::to_string(options_.read_timeout_s) + " s)"),
        true);
    return;
  }
  if (c.message_start_s == 0 && now_s - c.last_activity_s > options_.idle_timeout_s) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.clients_dropped;
    spdlog::info("hil serve: client idle for {} s; closing it", options_.idle_timeout_s);
    c.closed = true;
  }
}

void HilServer::HandleRequest(Client& c) {
  const RequestHeader header = *c.header;
  RenderReply reply;
  try {
    reply = Answer(header, c.body, c);
  } catch (const std::exception& e) {  // the catch-all: no request ends the server
    reply = ErrorReply(header.request_id, ReplyStatus::kInternalError, e.what());
  } catch (...) {
    reply = ErrorReply(header.request_id, ReplyStatus::kInternalError, "unknown error");
  }
  c.StartNextMessage();
  c.last_activity_s = SteadyNowS();
  Queue(c, reply, false);
}

RenderReply HilServer::Answer(const RequestHeader& header, const std::string& body, Client& c) {
  if (!c.bucket.Take()) {
    return ErrorReply(
        header.request_id,
        ReplyStatus::kRateLimited,
        "more than " + std::to_string(options_.max_requests_per_s) + " requests per second");
  }
  if (header.type == static_cast<std::uint16_t>(RequestType::kPing)) {
    RenderReply reply;
    reply.request_id = header.request_id;
    reply.extra = {{"server", description_}, {"protocol_version", kHilProtocolVersion}};
    return reply;
  }
  if (header.type != static_cast<std::uint16_t>(RequestType::kRender)) {
    return ErrorReply(header.request_id,
                      ReplyStatus::kUnknownType,
                      "request type " + std::to_string(header.type) + " is not known");
  }
  try {
    const RenderRequest request = ParseRenderRequest(body, header.request_id, num_bodies_);
    RenderReply reply = handler_(request);
    reply.request_id = header.request_id;
    return reply;
  } catch (const ProtocolError& e) {
    return ErrorReply(header.request_id, e.status(), e.what());
  } catch (const InputError& e) {
    return ErrorReply(header.request_id, ReplyStatus::kRenderFailed, e.what());
  } catch (const FrameDropped& e) {
    return ErrorReply(header.request_id, ReplyStatus::kRenderFailed, e.what());
  }
}

void HilServer::Queue(Client& c, const RenderReply& reply, bool close_after) {
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_.requests;  // every reply answers one request (or one broken message)
    if (reply.status == ReplyStatus::kOk) {
      ++stats_.ok;
    } else {
      ++stats_.errors;
    }
  }
  if (reply.status != ReplyStatus::kOk) {
    spdlog::warn("hil serve: request {}: {}: {}",
                 reply.request_id,
                 ReplyStatusName(reply.status),
                 reply.error);
  }
  try {
    c.out = EncodeReply(reply);
  } catch (const std::exception& e) {  // e.g. an image that cannot be encoded
    c.out = EncodeReply(ErrorReply(reply.request_id, ReplyStatus::kInternalError, e.what()));
  }
  c.out_done = 0;
  c.out_since_s = SteadyNowS();
  c.close_after_write = close_after;
  WriteTo(c);  // most replies fit the socket buffer at once
}

void HilServer::WriteTo(Client& c) {
  while (c.Writing()) {
    const ssize_t sent = ::send(c.fd.get(),
                                c.out.data() + c.out_done,
                                c.out.size() - c.out_done,
                                MSG_NOSIGNAL | MSG_DONTWAIT);
    if (sent < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;
      std::lock_guard lock(stats_mutex_);
      ++stats_.write_failures;
      spdlog::warn("hil serve: reply not delivered ({}); closing that client",
                   std::strerror(errno));
      c.closed = true;
      return;
    }
    c.out_done += static_cast<std::size_t>(sent);
  }
  c.out.clear();
  c.out.shrink_to_fit();
  c.out_done = 0;
  if (c.close_after_write) c.closed = true;
}

// ---- CORTO protocol -------------------------------------------------------------------------

CortoServer::CortoServer(const CortoServerOptions& options, RequestHandler handler)
    : options_(options), handler_(std::move(handler)) {
  CheckLocal(options_.udp, options_.allow_remote, "CORTO UDP address");
  CheckLocal(options_.tcp, options_.allow_remote, "CORTO TCP address");
  udp_ = BindUdp(options_.udp);
  listen_ = ListenTcp(options_.tcp, 4);
  udp_port_ = LocalPort(udp_);
  tcp_port_ = LocalPort(listen_);
}

void CortoServer::Send(const std::vector<std::uint8_t>& bytes) {
  if (!client_.valid()) {
    // A pose before the image connection: give the client a moment to connect.
    if (WaitReadable(listen_.get(), options_.wait_for_client_s)) {
      client_ = Fd(::accept4(listen_.get(), nullptr, nullptr, SOCK_CLOEXEC));
    }
    if (!client_.valid()) {
      ++stats_.write_failures;
      spdlog::warn("hil serve (CORTO): no TCP client connected; image dropped");
      return;
    }
  }
  if (WriteAll(client_.get(), bytes.data(), bytes.size(), 30.0) != IoStatus::kOk) {
    ++stats_.write_failures;
    spdlog::warn("hil serve (CORTO): TCP client gone mid-reply; waiting for the next");
    client_.Reset();
  }
}

void CortoServer::Serve(const std::atomic<bool>& stop) {
  spdlog::info("hil serve (CORTO): poses on UDP {}:{}, images on TCP {}:{}",
               options_.udp.host,
               udp_port_,
               options_.tcp.host,
               tcp_port_);
  std::vector<std::uint8_t> packet(65536);
  std::uint32_t request_id = 0;
  while (!stop &&
         !(options_.stop_after_requests > 0 && stats_.requests >= options_.stop_after_requests)) {
    pollfd fds[3] = {
        {udp_.get(), POLLIN, 0}, {listen_.get(), POLLIN, 0}, {client_.get(), POLLIN, 0}};
    const int n = ::poll(fds, client_.valid() ? 3 : 2, 100);
    if (n <= 0) continue;
    if (fds[1].revents & POLLIN) {
      Fd accepted(::accept4(listen_.get(), nullptr, nullptr, SOCK_CLOEXEC));
      if (accepted.valid() && client_.valid()) {
        // The image stream has one reader; switching silently would send a GNC loop's images
        // to somebody else.
        ++stats_.clients_refused;
        spdlog::warn(
            "hil serve (CORTO): a second TCP client connected while one receives the "
            "images; closing the new connection");
      } else if (accepted.valid()) {
        client_ = std::move(accepted);
        ++stats_.clients;
      }
    }
    if (client_.valid() && (fds[2].revents & (POLLIN | POLLHUP | POLLERR))) {
      // The image channel carries nothing from the client: readable means it closed.
      std::uint8_t byte;
      if (::recv(client_.get(), &byte, 1, MSG_DONTWAIT) <= 0) client_.Reset();
    }
    if (!(fds[0].revents & POLLIN)) continue;
    const ssize_t size = ::recv(udp_.get(), packet.data(), packet.size(), 0);
    if (size < 0) continue;
    ++stats_.requests;
    try {
      RenderRequest request;
      request.request_id = ++request_id;
      request.sample = DecodeCortoPosePacket(
          std::span<const std::uint8_t>(packet.data(), static_cast<std::size_t>(size)),
          options_.unit_m);
      request.options.bit_depth = options_.bit_depth;
      request.options.labels = false;
      request.options.timings = false;
      const RenderReply reply = handler_(request);
      if (reply.status != ReplyStatus::kOk) throw InputError(reply.error);
      ++stats_.ok;
      Send(EncodeCortoImageReply(EncodePng(reply.image)));
    } catch (const std::exception& e) {
      ++stats_.errors;
      spdlog::warn(
          "hil serve (CORTO): packet {}: {}; replying with length 0", request_id, e.what());
      Send(EncodeCortoImageReply({}));
    }
  }
}

// ---- bench handler --------------------------------------------------------------------------

nlohmann::json BenchDescription(const Bench& bench, const CameraModel& render_camera) {
  const ReplyCamera camera = bench.path->OutputCamera();
  nlohmann::json description = {{"bench", bench.Describe()},
                                {"camera", camera.ToJson()},
                                {"render_camera", CameraIntrinsicsToJson(render_camera)},
                                {"bodies", bench.render->num_bodies()},
                                {"width", camera.size.width},
                                {"height", camera.size.height}};
  const auto intrinsic = [&](double value) {
    return camera.model ? nlohmann::json(value) : nlohmann::json();
  };
  const CameraModel& m = camera.model ? *camera.model : render_camera;
  description["fx_px"] = intrinsic(m.fx());
  description["fy_px"] = intrinsic(m.fy());
  description["cx_px"] = intrinsic(m.cx());
  description["cy_px"] = intrinsic(m.cy());
  return description;
}

RequestHandler MakeBenchHandler(Bench& bench, RunMonitor* monitor) {
  auto frame_id = std::make_shared<std::uint32_t>(0);
  auto last_camera_s = std::make_shared<double>(-1e300);
  std::shared_ptr<RunTiming> timing;
  if (monitor) {
    timing = std::make_shared<RunTiming>();
    timing->Start();
    monitor->AttachTiming(std::shared_ptr<const RunTiming>(timing));
  }
  return [&bench, frame_id, last_camera_s, monitor, timing](const RenderRequest& request) {
    if (monitor && !monitor->control().WaitWhilePaused()) {
      throw std::runtime_error("the server is stopping (stopped from the console)");
    }
    const double start_s = SteadyNowS();
    const RenderedImage rendered = bench.render->Render(
        request.sample, *frame_id, request.options.bit_depth, request.options.labels);
    FrameCounters counters;
    AcquiredImage acquired;
    try {
      acquired = bench.path->Acquire(rendered, (*frame_id)++, request.options.bit_depth, counters);
    } catch (const FrameDropped& dropped) {
      if (monitor) {
        FrameReport report;
        report.index = rendered.index;
        report.frame_id = *frame_id - 1;
        report.dropped = true;
        report.drop_reason = dropped.what();
        monitor->PublishFrame(report);
        std::lock_guard lock(timing->mutex());
        ++timing->counters().dropped;
      }
      throw;
    }
    if (bench.postproc) bench.postproc->Apply(rendered, acquired);
    RenderReply reply;
    reply.request_id = request.request_id;
    reply.image = acquired.image;
    reply.encoding = request.options.encoding;
    if (request.options.labels) reply.labels = rendered.l1;
    if (request.options.timings) {
      nlohmann::json timings = acquired.timings_s;
      timings["render"] = rendered.render_s;
      timings["server_total"] = SteadyNowS() - start_s;
      reply.timings = timings;
    }
    const ReplyCamera camera = bench.path->OutputCamera();
    reply.extra = {{"frame_id", acquired.frame_id},
                   {"marker_region_px", camera.ToJson()["marker_region_px"]},
                   {"attempts", acquired.attempts},
                   {"transform", acquired.transform},
                   {"postproc", acquired.postproc},
                   {"mismatched", counters.mismatched},
                   {"unreadable", counters.unreadable}};
    if (monitor) {
      timing->Record("render", rendered.render_s);
      for (const auto& [stage, seconds] : acquired.timings_s) timing->Record(stage, seconds);
      timing->Record("end_to_end", SteadyNowS() - start_s);
      {
        std::lock_guard lock(timing->mutex());
        FrameCounters& total = timing->counters();
        ++total.frames;
        total.mismatched += counters.mismatched;
        total.unreadable += counters.unreadable;
        total.camera_faults += counters.camera_faults;
        total.reconnects += counters.reconnects;
      }
      PublishAcquired(*monitor, *bench.path, rendered, acquired, *last_camera_s);
    }
    return reply;
  };
}

}  // namespace celestim
