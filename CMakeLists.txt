cmake_minimum_required(VERSION 3.25)
project(maglev_hil VERSION 0.1.0 LANGUAGES CXX)

# Which source a recording was made with: recorded in its "software" metadata. Read when CMake
# configures (a build after new commits without a re-configure keeps the older description).
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE MAGLEV_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT MAGLEV_GIT_DESCRIBE)
  set(MAGLEV_GIT_DESCRIBE "no-git")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Warnings as errors for our code only; generated and third-party headers are
# included as SYSTEM so their warnings do not break the build.
add_library(maglev_warnings INTERFACE)
target_compile_options(maglev_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)

# The libFuzzer build of tests/fuzz (tests/fuzz/run.sh, its own build dir): clang instruments
# every library for coverage and ASan/UBSan, so a fault found inside a loader is reported where
# it happens; any UB aborts, so the fuzzer counts it. Off in the normal build, which replays the
# corpora with gcc instead.
option(MAGLEV_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(MAGLEV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MAGLEV_FUZZ needs clang (libFuzzer); configure with CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Beast/Asio, header-only: the dashboard gateway

set(MAGLEV_SOURCE_DIR ${CMAKE_SOURCE_DIR})
add_compile_definitions(MAGLEV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

enable_testing()

# The controller SDK's targets and maglev_add_controller_plugin(), as installed (issue 17).
include(cmake/sdk.cmake)

add_subdirectory(idl)
add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(transport)
add_subdirectory(plant_server)
add_subdirectory(controller_node)
add_subdirectory(supervisor)
add_subdirectory(tools)
add_subdirectory(dashboard)
add_subdirectory(bench)
# Programs written against the project's documents, not its code (each says which document).
add_subdirectory(examples/raw_dds_controller)
add_subdirectory(tests)

include(cmake/install.cmake)
include(cmake/package.cmake)
