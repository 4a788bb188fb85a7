// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "python/py_support.h"

#include <pybind11/stl.h>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/json_reader.h"

namespace celestim::python {
namespace {

// The exception classes, made once and never freed: they outlive every module object, and a
// static py::object would be released after the interpreter is gone.
PyObject* input_error = nullptr;
PyObject* config_error = nullptr;
PyObject* missing_file_error = nullptr;

PyObject* NewException(py::module_& m, const char* name, const char* doc, PyObject* bases) {
  const std::string qualified = std::string("celestim.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  Py_INCREF(type);  // one reference for the module attribute, one kept here
  m.add_object(name, py::handle(type));
  return type;
}

void Raise(PyObject* type, const std::string& message) { PyErr_SetString(type, message.c_str()); }

void RaiseConfigError(const ConfigError& e) {
  py::object error =
      py::reinterpret_steal<py::object>(PyObject_CallFunction(config_error, "s", e.what()));
  if (!error) return;  // the call set its own exception
  error.attr("file") = e.file();
  error.attr("json_path") = e.json_path();
  error.attr("value") = e.value();
  PyErr_SetObject(config_error, error.ptr());
}

}  // namespace

void RegisterErrors(py::module_& m) {
  input_error = NewException(m,
                             "InputError",
                             "Bad input: a config, a mesh, an image or an argument. The message "
                             "names the file, the field (JSON path) and the value.",
                             PyExc_ValueError);
  config_error = NewException(m,
                              "ConfigError",
                              "An InputError raised while reading a JSON config; its parts are "
                              "the attributes file, json_path and value.",
                              input_error);
  py::tuple missing_bases =
      py::make_tuple(py::handle(input_error), py::handle(PyExc_FileNotFoundError));
  missing_file_error = NewException(m,
                                    "MissingFileError",
                                    "An InputError for a named file that does not exist (also a "
                                    "FileNotFoundError).",
                                    missing_bases.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const MissingFileError& e) {
      Raise(missing_file_error, e.what());
    } catch (const ConfigError& e) {
      RaiseConfigError(e);
    } catch (const InputError& e) {
      Raise(input_error, e.what());
    }
  });
}

// Python functions looked up once and never released (a static py::object would be destroyed
// after the interpreter is finalised).
py::handle PythonFunction(const char* module, const char* name) {
  return py::object(py::module_::import(module).attr(name)).release();
}

nlohmann::json ToJson(const py::handle& object) {
  static const py::handle dumps = PythonFunction("json", "dumps");
  const std::string text = py::cast<std::string>(dumps(object, py::arg("allow_nan") = false));
  return ParseJsonText(text, "JSON from Python");
}

py::object FromJson(const nlohmann::json& json) {
  static const py::handle loads = PythonFunction("json", "loads");
  return loads(json.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

std::string PathOf(const py::handle& object) {
  static const py::handle fspath = PythonFunction("os", "fspath");
  return py::cast<std::string>(fspath(object));
}

bool IsMapping(const py::handle& object) { return py::isinstance<py::dict>(object); }

JobInput InputOf(const py::handle& object, const std::string& dict_name) {
  if (IsMapping(object)) return JobInput{dict_name, ToJson(object)};
  return JobInput{PathOf(object), std::nullopt};
}

nlohmann::json JsonOfInput(const py::handle& object,
                           std::string* source,
                           const std::string& dict_name) {
  if (IsMapping(object)) {
    *source = dict_name;
    return ToJson(object);
  }
  *source = PathOf(object);
  return ParseJsonFile(*source);
}

GeometrySample GeometrySampleOf(const py::handle& sample) {
  const nlohmann::json geometry = {{"samples", nlohmann::json::array({ToJson(sample)})}};
  return ReadGeometry(geometry, "sample (dict)").samples.front();
}

std::function<void(std::size_t, std::size_t)> ProgressCallback(const py::object& callback) {
  if (callback.is_none()) return nullptr;
  return [callback](std::size_t done, std::size_t total) {
    py::gil_scoped_acquire acquire;
    callback(done, total);
  };
}

namespace {

py::dtype DtypeOf(int depth) {
  switch (depth) {
    case CV_8U:
      return py::dtype::of<std::uint8_t>();
    case CV_8S:
      return py::dtype::of<std::int8_t>();
    case CV_16U:
      return py::dtype::of<std::uint16_t>();
    case CV_16S:
      return py::dtype::of<std::int16_t>();
    case CV_32S:
      return py::dtype::of<std::int32_t>();
    case CV_32F:
      return py::dtype::of<float>();
    case CV_64F:
      return py::dtype::of<double>();
    default:
      throw std::runtime_error("image of an unsupported OpenCV depth " + std::to_string(depth));
  }
}

int DepthOf(const py::dtype& dtype) {
  if (dtype.is(py::dtype::of<std::uint8_t>())) return CV_8U;
  if (dtype.is(py::dtype::of<std::uint16_t>())) return CV_16U;
  if (dtype.is(py::dtype::of<std::int16_t>())) return CV_16S;
  if (dtype.is(py::dtype::of<std::int32_t>())) return CV_32S;
  if (dtype.is(py::dtype::of<float>())) return CV_32F;
  if (dtype.is(py::dtype::of<double>())) return CV_64F;
  return -1;
}

}  // namespace

py::array ToArray(cv::Mat mat) {
  // A Mat over memory it does not own (a view of a caller's array) must not escape as if owned.
  if (!mat.empty() && !mat.u) mat = mat.clone();
  if (mat.dims != 2) throw std::runtime_error("only 2-D images become arrays");
  auto* owner = new cv::Mat(std::move(mat));
  py::capsule base(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const py::dtype dtype = DtypeOf(owner->depth());
  const auto element = static_cast<py::ssize_t>(owner->elemSize1());
  const int channels = owner->channels();
  if (channels == 1) {
    return py::array(dtype,
                     {owner->rows, owner->cols},
                     {static_cast<py::ssize_t>(owner->step[0]), element},
                     owner->data,
                     base);
  }
  return py::array(dtype,
                   {owner->rows, owner->cols, channels},
                   {static_cast<py::ssize_t>(owner->step[0]), element * channels, element},
                   owner->data,
                   base);
}

cv::Mat ViewOf(const py::handle& object, py::object& keep, const std::string& what) {
  if (!py::isinstance<py::array>(object)) {
    throw py::type_error(what + ": expected a numpy array, got " +
                         py::cast<std::string>(py::str(py::type::of(object))));
  }
  py::array array = py::array::ensure(object, py::array::c_style);
  const int depth = DepthOf(array.dtype());
  if (depth < 0) {
    throw py::type_error(what + ": arrays of dtype " +
                         py::cast<std::string>(py::str(array.dtype())) +
                         " are not images (uint8, uint16, int16, int32, float32 or float64)");
  }
  if (array.ndim() != 2 && !(array.ndim() == 3 && array.shape(2) <= 4)) {
    throw py::type_error(what + ": expected an H×W (or H×W×C, C ≤ 4) array, got " +
                         std::to_string(array.ndim()) + " dimensions");
  }
  const int channels = array.ndim() == 3 ? static_cast<int>(array.shape(2)) : 1;
  keep = array;
  return cv::Mat(static_cast<int>(array.shape(0)),
                 static_cast<int>(array.shape(1)),
                 CV_MAKETYPE(depth, channels),
                 const_cast<void*>(array.data()),
                 static_cast<std::size_t>(array.strides(0)));
}

}  // namespace celestim::python
