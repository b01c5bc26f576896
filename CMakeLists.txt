cmake_minimum_required(VERSION 3.22)
project(cfverify VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CFVERIFY_BUILD_TESTS "Build the unit tests" ON)
option(CFVERIFY_BUILD_BENCHMARKS "Build the benchmarks under bench/" ON)
option(CFVERIFY_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(CFVERIFY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CFVERIFY_TSAN "Build with ThreadSanitizer (the parallel paths)" OFF)
option(CFVERIFY_FUZZ "Also build the libFuzzer targets under fuzz/ (Clang; implies the sanitizers)" OFF)

# Never a CPU-specific -march flag: KDL's solvers crash on an Eigen alignment mismatch with the
# distribution's build (see docs/dependencies.md).
add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12 warns -Wrestrict inside libstdc++ for `"literal" + std::string` (GCC bug 105329, a
# false positive fixed in GCC 13); it would fail -Werror builds on Debian 12.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(CFVERIFY_WERROR)
  add_compile_options(-Werror)
endif()
if(CFVERIFY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CFVERIFY_FUZZ needs Clang (CXX=clang++); scripts/fuzz.sh sets it")
  endif()
  set(CFVERIFY_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(CFVERIFY_SANITIZE AND CFVERIFY_TSAN)
  message(FATAL_ERROR "CFVERIFY_SANITIZE and CFVERIFY_TSAN exclude each other")
endif()
if(CFVERIFY_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(CFVERIFY_SANITIZE)
  # Under ASan, Eigen stops trusting glibc's malloc alignment and switches to its own aligned
  # allocator, while Debian's KDL was built with plain malloc: blocks crossing into KDL would be
  # freed by the wrong allocator. glibc's malloc is 16-byte aligned on x86-64; say so.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if((CFVERIFY_SANITIZE OR CFVERIFY_TSAN) AND NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  # Line tables are all the sanitizers' reports need (a file and line in every frame); full
  # debug information of the Eigen-heavy files makes them compile 1.5 times slower.
  add_compile_options(-g1)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(fcl REQUIRED)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
include(cmake/cfverify_ompl.cmake)

# Data shipped with the repository (meshes, robots), used by tests, benchmarks and the demo.
set(CFVERIFY_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

if(CFVERIFY_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

include(cmake/cfverify_helpers.cmake)

add_subdirectory(src/cfverify/common)
add_subdirectory(src/cfverify/geometry)
add_subdirectory(src/cfverify/contact)
add_subdirectory(src/cfverify/robot)
add_subdirectory(src/cfverify/control)
add_subdirectory(src/cfverify/io)
add_subdirectory(src/cfverify/graph)
add_subdirectory(src/cfverify/scenario)
add_subdirectory(src/cfverify/verify)
add_subdirectory(src/cfverify/plan)
add_subdirectory(src/cfverify/viewer)
add_subdirectory(apps/cfverify)
add_subdirectory(fuzz)
option(CFVERIFY_BUILD_PYTHON "Build the Python module (python/)" ON)
if(CFVERIFY_BUILD_PYTHON AND NOT CFVERIFY_SANITIZE AND NOT CFVERIFY_TSAN AND NOT CFVERIFY_FUZZ)
  add_subdirectory(python)
endif()
if(CFVERIFY_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# ---- Install: the layers' static libraries, their headers and the command line, with a CMake
# package (find_package(cfverify), targets cfverify::<layer>) ----
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
get_property(cfverify_libraries GLOBAL PROPERTY CFVERIFY_LIBRARIES)
install(TARGETS ${cfverify_libraries} EXPORT cfverifyTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS cfverify RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY src/cfverify DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h"
        PATTERN "*_test.h" EXCLUDE PATTERN "test_*.h" EXCLUDE PATTERN "testing.h" EXCLUDE)
set(cfverify_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/cfverify)
install(EXPORT cfverifyTargets NAMESPACE cfverify:: DESTINATION ${cfverify_cmake_dir})
configure_package_config_file(cmake/cfverifyConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/cfverifyConfig.cmake
                              INSTALL_DESTINATION ${cfverify_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cfverifyConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cfverifyConfig.cmake
              ${PROJECT_BINARY_DIR}/cfverifyConfigVersion.cmake cmake/cfverify_ompl.cmake
        DESTINATION ${cfverify_cmake_dir})

# A consumer project built against a fresh install (examples/consumer). Not in the sanitizer
# builds, whose libraries need the sanitizers' flags in every program that links them.
if(CFVERIFY_BUILD_TESTS AND NOT CFVERIFY_SANITIZE AND NOT CFVERIFY_TSAN)
  add_test(NAME install_consumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${PROJECT_BINARY_DIR}/install_consumer
                   -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
                   -P ${PROJECT_SOURCE_DIR}/cmake/consumer_test.cmake)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
endif()
