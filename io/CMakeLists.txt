# io: file formats, manifests, atomic writers, the stage scaffolding. The bottom of the stack.
# The PCD reader and writer are io's one PCL user, in pcd_baseline.cc (CMakeLists.txt: the ISA
# firewall).
bodyspace_folder_library(io DEPS Eigen3::Eigen nlohmann_json::nlohmann_json CLI11::CLI11
                         spdlog::spdlog yaml-cpp OpenSSL::Crypto SQLite::SQLite3 ${OpenCV_LIBS}
                         BASELINE_DEPS bodyspace_pcl)
target_compile_definitions(bodyspace_io PRIVATE
  BODYSPACE_DEFAULT_DATA_DIR="${BODYSPACE_DATA_DIR}")
# The code version of every manifest, from `git describe` at build (not configure) time.
set(BODYSPACE_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/io/code_version.h)
add_custom_target(bodyspace_code_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${BODYSPACE_VERSION_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/code_version.cmake
  BYPRODUCTS ${BODYSPACE_VERSION_HEADER}
  COMMENT "code version")
add_dependencies(bodyspace_io bodyspace_code_version)
target_include_directories(bodyspace_io PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The front: `bodyspace <stage>` runs bodyspace-<stage> from its own directory (git style).
add_executable(bodyspace ${CMAKE_CURRENT_SOURCE_DIR}/front/bodyspace_main.cc)
target_link_libraries(bodyspace PRIVATE bodyspace_io)
target_compile_definitions(bodyspace PRIVATE BODYSPACE_PROJECT_VERSION="${PROJECT_VERSION}")
# three.js for the replay pages (io/replay_page.h), from the npm registry at build time and
# compiled in; without npm or the registry the pages fall back to a 2D canvas.
set(BODYSPACE_THREEJS_VERSION 0.158.0)
option(BODYSPACE_THREEJS "Inline three.js from the npm registry into replay pages" ON)
set(BODYSPACE_NPM "")
if(BODYSPACE_THREEJS)
  find_program(BODYSPACE_NPM_PROGRAM npm)
  if(BODYSPACE_NPM_PROGRAM)
    set(BODYSPACE_NPM ${BODYSPACE_NPM_PROGRAM})
  else()
    message(STATUS "npm not found: replay pages will use their 2D canvas, not three.js")
  endif()
endif()
set(BODYSPACE_THREEJS_CC ${CMAKE_CURRENT_BINARY_DIR}/generated/io/three_js.cc)
add_custom_command(
  OUTPUT ${BODYSPACE_THREEJS_CC}
  COMMAND ${CMAKE_COMMAND} -DNPM=${BODYSPACE_NPM} -DVERSION=${BODYSPACE_THREEJS_VERSION}
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/three -DOUT=${BODYSPACE_THREEJS_CC}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/three_js.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/three_js.cmake
  COMMENT "three.js ${BODYSPACE_THREEJS_VERSION} from the npm registry")
target_sources(bodyspace_io PRIVATE ${BODYSPACE_THREEJS_CC})
