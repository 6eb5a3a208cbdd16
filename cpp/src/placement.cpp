#include "cplace/placement.h"

#include <cmath>
#include <stdexcept>

#include "cplace/pose.h"

namespace cplace {

void Opening::validate() const {
  check_rigid_transform(T_world_opening, "T_world_opening");
  if (!size.allFinite() || (size.array() <= 0.0).any()) {
    throw std::invalid_argument("size: expected two positive finite side lengths in metres");
  }
  if (!std::isfinite(depth) || depth <= 0.0) {
    throw std::invalid_argument("depth: expected a positive finite receptacle depth in metres");
  }
}

}  // namespace cplace
