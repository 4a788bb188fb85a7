// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/gobject_release.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

namespace celestim {
namespace {

using std::chrono::milliseconds;

// Records on which thread the object was finalised.
struct Finalised {
  std::atomic<bool> done{false};
  std::thread::id on;
};

void OnFinalised(gpointer data, GObject* /*where_it_was*/) {
  auto* finalised = static_cast<Finalised*>(data);
  finalised->on = std::this_thread::get_id();
  finalised->done = true;
}

GObject* WatchedObject(Finalised& finalised) {
  GObject* object = G_OBJECT(g_object_new(G_TYPE_OBJECT, nullptr));
  g_object_weak_ref(object, &OnFinalised, &finalised);
  return object;
}

TEST(ReleaseLastReferenceHere, AnObjectNobodyElseHoldsIsFinalisedAtOnceOnThisThread) {
  Finalised finalised;
  GObject* object = WatchedObject(finalised);
  const auto start = std::chrono::steady_clock::now();
  ReleaseLastReferenceHere(object, milliseconds(5000));
  EXPECT_LT(std::chrono::steady_clock::now() - start, milliseconds(1000));
  ASSERT_TRUE(finalised.done);
  EXPECT_EQ(finalised.on, std::this_thread::get_id());
}

// The heartbeat-thread race: another thread holds a reference for a moment, as a signal emission
// does, while we let go. A plain g_object_unref would finalise the object on that thread.
TEST(ReleaseLastReferenceHere, WaitsForAShortLivedHolderAndFinalisesOnThisThread) {
  Finalised finalised;
  GObject* object = WatchedObject(finalised);
  std::promise<void> holding;
  std::thread holder([&] {
    g_object_ref(object);
    holding.set_value();
    std::this_thread::sleep_for(milliseconds(150));
    g_object_unref(object);
  });
  holding.get_future().wait();
  const auto start = std::chrono::steady_clock::now();
  ReleaseLastReferenceHere(object, milliseconds(5000));
  const auto waited = std::chrono::steady_clock::now() - start;
  holder.join();
  EXPECT_GE(waited, milliseconds(100));
  ASSERT_TRUE(finalised.done);
  EXPECT_EQ(finalised.on, std::this_thread::get_id());
}

TEST(ReleaseLastReferenceHere, AHolderPastTheWaitFinalisesItItself) {
  Finalised finalised;
  GObject* object = WatchedObject(finalised);
  g_object_ref(object);  // a holder that keeps it past the wait
  ReleaseLastReferenceHere(object, milliseconds(50));
  EXPECT_FALSE(finalised.done);
  std::thread holder([&] { g_object_unref(object); });
  const std::thread::id holder_id = holder.get_id();
  holder.join();
  ASSERT_TRUE(finalised.done);
  EXPECT_EQ(finalised.on, holder_id);
}

}  // namespace
}  // namespace celestim
