// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// Is a GigE Vision camera still there? One GVCP READREG of the bootstrap Version register
// (address 0) from a socket of our own, answered by any GigE Vision device to anyone (reads need
// no control privilege). Used by the Aravis backend to tell "no frame yet" from "camera gone"
// within a grab timeout: Aravis' own heartbeat declares control lost only after about 6 s.
#include <string>

namespace celestim {

enum class GvcpProbeResult {
  kAlive,     // an acknowledge came back
  kRefused,   // ICMP port unreachable: nothing listens on the GVCP port (process gone)
  kNoAnswer,  // nothing within the timeout
};

// `ipv4` is a dotted address; unicast to its UDP port 3956 only.
GvcpProbeResult ProbeGvcp(const std::string& ipv4, double timeout_s);

}  // namespace celestim
