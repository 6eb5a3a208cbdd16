#pragma once
// Binding of plain parameter structs: keyword construction from the C++ defaults, read-write
// attributes, validation through the struct's validate(), and a __repr__ listing every field.

#include <pybind11/pybind11.h>

#include <cmath>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

namespace cplace::bindings {

template <typename T>
struct ParamField {
  const char* name;
  std::variant<double T::*, int T::*, bool T::*> member;
  const char* doc;
};

template <typename T>
pybind11::class_<T> bind_params(pybind11::module_& m, const char* name, const char* doc,
                                std::vector<ParamField<T>> fields) {
  namespace py = pybind11;
  const T defaults{};
  std::string full_doc = std::string(doc) + "\n\nKeyword arguments (defaults):";
  for (const auto& f : fields) {
    std::ostringstream value;
    std::visit([&](auto member) { value << defaults.*member; }, f.member);
    full_doc += std::string("\n  ") + f.name + " = " + value.str() + ": " + f.doc;
  }
  py::class_<T> cls(m, name, full_doc.c_str());
  cls.def(py::init([fields](const py::kwargs& kwargs) {
    T params{};
    for (const auto& item : kwargs) {
      const std::string key = py::str(item.first);
      bool known = false;
      for (const auto& f : fields) {
        if (key != f.name) continue;
        known = true;
        std::visit(
            [&](auto member) {
              using V = std::decay_t<decltype(params.*member)>;
              try {
                params.*member = item.second.cast<V>();
              } catch (const py::cast_error&) {
                throw py::value_error(key + ": expected a value of type " +
                                      (std::is_same_v<V, double> ? std::string("float")
                                       : std::is_same_v<V, int>  ? std::string("int")
                                                                 : std::string("bool")));
              }
            },
            f.member);
      }
      if (!known) throw py::type_error(std::string("unexpected keyword argument '") + key + "'");
    }
    params.validate();
    return params;
  }));
  for (const auto& f : fields) {
    std::visit([&](auto member) { cls.def_readwrite(f.name, member, f.doc); }, f.member);
  }
  cls.def("__repr__", [fields, name = std::string(name)](const T& params) {
    std::ostringstream text;
    text << name << "(";
    for (std::size_t i = 0; i < fields.size(); ++i) {
      text << (i ? ", " : "") << fields[i].name << "=";
      std::visit(
          [&](auto member) {
            using V = std::decay_t<decltype(params.*member)>;
            if constexpr (std::is_same_v<V, bool>) {
              text << (params.*member ? "True" : "False");
            } else {
              text << params.*member;
            }
          },
          fields[i].member);
    }
    return text.str() + ")";
  });
  return cls;
}

}  // namespace cplace::bindings
