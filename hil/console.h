// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The operator console (docs/console.md): an HTTP server inside the celestim process that shows
// a RunMonitor (hil/run_monitor.h) to browsers and takes pause / resume / stop. Built on
// cpp-httplib (Debian libcpp-httplib-dev): a thread pool of fixed size serves the page, the
// images, a JSON snapshot and a live feed of Server-Sent Events.
//
//   GET  /                         the page (console.html, .js, .css, embedded in the binary)
//   GET  /api/state                the monitor's snapshot (JSON)
//   GET  /events                   the same snapshot as an SSE stream, at most state_rate_hz
//   GET  /image/NAME.png           NAME: rendered, shown, grabbed, difference, residuals
//   POST /api/control              {"action": "pause" | "resume" | "stop"}, with the header
//                                  X-Celestim-Token: the token printed at start; else 403
//
// Bounded: at most max_feeds live feeds (more get 503); each feed sends the latest snapshot, never
// a queue of them, so a slow client only sees fewer updates; images are encoded once per version,
// on a server thread, never on the run's threads. Requests larger than max_request_bytes get 413,
// malformed ones 400 (httplib), unknown paths 404.
// Listening on a non-loopback address needs allow_remote; control still needs the token.

#include <memory>
#include <string>

#include "hil/net.h"
#include "hil/run_monitor.h"

namespace celestim {

struct ConsoleOptions {
  Endpoint listen{"127.0.0.1", 0};
  bool allow_remote = false;
  std::string token;          // empty: 128 random bits, in hex
  std::size_t max_feeds = 8;  // live feeds at once
  int image_max_px = 384;     // images are shrunk to fit this square
  double state_rate_hz = 4;   // feed updates per second, at most
  std::size_t max_request_bytes = 4096;
  double io_timeout_s = 5;  // a client that does not read or write for this long is closed
  // A console of a run in another process (`celestim console`): control requests get 409.
  bool read_only = false;
};

class ConsoleServer {
 public:
  // Binds now and serves on threads of its own until destroyed. Throws InputError for a
  // non-loopback address without allow_remote or a port that cannot be bound.
  ConsoleServer(const ConsoleOptions& options, RunMonitor& monitor);
  ~ConsoleServer();
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  int port() const;
  const std::string& token() const;
  // http://HOST:PORT/ — and with the control token in the fragment (never sent to the server in
  // a request line, so it stays out of logs and caches).
  std::string Url() const;
  std::string ControlUrl() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "HOST:PORT" of --console; the flag's name in errors.
ConsoleOptions ParseConsoleListen(const std::string& text, bool allow_remote);

}  // namespace celestim
