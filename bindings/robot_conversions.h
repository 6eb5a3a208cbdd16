#pragma once
// Joint arrays and arm names at the binding boundary (bindings/robot.cpp); shared with the
// collision and planning bindings.

#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cplace/robot_model.h"

namespace cplace::bindings {

/// A 1-D array of finite joint values.
Eigen::VectorXd joint_vector(const pybind11::handle& value, const std::string& name);
/// Joint values of `arm`, of its size (and within its limits when `check_limits`).
Eigen::VectorXd arm_configuration(const RobotModel& robot, int arm, const pybind11::handle& value,
                                  const std::string& name, bool check_limits = true);
/// One joint array per arm, in arm order.
std::vector<Eigen::VectorXd> configurations(const RobotModel& robot, const pybind11::handle& value,
                                            const std::string& name, bool check_limits = true);
/// An arm given by name ("left") or index.
int arm_from(const RobotModel& robot, const pybind11::handle& arm, const std::string& name);

}  // namespace cplace::bindings
