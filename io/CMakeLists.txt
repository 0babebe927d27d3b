# io: file formats, manifests, atomic writers, the stage scaffolding. The bottom of the stack.
bodyspace_folder_library(io DEPS Eigen3::Eigen nlohmann_json::nlohmann_json CLI11::CLI11
                         spdlog::spdlog OpenSSL::Crypto SQLite::SQLite3 bodyspace_pcl ${OpenCV_LIBS})
target_compile_definitions(bodyspace_io PRIVATE
  BODYSPACE_DEFAULT_DATA_DIR="${BODYSPACE_DATA_DIR}"
  BODYSPACE_CODE_VERSION="${BODYSPACE_GIT_VERSION}")
# The front: `bodyspace <stage>` runs bodyspace-<stage> from its own directory (git style).
add_executable(bodyspace ${CMAKE_CURRENT_SOURCE_DIR}/front/bodyspace_main.cc)
target_link_libraries(bodyspace PRIVATE bodyspace_io)
target_compile_definitions(bodyspace PRIVATE BODYSPACE_VERSION="${PROJECT_VERSION}-${BODYSPACE_GIT_VERSION}")
