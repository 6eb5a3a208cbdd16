# ctest script: install cplace from CPLACE_BUILD_DIR into a scratch prefix, then build and run
# the downstream example in CONSUMER_SOURCE_DIR against that prefix with find_package(cplace).
foreach(var CPLACE_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "consumer_test.cmake needs -D${var}=...")
  endif()
endforeach()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "${what} failed (${result}):\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

run_step("install cplace" ${CMAKE_COMMAND} --install "${CPLACE_BUILD_DIR}" --prefix "${prefix}")
if(NOT EXISTS "${prefix}/lib/cmake/cplace/cplaceConfig.cmake")
  message(FATAL_ERROR "install did not produce lib/cmake/cplace/cplaceConfig.cmake")
endif()
run_step("configure consumer" ${CMAKE_COMMAND} -S "${CONSUMER_SOURCE_DIR}" -B "${WORK_DIR}/build"
         -G "${GENERATOR}" -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
run_step("build consumer" ${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run_step("run consumer" "${WORK_DIR}/build/cplace_consumer")
message(STATUS "consumer printed:\n${step_output}")
if(NOT step_output MATCHES "round trip ok")
  message(FATAL_ERROR "consumer did not report a successful round trip")
endif()
