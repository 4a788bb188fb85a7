// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Frames trace their pixels' samples 16 pixels at a time (sample s of each in a packet of
// primary rays, then the body-surface shadow rays of the lit hits in a packet): the image, the
// labels, the L1 record and the ray counts are those of tracing every ray on its own, for a
// generated body with boulders and craters (one sample, a bounce, stratified samples with box and
// Gaussian filters, adaptive sampling's first pass), for two bodies where one shadows the other,
// for an extended Sun (whose shadow rays stay single), through a distorted lens whose size is not a
// multiple of the 4-px packets.

#include <gtest/gtest.h>

#include <memory>
#include <numbers>

#include "core/procedural_body.h"
#include "render/renderer.h"
#include "render/scene_builder.h"
#include "tests/support/generated_body.h"
#include "tests/support/same_frames.h"

namespace celestim {
namespace {

void ExpectSameFrames(Renderer& renderer, const SceneDesc& scene, const GeometrySample& sample) {
  renderer.SetPacketRays(false);
  const RenderedFrame single = renderer.Render(scene, sample);
  renderer.SetPacketRays(true);
  const RenderedFrame packets = renderer.Render(scene, sample);
  ASSERT_GT(single.stats.hit_pixels, 100u);
  testing::ExpectIdenticalFrames(single, packets);
  EXPECT_EQ(packets.stats.primary_rays, single.stats.primary_rays);
  EXPECT_EQ(packets.stats.shadow_rays, single.stats.shadow_rays);
  EXPECT_EQ(packets.stats.bounce_rays, single.stats.bounce_rays);
}

TEST(PacketRays, GeneratedBodyWithBouldersAndLabels) {
  const RenderJob job =
      testing::GeneratedBodyJob(203, {"mask_lit", "depth_range", "normals", "instances", "l1"});
  const std::unique_ptr<Renderer> renderer = BuildRenderer(job, 2);
  ExpectSameFrames(*renderer, job.scene, job.geometry.samples[0]);
  // A bounce per hit: its rays leave each packet's hits one by one.
  SceneDesc bounced = job.scene;
  bounced.render.bounces = 1;
  ExpectSameFrames(*renderer, bounced, job.geometry.samples[0]);
  // Stratified samples, box and Gaussian filters: sample s of 16 pixels per packet.
  SceneDesc stratified = job.scene;
  stratified.outputs.labels = {"mask_lit", "l1"};
  stratified.render.samples_per_pixel = 9;
  ExpectSameFrames(*renderer, stratified, job.geometry.samples[0]);
  stratified.render.samples_per_pixel = 4;
  stratified.render.gaussian_filter = true;
  stratified.render.filter_sigma_px = 0.8;
  ExpectSameFrames(*renderer, stratified, job.geometry.samples[0]);
  // Adaptive sampling: its first pass (every pixel's centre) in packets.
  SceneDesc adaptive = job.scene;
  adaptive.render.error_target = ErrorTargetDesc{};
  ExpectSameFrames(*renderer, adaptive, job.geometry.samples[0]);
}

TEST(PacketRays, TwoBodiesPointAndExtendedSunThroughADistortedLens) {
  Renderer renderer(2);
  BodyDesc big;
  big.name = "big";
  big.material = {"lambert", {{"albedo", 0.3}}};
  BodyDesc moon = big;
  moon.name = "moon";
  moon.pass_index = 2;
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(40, 100.0)), big);
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(12, 30.0)), moon);
  SceneDesc scene;
  scene.camera = CameraModel(157, 131, 300, 300, 80, 64, {-0.2, 0.03, 0, 0.001, -0.002});
  scene.outputs.labels = {"mask_lit", "instances"};
  GeometrySample sample;
  sample.bodies = {Pose{}, Pose{}};
  // The moon between the Sun and the big body: its shadow falls on it.
  sample.bodies[1].position_m = {60, 0, -150};
  sample.sun.direction = Eigen::Vector3d(0.35, 0.0, -1.0).normalized();
  sample.camera.position_m = {0, -200, -700};
  sample.camera.orientation =
      LookAt(sample.camera.position_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  ExpectSameFrames(renderer, scene, sample);
  scene.sun.extended_disk = true;
  sample.sun.direction.reset();
  sample.sun.position_m = Eigen::Vector3d(0.35, 0.0, -1.0).normalized() * 2e9;
  ExpectSameFrames(renderer, scene, sample);
  scene.render.samples_per_pixel = 4;
  ExpectSameFrames(renderer, scene, sample);
}

}  // namespace
}  // namespace celestim
