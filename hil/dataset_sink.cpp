// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/dataset_sink.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/record_json.h"
#include "core/sample_layout.h"

namespace celestim {
namespace fs = std::filesystem;
namespace {

// Each sample folder's own manifest line, published with the sample.
constexpr const char* kSampleRecord = "sample.json";

// Plain writes inside the private staging folder: atomicity comes from the folder's rename.
void WriteBytes(const fs::path& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw InputError("cannot write " + path.string());
}
void WriteText(const fs::path& path, const std::string& text) {
  WriteBytes(path, std::vector<unsigned char>(text.begin(), text.end()));
}

std::vector<unsigned char> Png(const cv::Mat& image, int compression) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, compression})) {
    throw InputError("cannot encode a PNG");
  }
  return bytes;
}

}  // namespace

std::string ScenesFingerprint(const GeometryDesc& scenes) {
  GeometryDesc copy = scenes;
  copy.source_file.clear();
  return Fingerprint(GeometryToJson(copy).dump());
}

DatasetSink::DatasetSink(std::string output_dir,
                         const std::string& scenes_fingerprint,
                         std::size_t num_samples,
                         int png_compression)
    : output_dir_(std::move(output_dir)), png_compression_(png_compression) {
  const fs::path dir(output_dir_);
  std::error_code error;
  fs::create_directories(dir / "samples", error);
  if (error)
    throw InputError("cannot create " + (dir / "samples").string() + ": " + error.message());
  // Leftovers of a killed run: never published, so never part of the dataset.
  fs::remove_all(dir / ".partial", error);
  fs::create_directories(dir / ".partial", error);
  const fs::path run_file = dir / "run.json";
  const nlohmann::json run = {{"scenes", scenes_fingerprint}, {"samples", num_samples}};
  if (fs::exists(run_file)) {
    const nlohmann::json existing = ParseJsonFile(run_file.string());
    if (existing.value("scenes", "") != scenes_fingerprint ||
        existing.value("samples", std::size_t{0}) != num_samples) {
      throw InputError(run_file.string() + ": this dataset was made from other scenes (" +
                       existing.value("scenes", "?") + ", " +
                       std::to_string(existing.value("samples", std::size_t{0})) +
                       " samples); use another output folder");
    }
  } else {
    WriteTextAtomically(run_file.string(), run.dump(2) + "\n");
  }
}

std::string DatasetSink::SampleDir(std::size_t index) const {
  return (fs::path(output_dir_) / "samples" / SampleName(index)).string();
}

bool DatasetSink::Has(std::size_t index) const { return fs::is_directory(SampleDir(index)); }

double DatasetSink::Write(const RenderedImage& rendered, const AcquiredImage& acquired) {
  const double start_s = SteadyNowS();
  const std::string name = SampleName(rendered.index);
  const fs::path staging =
      fs::path(output_dir_) / ".partial" / (name + "." + std::to_string(::getpid()));
  fs::remove_all(staging);
  fs::create_directories(staging);
  // The sample's files as they will be once published, for its manifest line.
  const fs::path published = SampleDir(rendered.index);
  SampleFiles files;
  WriteBytes(staging / "image.png", Png(acquired.image, png_compression_));
  files.image_png = (published / "image.png").string();
  if (!rendered.l1.is_null()) {
    nlohmann::json l1 = rendered.l1;
    l1["sample"] = rendered.index;
    WriteText(staging / "l1.json", l1.dump(2) + "\n");
    files.l1_json = (published / "l1.json").string();
  }
  if (!rendered.label_maps.empty()) {
    for (const auto& [key, map] : rendered.label_maps) {
      std::string file = key;
      for (char& c : file) {
        if (c == '/') c = '.';
      }
      fs::create_directories(staging / "labels");
      const fs::path path = staging / "labels" / file;
      const std::string extension =
          map.depth() == CV_8U || map.depth() == CV_16U ? ".png" : ".tiff";
      if (extension == ".png") {
        WriteBytes(path.string() + extension, Png(map, png_compression_));
      } else {
        WriteFloatTiff(path.string() + extension, map);
      }
      files.labels[key] = (published / "labels" / (file + extension)).string();
    }
  }
  nlohmann::json transform = acquired.transform;
  transform["sample"] = rendered.index;
  transform["frame_id"] = acquired.frame_id;
  transform["attempts"] = acquired.attempts;
  transform["camera"] = PoseToJson(rendered.sample.camera);
  nlohmann::json bodies = nlohmann::json::array();
  for (const Pose& b : rendered.sample.bodies) bodies.push_back(PoseToJson(b));
  transform["bodies"] = bodies;
  nlohmann::json timings = acquired.timings_s;
  timings["render"] = rendered.render_s;
  transform["timings_s"] = timings;
  if (!acquired.record.is_null()) transform["bench"] = acquired.record;
  if (!acquired.postproc.is_null()) {
    transform["postproc"] = acquired.postproc["transform"];
    if (!acquired.postproc["labels_s2"].is_null()) {
      WriteText(staging / "labels_s2.json", acquired.postproc["labels_s2"].dump(2) + "\n");
    }
  }
  WriteText(staging / "transform.json", transform.dump(2) + "\n");
  nlohmann::json line = ManifestLine(rendered.index, files, output_dir_);
  line["transform"] = (fs::path("samples") / name / "transform.json").generic_string();
  WriteText(staging / kSampleRecord, line.dump() + "\n");
  // Publish: one rename makes the whole sample appear at once.
  const fs::path& target = published;
  std::error_code error;
  fs::rename(staging, target, error);
  if (error) {
    fs::remove_all(staging);
    throw InputError("cannot publish " + target.string() + ": " + error.message());
  }
  return SteadyNowS() - start_s;
}

void DatasetSink::WriteManifest() const {
  std::vector<nlohmann::json> lines;
  for (const auto& entry : fs::directory_iterator(fs::path(output_dir_) / "samples")) {
    const fs::path record = entry.path() / kSampleRecord;
    if (entry.is_directory() && fs::exists(record)) {
      lines.push_back(ParseJsonFile(record.string()));
    }
  }
  std::sort(lines.begin(), lines.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a["sample"].get<std::size_t>() < b["sample"].get<std::size_t>();
  });
  celestim::WriteManifest(output_dir_, lines);
}

}  // namespace celestim
