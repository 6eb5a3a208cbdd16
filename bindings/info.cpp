#include <pybind11/stl.h>

#include "bindings.h"
#include "cplace/build_info.h"

namespace py = pybind11;

namespace cplace::bindings {

void bind_info(py::module_& m) {
  m.attr("__version__") = version();
  m.def(
      "build_info",
      []() {
        py::list libraries;
        for (const LibraryInfo& library : build_libraries()) {
          py::dict entry;
          entry["name"] = library.name;
          entry["version"] = library.version;
          entry["purpose"] = library.purpose;
          libraries.append(entry);
        }
        py::dict info;
        info["version"] = version();
        info["libraries"] = libraries;
        return info;
      },
      "The cplace version and the libraries this build was compiled against, with their "
      "versions.");
}

}  // namespace cplace::bindings
