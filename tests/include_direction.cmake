# The folders' dependencies point one way (README, architecture.md): io at the bottom; hw and
# learn on io; datasets and perception on hw and io; plan on all of them. A source file that
# includes a header of a folder it may not use breaks the layering silently (the libraries
# still link, everything being linked into the executables), so this script fails on it.
# Usage: cmake -DSOURCE_DIR=<repo root> -P include_direction.cmake
cmake_minimum_required(VERSION 3.20)
if(NOT DEFINED SOURCE_DIR)
  message(FATAL_ERROR "include_direction: pass -DSOURCE_DIR=<repository root>")
endif()

set(allowed_io io)
set(allowed_hw io hw)
set(allowed_learn io learn)
set(allowed_datasets io hw datasets)
set(allowed_perception io hw perception)
set(allowed_plan io hw learn datasets perception plan)
set(folders io hw learn datasets perception plan)

set(violations "")
set(checked 0)
foreach(folder IN LISTS folders)
  file(GLOB_RECURSE sources RELATIVE "${SOURCE_DIR}" "${SOURCE_DIR}/${folder}/*.h"
       "${SOURCE_DIR}/${folder}/*.cc")
  foreach(source IN LISTS sources)
    math(EXPR checked "${checked} + 1")
    file(STRINGS "${SOURCE_DIR}/${source}" includes REGEX "^#include \"[a-z_]+/")
    # The ISA firewall (CMakeLists.txt): PCL only in *_baseline.cc files, built at baseline x86-64,
    # and their headers free of Eigen, whose types are laid out differently in the two worlds.
    file(STRINGS "${SOURCE_DIR}/${source}" pcl_includes REGEX "^#include <pcl/")
    if(pcl_includes AND NOT source MATCHES "_baseline\\.cc$")
      list(APPEND violations "${source} includes PCL: only *_baseline.cc files may (the ISA firewall)")
    endif()
    if(source MATCHES "_baseline\\.h$")
      file(STRINGS "${SOURCE_DIR}/${source}" eigen_includes REGEX "^#include <(Eigen|pcl)/")
      if(eigen_includes)
        list(APPEND violations "${source} includes Eigen or PCL: a *_baseline.h passes PODs only")
      endif()
    endif()
    # libstdc++ 12's temporary buffer ignores over-alignment (io/stable_sort.h): with AVX a stable
    # sort of a struct holding a fixed-size Eigen member faults.
    file(STRINGS "${SOURCE_DIR}/${source}" unaligned_sorts
         REGEX "std::(stable_sort|stable_partition|inplace_merge)\\(")
    if(unaligned_sorts AND NOT source STREQUAL "io/stable_sort.h")
      list(APPEND violations "${source} calls std::stable_sort & co.: use io::StableSort")
    endif()
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^#include \"([a-z_]+)/.*" "\\1" target "${line}")
      if(NOT target IN_LIST folders)
        continue()  # a third-party header laid out in folders
      endif()
      if(NOT target IN_LIST allowed_${folder})
        string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" header "${line}")
        list(JOIN allowed_${folder} ", " allowed)
        list(APPEND violations "${source} includes ${header}: ${folder}/ may use only ${allowed}")
      endif()
    endforeach()
  endforeach()
endforeach()

if(checked EQUAL 0)
  message(FATAL_ERROR "include_direction: no sources under ${SOURCE_DIR}")
endif()
list(LENGTH violations n)
if(n GREATER 0)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "include_direction: ${n} include(s) against the folders' direction:\n  ${text}")
endif()
message(STATUS "include_direction: ${checked} files, every include points down")
