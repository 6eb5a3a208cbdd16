# A downstream project: finds an installed cplace and links cplace::core.
#   cmake -S examples/cpp_consumer -B build/consumer -DCMAKE_PREFIX_PATH=/where/cplace/is/installed
cmake_minimum_required(VERSION 3.22)
project(cplace_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(cplace 0.1 CONFIG REQUIRED)

add_executable(cplace_consumer main.cpp)
target_link_libraries(cplace_consumer PRIVATE cplace::core)
