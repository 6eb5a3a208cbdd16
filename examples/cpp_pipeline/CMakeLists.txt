# The paper's perception and planning step from C++, against an installed cplace:
#   cmake -S examples/cpp_pipeline -B build/pipeline -DCMAKE_PREFIX_PATH=/where/cplace/is/installed
#   cmake --build build/pipeline
#   build/pipeline/cplace_pipeline examples/cpp_pipeline/data ROBOT.urdf 1000 ~/.cache/cplace/roadmaps
cmake_minimum_required(VERSION 3.22)
project(cplace_pipeline LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(cplace 0.1 CONFIG REQUIRED)

add_executable(cplace_pipeline main.cpp)
target_link_libraries(cplace_pipeline PRIVATE cplace::core)
