// Helpers shared by the binding files: JSON across the language boundary,
// frames as NumPy arrays without copies, and checked array arguments.
// Only python/ includes this; nothing in src/ includes the bindings.
#ifndef NMC_PYTHON_BINDINGS_COMMON_H_
#define NMC_PYTHON_BINDINGS_COMMON_H_

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/image.h"
#include "nmc/core/json_util.h"
#include "nmc/expert/planner.h"
#include "nmc/render/renderer.h"
#include "nmc/sim/agent.h"

namespace nmc::python {

namespace py = pybind11;

// A Python object (dict, list, number, None) as JSON, through Python's json
// module (None becomes an empty object: "no overrides").
inline Json ToJson(py::handle obj, const std::string& what) {
  if (obj.is_none()) return Json::object();
  std::string text;
  try {
    text = py::module_::import("json").attr("dumps")(obj).cast<std::string>();
  } catch (const py::error_already_set& e) {
    throw InputError(what + ": not JSON-serialisable: " + std::string(e.what()));
  }
  return ParseJson(text, what);
}

// JSON as plain Python objects.
inline py::object FromJson(const Json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

// The buffers of `frame` as arrays, without copies: the frame moves into a
// heap object that the arrays keep alive, so they stay valid after whatever
// rendered them is gone. Keys: rgb (H, W, 3) uint8, depth (H, W) float32
// metres, semantic (H, W) uint8 class, instance (H, W) uint16 (object + 1).
inline py::dict FrameToDict(render::Frame&& frame) {
  auto* f = new render::Frame(std::move(frame));
  py::capsule base(f, [](void* p) { delete static_cast<render::Frame*>(p); });
  const py::ssize_t h = f->height, w = f->width;
  py::dict d;
  if (!f->rgb.empty()) d["rgb"] = py::array_t<uint8_t>({h, w, py::ssize_t{3}}, f->rgb.data(), base);
  if (!f->depth.empty()) d["depth"] = py::array_t<float>({h, w}, f->depth.data(), base);
  if (!f->semantic.empty()) d["semantic"] = py::array_t<uint8_t>({h, w}, f->semantic.data(), base);
  if (!f->instance.empty()) d["instance"] = py::array_t<uint16_t>({h, w}, f->instance.data(), base);
  return d;
}

// An RGB image as an (H, W, 3) uint8 array (moved, not copied).
inline py::array_t<uint8_t> ImageToArray(Image&& image) {
  auto* img = new Image(std::move(image));
  py::capsule base(img, [](void* p) { delete static_cast<Image*>(p); });
  return py::array_t<uint8_t>({py::ssize_t{img->height}, py::ssize_t{img->width}, py::ssize_t{3}},
                              img->data.data(), base);
}

// The render outputs named in `names` ("rgb", "depth", "semantic",
// "instance") as a render::Output mask; throws InputError naming `field`.
inline int OutputMask(const std::vector<std::string>& names, const std::string& field) {
  int mask = 0;
  for (const std::string& n : names) {
    if (n == "rgb") mask |= render::kRgb;
    else if (n == "depth") mask |= render::kDepth;
    else if (n == "semantic") mask |= render::kSemantic;
    else if (n == "instance") mask |= render::kInstance;
    else ThrowInputError(field, n, "expected rgb, depth, semantic or instance");
  }
  if (!mask) ThrowInputError(field, "[]", "name at least one output");
  return mask;
}

// True iff `obj` is a Python or NumPy boolean (refused where an integer is
// expected: True is not action 1).
inline bool IsBool(py::handle obj) {
  if (py::isinstance<py::bool_>(obj)) return true;
  return py::hasattr(obj, "dtype") && py::isinstance<py::array>(obj) == false &&
         py::str(py::getattr(obj, "dtype").attr("kind")).cast<std::string>() == "b";
}

// An integer from Python (int or NumPy integer) that fits int, else
// InputError naming `field` (never a silent wrap or truncation).
inline int IntArg(py::handle obj, const std::string& field) {
  if (IsBool(obj) || !py::hasattr(obj, "__index__") || py::isinstance<py::float_>(obj))
    ThrowInputError(field, py::str(obj).cast<std::string>(), "expected an integer");
  const py::object i = py::reinterpret_borrow<py::object>(obj).attr("__index__")();
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
  if (overflow || v < INT32_MIN || v > INT32_MAX)
    ThrowInputError(field, py::str(obj).cast<std::string>(), "integer out of range");
  return static_cast<int>(v);
}

// A 1-D integer array of length n from any array-like of integers, copied
// (so another thread cannot change it under us); floats, booleans and
// values outside int's range are refused, never truncated or wrapped.
inline std::vector<int> IntArray(py::handle obj, py::ssize_t n, const std::string& field) {
  py::array a = py::array::ensure(obj);
  if (!a) ThrowInputError(field, py::str(obj).cast<std::string>(), "expected an integer array");
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    ThrowInputError(field, "dtype " + py::str(a.dtype()).cast<std::string>(),
                    "expected integers");
  if (a.ndim() != 1 || a.shape(0) != n)
    ThrowInputError(field, "shape of " + std::to_string(a.ndim()) + " dims",
                    "expected shape (" + std::to_string(n) + ",)");
  std::vector<int> out(static_cast<size_t>(n));
  auto check = [&](auto v, py::ssize_t i) {
    if (v < static_cast<decltype(v)>(0) ? static_cast<long long>(v) < INT32_MIN
                                        : static_cast<unsigned long long>(v) > INT32_MAX)
      ThrowInputError(field + "[" + std::to_string(i) + "]", std::to_string(v),
                      "integer out of range");
    out[i] = static_cast<int>(v);
  };
  if (kind == 'u') {
    const auto u = py::array_t<uint64_t, py::array::forcecast>::ensure(a);
    for (py::ssize_t i = 0; i < n; ++i) check(u.at(i), i);
  } else {
    const auto s = py::array_t<int64_t, py::array::forcecast>::ensure(a);
    for (py::ssize_t i = 0; i < n; ++i) check(s.at(i), i);
  }
  return out;
}

// A file system path from str or os.PathLike.
inline std::string PathArg(py::handle obj, const std::string& field) {
  try {
    return py::module_::import("os").attr("fspath")(obj).cast<std::string>();
  } catch (const py::error_already_set&) {
    ThrowInputError(field, py::str(obj.get_type()).cast<std::string>(), "expected a path");
  } catch (const py::cast_error&) {
    ThrowInputError(field, "bytes", "expected a str path");
  }
}

// Refuses a pose whose position is not finite or whose heading is not one
// of `num_headings`.
inline void CheckPoseValue(const sim::Pose& p, int num_headings, const std::string& field) {
  if (!(std::isfinite(p.x) && std::isfinite(p.z)))
    ThrowInputError(field, std::to_string(p.x) + ", " + std::to_string(p.z),
                    "position must be finite");
  if (p.heading < 0 || p.heading >= num_headings)
    ThrowInputError(field, std::to_string(p.heading),
                    "heading must be in [0, " + std::to_string(num_headings) + ")");
}

// An expert path as (poses (n, 3) float64 x, z, heading; actions (n,)
// int32).
inline py::tuple PathArrays(const expert::ExpertPath& p) {
  const py::ssize_t n = static_cast<py::ssize_t>(p.poses.size());
  py::array_t<double> poses({n, py::ssize_t{3}});
  auto w = poses.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    w(i, 0) = p.poses[i].x;
    w(i, 1) = p.poses[i].z;
    w(i, 2) = p.poses[i].heading;
  }
  return py::make_tuple(poses, py::array_t<int32_t>(p.actions.size(), p.actions.data()));
}

// Maps nmc::InputError (bad input) and JSON errors to ValueError with the
// C++ message, nmc::InternalError to RuntimeError (other C++ exceptions
// keep pybind11's mapping, RuntimeError for std::exception).
inline void RegisterErrors() {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const nlohmann::json::exception& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const InternalError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    } catch (const py::cast_error& e) {  // an argument of the wrong Python type
      PyErr_SetString(PyExc_TypeError, e.what());
    }
  });
}

// Binding registration, one function per module file.
void BindSim(py::module_& m);
void BindRender(py::module_& m);
void BindEqa(py::module_& m);
void BindExpert(py::module_& m);
void BindTask(py::module_& m);
void BindBench(py::module_& m);

}  // namespace nmc::python

#endif  // NMC_PYTHON_BINDINGS_COMMON_H_
