// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The kernels a user hands over, loaded as SPICE's FURNSH does: SPK files (binary or transfer
// format) into the ephemeris, text kernels into the pool, meta-kernels by their KERNELS_TO_LOAD
// (with PATH_SYMBOLS / PATH_VALUES; relative names resolve against the meta-kernel's folder).
// CK files give the orientation of CK frames (through the spacecraft clock of the SCLK kernel);
// binary PCK files give body-frame orientations; other DAF kinds are listed with a note.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <map>
#include <set>

#include "spice/ck.h"
#include "spice/ephemeris.h"
#include "spice/sclk.h"
#include "spice/text_kernel.h"
#include "spice/time.h"

namespace celestim::spice {

class KernelSet {
 public:
  // Loads one kernel or meta-kernel. Throws InputError naming the file.
  void Load(const std::string& path);

  const KernelPool& pool() const { return pool_; }
  const Ephemeris& ephemeris() const { return ephemeris_; }
  // The leap seconds of the loaded LSK. Throws InputError when none was loaded.
  const LeapSeconds& leap_seconds() const;
  const std::vector<std::string>& loaded() const { return loaded_; }
  // The loaded files' names, for messages.
  std::string LoadedText() const;
  // What was recognised but not read (one line each).
  const std::vector<std::string>& notes() const { return notes_; }

  // The rotation J2000 → `frame` (v_frame = R · v_J2000) at `et`, chained through each frame's
  // relative frame down to J2000: inertial (J2000, ECLIPJ2000), PCK body frames (binary PCK
  // type 2, else the text PCK's pole and prime meridian with nutation and precession terms), CK
  // frames, TK frames (ANGLES, MATRIX, QUATERNION) and parameterized Euler dynamic frames (see
  // docs/spice.md). Throws InputError naming the frame, the time and what is missing.
  Eigen::Matrix3d FrameFromJ2000(int frame, double et) const;
  Eigen::Matrix3d CkFrameFromJ2000(int frame, double et) const { return FrameFromJ2000(frame, et); }
  // The rotation `from` → `to` (v_to = R · v_from) at `et`. When `from` is on `to`'s chain of
  // relative frames (an instrument mounted on its spacecraft) only the links between them are
  // evaluated, so the kernels need not give the frames below `from`.
  Eigen::Matrix3d FrameFromFrame(int to, int from, double et) const;
  // `target` seen from `observer` (NAIF ids), corrected by `correction`, in frame `frame` at
  // `et`: r' = R r, v' = R v + Ṙ r with R = FrameFromJ2000(frame) and Ṙ from R at et ± 1 s.
  // The one-way light time goes to `light_time_s` when given. Throws InputError.
  StateVector StateInFrame(int target,
                           int observer,
                           int frame,
                           double et,
                           Aberration correction,
                           double* light_time_s = nullptr) const;
  // CK frame `frame` taken as constant where its CK does not cover the time: a structural
  // alignment whose CK was sliced to other dates. Its segment must not turn (checked).
  void HoldFrameConstant(int frame) { constant_frames_.insert(frame); }
  // A frame's NAIF id from an integer or a name (FRAME_<NAME> of the text kernels, J2000,
  // ECLIPJ2000, IAU_<body> of the planets, the Moon and the Sun). Throws InputError naming
  // `source`.
  int FrameId(const std::string& name_or_id, const std::string& source) const;
  // The spacecraft clock of NAIF clock id `clock_id` (from the loaded SCLK kernel).
  const SpacecraftClock& Clock(int clock_id) const;

  // A NAIF id from an integer or a name (the built-in names of the planets, their barycentres,
  // major moons, the Sun and the SSB, then NAIF_BODY_NAME / NAIF_BODY_CODE of the text kernels).
  // Throws InputError naming `source`.
  int BodyId(const std::string& name_or_id, const std::string& source) const;
  std::string BodyName(int id) const;
  // ET from "ET 488002614.62" / a number of TDB seconds, or a UTC time (needs the LSK).
  double EtFromText(const std::string& text, const std::string& source) const;

 private:
  void LoadMetaKernel(const std::string& path, const KernelPool& meta, int depth);
  void LoadOne(const std::string& path, int depth);
  Eigen::Matrix3d CkRotation(int frame, double et, int& reference) const;
  // `frame` from `stop_at` (or J2000 when the chain does not pass it); *reached says which.
  Eigen::Matrix3d FrameChain(int frame, double et, int stop_at, int* reached = nullptr) const;
  Eigen::Matrix3d TkRotation(int frame, int& relative) const;
  Eigen::Matrix3d EulerRotation(int frame, double et, int& relative) const;
  Eigen::Matrix3d PckRotation(int frame, int body, double et, int& relative) const;
  // A keyword of frame `id`, looked up by the id and then by the frame's name.
  const PoolValues* FrameKeyword(const std::string& prefix,
                                 int id,
                                 const std::string& suffix) const;

  KernelPool pool_;
  Ephemeris ephemeris_;
  std::vector<CkSegment> ck_segments_;
  std::set<int> constant_frames_;
  std::vector<SpkSegment>
      pck_segments_;  // binary PCK type 2: target = body frame, centre = reference
  mutable std::map<int, SpacecraftClock> clocks_;
  mutable std::optional<LeapSeconds> leap_seconds_;
  std::vector<std::string> loaded_;
  std::vector<std::string> notes_;
};

// The kernel files of `directory` (binary or transfer SPK, CK, PCK; text LSK, SCLK, FK, IK, PCK:
// .bsp .xsp .bc .xc .bpc .xpc .tls .tsc .tf .ti .tpc, in any case), in the order a meta-kernel
// lists them: the generic planetary PCKs (pck0…) first, then the rest by name, since later
// kernels take priority.
std::vector<std::string> KernelFilesIn(const std::string& directory);

}  // namespace celestim::spice
