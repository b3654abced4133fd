cmake_minimum_required(VERSION 3.18)
project(lsp VERSION 0.1.0 LANGUAGES CXX)

# Logic-Skill Programming: TT skill library trainer, planner daemon and benchmarks.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (default Release)" FORCE)
endif()

option(LSP_NATIVE "Compile with -march=native (not portable)" OFF)
option(LSP_BUILD_TESTS "Build the Catch2 test suite" ON)
option(LSP_WITH_TORCH "Build the SAC/PPO baselines if libtorch is found" ON)
# Each library as a few large translation units: a cold build parses the common headers (Eigen,
# nlohmann-json, spdlog, CLI11) a few times instead of once per file. scripts/build.sh turns it on;
# off, an edit recompiles one file instead of its batch.
option(LSP_UNITY_BUILD "Compile unity translation units (faster cold builds)" OFF)
set(CMAKE_UNITY_BUILD ${LSP_UNITY_BUILD})

add_compile_options(-Wall -Wextra)
if(LSP_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(common)
add_subdirectory(trainer)
add_subdirectory(planner)

if(LSP_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
