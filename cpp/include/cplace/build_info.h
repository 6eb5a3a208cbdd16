#pragma once
/// What this build of cplace is: its version and the libraries it was compiled against.

#include <string>
#include <vector>

namespace cplace {

/// One third-party library compiled into cplace_core.
struct LibraryInfo {
  std::string name;     ///< the library's name, e.g. "PCL"
  std::string version;  ///< its version as reported by the library's own headers or runtime
  std::string purpose;  ///< what cplace uses it for
};

/// The cplace version (the `project.version` of pyproject.toml).
std::string version();

/// The libraries this build links, with the versions their headers (or runtime) report.
std::vector<LibraryInfo> build_libraries();

}  // namespace cplace
