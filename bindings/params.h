#pragma once
// One binding for every parameter struct: keyword construction from the C++ defaults (every field,
// nested structs as an instance or a mapping), every field readable and writable, validation
// through the struct's validate(), equality, pickling and a __repr__ that lists every field.
// `_fields` names the fields in order, so Python code (YAML loading, to_dict) can walk any struct.

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace cplace::bindings {

namespace params_detail {

namespace py = pybind11;

template <typename V>
constexpr bool is_vector3 = std::is_same_v<V, Eigen::Vector3d>;

template <typename V>
constexpr bool is_scalar =
    std::is_same_v<V, double> || std::is_same_v<V, int> || std::is_same_v<V, bool> ||
    std::is_same_v<V, std::uint64_t> || std::is_same_v<V, std::string>;

template <typename V>
const char* expected_type() {
  if constexpr (std::is_same_v<V, double>) return "a number";
  if constexpr (std::is_same_v<V, int>) return "an integer";
  if constexpr (std::is_same_v<V, std::uint64_t>) return "a non-negative integer";
  if constexpr (std::is_same_v<V, bool>) return "a bool";
  if constexpr (std::is_same_v<V, std::string>) return "a string";
  if constexpr (is_vector3<V>) return "3 numbers";
  return "a mapping or an instance of the nested settings";
}

/// Assigns `value` to `target`, or throws a ValueError naming `name` and the type expected.
/// Booleans are never taken for numbers, nor numbers for booleans. A nested struct is taken whole
/// as an instance, or as a mapping of some of its fields that override the current value: the
/// planner's `world={"acm_samples": 300}` keeps the planner's own mesh padding.
template <typename V>
void assign_field(V& target, const py::handle& value, const std::string& name) {
  const auto fail = [&]() {
    throw py::value_error(name + ": expected " + expected_type<V>() + ", got " +
                          std::string(py::repr(value)));
  };
  const bool is_bool = py::isinstance<py::bool_>(value) ||
                       py::isinstance(value, py::module_::import("numpy").attr("bool_"));
  if constexpr (std::is_same_v<V, bool>) {
    if (!is_bool) fail();
    target = value.cast<bool>();
  } else if constexpr (std::is_arithmetic_v<V>) {
    if (is_bool) fail();
    if (!std::is_same_v<V, double> && !py::isinstance<py::int_>(value) &&
        !py::hasattr(value, "__index__")) {
      fail();
    }
    try {
      target = value.cast<V>();
    } catch (const py::cast_error&) {
      fail();
    }
  } else if constexpr (std::is_same_v<V, std::string>) {
    if (!py::isinstance<py::str>(value)) fail();
    target = value.cast<std::string>();
  } else if constexpr (is_vector3<V>) {
    try {
      target = value.cast<V>();
    } catch (const py::cast_error&) {
      fail();
    }
  } else {
    if (py::isinstance<V>(value)) {
      target = value.cast<V>();
      return;
    }
    if (!py::isinstance<py::dict>(value)) fail();
    py::dict merged = py::cast(target).attr("__getstate__")();
    for (const auto& item : py::reinterpret_borrow<py::dict>(value))
      merged[item.first] = item.second;
    try {
      target = py::type::of<V>()(**merged).template cast<V>();
    } catch (py::error_already_set& error) {
      if (error.matches(PyExc_ValueError) || error.matches(PyExc_TypeError)) {
        throw py::value_error(name + ": " + std::string(py::str(error.value())));
      }
      throw;
    }
  }
}

/// The Python type of a field, for the constructor's signature (stubs, help()).
template <typename V>
std::string type_name() {
  if constexpr (std::is_same_v<V, double>) return "float";
  if constexpr (std::is_same_v<V, int> || std::is_same_v<V, std::uint64_t>) return "int";
  if constexpr (std::is_same_v<V, bool>) return "bool";
  if constexpr (std::is_same_v<V, std::string>) return "str";
  if constexpr (is_vector3<V>) return "tuple[float, float, float] | numpy.ndarray";
  if constexpr (!is_scalar<V> && !is_vector3<V>) {
    return py::str(py::type::of<V>().attr("__name__")).cast<std::string>() + " | dict";
  }
}

/// The field as plain Python data: vectors as tuples (comparable, printable), the rest as is.
template <typename V>
py::object plain(const V& value) {
  if constexpr (is_vector3<V>) {
    return py::make_tuple(value.x(), value.y(), value.z());
  } else {
    return py::cast(value);
  }
}

}  // namespace params_detail

/// One field of a parameter struct T.
template <typename T>
struct ParamField {
  std::string name;
  std::string doc;
  std::string type;
  bool scalar = true;  ///< a default that prints as a Python literal
  std::function<void(T&, const pybind11::handle&)> set;
  std::function<pybind11::object(const T&)> get;
  std::function<void(pybind11::class_<T>&)> define;
};

/// The field `name` of T (`member`), documented by `doc`.
template <typename T, typename V>
ParamField<T> param(const char* name, V T::*member, const char* doc) {
  namespace py = pybind11;
  ParamField<T> field;
  field.name = name;
  field.doc = doc;
  field.type = params_detail::type_name<V>();
  field.scalar = params_detail::is_scalar<V>;
  field.set = [member, name = std::string(name)](T& params, const py::handle& value) {
    params_detail::assign_field(params.*member, value, name);
  };
  field.get = [member](const T& params) { return params_detail::plain(params.*member); };
  field.define = [member, name = std::string(name), doc = std::string(doc)](py::class_<T>& cls) {
    const auto setter = [member, name](T& params, const py::handle& value) {
      params_detail::assign_field(params.*member, value, name);
    };
    if constexpr (params_detail::is_scalar<V>) {
      cls.def_property(
          name.c_str(), [member](const T& params) -> V { return params.*member; }, setter,
          doc.c_str());
    } else {
      // A view into the struct (def_property's getter keeps its owner alive): `params.ik.seed = 3`
      // and `params.roi_min[0] = 0.1` write through.
      cls.def_property(
          name.c_str(), [member](T& params) -> V& { return params.*member; }, setter, doc.c_str());
    }
  };
  return field;
}

/// Binds the parameter struct T as `name`; every field of T is listed in `fields`.
template <typename T>
pybind11::class_<T> bind_params(pybind11::module_& m, const char* name, const char* doc,
                                std::vector<ParamField<T>> fields) {
  namespace py = pybind11;
  const T defaults{};
  std::string full_doc = std::string(doc) + "\n\nKeyword arguments (defaults):";
  py::list names;
  for (const auto& f : fields) {
    full_doc += "\n  " + f.name + " = " + std::string(py::repr(f.get(defaults))) + ": " + f.doc;
    names.append(f.name);
  }
  py::class_<T> cls(m, name, full_doc.c_str());
  const auto from_kwargs = [fields](const py::dict& kwargs) {
    T params{};
    for (const auto& item : kwargs) {
      const std::string key = py::str(item.first);
      bool known = false;
      for (const auto& f : fields) {
        if (key != f.name) continue;
        known = true;
        f.set(params, item.second);
      }
      if (!known) {
        std::string known_names;
        for (const auto& f : fields) known_names += (known_names.empty() ? "" : ", ") + f.name;
        throw py::type_error("unexpected keyword argument '" + key + "'; expected one of " +
                             known_names);
      }
    }
    params.validate();
    return params;
  };
  const auto state = [fields](const T& params) {
    py::dict out;
    for (const auto& f : fields) out[f.name.c_str()] = f.get(params);
    return out;
  };
  // The constructor takes keyword arguments only; its signature lists them with their types and
  // defaults (pybind11 would show **kwargs), for help() and the generated stubs.
  std::string signature = "__init__(self, *";
  for (const auto& f : fields) {
    signature += ", " + f.name + ": " + f.type + " = " +
                 (f.scalar ? std::string(py::repr(f.get(defaults))) : std::string("..."));
  }
  signature +=
      ") -> None\n\nEvery field by keyword; the rest keep their defaults (nested settings: an "
      "instance, or a mapping of the fields to change).";
  {
    py::options options;
    options.disable_function_signatures();
    cls.def(py::init([from_kwargs](const py::kwargs& kwargs) { return from_kwargs(kwargs); }),
            signature.c_str());
  }
  for (const auto& f : fields) f.define(cls);
  cls.attr("_fields") = py::tuple(names);
  cls.def("validate", &T::validate, "Raises ValueError naming the first field out of range.");
  cls.def("__eq__", [state](const T& a, const py::object& b) -> py::object {
    if (!py::isinstance<T>(b)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
    return py::bool_(state(a).equal(state(b.cast<const T&>())));
  });
  cls.attr("__hash__") = py::none();
  cls.def(py::pickle([state](const T& params) { return state(params); },
                     [from_kwargs](const py::dict& data) { return from_kwargs(data); }));
  cls.def("__copy__", [](const T& params) { return T(params); });
  cls.def("__deepcopy__", [](const T& params, const py::dict&) { return T(params); });
  cls.def("__repr__", [fields, name = std::string(name)](const T& params) {
    std::string text = name + "(";
    for (std::size_t i = 0; i < fields.size(); ++i) {
      text += (i ? ", " : "") + fields[i].name + "=" + std::string(py::repr(fields[i].get(params)));
    }
    return text + ")";
  });
  return cls;
}

}  // namespace cplace::bindings
