#include "cplace/build_info.h"

#include <gtest/gtest.h>

#include <regex>
#include <set>

namespace cplace {
namespace {

TEST(BuildInfo, ListsEveryDesignCardLibraryWithAVersion) {
  std::set<std::string> names;
  const std::regex version_pattern(R"(^\d+\.\d+(\.\d+)?$)");
  for (const LibraryInfo& library : build_libraries()) {
    names.insert(library.name);
    EXPECT_TRUE(std::regex_match(library.version, version_pattern))
        << library.name << " reports version '" << library.version << "'";
    EXPECT_FALSE(library.purpose.empty()) << library.name;
  }
  for (const char* required : {"Eigen", "PCL", "OctoMap", "FCL", "OMPL", "Bullet"}) {
    EXPECT_TRUE(names.count(required)) << required << " missing from build_libraries()";
  }
  EXPECT_TRUE(std::regex_match(version(), version_pattern)) << version();
}

}  // namespace
}  // namespace cplace
