// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

#include <glib-object.h>  // IWYU pragma: export

#include <chrono>

namespace celestim {

// Drops the caller's reference to `object` and finalises it on the calling thread once every
// other reference is gone, waiting at most `wait`; after that the last holder finalises it.
//
// Why: a GLib signal emission holds a reference to its instance. When one of Aravis' threads
// (the heartbeat thread emitting "control-lost") is mid-emission as we drop our last reference,
// that thread finalises the device, whose finalizer joins that very thread: GLib aborts with
// "Resource deadlock avoided". Finalising here also keeps the device's leave-control write
// before a new connection takes control of the same camera.
void ReleaseLastReferenceHere(GObject* object, std::chrono::milliseconds wait);

}  // namespace celestim
