# plan: PMP reaching, target selection, collision anticipation, cooperation, programs; the
# engineered baseline (Orocos KDL inverse kinematics on the true robot description), the exact
# reference scheduler and the planner benchmark.
find_package(orocos_kdl QUIET CONFIG)
if(orocos_kdl_FOUND)
  # Debian's config names the library without a target; resolve it to a path.
  find_library(BODYSPACE_KDL_LIBRARY NAMES ${orocos_kdl_LIBRARIES} orocos-kdl REQUIRED)
  find_path(BODYSPACE_KDL_INCLUDE_DIR kdl/chainiksolverpos_lma.hpp
            HINTS ${orocos_kdl_INCLUDE_DIRS} REQUIRED)
else()
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(BODYSPACE_KDL_PC orocos-kdl)
  find_library(BODYSPACE_KDL_LIBRARY NAMES orocos-kdl HINTS ${BODYSPACE_KDL_PC_LIBRARY_DIRS})
  find_path(BODYSPACE_KDL_INCLUDE_DIR kdl/chainiksolverpos_lma.hpp
            HINTS ${BODYSPACE_KDL_PC_INCLUDE_DIRS})
  if(NOT BODYSPACE_KDL_LIBRARY OR NOT BODYSPACE_KDL_INCLUDE_DIR)
    message(FATAL_ERROR "Orocos KDL not found: install the Debian package liborocos-kdl-dev "
                        "(make deps does)")
  endif()
endif()
add_library(bodyspace_kdl INTERFACE)
target_include_directories(bodyspace_kdl SYSTEM INTERFACE ${BODYSPACE_KDL_INCLUDE_DIR})
target_link_libraries(bodyspace_kdl INTERFACE ${BODYSPACE_KDL_LIBRARY})

bodyspace_folder_library(plan DEPS bodyspace_learn bodyspace_perception bodyspace_datasets
                         bodyspace_hw bodyspace_io bodyspace_kdl urdfdom::urdfdom_model)
