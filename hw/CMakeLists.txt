# hw: robots, gripper, camera and cell; true kinematics and the simulator. Never includes learn/.
# TinyXML (Debian libtinyxml-dev, urdfdom's own XML library) prints the calibrated URDFs that
# urdfdom's exporter builds.
find_library(TINYXML_LIBRARY tinyxml REQUIRED)
find_path(TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
# assimp (Debian libassimp-dev) reads the descriptions' collision meshes (hw/mesh_import.h).
find_package(assimp REQUIRED)
bodyspace_folder_library(hw DEPS bodyspace_io urdfdom::urdfdom_model embree ${OpenCV_LIBS}
                         ${TINYXML_LIBRARY} assimp::assimp)
target_include_directories(bodyspace_hw SYSTEM PRIVATE ${TINYXML_INCLUDE_DIR})
