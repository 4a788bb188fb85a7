// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The closed-loop servers on loopback with a handler whose answer is known (an image filled
// with the request id): well-formed requests, every kind of bad request (each answered, the
// server serving on), 1000 mutated frames, a client gone mid-reply, concurrent clients (silent,
// trickling and never-reading ones delay nobody), the client limit, the rate limit, and CORTO's
// UDP/TCP protocol.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <thread>

#include "core/errors.h"
#include "hil/client.h"
#include "hil/server.h"

namespace celestim {
namespace {

constexpr double kHugeImageMarker = 999.0;

// An image of the requested depth filled with the request id; 64 MB when the camera's x is
// kHugeImageMarker (to fill the socket buffers).
// A camera y > 0 makes the render take y milliseconds (at most 50).
RenderReply FakeHandler(const RenderRequest& request) {
  if (request.sample.camera.position_m.x() < 0) throw InputError("camera inside the body");
  const double render_ms = std::min(request.sample.camera.position_m.y(), 50.0);
  if (render_ms > 0) {
    std::this_thread::sleep_for(std::chrono::microseconds(std::lround(1e3 * render_ms)));
  }
  RenderReply reply;
  const bool huge = request.sample.camera.position_m.x() == kHugeImageMarker;
  const int type = request.options.bit_depth == 16 ? CV_16UC1 : CV_8UC1;
  reply.image = huge ? cv::Mat(4096, 8192, CV_16UC1, cv::Scalar(1))
                     : cv::Mat(48, 64, type, cv::Scalar(request.request_id % 250));
  reply.encoding = request.options.encoding;
  reply.labels = {{"camera_z_m", request.sample.camera.position_m.z()}};
  reply.timings = {{"render", 0.001}};
  return reply;
}

GeometrySample Sample(double x = 0, double render_ms = 0) {
  GeometrySample s;
  s.camera.position_m = {x, render_ms, 10};
  s.bodies.emplace_back();
  s.sun.direction = Eigen::Vector3d::UnitX();
  return s;
}

class ServerTest : public ::testing::Test {
 protected:
  void Start(ServerOptions options = {}) {
    options.read_timeout_s = 0.5;
    server_ = std::make_unique<HilServer>(options, FakeHandler, 1, nlohmann::json{{"fake", true}});
    thread_ = std::thread([this] { server_->Serve(stop_); });
  }
  void TearDown() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  Endpoint Address() const { return {"127.0.0.1", server_->port()}; }
  // A fresh client gets a correct reply: the server is still serving.
  void ExpectServing() {
    HilClient client(Address(), 10);
    const RenderReply reply = client.Render(Sample());
    EXPECT_EQ(reply.status, ReplyStatus::kOk) << reply.error;
  }

  std::atomic<bool> stop_{false};
  std::unique_ptr<HilServer> server_;
  std::thread thread_;
};

TEST_F(ServerTest, RendersRequestedDepthAndEncoding) {
  Start();
  HilClient client(Address(), 10);
  RequestOptions options;
  options.bit_depth = 16;
  const RenderReply raw = client.Render(Sample(), options);
  ASSERT_EQ(raw.status, ReplyStatus::kOk) << raw.error;
  EXPECT_EQ(raw.image.type(), CV_16UC1);
  EXPECT_EQ(raw.image.at<std::uint16_t>(5, 5), raw.request_id % 250);
  EXPECT_EQ(raw.labels["camera_z_m"], 10.0);
  EXPECT_TRUE(raw.timings.contains("render"));
  options.encoding = ImageEncoding::kPng;
  options.bit_depth = 8;
  const RenderReply png = client.Render(Sample(), options);
  ASSERT_EQ(png.status, ReplyStatus::kOk);
  EXPECT_EQ(png.image.type(), CV_8UC1);
  EXPECT_EQ(png.image.at<std::uint8_t>(0, 0), png.request_id % 250);
  const RenderReply ping = client.Ping();
  EXPECT_EQ(ping.status, ReplyStatus::kOk);
  EXPECT_EQ(ping.extra["server"]["fake"], true);
}

TEST_F(ServerTest, MalformedJsonIsAnsweredAndTheConnectionStays) {
  Start();
  HilClient client(Address(), 10);
  RequestHeader header;
  header.request_id = 77;
  header.json_bytes = 9;
  std::vector<std::uint8_t> bytes = EncodeRequestHeader(header);
  for (char c : std::string("{not json")) bytes.push_back(static_cast<std::uint8_t>(c));
  client.SendRaw(bytes);
  const RenderReply reply = client.ReadReply();
  EXPECT_EQ(reply.status, ReplyStatus::kMalformed);
  EXPECT_EQ(reply.request_id, 77u);
  EXPECT_FALSE(reply.error.empty());
  // Same connection, next request: served.
  EXPECT_EQ(client.Render(Sample()).status, ReplyStatus::kOk);
  // A valid request the bench cannot serve is a render_failed reply, not a dropped client.
  EXPECT_EQ(client.Render(Sample(-1)).status, ReplyStatus::kRenderFailed);
  EXPECT_EQ(client.Render(Sample()).status, ReplyStatus::kOk);
}

TEST_F(ServerTest, TruncatedRequestIsAnsweredThenClosed) {
  Start();
  {
    HilClient client(Address(), 10);
    RequestHeader header;
    header.json_bytes = 100;
    std::vector<std::uint8_t> bytes = EncodeRequestHeader(header);
    bytes.resize(bytes.size() + 10, '{');
    client.SendRaw(bytes);
    ::shutdown(client.fd(), SHUT_WR);  // the rest never comes
    const RenderReply reply = client.ReadReply();
    EXPECT_EQ(reply.status, ReplyStatus::kTruncated);
    EXPECT_NE(reply.error.find("10 of 100"), std::string::npos) << reply.error;
  }
  {
    // A header cut short: a stall past the read timeout.
    HilClient client(Address(), 10);
    const std::vector<std::uint8_t> bytes = EncodeRequestHeader({});
    client.SendRaw(std::span(bytes).first(7));
    const RenderReply reply = client.ReadReply();
    EXPECT_EQ(reply.status, ReplyStatus::kTruncated);
  }
  ExpectServing();
}

TEST_F(ServerTest, OversizedRequestIsRefusedWithoutReadingIt) {
  ServerOptions options;
  options.max_request_bytes = 1024;
  Start(options);
  {
    HilClient client(Address(), 10);
    RequestHeader header;
    header.json_bytes = 512u << 20;  // 512 MiB announced, nothing sent
    client.SendRaw(EncodeRequestHeader(header));
    const RenderReply reply = client.ReadReply();
    EXPECT_EQ(reply.status, ReplyStatus::kTooLarge);
    EXPECT_NE(reply.error.find("1024"), std::string::npos) << reply.error;
  }
  ExpectServing();
}

TEST_F(ServerTest, BadMagicAndVersionAreAnswered) {
  Start();
  {
    HilClient client(Address(), 10);
    std::vector<std::uint8_t> bytes = EncodeRequestHeader({});
    bytes[1] = 'X';
    client.SendRaw(bytes);
    EXPECT_EQ(client.ReadReply().status, ReplyStatus::kMalformed);
  }
  {
    HilClient client(Address(), 10);
    std::vector<std::uint8_t> bytes = EncodeRequestHeader({});
    bytes[4] = 2;
    client.SendRaw(bytes);
    EXPECT_EQ(client.ReadReply().status, ReplyStatus::kUnsupportedVersion);
  }
  {
    HilClient client(Address(), 10);
    RequestHeader header;
    header.type = 40;
    header.json_bytes = 2;
    std::vector<std::uint8_t> bytes = EncodeRequestHeader(header);
    bytes.push_back('{');
    bytes.push_back('}');
    client.SendRaw(bytes);
    EXPECT_EQ(client.ReadReply().status, ReplyStatus::kUnknownType);
    EXPECT_EQ(client.Render(Sample()).status, ReplyStatus::kOk);
  }
  ExpectServing();
}

TEST_F(ServerTest, ClientGoneMidReplyDoesNotStopTheServer) {
  Start();
  {
    HilClient client(Address(), 10);
    RenderRequest request;
    request.sample = Sample(kHugeImageMarker);
    client.SendRaw(EncodeRenderRequest(request));
    // Read a little of the 64 MB reply, then vanish.
    std::vector<std::uint8_t> some(4096);
    std::size_t done = 0;
    ReadExact(client.fd(), some.data(), some.size(), 10, &done);
    EXPECT_EQ(done, some.size());
  }
  ExpectServing();
  EXPECT_EQ(server_->stats().write_failures, 1u);
}

// Median seconds of `n` renders of `render_ms` each on `client`.
double MedianLatencyS(HilClient& client, int n, double render_ms) {
  std::vector<double> seconds;
  for (int i = 0; i < n; ++i) {
    const auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(client.Render(Sample(0, render_ms)).status, ReplyStatus::kOk);
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::nth_element(seconds.begin(), seconds.begin() + n / 2, seconds.end());
  return seconds[n / 2];
}

TEST_F(ServerTest, SilentTricklingAndNonReadingClientsDoNotDelayAnother) {
  ServerOptions options;
  options.idle_timeout_s = 30;
  Start(options);
  HilClient measured(Address(), 10);
  const double alone_s = MedianLatencyS(measured, 15, 10.0);
  // A client that connects and says nothing.
  HilClient silent(Address(), 10);
  // One that asks for 64 MB replies and never reads them.
  HilClient never_reads(Address(), 10);
  RenderRequest huge;
  huge.sample = Sample(kHugeImageMarker);
  for (int i = 0; i < 3; ++i) never_reads.SendRaw(EncodeRenderRequest(huge));
  // One that trickles a request a byte at a time, under the read timeout per byte but not per
  // message: it is dropped at the read timeout, and never holds the others up.
  HilClient trickling(Address(), 10);
  RenderRequest slow;
  slow.sample = Sample();
  const std::vector<std::uint8_t> slow_bytes = EncodeRenderRequest(slow);
  std::atomic<bool> trickle_done{false};
  std::thread trickle([&] {
    for (std::size_t i = 0; i < slow_bytes.size() && !trickle_done; ++i) {
      if (::send(trickling.fd(), &slow_bytes[i], 1, MSG_NOSIGNAL) != 1) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const double with_others_s = MedianLatencyS(measured, 15, 10.0);
  trickle_done = true;
  trickle.join();
  EXPECT_LT(with_others_s, 2.0 * alone_s) << "alone " << alone_s << " s";
  EXPECT_GE(server_->stats().clients, 4u);
  // The trickling client was answered "truncated" when its message stalled past 0.5 s.
  const RenderReply cut = trickling.ReadReply();
  EXPECT_EQ(cut.status, ReplyStatus::kTruncated);
  ExpectServing();
}

TEST_F(ServerTest, ClientsAreServedConcurrentlyInTurn) {
  Start();
  auto first = std::make_unique<HilClient>(Address(), 10);
  EXPECT_EQ(first->Render(Sample()).status, ReplyStatus::kOk);
  HilClient second(Address(), 10);
  RenderRequest request;
  request.request_id = 5;
  request.sample = Sample();
  second.SendRaw(EncodeRenderRequest(request));
  // Served while the first client is still connected.
  const RenderReply reply = second.ReadReply();
  EXPECT_EQ(reply.status, ReplyStatus::kOk);
  EXPECT_EQ(reply.request_id, 5u);
  EXPECT_EQ(first->Render(Sample()).status, ReplyStatus::kOk);
}

TEST_F(ServerTest, ConnectionsBeyondTheLimitAreRefusedAsBusy) {
  ServerOptions options;
  options.max_clients = 2;
  Start(options);
  HilClient a(Address(), 10), b(Address(), 10);
  EXPECT_EQ(a.Render(Sample()).status, ReplyStatus::kOk);
  EXPECT_EQ(b.Render(Sample()).status, ReplyStatus::kOk);
  HilClient c(Address(), 10);
  EXPECT_EQ(c.ReadReply().status, ReplyStatus::kBusy);
  EXPECT_EQ(server_->stats().clients_refused, 1u);
  EXPECT_EQ(a.Render(Sample()).status, ReplyStatus::kOk);
}

TEST_F(ServerTest, InvalidUtf8InARequestIsAnsweredNotFatal) {
  Start();
  HilClient client(Address(), 10);
  for (const std::string& json : {std::string("{\"camera\": \"\xff\xfe\"}"),
                                  std::string("{\"\xc3\x28\": 1}"),
                                  std::string("{\"camera\": 1, \"camera\": 2}"),
                                  std::string("{\"camera\": 1e400}")}) {
    RequestHeader header;
    header.json_bytes = static_cast<std::uint32_t>(json.size());
    std::vector<std::uint8_t> bytes = EncodeRequestHeader(header);
    bytes.insert(bytes.end(), json.begin(), json.end());
    client.SendRaw(bytes);
    const RenderReply reply = client.ReadReply();
    EXPECT_EQ(reply.status, ReplyStatus::kMalformed) << reply.error;
    EXPECT_EQ(client.Render(Sample()).status, ReplyStatus::kOk);
  }
}

// Resident set size of this process (which runs the server), from /proc/self/status.
double ResidentMiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1;
}

TEST_F(ServerTest, ThousandRandomMalformedFramesLeaveItServing) {
  ServerOptions options;
  options.max_requests_per_s = 1e6;  // the good client's 1000 requests are not rate limited
  options.burst_requests = 1e6;
  Start(options);
  HilClient good(Address(), 10);
  RenderRequest request;
  request.sample = Sample();
  const std::vector<std::uint8_t> valid = EncodeRenderRequest(request);
  std::mt19937_64 random(20261221);
  int alive = 0;
  double rss_after_100_mib = 0;
  for (int i = 0; i < 1000; ++i) {
    if (i == 100) rss_after_100_mib = ResidentMiB();
    std::vector<std::uint8_t> frame = valid;
    // Flip, insert or cut bytes anywhere (header included), sometimes many.
    const int edits = 1 + static_cast<int>(random() % 8);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = random() % frame.size();
      switch (random() % 4) {
        case 0:
          frame[at] = static_cast<std::uint8_t>(random());
          break;
        case 1:
          frame.insert(frame.begin() + at, static_cast<std::uint8_t>(random()));
          break;
        case 2:
          frame.erase(frame.begin() + at);
          break;
        default:
          frame[at] ^= 0x80;
          break;
      }
      if (frame.empty()) frame.push_back(0);
    }
    {
      HilClient bad(Address(), 10);
      bad.SendRaw(frame);
      ::shutdown(bad.fd(), SHUT_WR);  // the end of the frame, as a crashed client leaves it
      try {
        while (true) bad.ReadReply();  // every reply the frame earns, until the server closes
      } catch (const ProtocolError&) {
      }
    }
    alive += good.Render(Sample()).status == ReplyStatus::kOk;
  }
  EXPECT_EQ(alive, 1000);
  EXPECT_GE(server_->stats().errors, 500u);  // most mutations are caught, not rendered
  // Bounded memory: announcements of up to 4 GiB are refused before any allocation, so the
  // 900 frames after the first 100 leave the resident set where it was.
  const double rss_end_mib = ResidentMiB();
  std::printf("resident set: %.1f MiB after 100 malformed frames, %.1f MiB after 1000\n",
              rss_after_100_mib,
              rss_end_mib);
  ASSERT_GT(rss_after_100_mib, 0);
  EXPECT_LT(rss_end_mib - rss_after_100_mib, 16.0);
}

TEST_F(ServerTest, RateLimitAnswersThenRecovers) {
  ServerOptions options;
  options.max_requests_per_s = 4;
  options.burst_requests = 2;
  Start(options);
  HilClient client(Address(), 10);
  int limited = 0, ok = 0;
  for (int i = 0; i < 6; ++i) {
    const ReplyStatus status = client.Render(Sample()).status;
    (status == ReplyStatus::kRateLimited ? limited : ok) += 1;
  }
  // Burst 2 then 4 per second: six back-to-back requests cannot all pass.
  EXPECT_GE(limited, 1);
  EXPECT_GE(ok, 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  EXPECT_EQ(client.Render(Sample()).status, ReplyStatus::kOk);
}

TEST(ServerOptionsTest, RemoteAddressNeedsConsent) {
  ServerOptions options;
  options.listen = {"0.0.0.0", 0};
  EXPECT_THROW(HilServer(options, FakeHandler, 1, {}), InputError);
  EXPECT_TRUE(ParseEndpoint("127.0.0.5:80", "x").IsLoopback());
  EXPECT_FALSE(ParseEndpoint("10.0.0.1:80", "x").IsLoopback());
  EXPECT_THROW(ParseEndpoint("localhost:99999", "--listen"), InputError);
  EXPECT_THROW(ParseEndpoint("example.org:80", "--listen"), InputError);
}

// ---- CORTO ----------------------------------------------------------------------------------

void SendUdp(int port, const std::vector<std::uint8_t>& bytes) {
  Fd fd(::socket(AF_INET, SOCK_DGRAM, 0));
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  ASSERT_EQ(
      ::sendto(
          fd.get(), bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof(to)),
      static_cast<ssize_t>(bytes.size()));
}

std::vector<std::uint8_t> ReadCortoReply(int fd) {
  std::uint8_t length_bytes[8];
  std::size_t done = 0;
  EXPECT_EQ(ReadExact(fd, length_bytes, 8, 10, &done), IoStatus::kOk);
  std::uint64_t length = 0;
  for (int i = 7; i >= 0; --i) length = (length << 8) | length_bytes[i];
  std::vector<std::uint8_t> png(length);
  EXPECT_EQ(ReadExact(fd, png.data(), png.size(), 10, &done), IoStatus::kOk);
  return png;
}

TEST(CortoServerTest, UdpPoseInLengthAndPngOut) {
  CortoServerOptions options;
  options.udp.port = 0;
  options.tcp.port = 0;
  options.unit_m = 1000;
  std::vector<double> seen_z;
  CortoServer server(options, [&](const RenderRequest& request) {
    seen_z.push_back(request.sample.camera.position_m.z());
    return FakeHandler(request);
  });
  std::atomic<bool> stop{false};
  std::thread thread([&] { server.Serve(stop); });
  Fd image_channel = ConnectTcp({"127.0.0.1", server.tcp_port()}, 5);
  GeometrySample sample = Sample();
  sample.camera.position_m.z() = 7000;  // 7 Blender units of 1 km
  SendUdp(server.udp_port(), EncodeCortoPosePacket(sample, 1000));
  const std::vector<std::uint8_t> png = ReadCortoReply(image_channel.get());
  const cv::Mat image = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.size(), cv::Size(64, 48));
  // A malformed packet (21 doubles) is answered with length 0; the next good one is served.
  SendUdp(server.udp_port(), std::vector<std::uint8_t>(21 * 8, 0));
  EXPECT_TRUE(ReadCortoReply(image_channel.get()).empty());
  SendUdp(server.udp_port(), EncodeCortoPosePacket(sample, 1000));
  EXPECT_FALSE(ReadCortoReply(image_channel.get()).empty());
  stop = true;
  thread.join();
  ASSERT_EQ(seen_z.size(), 2u);
  EXPECT_DOUBLE_EQ(seen_z[0], 7000.0);
  EXPECT_EQ(server.stats().errors, 1u);
}

TEST(CortoServerTest, ASecondImageClientIsRefusedNotSwitchedTo) {
  CortoServerOptions options;
  options.udp.port = 0;
  options.tcp.port = 0;
  CortoServer server(options, FakeHandler);
  std::atomic<bool> stop{false};
  std::thread thread([&] { server.Serve(stop); });
  Fd first = ConnectTcp({"127.0.0.1", server.tcp_port()}, 5);
  SendUdp(server.udp_port(), EncodeCortoPosePacket(Sample(), 1));
  EXPECT_FALSE(ReadCortoReply(first.get()).empty());
  Fd second = ConnectTcp({"127.0.0.1", server.tcp_port()}, 5);
  // The server closes the newcomer: it reads end of stream, and the first keeps the images.
  std::uint8_t byte = 0;
  std::size_t done = 0;
  EXPECT_EQ(ReadExact(second.get(), &byte, 1, 5, &done), IoStatus::kEof);
  SendUdp(server.udp_port(), EncodeCortoPosePacket(Sample(), 1));
  EXPECT_FALSE(ReadCortoReply(first.get()).empty());
  // Once the first has gone, a new connection receives the stream.
  first.Reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  Fd third = ConnectTcp({"127.0.0.1", server.tcp_port()}, 5);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  SendUdp(server.udp_port(), EncodeCortoPosePacket(Sample(), 1));
  EXPECT_FALSE(ReadCortoReply(third.get()).empty());
  stop = true;
  thread.join();
  EXPECT_EQ(server.stats().clients_refused, 1u);
}

}  // namespace
}  // namespace celestim
