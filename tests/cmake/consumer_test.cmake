# ctest script: install cplace from CPLACE_BUILD_DIR into a scratch prefix, then build the
# downstream example in CONSUMER_SOURCE_DIR against that prefix with find_package(cplace), run its
# EXECUTABLE with RUN_ARGS (optional, separated by '|': add_test would split a ;-list) and check
# that its output matches EXPECT.
foreach(var CPLACE_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR EXECUTABLE EXPECT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "consumer_test.cmake needs -D${var}=...")
  endif()
endforeach()

string(REPLACE "|" ";" RUN_ARGS "${RUN_ARGS}")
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
run_step("configure ${EXECUTABLE}" ${CMAKE_COMMAND} -S "${CONSUMER_SOURCE_DIR}"
         -B "${WORK_DIR}/build" -G "${GENERATOR}" -DCMAKE_PREFIX_PATH=${prefix}
         -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
run_step("build ${EXECUTABLE}" ${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run_step("run ${EXECUTABLE}" "${WORK_DIR}/build/${EXECUTABLE}" ${RUN_ARGS})
message(STATUS "${EXECUTABLE} printed:\n${step_output}")
if(NOT step_output MATCHES "${EXPECT}")
  message(FATAL_ERROR "${EXECUTABLE} did not print '${EXPECT}'")
endif()
