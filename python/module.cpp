// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// The extension module celestim._celestim; the package celestim (python/celestim/) re-exports it.

#include <spdlog/spdlog.h>

#include "core/render_job.h"
#include "python/py_support.h"
#include "spice/kernel_geometry.h"

namespace py = pybind11;

PYBIND11_MODULE(_celestim, m) {
  m.doc() =
      "celestim: exact synthetic images of celestial bodies, their labels, noise, "
      "post-processing and validation (docs/python.md).";
  m.attr("__version__") = CELESTIM_VERSION;
  celestim::python::RegisterErrors(m);
  // Geometry files may name SPICE kernels, as for the celestim command.
  celestim::RegisterGeometryReader(celestim::spice::KernelGeometryIfAny);
  // Library code logs what it builds and skips; a Python program sees warnings unless it asks.
  spdlog::set_level(spdlog::level::warn);
  m.def(
      "set_log_level",
      [](const std::string& level) {
        const spdlog::level::level_enum parsed = spdlog::level::from_str(level);
        if (parsed == spdlog::level::off && level != "off") {
          throw py::value_error("log level '" + level +
                                "': expected trace, debug, info, warning, error, critical or off");
        }
        spdlog::set_level(parsed);
      },
      py::arg("level"),
      "Level of celestim's log lines on standard error (default \"warning\").");
  celestim::python::BindRender(m);
  celestim::python::BindProcessing(m);
  celestim::python::BindRuns(m);
}
