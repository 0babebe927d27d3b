#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace bodyspace::hw {

// The vertices and triangles of a mesh file (STL, COLLADA and whatever else assimp reads), in
// metres after the description's <mesh scale>, in the frame of the file.
struct ImportedMesh {
  std::string path;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;

  // Enclosed volume (m^3) by the divergence theorem; meaningful for a closed mesh only, and
  // taken as an absolute value, since some exporters wind every face inwards.
  double Volume() const;
};

// Reads a mesh through assimp with its scene graph flattened. COLLADA's up axis is ignored, as
// ROS tools do: a description's mesh is in its link's frame whatever the file declares. Throws
// Error naming the file when it cannot be read, holds no triangle, or is not finite, or when it
// spans more than 10 m (a mesh in millimetres without a <mesh scale>).
ImportedMesh ImportMesh(const std::string& path, const Eigen::Vector3d& scale);

// Resolves a URDF mesh filename: package://<package>/<rest> through `packages` (package name
// -> directory) and then ROS_PACKAGE_PATH (each entry holding <package>/ directly or being the
// package itself), file:// URIs, absolute paths, and paths relative to the URDF's directory.
// Throws Error naming the URDF and the package when it cannot be found.
std::string ResolveMeshPath(const std::string& filename, const std::string& urdf_path,
                            const std::map<std::string, std::string>& packages);

}  // namespace bodyspace::hw
