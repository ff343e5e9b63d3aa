# cmake -P script of the ctest test package.consumer (see CMakeLists.txt here): install the
# build into a scratch prefix, configure, build and run consumer/ against that prefix.
# Every step's output goes to the test log; the first failing step fails the test.
foreach(variable HINFMC_BUILD_DIR HINFMC_CONSUMER_SOURCE_DIR HINFMC_WORK_DIR HINFMC_GENERATOR
                 HINFMC_CXX_COMPILER HINFMC_BUILD_TYPE)
  if(NOT DEFINED ${variable} OR "${${variable}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${variable}=... is required")
  endif()
endforeach()

set(prefix ${HINFMC_WORK_DIR}/prefix)
set(build ${HINFMC_WORK_DIR}/build)
file(REMOVE_RECURSE ${HINFMC_WORK_DIR})

function(step name)
  string(TIMESTAMP start "%s")
  message(STATUS "package.consumer: ${name}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result)
  string(TIMESTAMP end "%s")
  math(EXPR seconds "${end} - ${start}")
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "package.consumer: ${name} failed (${result}) after ${seconds} s")
  endif()
  message(STATUS "package.consumer: ${name} done in ${seconds} s")
endfunction()

step("install into ${prefix}" ${CMAKE_COMMAND} --install ${HINFMC_BUILD_DIR} --prefix ${prefix})

set(configure ${CMAKE_COMMAND} -S ${HINFMC_CONSUMER_SOURCE_DIR} -B ${build}
  -G ${HINFMC_GENERATOR}
  -DCMAKE_BUILD_TYPE=${HINFMC_BUILD_TYPE}
  -DCMAKE_CXX_COMPILER=${HINFMC_CXX_COMPILER}
  -DCMAKE_PREFIX_PATH=${prefix}
  -DHINFMC_EXPECTED_DIR=${prefix}/lib/cmake/hinfmc
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  "-DCMAKE_CXX_FLAGS=${HINFMC_CXX_FLAGS}"
  "-DCMAKE_EXE_LINKER_FLAGS=${HINFMC_LINKER_FLAGS}")
if(HINFMC_MAKE_PROGRAM)
  list(APPEND configure -DCMAKE_MAKE_PROGRAM=${HINFMC_MAKE_PROGRAM})
endif()
step("configure the consumer" ${configure})
step("build the consumer" ${CMAKE_COMMAND} --build ${build} --config ${HINFMC_BUILD_TYPE} --parallel 2)

if(EXISTS ${build}/hinfmc_consumer)
  set(consumer ${build}/hinfmc_consumer)
else()
  set(consumer ${build}/${HINFMC_BUILD_TYPE}/hinfmc_consumer)
endif()
# Sanitized builds: Simbody, OpenMPI and MUMPS keep process-lifetime allocations (see
# scripts/sanitize), so leak checking is off unless the caller chose otherwise.
if(NOT DEFINED ENV{ASAN_OPTIONS})
  set(ENV{ASAN_OPTIONS} detect_leaks=0)
endif()
step("run the consumer" ${consumer})
