// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/gobject_release.h"

#include <condition_variable>
#include <mutex>

namespace celestim {
namespace {

// A toggle reference is told when it becomes the object's only reference.
struct ToggleWatch {
  std::mutex mutex;
  std::condition_variable changed;
  bool only_reference = false;
};

void OnToggle(gpointer data, GObject* /*object*/, gboolean is_last_ref) {
  auto* watch = static_cast<ToggleWatch*>(data);
  std::lock_guard<std::mutex> lock(watch->mutex);
  watch->only_reference = is_last_ref != FALSE;
  watch->changed.notify_all();
}

}  // namespace

void ReleaseLastReferenceHere(GObject* object, std::chrono::milliseconds wait) {
  ToggleWatch watch;
  g_object_add_toggle_ref(object, &OnToggle, &watch);
  g_object_unref(object);  // the caller's reference; the toggle reference keeps the object
  {
    std::unique_lock<std::mutex> lock(watch.mutex);
    watch.changed.wait_for(lock, wait, [&] { return watch.only_reference; });
  }
  g_object_remove_toggle_ref(object, &OnToggle, &watch);
}

}  // namespace celestim
