cmake_minimum_required(VERSION 3.25)
project(gtrs_bench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GTRS_BUILD_TESTS "Build the unit tests" ${PROJECT_IS_TOP_LEVEL})
option(GTRS_BUILD_PERF "Build the Google Benchmark programs in bench/perf" ${PROJECT_IS_TOP_LEVEL})
# The sanitizer build (scripts/sanitize.sh): AddressSanitizer and
# UndefinedBehaviorSanitizer on the modules without the simulator, the
# renderer and libtorch (core, metrics, scenarios, planner) and their unit
# tests, plus the libFuzzer targets of fuzz/ (clang).
option(GTRS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GTRS_LIGHT_MODULES "Only core, metrics, scenarios and planner (and their tests)" OFF)
option(GTRS_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(GTRS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(OpenSSL REQUIRED)

# Includes are written from the repository root ("metrics/epdms.h").
set(GTRS_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(metrics)
add_subdirectory(scenarios)
add_subdirectory(planner)
# Their torch-free and OpenCV-free parts (the dataset and checkpoint readers,
# the degradation spec grammar) are built in the light builds too.
add_subdirectory(planner/gtrs)
add_subdirectory(sim/render)
# Where the Python package gtrs_bench is put together in the build tree.
set(GTRS_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/gtrs_bench)
if(NOT GTRS_LIGHT_MODULES)
  add_subdirectory(planner/external)
  add_subdirectory(sim)
  add_subdirectory(sim/sumo)
  add_subdirectory(bench)
endif()
# The engine as a Python module (python/README.md); light and sanitizer
# builds leave it out.
if(NOT GTRS_LIGHT_MODULES AND NOT GTRS_SANITIZE)
  # Debian's interpreter (its python3-numpy) unless another is asked for.
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python of the gtrs_bench module")
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  add_subdirectory(python)
endif()
if(GTRS_FUZZ)
  add_subdirectory(fuzz)
endif()

if(GTRS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
