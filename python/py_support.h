// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// What every binding file of the Python module shares: images as numpy arrays, JSON as Python
// objects, paths or dicts as inputs, and celestim's errors as Python exceptions.
//
// Images leave C++ without a copy: the array's base is a capsule holding a cv::Mat header, so the
// pixels live as long as either side uses them. Arrays enter C++ as cv::Mat views of the numpy
// buffer (C-contiguous; others are made contiguous first); a result that would alias a caller's
// buffer is copied on the way out.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "core/render_job.h"

namespace celestim::python {

namespace py = pybind11;

// ---- errors ---------------------------------------------------------------------------------
// celestim.InputError (ValueError), celestim.ConfigError (InputError; .file .json_path .value),
// celestim.MissingFileError (InputError and FileNotFoundError). Registered once by the module.
void RegisterErrors(py::module_& m);

// ---- JSON -----------------------------------------------------------------------------------
// A Python object (dict, list, numbers, strings) as JSON, through Python's json module, so that
// the C++ readers check it exactly as they check a file. NaN and infinities are refused.
nlohmann::json ToJson(const py::handle& object);
py::object FromJson(const nlohmann::json& json);

// A path (str or os.PathLike) as a string; TypeError otherwise.
std::string PathOf(const py::handle& object);
bool IsMapping(const py::handle& object);
// A job input: a dict (JSON in memory, named `dict_name` in messages) or a path.
JobInput InputOf(const py::handle& object, const std::string& dict_name);
// The JSON of a dict, or of the file a path names (ParseJsonFile: the CLI's errors).
nlohmann::json JsonOfInput(const py::handle& object,
                           std::string* source,
                           const std::string& dict_name);

// One pose set given as the native Geometry JSON's sample object, read by the Geometry reader
// (errors name "sample (dict)" and the path /samples/0/...).
GeometrySample GeometrySampleOf(const py::handle& sample);

// A progress callback(done, total) for the C++ runs: called with the GIL taken; empty for None.
std::function<void(std::size_t, std::size_t)> ProgressCallback(const py::object& callback);

// ---- images ---------------------------------------------------------------------------------
// A numpy array sharing `mat`'s pixels (H×W, or H×W×C for several channels).
py::array ToArray(cv::Mat mat);
// A cv::Mat view of a 2-D (or H×W×C) numpy array of uint8, uint16, int16, int32, float32 or
// float64. `keep` receives the (possibly made contiguous) array that owns the pixels: keep it
// alive while the view is used. TypeError naming `what` for other arrays.
cv::Mat ViewOf(const py::handle& object, py::object& keep, const std::string& what);

// A float64 numpy vector of a fixed-size Eigen vector (positions, pixels).
template <int N>
py::array VectorArray(const Eigen::Matrix<double, N, 1>& v) {
  py::array_t<double> out(N);
  for (int k = 0; k < N; ++k) out.mutable_at(k) = v[k];
  return out;
}

// ---- module parts ---------------------------------------------------------------------------
void BindRender(py::module_& m);
void BindProcessing(py::module_& m);
void BindRuns(py::module_& m);

}  // namespace celestim::python
