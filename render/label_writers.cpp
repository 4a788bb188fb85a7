// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Label maps and the L1 record of one Render call, from the per-pixel records of the centre
// rays (render/render_scene.h). Which maps exist, their types and output keys come from the
// label catalogue (core/label_catalog.h).

#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "core/label_catalog.h"
#include "core/record_json.h"
#include "render/render_scene.h"

namespace celestim::render_detail {

const DetailFeature* FrameTracer::AmplifiedFeature(const PixelRecord& r) const {
  const auto b = static_cast<std::size_t>(r.body);
  if (!context_.amplified[b] || instances[r.instance].boulder >= 0) return nullptr;
  const Eigen::Vector3i& f = context_.amplified[b]->mesh->faces[r.face];
  const float w0 = 1.0f - r.bu - r.bv;
  const int corner = w0 >= r.bu && w0 >= r.bv ? f[0] : (r.bu >= r.bv ? f[1] : f[2]);
  return &(*context_.amplified_features[b])[static_cast<std::size_t>(corner)];
}

SurfaceHit FrameTracer::HitFromRecord(const PixelRecord& r, const Eigen::Vector3d& dir) const {
  SurfaceHit hit;
  hit.body = static_cast<unsigned>(r.body);
  hit.instance = r.instance;
  hit.face = r.face;
  hit.bu = r.bu;
  hit.bv = r.bv;
  hit.t = r.t;
  hit.point = hit.t * dir;
  SetHitNormals(hit);
  return hit;
}

// One centre ray per pixel (and a shadow ray where `need_lit`), in parallel.
void FrameTracer::TraceLabelRays(bool need_lit,
                                 RayCounts& counts,
                                 std::vector<PixelRecord>& records) {
  const CameraModel& camera = scene->camera;
  std::atomic<std::size_t> primary{0}, shadow{0};
  if (cull_tiles) CacheTileCones(0.0);
  arena.execute([&] {
    ForEachTile([&](std::size_t tile_index, const tbb::blocked_range2d<int>& tile) {
      ResetRecords(tile, camera.width(), records);
      if (!TileMayHit(tile_index, 0.0)) {
        return;
      }
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      std::size_t local_primary = 0, local_shadow = 0;
      for (int row = tile.rows().begin(); row < tile.rows().end(); ++row) {
        for (int col = tile.cols().begin(); col < tile.cols().end(); ++col) {
          const Eigen::Vector3d dir = camera.Unproject({col + 0.5, row + 0.5});
          SurfaceHit hit;
          ++local_primary;
          if (!Intersect(Eigen::Vector3d::Zero(), dir, context, hit)) continue;
          PixelRecord& r = records[static_cast<std::size_t>(row) * camera.width() + col];
          r.body = static_cast<int>(hit.body);
          r.instance = hit.instance;
          r.face = hit.face;
          r.bu = static_cast<float>(hit.bu);
          r.bv = static_cast<float>(hit.bv);
          r.t = static_cast<float>(hit.t);
          if (need_lit && hit.normal.dot(placed[hit.body].sun_dir) > 0) {
            ++local_shadow;
            r.lit = !SunHidden(hit, placed[hit.body].sun_dir);
          }
        }
      }
      primary += local_primary;
      shadow += local_shadow;
    });
  });
  counts.primary += primary;
  counts.shadow += shadow;
}

// Sizes the per-pixel record buffer, kept from frame to frame: allocating 28 bytes a pixel
// anew would page-fault tens of megabytes per frame. Each tile resets its own part.
void FrameTracer::SizeRecords(std::size_t pixels) {
  if (record_buffer.size() != pixels) record_buffer.assign(pixels, PixelRecord{});
}

void FrameTracer::ResetRecords(const tbb::blocked_range2d<int>& tile,
                               int width,
                               std::vector<PixelRecord>& records) {
  for (int row = tile.rows().begin(); row < tile.rows().end(); ++row) {
    const auto first = records.begin() + static_cast<std::ptrdiff_t>(row) * width;
    std::fill(first + tile.cols().begin(), first + tile.cols().end(), PixelRecord{});
  }
}

namespace {

void Put3(cv::Mat& map, int row, int col, const Eigen::Vector3d& v) {
  map.at<cv::Vec3f>(row, col) =
      cv::Vec3f(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
}

float AcosF(double cosine) { return static_cast<float>(std::acos(std::clamp(cosine, -1.0, 1.0))); }

int RimCrater(const BodyEntry& body, const Eigen::Vector3d& p) {
  int id = 0;
  double smallest = std::numeric_limits<double>::infinity();
  body.crater_index.ForEachNear(p, 0.0, [&](int c, const Eigen::Vector3d&, double) {
    const Crater& crater = body.craters[static_cast<std::size_t>(c)];
    const Eigen::Vector3d q = p - crater.centre_m;
    const double along = q.dot(crater.normal);
    const double radius = 0.5 * crater.diameter_m;
    if (std::abs(along) > radius) return;
    const double x = std::sqrt(std::max(0.0, q.squaredNorm() - along * along)) / radius;
    if (std::abs(x - 1.0) <= kRimHalfWidth && crater.diameter_m < smallest) {
      smallest = crater.diameter_m;
      id = crater.id;
    }
  });
  return id;
}

// Nearest texel of an equirectangular class map.
int NearestLabel(const cv::Mat& map, const Eigen::Vector3d& p, bool longitude_from_zero) {
  double longitude = std::atan2(p.y(), p.x());
  if (longitude_from_zero) {
    if (longitude < 0) longitude += 2.0 * std::numbers::pi;
  } else {
    longitude += std::numbers::pi;
  }
  const double latitude = std::asin(std::clamp(p.z() / p.norm(), -1.0, 1.0));
  int col = static_cast<int>(std::floor(longitude / (2.0 * std::numbers::pi) * map.cols));
  int row = static_cast<int>(
      std::floor((0.5 * std::numbers::pi - latitude) / std::numbers::pi * map.rows));
  col = std::clamp(col, 0, map.cols - 1);
  row = std::clamp(row, 0, map.rows - 1);
  return map.at<int>(row, col);
}

// Pixels on a body where the sign of cos(incidence) differs from a 4-neighbour on the same
// body: the attached-shadow boundary (cast-shadow edges are not terminator).
void ComputeTerminator(const std::vector<PixelRecord>& records,
                       const cv::Mat& cos_incidence,
                       cv::Mat& terminator) {
  const int w = cos_incidence.cols, h = cos_incidence.rows;
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const PixelRecord& r = records[static_cast<std::size_t>(row) * w + col];
      if (r.body < 0) continue;
      const bool lit_side = cos_incidence.at<float>(row, col) > 0;
      for (const auto& [dr, dc] : {std::pair{0, 1}, {1, 0}, {0, -1}, {-1, 0}}) {
        const int nr = row + dr, nc = col + dc;
        if (nr < 0 || nc < 0 || nr >= h || nc >= w) continue;
        if (records[static_cast<std::size_t>(nr) * w + nc].body != r.body) continue;
        if ((cos_incidence.at<float>(nr, nc) > 0) != lit_side) {
          terminator.at<uint8_t>(row, col) = 255;
          break;
        }
      }
    }
  }
}

// What the centre ray of one pixel met, resolved once for every label map that reads it (as
// pbrt-v4's VisibleSurface): which body, boulder and face, and — when some label asked needs
// geometry (LabelSpec::needs_geometry) — the point, normals and Sun direction.
struct VisibleSurface {
  VisibleSurface(const PixelRecord& r, const BodyEntry& b, const TriangleMesh& mesh)
      : record(r), body(b), body_mesh(mesh) {}
  const PixelRecord& record;
  const BodyEntry& body;
  const TriangleMesh& body_mesh;  // the body's surface mesh (not a boulder's)
  int boulder = -1;               // −1: the body's surface
  bool has_geometry = false;
  Eigen::Vector3d dir;  // the pixel's centre ray, camera frame, unit
  SurfaceHit hit;       // point and normals in the camera frame
  Eigen::Vector3d point_in_body;
  const BodyInCamera* placed = nullptr;
  double mu0 = 0;  // cos(incidence) at the point
  // On an amplified surface: the rock or crater of the hit face's nearest corner.
  const DetailFeature* detail = nullptr;
};

// Writes one pixel of a label: maps[k] is the label's k-th catalogue map (for a per-body label,
// the map of the body seen), maps[outputs] its scratch map when it has one.
using PixelWriter = void (*)(const VisibleSurface& s, int row, int col, cv::Mat* const* maps);
// After every pixel: labels that need their neighbourhood (the terminator).
using FinishWriter = void (*)(const std::vector<PixelRecord>& records, cv::Mat* const* maps);

// The code of each label of the catalogue (core/label_catalog.h), by name.
struct LabelWriter {
  LabelWriter(const char* label, PixelWriter pixel, int scratch = -1, FinishWriter done = nullptr)
      : name(label), write(pixel), scratch_type(scratch), finish(done) {}
  const char* name;
  PixelWriter write;
  int scratch_type;  // ≥ 0: a per-frame map of this type, maps[outputs]
  FinishWriter finish;
};

const std::vector<LabelWriter>& LabelWriters() {
  static const std::vector<LabelWriter> writers = {
      {"mask_lit",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         if (s.record.lit) m[0]->at<uint8_t>(r, c) = 255;
       }},
      {"mask_silhouette",
       [](const VisibleSurface&, int r, int c, cv::Mat* const* m) {
         m[0]->at<uint8_t>(r, c) = 255;
       }},
      {"instance",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         m[0]->at<uint16_t>(r, c) = static_cast<uint16_t>(s.body.pass_index);
       }},
      {"depth_range",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         m[0]->at<float>(r, c) = s.record.t;
       }},
      {"depth_z",
       // z from the body-frame point, so that it does not inherit the float ray distance.
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         m[0]->at<float>(r, c) =
             static_cast<float>((s.placed->camera_from_body * s.point_in_body).z());
       }},
      {"normal_camera",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         Put3(*m[0], r, c, s.hit.normal);
       }},
      {"normal_body",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         Put3(*m[0], r, c, s.placed->camera_from_body.rotation.transpose() * s.hit.normal);
       }},
      {"slope",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         const Eigen::Vector3d n_body =
             s.placed->camera_from_body.rotation.transpose() * s.hit.geometric_normal;
         m[0]->at<float>(r, c) = AcosF(n_body.dot(s.point_in_body.normalized()));
       }},
      {"incidence",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         m[0]->at<float>(r, c) = AcosF(s.mu0);
       }},
      {"emission",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         m[0]->at<float>(r, c) = AcosF(-s.hit.normal.dot(s.dir));
       }},
      {"phase",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         m[0]->at<float>(r, c) = AcosF(-s.placed->sun_dir.dot(s.dir));
       }},
      {"longitude_latitude",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         const Eigen::Vector3d& p = s.point_in_body;
         m[0]->at<float>(r, c) = static_cast<float>(std::atan2(p.y(), p.x()));
         m[1]->at<float>(r, c) =
             static_cast<float>(std::asin(std::clamp(p.z() / p.norm(), -1.0, 1.0)));
       }},
      {"body_xyz",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         Put3(*m[0], r, c, s.point_in_body);
       }},
      {"class_texture",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         if (s.body.label_map.empty()) return;
         m[0]->at<uint16_t>(r, c) = static_cast<uint16_t>(
             NearestLabel(s.body.label_map, s.point_in_body, s.body.label_map_longitude_from_zero));
       }},
      {"class_group",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         if (s.body.group_classes.empty() || s.boulder >= 0) return;
         m[0]->at<uint16_t>(r, c) =
             static_cast<uint16_t>(s.body.group_classes[s.body_mesh.face_groups[s.record.face]]);
       }},
      {"terminator",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         m[1]->at<float>(r, c) = static_cast<float>(s.mu0);
       },
       CV_32FC1,
       [](const std::vector<PixelRecord>& records, cv::Mat* const* m) {
         ComputeTerminator(records, *m[1], *m[0]);
       }},
      {"boulder_instance",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         if (s.detail && s.detail->kind == DetailFeature::Kind::kBoulder) {
           m[0]->at<uint16_t>(r, c) = DetailLabelValue(s.detail->id);
         }
         if (s.boulder < 0) return;
         m[0]->at<uint16_t>(r, c) =
             static_cast<uint16_t>(s.body.boulders[static_cast<std::size_t>(s.boulder)].id);
       }},
      {"crater_rim",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         if (s.boulder >= 0) return;
         const int generated = s.body.craters.empty() ? 0 : RimCrater(s.body, s.point_in_body);
         if (generated != 0) {
           m[0]->at<uint16_t>(r, c) = static_cast<uint16_t>(generated);
         } else if (s.detail && s.detail->rim_id != 0) {
           m[0]->at<uint16_t>(r, c) = DetailLabelValue(s.detail->rim_id);
         }
       }},
      {"class_hierarchy",
       [](const VisibleSurface& s, int r, int c, cv::Mat* const* m) {
         if (s.boulder >= 0) {
           m[0]->at<uint8_t>(r, c) = static_cast<uint8_t>(
               s.body.boulders[static_cast<std::size_t>(s.boulder)].boulder_class);
         } else if (s.detail && s.detail->kind == DetailFeature::Kind::kBoulder) {
           m[0]->at<uint8_t>(r, c) = static_cast<uint8_t>(
               s.detail->prominent ? BoulderClass::kProminent : BoulderClass::kSmall);
         } else {
           m[0]->at<uint8_t>(r, c) = 1;
         }
       }},
  };
  return writers;
}

const LabelWriter& WriterFor(const std::string& name) {
  for (const LabelWriter& writer : LabelWriters()) {
    if (writer.name == name) return writer;
  }
  throw std::logic_error("label '" + name + "' is in the catalogue but has no writer");
}

// One wanted label this frame: its writer and maps (per body for per-body labels).
struct ActiveLabel {
  const LabelSpec* spec = nullptr;
  const LabelWriter* writer = nullptr;
  std::vector<std::vector<cv::Mat*>> maps;  // [body or 0][output, then scratch]
  std::unique_ptr<cv::Mat> scratch;         // on the heap: `maps` points to it across moves
};

}  // namespace

void FrameTracer::ComputeLabelMaps(const std::set<std::string>& wanted,
                                   const std::vector<PixelRecord>& records,
                                   RenderedFrame& frame) {
  const CameraModel& camera = scene->camera;
  const int w = camera.width(), h = camera.height();
  std::vector<ActiveLabel> active;
  bool need_geometry = false;
  for (const LabelSpec& spec : LabelCatalog()) {
    if (!wanted.count(spec.name)) continue;
    ActiveLabel label;
    label.spec = &spec;
    label.writer = &WriterFor(spec.name);
    if (label.writer->scratch_type >= 0) {
      label.scratch = std::make_unique<cv::Mat>(cv::Mat::zeros(h, w, label.writer->scratch_type));
    }
    const std::size_t sets = spec.per_body ? bodies.size() : 1;
    for (std::size_t b = 0; b < sets; ++b) {
      std::vector<cv::Mat*> maps;
      for (const LabelMapSpec& map : spec.maps) {
        const std::string key = spec.per_body ? map.key + "/" + bodies[b].name : map.key;
        maps.push_back(&(frame.labels[key] = cv::Mat::zeros(h, w, map.cv_type)));
      }
      if (label.scratch) maps.push_back(label.scratch.get());
      label.maps.push_back(std::move(maps));
    }
    need_geometry |= spec.needs_geometry;
    active.push_back(std::move(label));
  }
  if (active.empty()) return;  // only the L1 record was asked for
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
      for (int row = rows.begin(); row < rows.end(); ++row) {
        for (int col = 0; col < w; ++col) {
          const PixelRecord& r = records[static_cast<std::size_t>(row) * w + col];
          if (r.body < 0) continue;
          const BodyEntry& body = bodies[static_cast<std::size_t>(r.body)];
          VisibleSurface s{r, body, *SurfaceOf(static_cast<std::size_t>(r.body)).mesh};
          s.boulder = instances[r.instance].boulder;
          s.detail = AmplifiedFeature(r);
          if (need_geometry) {
            s.has_geometry = true;
            s.dir = camera.Unproject({col + 0.5, row + 0.5});
            s.hit = HitFromRecord(r, s.dir);
            s.placed = &placed[s.hit.body];
            s.point_in_body = PointInBody(s.hit);
            s.mu0 = s.hit.normal.dot(s.placed->sun_dir);
          } else {
            s.placed = &placed[static_cast<std::size_t>(r.body)];
          }
          for (const ActiveLabel& label : active) {
            const std::size_t set = label.spec->per_body ? static_cast<std::size_t>(r.body) : 0;
            label.writer->write(s, row, col, label.maps[set].data());
          }
        }
      }
    });
  });
  for (const ActiveLabel& label : active) {
    if (label.writer->finish) label.writer->finish(records, label.maps[0].data());
  }
}

nlohmann::json FrameTracer::Angle(double rad) {
  return {{"rad", rad}, {"deg", rad * 180.0 / std::numbers::pi}};
}

nlohmann::json FrameTracer::CameraJson(const Pose& camera_pose) const {
  nlohmann::json camera = PoseToJson(camera_pose);
  camera["intrinsics"] = CameraIntrinsicsToJson(scene->camera);
  return camera;
}

// Per-body L1 record; `records` gives the bounding boxes and pixel counts.
nlohmann::json FrameTracer::BodyL1(std::size_t b,
                                   const Pose& body_pose,
                                   const std::vector<PixelRecord>& records) {
  const BodyInCamera& p = placed[b];
  const CameraModel& camera = scene->camera;
  const Eigen::Vector3d t = p.camera_from_body.translation;
  const double range_m = t.norm();
  const Eigen::Vector3d to_camera = -t / range_m;
  nlohmann::json body = {
      {"name", bodies[b].name},
      {"pass_index", bodies[b].pass_index},
      {"position_m", Vector3ToJson(body_pose.position_m)},
      {"orientation", QuaternionToJson(body_pose.orientation)},
      {"position_in_camera_m", Vector3ToJson(t)},
      {"orientation_camera_from_body",
       QuaternionToJson(Eigen::Quaterniond(p.camera_from_body.rotation))},
      {"camera_position_in_body_m", Vector3ToJson(p.camera_from_body.Inverse().translation)},
      {"range_m", range_m},
      {"sun_direction_camera", Vector3ToJson(p.sun_dir)},
      {"sun_direction_body", Vector3ToJson(p.camera_from_body.rotation.transpose() * p.sun_dir)},
      {"solar_irradiance_W_m2", p.irradiance_W_m2},
      {"phase_angle", Angle(std::acos(std::clamp(p.sun_dir.dot(to_camera), -1.0, 1.0)))},
      {"resolved", p.resolved}};
  // Centre of figure: the projection of the centre of mass (the body frame's origin).
  const auto cof = camera.Project(t);
  if (cof) {
    const bool in_image =
        cof->x() >= 0 && cof->y() >= 0 && cof->x() <= camera.width() && cof->y() <= camera.height();
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    SurfaceHit first;
    bool occluded = false;
    if (Intersect(Eigen::Vector3d::Zero(), t / range_m, context, first)) {
      occluded = first.body != b && first.t < range_m;
    }
    body["centre_of_figure_px"] = {cof->x(), cof->y()};
    body["centre_of_figure_visible"] = in_image && !occluded;
    body["centre_of_figure_in_image"] = in_image;
  } else {
    body["centre_of_figure_px"] = nullptr;
    body["centre_of_figure_visible"] = false;
    body["centre_of_figure_in_image"] = false;
  }
  // Bounding boxes [x, y, width, height] of the body's pixels, without and with shadows.
  int min_c[2] = {INT32_MAX, INT32_MAX}, min_r[2] = {INT32_MAX, INT32_MAX};
  int max_c[2] = {-1, -1}, max_r[2] = {-1, -1};
  std::size_t count[2] = {0, 0};
  for (int row = 0; row < camera.height(); ++row) {
    for (int col = 0; col < camera.width(); ++col) {
      const PixelRecord& r = records[static_cast<std::size_t>(row) * camera.width() + col];
      if (r.body != static_cast<int>(b)) continue;
      for (int k = 0; k < (r.lit ? 2 : 1); ++k) {
        min_c[k] = std::min(min_c[k], col);
        max_c[k] = std::max(max_c[k], col);
        min_r[k] = std::min(min_r[k], row);
        max_r[k] = std::max(max_r[k], row);
        ++count[k];
      }
    }
  }
  const char* names[2] = {"silhouette", "lit"};
  for (int k = 0; k < 2; ++k) {
    body[std::string("bbox_") + names[k] + "_px"] =
        count[k]
            ? nlohmann::json{min_c[k], min_r[k], max_c[k] - min_c[k] + 1, max_r[k] - min_r[k] + 1}
            : nlohmann::json(nullptr);
    body[std::string("pixels_") + names[k]] = count[k];
  }
  return body;
}

nlohmann::json FrameTracer::ComputeL1(const GeometrySample& sample,
                                      const cv::Mat& radiance,
                                      const std::vector<PixelRecord>& records) {
  nlohmann::json l1 = {{"camera", CameraJson(sample.camera)}};
  nlohmann::json body_list = nlohmann::json::array();
  for (std::size_t b = 0; b < bodies.size(); ++b)
    body_list.push_back(BodyL1(b, sample.bodies[b], records));
  l1["bodies"] = body_list;
  // The surface point on the boresight (the ray through the principal point).
  const Eigen::Vector3d boresight =
      scene->camera.Unproject({scene->camera.cx(), scene->camera.cy()});
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  SurfaceHit hit;
  if (Intersect(Eigen::Vector3d::Zero(), boresight, context, hit)) {
    const Eigen::Vector3d& s = placed[hit.body].sun_dir;
    l1["boresight"] = {
        {"body", bodies[hit.body].name},
        {"range_m", hit.t},
        {"solar_incidence", Angle(std::acos(std::clamp(hit.normal.dot(s), -1.0, 1.0)))},
        {"emission", Angle(std::acos(std::clamp(-hit.normal.dot(boresight), -1.0, 1.0)))},
        {"phase", Angle(std::acos(std::clamp(-s.dot(boresight), -1.0, 1.0)))}};
  } else {
    l1["boresight"] = nullptr;
  }
  // Centre of brightness: the radiance-weighted centroid of the image.
  double sum = 0, sum_u = 0, sum_v = 0;
  for (int row = 0; row < radiance.rows; ++row) {
    const float* line = radiance.ptr<float>(row);
    for (int col = 0; col < radiance.cols; ++col) {
      sum += line[col];
      sum_u += line[col] * (col + 0.5);
      sum_v += line[col] * (row + 0.5);
    }
  }
  l1["centre_of_brightness_px"] =
      sum > 0 ? nlohmann::json{sum_u / sum, sum_v / sum} : nlohmann::json(nullptr);
  return l1;
}

}  // namespace celestim::render_detail
