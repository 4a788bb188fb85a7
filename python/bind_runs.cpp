// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Long runs and outside systems: dataset generation, SPICE kernels, and the closed-loop client.

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "core/config_io.h"
#include "core/errors.h"
#include "dataset/dataset_config.h"
#include "dataset/generator.h"
#include "hil/client.h"
#include "hil/net.h"
#include "hil/protocol.h"
#include "python/py_support.h"
#include "spice/kernel_set.h"

namespace celestim::python {
namespace {

// ---- datasets -------------------------------------------------------------------------------

py::dict GenerateDatasetFrom(const py::object& config_in,
                             const py::object& output_dir,
                             int threads,
                             const std::string& parallel,
                             const std::pair<int, int>& shard,
                             const py::object& progress) {
  DatasetConfig config;
  if (IsMapping(config_in)) {
    config = ReadDatasetConfig(ToJson(config_in), "dataset (dict)");
  } else {
    config = LoadDatasetConfig(PathOf(config_in));
  }
  GenerateOptions options;
  options.output_dir = PathOf(output_dir);
  options.num_threads = threads;
  options.parallel = ParseParallelMode(parallel, "parallel");
  options.shard = shard.first;
  options.shard_count = shard.second;
  options.progress = false;
  options.on_sample = ProgressCallback(progress);
  GenerateResult result;
  {
    py::gil_scoped_release release;
    result = GenerateDataset(config, options);
  }
  py::dict out;
  out["first"] = result.first;
  out["end"] = result.end;
  out["generated"] = result.generated;
  out["skipped"] = result.skipped;
  out["seconds"] = result.seconds;
  out["assembled"] = result.assembled;
  return out;
}

// ---- SPICE ----------------------------------------------------------------------------------

py::array Matrix3(const Eigen::Matrix3d& m) {
  py::array_t<double> out({3, 3});
  auto view = out.mutable_unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) view(i, j) = m(i, j);
  return out;
}

double EtOf(const spice::KernelSet& kernels, const py::handle& time, const std::string& what) {
  if (py::isinstance<py::float_>(time) || py::isinstance<py::int_>(time))
    return py::cast<double>(time);
  return kernels.EtFromText(py::cast<std::string>(time), what);
}

py::dict State(const spice::KernelSet& kernels,
               const std::string& target,
               const std::string& observer,
               const py::object& time,
               const std::string& frame,
               const std::string& abcorr) {
  const int frame_id = kernels.FrameId(frame, "frame");
  const int target_id = kernels.BodyId(target, "target");
  const int observer_id = kernels.BodyId(observer, "observer");
  const spice::Aberration correction = spice::ParseAberration(abcorr, "abcorr");
  const double et = EtOf(kernels, time, "time");
  double light_time_s = 0;
  const spice::StateVector s =
      kernels.StateInFrame(target_id, observer_id, frame_id, et, correction, &light_time_s);
  py::dict out;
  out["et"] = et;
  out["position_m"] = VectorArray<3>(1e3 * s.position_km);
  out["velocity_m_s"] = VectorArray<3>(1e3 * s.velocity_km_s);
  out["light_time_s"] = light_time_s;
  return out;
}

py::array Rotation(const spice::KernelSet& kernels,
                   const std::string& from,
                   const std::string& to,
                   const py::object& time) {
  const int from_id = kernels.FrameId(from, "from_frame"), to_id = kernels.FrameId(to, "to_frame");
  const double et = EtOf(kernels, time, "time");
  // As `celestim spice frame`: v_to = R · v_from.
  return Matrix3(kernels.FrameFromJ2000(to_id, et) *
                 kernels.FrameFromJ2000(from_id, et).transpose());
}

void BindSpice(py::module_& m) {
  py::module_ spice =
      m.def_submodule("spice", "SPICE kernels read by celestim's own reader (docs/spice.md).");
  py::class_<spice::KernelSet>(spice,
                               "Kernels",
                               "Kernels loaded as SPICE's FURNSH does: SPK, CK, PCK, frames, "
                               "instrument, clock and leap-seconds kernels, and meta-kernels.")
      .def(py::init([](const py::args& paths) {
        auto kernels = std::make_unique<spice::KernelSet>();
        for (const py::handle& path : paths) kernels->Load(PathOf(path));
        return kernels;
      }))
      .def(
          "load",
          [](spice::KernelSet& k, const py::object& path) { k.Load(PathOf(path)); },
          py::arg("path"))
      .def_property_readonly("loaded", [](const spice::KernelSet& k) { return k.loaded(); })
      .def_property_readonly("notes", [](const spice::KernelSet& k) { return k.notes(); })
      .def(
          "et",
          [](const spice::KernelSet& k, const std::string& text) {
            return k.EtFromText(text, "time");
          },
          py::arg("time"),
          "TDB seconds past J2000 from a UTC time or \"ET <seconds>\".")
      .def(
          "body_id",
          [](const spice::KernelSet& k, const std::string& name) { return k.BodyId(name, "body"); })
      .def("frame_id",
           [](const spice::KernelSet& k, const std::string& name) {
             return k.FrameId(name, "frame");
           })
      .def("state",
           &State,
           py::arg("target"),
           py::arg("observer"),
           py::arg("time"),
           py::arg("frame") = "J2000",
           py::arg("abcorr") = "NONE",
           "`target` seen from `observer` (SPKEZR): dict of et, position_m, velocity_m_s, "
           "light_time_s; time is UTC text, \"ET ...\" or TDB seconds.")
      .def("rotation",
           &Rotation,
           py::arg("from_frame"),
           py::arg("to_frame"),
           py::arg("time"),
           "3×3 rotation with v_to = R · v_from (PXFORM).");
}

// ---- closed loop ------------------------------------------------------------------------------

py::dict ReplyToDict(const RenderReply& reply) {
  if (reply.status != ReplyStatus::kOk) {
    throw InputError("celestim hil server replied " + ReplyStatusName(reply.status) + ": " +
                     reply.error);
  }
  py::dict out;
  out["request_id"] = reply.request_id;
  out["image"] = reply.image.empty() ? py::object(py::none()) : py::object(ToArray(reply.image));
  out["labels"] = FromJson(reply.labels);
  out["timings"] = FromJson(reply.timings);
  out["extra"] = FromJson(reply.extra);
  return out;
}

void BindClient(py::module_& m) {
  py::class_<HilClient>(m,
                        "HilClient",
                        "Client of `celestim hil serve` (protocol v1, docs/hil.md): one blocking "
                        "request at a time; the GIL is released while waiting.")
      .def(py::init([](int port, const std::string& host, double timeout_s) {
             Endpoint endpoint;
             endpoint.host = host;
             endpoint.port = port;
             py::gil_scoped_release release;
             return std::make_unique<HilClient>(endpoint, timeout_s);
           }),
           py::arg("port"),
           py::arg("host") = "127.0.0.1",
           py::arg("timeout_s") = 30.0)
      .def("ping",
           [](HilClient& c) {
             RenderReply reply;
             {
               py::gil_scoped_release release;
               reply = c.Ping();
             }
             return ReplyToDict(reply);
           })
      .def(
          "render",
          [](HilClient& c, const py::object& sample, int bit_depth, bool labels, bool timings) {
            const GeometrySample pose_set = GeometrySampleOf(sample);
            RequestOptions options;
            options.bit_depth = bit_depth;
            options.labels = labels;
            options.timings = timings;
            RenderReply reply;
            {
              py::gil_scoped_release release;
              reply = c.Render(pose_set, options);
            }
            return ReplyToDict(reply);
          },
          py::arg("sample"),
          py::arg("bit_depth") = 8,
          py::arg("labels") = true,
          py::arg("timings") = true,
          "Sends one geometry sample (dict) and returns the reply: image (array), labels (L1), "
          "timings, extra. A reply with an error status raises InputError with its message.")
      .def("close", &HilClient::Close);
}

}  // namespace

void BindRuns(py::module_& m) {
  m.def("generate_dataset",
        &GenerateDatasetFrom,
        py::arg("config"),
        py::arg("output_dir"),
        py::arg("threads") = 0,
        py::arg("parallel") = "tiles",
        py::arg("shard") = std::pair<int, int>(1, 1),
        py::arg("progress") = py::none(),
        "`celestim dataset generate`: a Dataset JSON (a path or a dict) into a folder; resumes a "
        "folder left by an interrupted run. progress(done, total) after each sample.");
  BindSpice(m);
  BindClient(m);
}

}  // namespace celestim::python
