// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/server.h"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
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
          {"requests", requests},
          {"ok", ok},
          {"errors", errors},
          {"write_failures", write_failures}};
}

// ---- celestim protocol ----------------------------------------------------------------------

HilServer::HilServer(const ServerOptions& options,
                     RequestHandler handler,
                     std::size_t num_bodies,
                     nlohmann::json description)
    : options_(options),
      handler_(std::move(handler)),
      num_bodies_(num_bodies),
      description_(std::move(description)) {
  CheckLocal(options_.listen, options_.allow_remote, "listen address");
  listen_ = ListenTcp(options_.listen, options_.backlog);
  port_ = LocalPort(listen_);
}

bool HilServer::Done() const {
  return options_.stop_after_requests > 0 && stats_.requests >= options_.stop_after_requests;
}

void HilServer::Serve(const std::atomic<bool>& stop) {
  spdlog::info("hil serve: listening on {}:{} (protocol v{})",
               options_.listen.host,
               port_,
               kHilProtocolVersion);
  while (!stop && !Done()) {
    if (!WaitReadable(listen_.get(), 0.1)) continue;
    Fd client(::accept4(listen_.get(), nullptr, nullptr, SOCK_CLOEXEC));
    if (!client.valid()) continue;
    const int one = 1;
    ::setsockopt(client.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    ++stats_.clients;
    ServeClient(std::move(client), stop);
  }
}

bool HilServer::Reply(int fd, const RenderReply& reply) {
  if (reply.status == ReplyStatus::kOk) {
    ++stats_.ok;
  } else {
    ++stats_.errors;
    spdlog::warn("hil serve: request {}: {}: {}",
                 reply.request_id,
                 ReplyStatusName(reply.status),
                 reply.error);
  }
  const std::vector<std::uint8_t> bytes = EncodeReply(reply);
  const IoStatus status = WriteAll(fd, bytes.data(), bytes.size(), options_.write_timeout_s);
  if (status != IoStatus::kOk) {
    ++stats_.write_failures;
    spdlog::warn("hil serve: reply to request {} not delivered ({}); closing that client",
                 reply.request_id,
                 IoStatusName(status));
    return false;
  }
  return true;
}

void HilServer::ServeClient(Fd client, const std::atomic<bool>& stop) {
  TokenBucket bucket(options_.max_requests_per_s, options_.burst_requests);
  double idle_since_s = SteadyNowS();
  while (!stop && !Done()) {
    if (!WaitReadable(client.get(), 0.1)) {
      if (SteadyNowS() - idle_since_s > options_.idle_timeout_s) {
        spdlog::info("hil serve: client idle for {} s; serving the next", options_.idle_timeout_s);
        return;
      }
      continue;
    }
    std::vector<std::uint8_t> header_bytes(kRequestHeaderBytes);
    std::size_t done = 0;
    const IoStatus status = ReadExact(
        client.get(), header_bytes.data(), header_bytes.size(), options_.read_timeout_s, &done);
    if (status != IoStatus::kOk) {
      if (done > 0) {
        ++stats_.requests;
        Reply(client.get(),
              ErrorReply(0,
                         ReplyStatus::kTruncated,
                         "request header cut short after " + std::to_string(done) +
                             " of 16 bytes (" + IoStatusName(status) + ")"));
      }
      return;  // EOF between messages: the client is done
    }
    ++stats_.requests;
    RequestHeader header;
    try {
      header = DecodeRequestHeader(header_bytes);
    } catch (const ProtocolError& e) {
      Reply(client.get(), ErrorReply(0, e.status(), e.what()));
      return;
    }
    if (header.json_bytes > options_.max_request_bytes) {
      Reply(client.get(),
            ErrorReply(header.request_id,
                       ReplyStatus::kTooLarge,
                       "request of " + std::to_string(header.json_bytes) +
                           " bytes is above the limit of " +
                           std::to_string(options_.max_request_bytes)));
      return;
    }
    std::string body(header.json_bytes, '\0');
    const IoStatus body_status =
        ReadExact(client.get(), body.data(), body.size(), options_.read_timeout_s, &done);
    if (body_status != IoStatus::kOk) {
      Reply(client.get(),
            ErrorReply(header.request_id,
                       ReplyStatus::kTruncated,
                       "request body cut short after " + std::to_string(done) + " of " +
                           std::to_string(header.json_bytes) + " bytes (" +
                           IoStatusName(body_status) + ")"));
      return;
    }
    idle_since_s = SteadyNowS();
    RenderReply reply;
    if (!bucket.Take()) {
      reply = ErrorReply(
          header.request_id,
          ReplyStatus::kRateLimited,
          "more than " + std::to_string(options_.max_requests_per_s) + " requests per second");
    } else if (header.type == static_cast<std::uint16_t>(RequestType::kPing)) {
      reply.request_id = header.request_id;
      reply.extra = {{"server", description_}, {"protocol_version", kHilProtocolVersion}};
    } else if (header.type != static_cast<std::uint16_t>(RequestType::kRender)) {
      reply = ErrorReply(header.request_id,
                         ReplyStatus::kUnknownType,
                         "request type " + std::to_string(header.type) + " is not known");
    } else {
      try {
        const RenderRequest request = ParseRenderRequest(body, header.request_id, num_bodies_);
        reply = handler_(request);
        reply.request_id = header.request_id;
      } catch (const ProtocolError& e) {
        reply = ErrorReply(header.request_id, e.status(), e.what());
      } catch (const InputError& e) {
        reply = ErrorReply(header.request_id, ReplyStatus::kRenderFailed, e.what());
      } catch (const FrameDropped& e) {
        reply = ErrorReply(header.request_id, ReplyStatus::kRenderFailed, e.what());
      } catch (const std::exception& e) {
        reply = ErrorReply(header.request_id, ReplyStatus::kInternalError, e.what());
      }
    }
    if (!Reply(client.get(), reply)) return;
  }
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
      if (accepted.valid()) {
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

RequestHandler MakeBenchHandler(Bench& bench) {
  auto frame_id = std::make_shared<std::uint32_t>(0);
  return [&bench, frame_id](const RenderRequest& request) {
    const double start_s = SteadyNowS();
    const RenderedImage rendered = bench.render->Render(
        request.sample, *frame_id, request.options.bit_depth, request.options.labels);
    FrameCounters counters;
    AcquiredImage acquired =
        bench.path->Acquire(rendered, (*frame_id)++, request.options.bit_depth, counters);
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
    reply.extra = {{"frame_id", acquired.frame_id},
                   {"attempts", acquired.attempts},
                   {"transform", acquired.transform},
                   {"postproc", acquired.postproc},
                   {"mismatched", counters.mismatched},
                   {"unreadable", counters.unreadable}};
    return reply;
  };
}

}  // namespace celestim
