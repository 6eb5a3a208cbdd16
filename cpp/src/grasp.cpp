#include "cplace/grasp.h"

#include <stdexcept>

namespace cplace {

GripperKind gripper_kind_from_string(const std::string& name, const std::string& argument) {
  if (name == "vacuum") return GripperKind::kVacuum;
  if (name == "fingers") return GripperKind::kFingers;
  throw std::invalid_argument(argument + ": expected \"vacuum\" or \"fingers\", got \"" + name +
                              "\"");
}

std::string to_string(GripperKind kind) {
  return kind == GripperKind::kVacuum ? "vacuum" : "fingers";
}

}  // namespace cplace
