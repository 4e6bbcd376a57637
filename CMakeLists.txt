cmake_minimum_required(VERSION 3.25)
project(unfold VERSION 0.1.0 LANGUAGES CXX)

# C++23 for std::expected (g++ 12's libstdc++ has it); the rest of the code is plain C++20.
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(UNFOLD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(UNFOLD_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; see scripts/fuzz.sh)" OFF)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(draco REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)  # core/io compiles its implementation
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)  # the tests decode PNG previews
find_library(STB_LIBRARY NAMES stb REQUIRED)

# SuiteSparse (CHOLMOD, UMFPACK) and draco link from the static archives their Debian -dev packages ship:
# resolved at link time, they spare every process start the dynamic loader's symbol lookups (about 2 ms of
# the 58 ms `unfold local` takes on a 5k-triangle mesh). An archive names none of its dependencies, so
# unfold_suitesparse lists them, in link order: METIS, then BLAS and LAPACK through unfold_lazy_blas
# (core/param/lazy_blas.cpp: loaded on first use, so that no process start pays for OpenBLAS), OpenMP.
foreach(lib umfpack cholmod amd camd colamd ccolamd suitesparseconfig)
  string(TOUPPER ${lib} name)
  find_library(${name}_ARCHIVE NAMES lib${lib}.a REQUIRED)
  list(APPEND SUITESPARSE_ARCHIVES ${${name}_ARCHIVE})
endforeach()
find_library(METIS_LIBRARY NAMES metis libmetis.so.5 REQUIRED)  # libmetis5 ships no libmetis.so link
find_package(OpenMP REQUIRED COMPONENTS CXX)
add_library(unfold_suitesparse INTERFACE)
target_include_directories(unfold_suitesparse SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(unfold_suitesparse INTERFACE ${SUITESPARSE_ARCHIVES} ${METIS_LIBRARY} unfold_lazy_blas
  OpenMP::OpenMP_CXX m)
find_library(DRACO_ARCHIVE NAMES libdraco.a REQUIRED)
add_library(unfold_draco INTERFACE)
target_include_directories(unfold_draco SYSTEM INTERFACE $<TARGET_PROPERTY:draco::draco,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(unfold_draco INTERFACE ${DRACO_ARCHIVE} Threads::Threads)

# Warnings for our own targets only.
add_library(unfold_warnings INTERFACE)
target_compile_options(unfold_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(pool)
add_subdirectory(server)
add_subdirectory(client)

if(UNFOLD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(UNFOLD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
