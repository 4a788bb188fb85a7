// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The closed-loop servers on loopback with a handler whose answer is known (an image filled
// with the request id): well-formed requests, every kind of bad request (each answered, the
// server serving on), a client gone mid-reply, the one-client-at-a-time queue, the rate limit,
// and CORTO's UDP/TCP protocol.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <gtest/gtest.h>

#include <atomic>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "core/errors.h"
#include "hil/client.h"
#include "hil/server.h"

namespace celestim {
namespace {

constexpr double kHugeImageMarker = 999.0;

// An image of the requested depth filled with the request id; 64 MB when the camera's x is
// kHugeImageMarker (to fill the socket buffers).
RenderReply FakeHandler(const RenderRequest& request) {
  if (request.sample.camera.position_m.x() < 0) throw InputError("camera inside the body");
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

GeometrySample Sample(double x = 0) {
  GeometrySample s;
  s.camera.position_m = {x, 0, 10};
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

TEST_F(ServerTest, OneClientAtATimeOthersQueue) {
  Start();
  auto first = std::make_unique<HilClient>(Address(), 10);
  EXPECT_EQ(first->Render(Sample()).status, ReplyStatus::kOk);
  HilClient second(Address(), 10);
  RenderRequest request;
  request.request_id = 5;
  request.sample = Sample();
  second.SendRaw(EncodeRenderRequest(request));
  // Not served while the first client is connected…
  EXPECT_FALSE(WaitReadable(second.fd(), 0.5));
  EXPECT_EQ(first->Render(Sample()).status, ReplyStatus::kOk);
  first.reset();
  // …and served in turn once it leaves.
  const RenderReply reply = second.ReadReply();
  EXPECT_EQ(reply.status, ReplyStatus::kOk);
  EXPECT_EQ(reply.request_id, 5u);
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

}  // namespace
}  // namespace celestim
