cmake_minimum_required(VERSION 3.22)

# The version has one source: pyproject.toml's project.version.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _cplace_version_line
     REGEX "^version = \"[0-9]+\\.[0-9]+\\.[0-9]+\"$" LIMIT_COUNT 1)
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" CPLACE_VERSION "${_cplace_version_line}")
if(NOT CPLACE_VERSION)
  message(FATAL_ERROR "could not read project.version from pyproject.toml")
endif()

project(cplace VERSION ${CPLACE_VERSION} LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CPLACE_CCACHE ccache)
if(CPLACE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CPLACE_CCACHE}")
endif()

option(CPLACE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(CPLACE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies (Debian 12 packages; see third_party_notes.md) ----
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PCL 1.12 REQUIRED COMPONENTS common kdtree search registration filters features)
find_package(octomap REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(ompl REQUIRED)
find_package(Bullet REQUIRED)
find_package(urdfdom REQUIRED)
# urdfdom's CMake package has no version file; its pkg-config file does.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPLACE_URDFDOM_PC QUIET urdfdom)
find_package(assimp REQUIRED)

# ---- the core library ----
# Inside a Python wheel the core is linked statically into the extension module; a plain CMake
# build makes a shared library that other robot software links through find_package(cplace).
if(SKBUILD)
  set(_cplace_library_type STATIC)
else()
  set(_cplace_library_type SHARED)
endif()

add_library(cplace_core ${_cplace_library_type}
  cpp/src/build_info.cpp
  cpp/src/camera.cpp
  cpp/src/collision_world.cpp
  cpp/src/enclosing_box.cpp
  cpp/src/grasp.cpp
  cpp/src/grasp_sampler.cpp
  cpp/src/load.cpp
  cpp/src/handoff_stage.cpp
  cpp/src/manipulation_planner.cpp
  cpp/src/next_best_view.cpp
  cpp/src/object_model.cpp
  cpp/src/pick_stage.cpp
  cpp/src/place_stage.cpp
  cpp/src/placement.cpp
  cpp/src/placement_generator.cpp
  cpp/src/pose.cpp
  cpp/src/rasterizer.cpp
  cpp/src/roadmap.cpp
  cpp/src/robot_model.cpp
  cpp/src/suction_seal.cpp
  cpp/src/task_search.cpp
  cpp/src/tracker.cpp
)
add_library(cplace::core ALIAS cplace_core)
set_target_properties(cplace_core PROPERTIES
  EXPORT_NAME core
  OUTPUT_NAME cplace_core
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(cplace_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(cplace_core SYSTEM PRIVATE
  ${OMPL_INCLUDE_DIRS} ${BULLET_INCLUDE_DIRS})
target_link_libraries(cplace_core
  PUBLIC Eigen3::Eigen
  PRIVATE pcl_common pcl_kdtree pcl_search pcl_registration pcl_filters pcl_features
          octomap octomath fcl ${OMPL_LIBRARIES} ${BULLET_LIBRARIES}
          urdfdom::urdfdom_model assimp::assimp)
target_compile_definitions(cplace_core PRIVATE
  CPLACE_VERSION="${PROJECT_VERSION}"
  CPLACE_OCTOMAP_VERSION="${octomap_VERSION}"
  CPLACE_URDFDOM_VERSION="${CPLACE_URDFDOM_PC_VERSION}")
target_compile_options(cplace_core PRIVATE -Wall -Wextra -Wpedantic)

# ---- the Python extension module (only when scikit-build-core drives the build) ----
if(SKBUILD)
  find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE
    bindings/module.cpp
    bindings/conversions.cpp
    bindings/camera.cpp
    bindings/collision.cpp
    bindings/grasp.cpp
    bindings/grasp_sampler.cpp
    bindings/info.cpp
    bindings/object_model.cpp
    bindings/placement.cpp
    bindings/planning.cpp
    bindings/placement_generator.cpp
    bindings/rasterizer.cpp
    bindings/robot.cpp
    bindings/tracker.cpp
  )
  target_link_libraries(_core PRIVATE cplace_core)
  target_compile_options(_core PRIVATE -Wall -Wextra)
  install(TARGETS _core LIBRARY DESTINATION cplace COMPONENT python)
  return()
endif()

# ---- install and export for find_package(cplace) ----
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS cplace_core EXPORT cplaceTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY cpp/include/cplace DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT cplaceTargets NAMESPACE cplace:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cplace)
configure_package_config_file(cmake/cplaceConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/cplaceConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cplace)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/cplaceConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/cplaceConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/cplaceConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cplace)

# ---- benchmarks (run by `make bench`; they measure, tests assert behaviour) ----
option(CPLACE_BUILD_BENCHMARKS "Build the C++ benchmarks of benchmarks/ (make bench turns it on)" OFF)
if(CPLACE_BUILD_BENCHMARKS)
  add_executable(object_model_benchmark benchmarks/object_model_benchmark.cpp)
  target_include_directories(object_model_benchmark PRIVATE tests/cpp)  # the test ray-caster
  target_link_libraries(object_model_benchmark PRIVATE cplace_core octomap octomath fcl)
  target_compile_options(object_model_benchmark PRIVATE -Wall -Wextra)
endif()

# ---- tests ----
include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(cplace_tests
    tests/cpp/camera_test.cpp
    tests/cpp/object_model_test.cpp
    tests/cpp/pose_test.cpp
    tests/cpp/rasterizer_test.cpp
    tests/cpp/tracker_test.cpp
    tests/cpp/point_grid_test.cpp
    tests/cpp/build_info_test.cpp
    tests/cpp/collision_world_test.cpp
    tests/cpp/robot_model_test.cpp
    tests/cpp/pick_stage_test.cpp
    tests/cpp/place_stage_test.cpp
    tests/cpp/handoff_stage_test.cpp
    tests/cpp/placement_generator_test.cpp
    tests/cpp/enclosing_box_test.cpp
    tests/cpp/grasp_sampler_test.cpp
    tests/cpp/suction_seal_test.cpp
    tests/cpp/roadmap_test.cpp
  )
  # fcl: the object-model test checks its collision geometry with fcl::collide; pcl_common: the
  # grid test builds PCL clouds.
  target_link_libraries(cplace_tests PRIVATE cplace_core fcl pcl_common GTest::gtest_main)
  target_compile_options(cplace_tests PRIVATE -Wall -Wextra)
  # The stage tests reach the task search's internal header (cpp/src/task_search.h), the grid test
  # the tracker's (cpp/src/point_grid.h).
  target_include_directories(cplace_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
  # The planning tests load the dual-arm URDF with pybullet_data's Panda meshes (from .venv).
  file(GLOB _cplace_panda_meshes LIST_DIRECTORIES true
       "${CMAKE_CURRENT_SOURCE_DIR}/.venv/lib/python3*/site-packages/pybullet_data/franka_panda/meshes")
  list(APPEND _cplace_panda_meshes "")
  list(GET _cplace_panda_meshes 0 _cplace_panda_meshes)
  target_compile_definitions(cplace_tests PRIVATE
    CPLACE_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    CPLACE_TEST_PANDA_MESHES="${_cplace_panda_meshes}")
  gtest_discover_tests(cplace_tests DISCOVERY_TIMEOUT 60)

  if(NOT CPLACE_SANITIZE)
    # Installs this build into a scratch prefix, then configures, builds and runs
    # examples/cpp_consumer against it, as another project would.
    add_test(NAME cpp_consumer_find_package
      COMMAND ${CMAKE_COMMAND}
        -DCPLACE_BUILD_DIR=${CMAKE_BINARY_DIR}
        -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/examples/cpp_consumer
        -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer_test
        -DGENERATOR=${CMAKE_GENERATOR}
        -DEXECUTABLE=cplace_consumer "-DEXPECT=round trip ok"
        -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/cmake/consumer_test.cmake)
    if(_cplace_panda_meshes)
      # The same with examples/cpp_pipeline: the paper's perception and planning step from a
      # shipped first view, on the dual-arm URDF written here (1000-node roadmaps, cached).
      file(READ "${CMAKE_CURRENT_SOURCE_DIR}/python/cplace/data/dual_panda.urdf.in" _urdf)
      string(REPLACE "@PANDA_MESHES@" "${_cplace_panda_meshes}" _urdf "${_urdf}")
      file(WRITE "${CMAKE_BINARY_DIR}/example/dual_panda.urdf" "${_urdf}")
      configure_file("${CMAKE_CURRENT_SOURCE_DIR}/python/cplace/data/dual_panda.arms"
                     "${CMAKE_BINARY_DIR}/example/dual_panda.arms" COPYONLY)
      add_test(NAME cpp_pipeline_example
        COMMAND ${CMAKE_COMMAND}
          -DCPLACE_BUILD_DIR=${CMAKE_BINARY_DIR}
          -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/examples/cpp_pipeline
          -DWORK_DIR=${CMAKE_BINARY_DIR}/pipeline_example_test
          -DGENERATOR=${CMAKE_GENERATOR}
          -DEXECUTABLE=cplace_pipeline "-DEXPECT=verify: ok, collision-free"
          "-DRUN_ARGS=${CMAKE_CURRENT_SOURCE_DIR}/examples/cpp_pipeline/data|${CMAKE_BINARY_DIR}/example/dual_panda.urdf|1000|${CMAKE_CURRENT_SOURCE_DIR}/build/test-cache/roadmaps"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/cmake/consumer_test.cmake)
    endif()
  endif()
endif()
