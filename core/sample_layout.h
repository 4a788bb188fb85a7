// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The names of a dataset's samples and the manifest that lists their files: one layout shared by
// `celestim render`, `hil run`, `dataset generate` and `celestim postproc`.
//
// DATASET/manifest.jsonl holds one JSON object per sample, in sample order:
//   {"sample": N, "image_png": P, "radiance_tiff": P, "electrons_tiff": P, "l1": P,
//    "labels": {KEY: P, ...}}
// Every P is relative to DATASET, so a moved or copied dataset still reads; outputs a run did not
// write are absent keys. Writers may add keys of their own (readers ignore what they do not use).
// Label KEYs are RenderedFrame::labels names ("depth_range", "mask_lit/<body>").

#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace celestim {

// "000042": the zero-padded name of sample 42, for file and folder names.
std::string SampleName(std::size_t index);

// The folder of a label map under labels/: the key, with the body name of a per-body key
// ("mask_lit/<body>") made safe as a directory name.
std::string LabelFolder(const std::string& key);

// The files of one sample ("" for outputs not written).
struct SampleFiles {
  std::string image_png, radiance_tiff, electrons_tiff, l1_json;
  std::map<std::string, std::string> labels;  // label key → path
  std::vector<std::string> All() const;
};

// The manifest line of sample `index` with paths made relative to `dataset_dir`.
nlohmann::json ManifestLine(std::size_t index,
                            const SampleFiles& files,
                            const std::string& dataset_dir);
// Writes DATASET/manifest.jsonl atomically from the lines (one per sample).
void WriteManifest(const std::string& dataset_dir, const std::vector<nlohmann::json>& lines);

// One manifest line read back, with every path resolved to a file in the dataset.
struct ManifestSample {
  std::size_t sample = 0;
  SampleFiles files;
  // The sample's image: image_png, else radiance_tiff, else electrons_tiff.
  const std::string& Image() const;
};
// True when `dir` holds a manifest.jsonl.
bool HasManifest(const std::string& dir);
// Reads DATASET/manifest.jsonl (blank lines skipped). Relative paths are taken in DATASET; an
// absolute path (manifests of older versions) by its last components in DATASET when that file
// exists, so a moved dataset still reads. Throws InputError / ConfigError naming the file, the
// line and the field when the manifest is missing or a line is malformed or names no image.
std::vector<ManifestSample> ReadManifest(const std::string& dataset_dir);

// "fnv1a64:<16 hex digits>" of `text`: the identity of a dataset's inputs, recorded in the
// dataset so that a resumed run cannot mix two jobs.
std::string Fingerprint(const std::string& text);

// Removes the temporaries of atomic writes (core/image_io.h: "<file>.tmp-<pid>") under
// `dataset_dir` whose process is gone: what a killed run left. Returns how many were removed.
std::size_t RemoveStaleTemporaries(const std::string& dataset_dir);

}  // namespace celestim
