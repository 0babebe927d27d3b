cmake_minimum_required(VERSION 3.25)
# C is enabled as well: PCL's CMake config pulls in VTK, whose targets name MPI::MPI_C.
project(bodyspace VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(BODYSPACE_WERROR "Treat compiler warnings as errors" OFF)
option(BODYSPACE_NATIVE "Tune for the building machine (-march=native)" ON)
option(BODYSPACE_BUILD_TESTS "Build the test suite" ON)
option(BODYSPACE_BUILD_BENCHMARKS "Build the benchmarks" ON)
# Instrumented builds, each in a build directory of its own (`make fuzz`, `make test-sanitize`,
# `make test-tsan`; README "Fuzzing and sanitizers"). BODYSPACE_SANITIZE=address is ASan + UBSan,
# =thread is TSan; BODYSPACE_FUZZ adds libFuzzer's coverage hooks to everything and builds the
# targets of tests/fuzz (clang only). UBSan does not recover, so any UB fails the test or target.
set(BODYSPACE_SANITIZE "" CACHE STRING "Sanitizers for every target: address (ASan + UBSan), thread (TSan) or empty")
option(BODYSPACE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; implies ASan + UBSan)" OFF)
if(BODYSPACE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BODYSPACE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(BODYSPACE_SANITIZE address)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(BODYSPACE_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(BODYSPACE_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT BODYSPACE_SANITIZE STREQUAL "")
  message(FATAL_ERROR "BODYSPACE_SANITIZE: address, thread or empty, not '${BODYSPACE_SANITIZE}'")
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12's -Wrestrict misfires on std::string concatenation at -O2/-O3 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
  # ... and -Wmaybe-uninitialized on Eigen's AVX-512 packet code inlined into callers
  # (avx512fintrin.h '__Y' may be used uninitialized), a known false positive.
  add_compile_options(-Wno-maybe-uninitialized)
  # ... and -Warray-bounds on the same code: a 512-bit unaligned load that Eigen guards by the
  # vector's size is reported against a 2- or 3-vector.
  add_compile_options(-Wno-array-bounds)
endif()
if(BODYSPACE_WERROR)
  add_compile_options(-Werror)
endif()
# Two instruction-set worlds (notebooks_docs/architecture.md, "The ISA firewall").
# Debian builds PCL, Orocos KDL and Ceres for baseline x86-64, where Eigen aligns to 16 bytes and
# allocates with plain malloc/free. Our code builds for the machine (-march=native: AVX-512
# where present), where Eigen aligns to 32 or 64 bytes and allocates with its own handmade
# aligned malloc (the original pointer stored before the block). A block allocated in one world
# and freed in the other corrupts the heap ("double free or corruption (out)" in PCL's RANSAC),
# and an inline Eigen function compiled in both worlds has one mangled name and two bodies.
# So:
# - Only the *_baseline.cc files include PCL. Each folder's *_baseline.cc files form a shared
#   library bodyspace_<folder>_baseline built with BODYSPACE_BASELINE_FLAGS; their headers
#   (*_baseline.h) pass plain buffers and PODs, never Eigen types (tests/include_direction.cmake
#   fails the suite otherwise).
# - Everything builds with hidden visibility: the baseline libraries' Eigen instantiations bind
#   inside them and never meet ours at link time, and our executables export none of our AVX
#   Eigen code, which would otherwise interpose on the weak Eigen::internal::aligned_malloc
#   that libpcl and liborocos-kdl export (nm -D), splitting their allocations between two
#   allocators.
# - io::CheckIsaFirewall() (io/isa_world.h) compares what each world was compiled for and
#   probes our allocator at start-up; a stage refuses to run when an assumption does not hold.
set(BODYSPACE_BASELINE_FLAGS -march=x86-64 -mtune=generic)
if(BODYSPACE_NATIVE)
  set(BODYSPACE_NATIVE_FLAGS -march=native)
else()
  # Binaries for another x86-64 machine: both worlds at the baseline ISA.
  set(BODYSPACE_NATIVE_FLAGS ${BODYSPACE_BASELINE_FLAGS})
endif()
add_compile_options(${BODYSPACE_NATIVE_FLAGS})
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)

# ---- System packages (Debian 12) -------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters segmentation search kdtree
             sample_consensus registration features)
find_package(urdfdom REQUIRED)
find_package(embree 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# yaml-cpp 0.7 (Debian libyaml-cpp-dev): the ROS trajectory YAML (io/ros_trajectory_writer.h).
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# SuiteSparse 5.12 ships no CMake config.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(bodyspace_cholmod INTERFACE)
target_include_directories(bodyspace_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(bodyspace_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

# OpenBLAS (Debian libopenblas-openmp-dev) for learn/'s dense kernels (learn/blas.h): the
# Levenberg-Marquardt's syrk, products and Cholesky. Its kernels are chosen at run time (AVX2,
# AVX-512); only learn/blas.cc sees its header, and it is called explicitly, never through
# EIGEN_USE_BLAS (learn/blas.h says why). Without it learn/ falls back to Eigen's kernels.
option(BODYSPACE_OPENBLAS "Use OpenBLAS for learn/'s dense kernels when it is installed" ON)
add_library(bodyspace_blas INTERFACE)
if(BODYSPACE_OPENBLAS)
  find_package(OpenBLAS CONFIG QUIET)
endif()
if(OpenBLAS_FOUND)
  message(STATUS "OpenBLAS ${OpenBLAS_VERSION}: ${OpenBLAS_LIBRARIES}")
  target_include_directories(bodyspace_blas SYSTEM INTERFACE ${OpenBLAS_INCLUDE_DIRS})
  target_link_libraries(bodyspace_blas INTERFACE ${OpenBLAS_LIBRARIES})
  target_compile_definitions(bodyspace_blas INTERFACE BODYSPACE_HAVE_OPENBLAS=1)
else()
  message(STATUS "OpenBLAS not used: learn/ runs Eigen's kernels")
endif()

# PCL exports plain variables; wrap them in one target so folders link it like the others.
add_library(bodyspace_pcl INTERFACE)
target_include_directories(bodyspace_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(bodyspace_pcl INTERFACE ${PCL_LIBRARIES})
target_compile_definitions(bodyspace_pcl INTERFACE ${PCL_DEFINITIONS})

# Where the built-in reference cell lives; BODYSPACE_DATA_DIR in the environment overrides it.
set(BODYSPACE_DATA_DIR "${CMAKE_SOURCE_DIR}/hw/data")

# ---- Helpers -------------------------------------------------------------------------------
# bodyspace_folder_library(<folder> DEPS ... [BASELINE_DEPS ...]): one static library per source
# folder from the folder's *.cc files; *_command.cc files become stage executables
# bodyspace-<stage>; *_baseline.cc files (the only ones that may include PCL) become the shared
# library bodyspace_<folder>_baseline, built for baseline x86-64 against BASELINE_DEPS only (it
# must not reach into our native static libraries: --no-undefined checks it).
function(bodyspace_folder_library folder)
  cmake_parse_arguments(ARG "" "" "DEPS;BASELINE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  file(GLOB commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cc)
  file(GLOB baseline_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_baseline.cc)
  if(commands)
    list(REMOVE_ITEM sources ${commands})
  endif()
  set(target bodyspace_${folder})
  if(baseline_sources)
    list(REMOVE_ITEM sources ${baseline_sources})
    add_library(${target}_baseline SHARED ${baseline_sources})
    target_include_directories(${target}_baseline PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_options(${target}_baseline PRIVATE ${BODYSPACE_BASELINE_FLAGS})
    # Debian's PCL allocates with plain malloc; Eigen would stop assuming so under ASan.
    target_compile_definitions(${target}_baseline PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1
                                                          BODYSPACE_BASELINE_WORLD=1)
    # Under clang's sanitizers a shared library leaves __asan_*, __ubsan_* and __sanitizer_cov_*
    # to the runtime linked into the executable, so --no-undefined would refuse it; the
    # uninstrumented builds keep the check.
    if(BODYSPACE_SANITIZE STREQUAL "")
      target_link_options(${target}_baseline PRIVATE -Wl,--no-undefined)
    endif()
    target_link_libraries(${target}_baseline PRIVATE ${ARG_BASELINE_DEPS})
    list(APPEND ARG_DEPS ${target}_baseline)
  endif()
  if(sources)
    add_library(${target} STATIC ${sources})
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} PUBLIC ${ARG_DEPS})
  else()
    # A folder whose code has not landed yet still takes part in the dependency graph.
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} INTERFACE ${ARG_DEPS})
  endif()
  foreach(cmd ${commands})
    get_filename_component(name ${cmd} NAME_WE)
    string(REGEX REPLACE "_command$" "" stage ${name})
    string(REPLACE "_" "-" stage ${stage})
    add_executable(bodyspace-${stage} ${cmd})
    target_link_libraries(bodyspace-${stage} PRIVATE ${target})
    set_property(GLOBAL APPEND PROPERTY BODYSPACE_STAGES bodyspace-${stage})
  endforeach()
endfunction()

add_subdirectory(io)
add_subdirectory(hw)
add_subdirectory(learn)
add_subdirectory(datasets)
add_subdirectory(perception)
add_subdirectory(plan)

if(BODYSPACE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_custom_target(benchmarks)
endif()

if(BODYSPACE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(BODYSPACE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

