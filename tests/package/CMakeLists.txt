# package.consumer: the installed package as a consumer sees it. run_consumer.cmake installs
# this build into a scratch prefix (cmake --install), then configures consumer/ against it
# with -DCMAKE_PREFIX_PATH=<prefix> (same generator, compiler and build type as this build),
# builds it and runs it. Needs the whole build (every installed target) done first.
#
# Under HINFMC_SANITIZE the installed libraries are instrumented, so the consumer is
# compiled and linked with the same -fsanitize flags (and runs with leak checking off unless
# ASAN_OPTIONS says otherwise, as in scripts/sanitize).
set(consumer_cxx_flags "")
set(consumer_linker_flags "")
if(HINFMC_SANITIZE)
  set(consumer_cxx_flags "-fsanitize=address,undefined -fno-omit-frame-pointer")
  set(consumer_linker_flags "-fsanitize=address,undefined")
endif()
if(CMAKE_BUILD_TYPE)
  set(consumer_build_type ${CMAKE_BUILD_TYPE})
else()
  set(consumer_build_type Release)
endif()
add_test(NAME package.consumer
  COMMAND ${CMAKE_COMMAND}
    -DHINFMC_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DHINFMC_CONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DHINFMC_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    "-DHINFMC_GENERATOR=${CMAKE_GENERATOR}"
    -DHINFMC_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
    -DHINFMC_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DHINFMC_BUILD_TYPE=${consumer_build_type}
    "-DHINFMC_CXX_FLAGS=${consumer_cxx_flags}"
    "-DHINFMC_LINKER_FLAGS=${consumer_linker_flags}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(package.consumer PROPERTIES TIMEOUT 300 LABELS package)
