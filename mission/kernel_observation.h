// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A mission image's geometry from SPICE kernels (spice/), for labels that carry only the epoch
// and names: `celestim mission import IMAGE --kernels META.tm`.
//
// The epoch is the label's spacecraft clock count (through the SCLK kernel) or its UTC (through
// the LSK), plus the keyword map's offset and half the exposure when the map takes the
// exposure's centre. At that epoch, as ISIS's spiceinit and ALE compute it:
//   spacecraft   the spacecraft seen from the target with the instrument kernel's
//                INS<id>_LIGHTTIME_CORRECTION (default LT+S); with
//                INS<id>_SWAP_OBSERVER_TARGET = 'TRUE', the target seen from the spacecraft,
//                negated (the two differ by the stellar aberration, up to 2 v/c of the range)
//   body         the target's body-fixed frame (OBJECT_<id>_FRAME, else IAU_<name>) at the epoch
//                minus the light time (ISIS takes it at the epoch: they differ by the body's
//                rotation over the light time)
//   camera       the instrument's frame (the frame named as the instrument, else its
//                INS<id>_FOV_FRAME)
//   Sun          the Sun seen from the target, same correction
//   camera model INS<id>_FOCAL_LENGTH, TRANSX/TRANSY (else PIXEL_PITCH or PIXEL_SIZE),
//                CCD_CENTER, and RAD_DIST_COEFF or OPENCV_OD_* for the distortion, unless the
//                file already describes the camera.

#include <string>
#include <vector>

#include "mission/keyword_geometry.h"
#include "mission/mission_image.h"

namespace celestim {

struct KernelImportOptions {
  std::vector<std::string> kernels;  // kernels or meta-kernels, loaded in order
  // NAIF names or ids overriding the keyword map's (templates with {KEYWORD} allowed).
  std::string spacecraft, instrument, target;
  // CK frames taken as constant outside their CK's coverage (KernelSet::HoldFrameConstant).
  std::vector<std::string> constant_frames;
};

// Fills image->metadata.geometry (replacing what the label's keywords gave; the label's camera
// attitude, when it has one, is compared with the kernels' in the provenance) and, when absent,
// metadata.camera. `map` may be null when the options name spacecraft, instrument and target.
// Throws InputError naming the kernel, body, frame or keyword and the time asked.
void ApplyKernelGeometry(MissionImage* image,
                         const KeywordMap* map,
                         const KernelImportOptions& options);

// Where a mission image's geometry comes from besides the file itself.
struct GeometrySources {
  std::vector<std::string> keyword_map_files;  // user maps, tried before the built-in ones
  KernelImportOptions kernels;                 // no kernels: the file's own geometry only
};

// ReadMissionImage with the user's keyword maps, then the kernels' geometry when kernels are
// given. Throws InputError naming the map file, the kernel or the keyword.
MissionImage ReadMissionImageWithGeometry(const std::string& path, const GeometrySources& sources);

}  // namespace celestim
