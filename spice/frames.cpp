// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Frames of the loaded kernels (KernelSet::FrameFromJ2000): NAIF's frames required reading.
// Rotations here are frame rotations: v_frame = R · v_relative.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "core/errors.h"
#include "spice/kernel_set.h"

namespace celestim::spice {
namespace {

constexpr double kDegree = M_PI / 180.0;

// SPICE's ROTATE: the frame rotation by `angle` about axis 1, 2 or 3.
Eigen::Matrix3d Rotate(int axis, double angle);

// A rotation about the axis numbered `axis` (1, 2 or 3) of a kernel's AXES list.
Eigen::Matrix3d RotateAbout(double axis, double angle, const std::string& what) {
  if (axis != 1 && axis != 2 && axis != 3) {
    throw InputError(what + ": axis " + std::to_string(axis) + " is not 1, 2 or 3");
  }
  return Rotate(static_cast<int>(axis), angle);
}

Eigen::Matrix3d Rotate(int axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix3d m;
  switch (axis) {
    case 1:
      m << 1, 0, 0, 0, c, s, 0, -s, c;
      break;
    case 2:
      m << c, 0, -s, 0, 1, 0, s, 0, c;
      break;
    default:
      m << c, s, 0, -s, c, 0, 0, 0, 1;
      break;
  }
  return m;
}

struct BuiltInFrame {
  const char* name;
  int id;
  int body;  // PCK body frames: the body whose pole and meridian define it; 0 otherwise
};
// SPICE's built-in frames that navigation scenes name most (frames required reading).
constexpr BuiltInFrame kBuiltIn[] = {
    {"J2000", 1, 0},
    {"ECLIPJ2000", 17, 0},
    {"IAU_SUN", 10010, 10},
    {"IAU_MERCURY", 10011, 199},
    {"IAU_VENUS", 10012, 299},
    {"IAU_EARTH", 10013, 399},
    {"IAU_MARS", 10014, 499},
    {"IAU_JUPITER", 10015, 599},
    {"IAU_SATURN", 10016, 699},
    {"IAU_URANUS", 10017, 799},
    {"IAU_NEPTUNE", 10018, 899},
    {"IAU_PLUTO", 10019, 999},
    {"IAU_MOON", 10020, 301},
    {"IAU_PHOBOS", 10021, 401},
    {"IAU_DEIMOS", 10022, 402},
};

std::string FrameText(int id) { return "frame " + std::to_string(id); }

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

const PoolValues* KernelSet::FrameKeyword(const std::string& prefix,
                                          int id,
                                          const std::string& suffix) const {
  if (const PoolValues* v = pool_.Find(prefix + std::to_string(id) + suffix)) return v;
  if (const auto name = pool_.String("FRAME_" + std::to_string(id) + "_NAME")) {
    return pool_.Find(prefix + *name + suffix);
  }
  return nullptr;
}

int KernelSet::FrameId(const std::string& name_or_id, const std::string& source) const {
  char* end = nullptr;
  const long id = std::strtol(name_or_id.c_str(), &end, 10);
  if (!name_or_id.empty() && *end == '\0') return IntegerValue(static_cast<double>(id), source);
  const std::string name = Upper(name_or_id);
  if (const auto v = pool_.Number("FRAME_" + name))
    return IntegerValue(*v, pool_.Find("FRAME_" + name)->source + ": FRAME_" + name);
  for (const BuiltInFrame& f : kBuiltIn) {
    if (name == f.name) return f.id;
  }
  throw InputError(source + ": no frame named '" + name_or_id +
                   "' (give its NAIF id, or load the frames kernel that defines FRAME_" + name +
                   ")");
}

Eigen::Matrix3d KernelSet::FrameFromJ2000(int frame, double et) const {
  return FrameChain(frame, et, 1);
}

StateVector KernelSet::StateInFrame(int target,
                                    int observer,
                                    int frame,
                                    double et,
                                    Aberration correction,
                                    double* light_time_s) const {
  StateVector s = ephemeris_.State(target, observer, et, correction, light_time_s);
  if (frame == 1) return s;  // J2000
  const Eigen::Matrix3d r = FrameFromJ2000(frame, et);
  const Eigen::Matrix3d rate =
      0.5 * (FrameFromJ2000(frame, et + 1) - FrameFromJ2000(frame, et - 1));
  s.velocity_km_s = r * s.velocity_km_s + rate * s.position_km;
  s.position_km = r * s.position_km;
  return s;
}

Eigen::Matrix3d KernelSet::FrameFromFrame(int to, int from, double et) const {
  // `from` on `to`'s chain (an instrument on its spacecraft): only the links between them, so
  // the kernels need not give the spacecraft's attitude. Else through J2000.
  int reached = 0;
  const Eigen::Matrix3d to_from_reached = FrameChain(to, et, from, &reached);
  if (reached == from) return to_from_reached;
  return to_from_reached * FrameFromJ2000(from, et).transpose();
}

Eigen::Matrix3d KernelSet::FrameChain(int frame, double et, int stop_at, int* reached) const {
  Eigen::Matrix3d frame_from_j2000 = Eigen::Matrix3d::Identity();
  int current = frame;
  for (int depth = 0; current != 1 && current != stop_at; ++depth) {
    if (depth > 32) throw InputError(FrameText(frame) + ": its relative frames form a loop");
    if (current == 17) {  // ECLIPJ2000: the mean obliquity of J2000, 84381.448″
      frame_from_j2000 = frame_from_j2000 * Rotate(1, 84381.448 / 3600.0 * kDegree);
      break;
    }
    int relative = 1;
    Eigen::Matrix3d step;
    const auto frame_class = pool_.Number("FRAME_" + std::to_string(current) + "_CLASS");
    const auto class_id = pool_.Number("FRAME_" + std::to_string(current) + "_CLASS_ID");
    int body = 0;
    for (const BuiltInFrame& f : kBuiltIn) {
      if (f.id == current) body = f.body;
    }
    if (frame_class && *frame_class == 2) {
      step = PckRotation(
          current,
          class_id
              ? IntegerValue(*class_id,
                             pool_.Find("FRAME_" + std::to_string(current) + "_CLASS_ID")->source +
                                 ": " + FrameText(current) + " CLASS_ID")
              : current,
          et,
          relative);
    } else if (frame_class && *frame_class == 3) {
      step = CkRotation(
          class_id
              ? IntegerValue(*class_id,
                             pool_.Find("FRAME_" + std::to_string(current) + "_CLASS_ID")->source +
                                 ": " + FrameText(current) + " CLASS_ID")
              : current,
          et,
          relative);
    } else if (frame_class && *frame_class == 4) {
      step = TkRotation(current, relative);
    } else if (frame_class && *frame_class == 5) {
      step = EulerRotation(current, et, relative);
    } else if (frame_class) {
      throw InputError(FrameText(current) + ": frame class " + std::to_string(*frame_class) +
                       " is not one of 2 (PCK), 3 (CK), 4 (TK), 5 (dynamic)");
    } else if (body != 0) {
      step = PckRotation(current, body, et, relative);
    } else {
      // No definition: a CK frame when the CK kernels name it (spacecraft frames often are).
      bool in_ck = false;
      for (const CkSegment& s : ck_segments_) in_ck = in_ck || s.frame == current;
      if (!in_ck) {
        throw InputError(FrameText(current) + " is not defined: load the frames kernel (FRAME_" +
                         std::to_string(current) + "_CLASS …) or the CK that gives it");
      }
      step = CkRotation(current, et, relative);
    }
    frame_from_j2000 = frame_from_j2000 * step;
    current = relative;
  }
  if (reached) *reached = current == 17 ? 1 : current;
  return frame_from_j2000;
}

Eigen::Matrix3d KernelSet::CkRotation(int frame, double et, int& reference) const {
  // The frame's clock: CK_<id>_SCLK, else the id divided by 1000 (SPICE's default).
  const auto clock_id = pool_.Number("CK_" + std::to_string(frame) + "_SCLK");
  const int clock = clock_id
                        ? IntegerValue(*clock_id,
                                       pool_.Find("CK_" + std::to_string(frame) + "_SCLK")->source +
                                           ": CK_" + std::to_string(frame) + "_SCLK")
                        : frame / 1000;
  const double ticks = Clock(clock).TicksFromEt(et);
  for (auto it = ck_segments_.rbegin(); it != ck_segments_.rend(); ++it) {
    if (it->frame != frame) continue;
    if (const auto rotation = it->Rotation(ticks)) {
      reference = it->reference;
      return *rotation;
    }
  }
  if (constant_frames_.count(frame)) {
    // Held constant by the user (an alignment CK sliced to other dates): a segment whose
    // rotation is the same at its start, middle and end.
    for (auto it = ck_segments_.rbegin(); it != ck_segments_.rend(); ++it) {
      if (it->frame != frame) continue;
      const auto a = it->Rotation(it->start_ticks);
      const auto b = it->Rotation(0.5 * (it->start_ticks + it->stop_ticks));
      const auto c = it->Rotation(it->stop_ticks);
      if (!a || !b || !c) continue;
      const double change =
          std::max(Eigen::AngleAxisd(Eigen::Matrix3d(*a * b->transpose())).angle(),
                   Eigen::AngleAxisd(Eigen::Matrix3d(*a * c->transpose())).angle());
      if (change > 1e-12)
        throw InputError(FrameText(frame) + " is held constant, but its CK segment in " + it->file +
                         " turns by " + std::to_string(change) + " rad over its interval");
      reference = it->reference;
      return *a;
    }
  }
  std::string coverage;
  for (const CkSegment& s : ck_segments_) {
    if (s.frame != frame) continue;
    char range[160];
    std::snprintf(range,
                  sizeof(range),
                  "%s[%.3f, %.3f] ticks (%s)",
                  coverage.empty() ? "" : ", ",
                  s.start_ticks,
                  s.stop_ticks,
                  s.file.substr(s.file.find_last_of('/') + 1).c_str());
    coverage += range;
  }
  char when[96];
  std::snprintf(when, sizeof(when), "ET %.6f (clock %d: %.3f ticks)", et, clock, ticks);
  throw InputError(
      "no CK segment gives frame " + std::to_string(frame) + " at " + when + ": " +
      (coverage.empty() ? "the loaded kernels have none for it" : "coverage " + coverage));
}

Eigen::Matrix3d KernelSet::TkRotation(int frame, int& relative) const {
  const auto need = [&](const std::string& suffix) -> const PoolValues& {
    const PoolValues* v = FrameKeyword("TKFRAME_", frame, suffix);
    if (v == nullptr) {
      throw InputError(FrameText(frame) + " is a TK frame but the kernels give no TKFRAME_" +
                       std::to_string(frame) + suffix);
    }
    return *v;
  };
  const PoolValues& relative_value = need("_RELATIVE");
  relative = !relative_value.strings.empty()
                 ? FrameId(relative_value.strings[0], FrameText(frame) + " RELATIVE")
                 : IntegerValue(relative_value.numbers.at(0),
                                relative_value.source + ": " + FrameText(frame) + " RELATIVE");
  const PoolValues& spec = need("_SPEC");
  const std::string kind = spec.strings.empty() ? "" : Upper(spec.strings[0]);
  if (kind == "MATRIX") {
    const std::vector<double>& m = need("_MATRIX").numbers;
    if (m.size() != 9) throw InputError(FrameText(frame) + ": TKFRAME MATRIX needs 9 values");
    // Column-major R(relative ← frame), read row-major: R(frame ← relative). Kernels write the
    // matrix to a few digits, so it is not quite a rotation; SPICE's TKFRAM sharpens it (SHARPR:
    // the first column normalised, the third the normalised cross product of the first two, the
    // second the third × the first), and so does this: on the columns of R(relative ← frame),
    // the rows of r. Without it MRO's chain of four matrices is 1e-8 off SPICE's.
    Eigen::Matrix3d r;
    r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
    const Eigen::Vector3d x = r.row(0).transpose();
    const Eigen::Vector3d y = r.row(1).transpose();
    if (!(x.norm() > 0.5 && y.norm() > 0.5 && x.cross(y).norm() > 0.5))
      throw InputError(FrameText(frame) + ": TKFRAME MATRIX is not a rotation");
    const Eigen::Vector3d c1 = x.normalized();
    const Eigen::Vector3d c3 = c1.cross(y).normalized();
    const Eigen::Vector3d c2 = c3.cross(c1);
    r.row(0) = c1.transpose();
    r.row(1) = c2.transpose();
    r.row(2) = c3.transpose();
    return r;
  }
  if (kind == "QUATERNION") {
    const std::vector<double>& q = need("_Q").numbers;
    if (q.size() != 4) throw InputError(FrameText(frame) + ": TKFRAME Q needs 4 values");
    return RotationFromSpiceQuaternion(q.data()).transpose();  // q2m(q) = R(relative ← frame)
  }
  if (kind != "ANGLES") {
    throw InputError(FrameText(frame) + ": TKFRAME SPEC '" +
                     (spec.strings.empty() ? "" : spec.strings[0]) +
                     "' is not ANGLES, MATRIX or QUATERNION");
  }
  const std::vector<double>& angles = need("_ANGLES").numbers;
  const std::vector<double>& axes = need("_AXES").numbers;
  const PoolValues* units = FrameKeyword("TKFRAME_", frame, "_UNITS");
  const std::string unit = units && !units->strings.empty() ? Upper(units->strings[0]) : "RADIANS";
  const double scale = unit == "DEGREES"      ? kDegree
                       : unit == "ARCSECONDS" ? kDegree / 3600.0
                       : unit == "ARCMINUTES" ? kDegree / 60.0
                       : unit == "RADIANS"    ? 1.0
                                              : -1.0;
  if (scale < 0) throw InputError(FrameText(frame) + ": TKFRAME UNITS '" + unit + "' is not known");
  if (angles.size() != 3 || axes.size() != 3)
    throw InputError(FrameText(frame) + ": TKFRAME ANGLES and AXES need 3 values");
  // R(relative ← frame) = [a1]ax1 · [a2]ax2 · [a3]ax3.
  const std::string what = FrameText(frame) + " TKFRAME AXES";
  const Eigen::Matrix3d relative_from_frame = RotateAbout(axes[0], angles[0] * scale, what) *
                                              RotateAbout(axes[1], angles[1] * scale, what) *
                                              RotateAbout(axes[2], angles[2] * scale, what);
  return relative_from_frame.transpose();
}

Eigen::Matrix3d KernelSet::EulerRotation(int frame, double et, int& relative) const {
  const std::string id = std::to_string(frame);
  const auto family = pool_.String("FRAME_" + id + "_FAMILY");
  if (!family || Upper(*family) != "EULER") {
    throw InputError(FrameText(frame) + ": dynamic frame family '" + family.value_or("") +
                     "' is not supported (parameterized EULER frames are)");
  }
  const auto relative_name = pool_.String("FRAME_" + id + "_RELATIVE");
  if (!relative_name) throw InputError(FrameText(frame) + ": no FRAME_" + id + "_RELATIVE");
  relative = FrameId(*relative_name, FrameText(frame) + " RELATIVE");
  const std::vector<double> axes = pool_.Numbers("FRAME_" + id + "_AXES");
  if (axes.size() != 3)
    throw InputError(FrameText(frame) + ": FRAME_" + id + "_AXES needs 3 values");
  const auto unit = pool_.String("FRAME_" + id + "_UNITS");
  const double scale = unit && Upper(*unit) == "DEGREES" ? kDegree : 1.0;
  const double epoch = pool_.Number("FRAME_" + id + "_EPOCH").value_or(0.0);
  const double t = et - epoch;
  double angle[3];
  for (int i = 0; i < 3; ++i) {
    const std::vector<double> c =
        pool_.Numbers("FRAME_" + id + "_ANGLE_" + std::to_string(i + 1) + "_COEFFS");
    if (c.empty())
      throw InputError(FrameText(frame) + ": no FRAME_" + id + "_ANGLE_" + std::to_string(i + 1) +
                       "_COEFFS");
    double value = 0;
    for (std::size_t k = c.size(); k-- > 0;) value = value * t + c[k];
    angle[i] = value * scale;
  }
  const std::string what = FrameText(frame) + " AXES";
  const Eigen::Matrix3d relative_from_frame = RotateAbout(axes[0], angle[0], what) *
                                              RotateAbout(axes[1], angle[1], what) *
                                              RotateAbout(axes[2], angle[2], what);
  return relative_from_frame.transpose();
}

Eigen::Matrix3d KernelSet::PckRotation(int frame, int body, double et, int& relative) const {
  // A binary PCK segment for the frame's class id first (loaded last wins).
  for (auto it = pck_segments_.rbegin(); it != pck_segments_.rend(); ++it) {
    if (it->target != body || et < it->start_et || et > it->stop_et) continue;
    const StateVector angles = it->Evaluate(et);  // φ1, φ2, φ3 (rad) and their rates
    relative = it->center;
    return Rotate(3, angles.position_km[2]) * Rotate(1, angles.position_km[1]) *
           Rotate(3, angles.position_km[0]);
  }
  // The text PCK: R = [W]₃ [90° − δ]₁ [90° + α]₃ relative to J2000 (or
  // BODY<id>_CONSTANTS_REF_FRAME).
  const std::string b = std::to_string(body);
  const std::vector<double> ra = pool_.Numbers("BODY" + b + "_POLE_RA");
  const std::vector<double> dec = pool_.Numbers("BODY" + b + "_POLE_DEC");
  const std::vector<double> pm = pool_.Numbers("BODY" + b + "_PM");
  if (ra.empty() || dec.empty() || pm.empty()) {
    throw InputError(FrameText(frame) + " (body " + b + "): no binary PCK segment covers ET " +
                     std::to_string(et) + " and the text PCK gives no BODY" + b +
                     "_POLE_RA / _POLE_DEC / _PM");
  }
  if (const auto ref = pool_.Number("BODY" + b + "_CONSTANTS_REF_FRAME"); ref && *ref != 1) {
    throw InputError("BODY" + b + "_CONSTANTS_REF_FRAME = " + std::to_string(*ref) +
                     ": only J2000 (1) PCK constants are supported");
  }
  relative = 1;
  const double d = et / 86400.0, T = d / 36525.0;
  const auto poly = [](const std::vector<double>& c, double x) {
    double v = 0;
    for (std::size_t k = c.size(); k-- > 0;) v = v * x + c[k];
    return v;
  };
  double alpha = poly(ra, T), delta = poly(dec, T), w = poly(pm, d);
  // Nutation and precession: angles of the body's barycentre (a planet's satellites: id / 100).
  const std::vector<double> nut_ra = pool_.Numbers("BODY" + b + "_NUT_PREC_RA");
  const std::vector<double> nut_dec = pool_.Numbers("BODY" + b + "_NUT_PREC_DEC");
  const std::vector<double> nut_pm = pool_.Numbers("BODY" + b + "_NUT_PREC_PM");
  if (!nut_ra.empty() || !nut_dec.empty() || !nut_pm.empty()) {
    const int barycentre = body < 1000 && body > 100 ? body / 100 : body;
    const std::vector<double> angles =
        pool_.Numbers("BODY" + std::to_string(barycentre) + "_NUT_PREC_ANGLES");
    const std::size_t n = angles.size() / 2;
    const auto theta = [&](std::size_t i) {
      return (angles[2 * i] + angles[2 * i + 1] * T) * kDegree;
    };
    for (std::size_t i = 0; i < std::min(n, nut_ra.size()); ++i)
      alpha += nut_ra[i] * std::sin(theta(i));
    for (std::size_t i = 0; i < std::min(n, nut_dec.size()); ++i)
      delta += nut_dec[i] * std::cos(theta(i));
    for (std::size_t i = 0; i < std::min(n, nut_pm.size()); ++i)
      w += nut_pm[i] * std::sin(theta(i));
  }
  return Rotate(3, w * kDegree) * Rotate(1, (90.0 - delta) * kDegree) *
         Rotate(3, (90.0 + alpha) * kDegree);
}

}  // namespace celestim::spice
