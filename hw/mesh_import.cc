#include "hw/mesh_import.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "io/error.h"
#include "io/path_check.h"

namespace bodyspace::hw {
namespace fs = std::filesystem;

namespace {

// No robot link is this long; a mesh that is was exported in millimetres.
constexpr double kMaxMeshSpan = 10.0;  // m

void Collect(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent,
             ImportedMesh* out) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int first = static_cast<int>(out->vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = transform * mesh.mVertices[v];
      out->vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      out->triangles.emplace_back(first + static_cast<int>(face.mIndices[0]),
                                  first + static_cast<int>(face.mIndices[1]),
                                  first + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    Collect(scene, *node.mChildren[c], transform, out);
}

std::vector<std::string> Split(const std::string& s, char separator) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, separator);) {
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

}  // namespace

double ImportedMesh::Volume() const {
  double six_v = 0.0;
  for (const Eigen::Vector3i& t : triangles) {
    six_v += vertices[t[0]].dot(vertices[t[1]].cross(vertices[t[2]]));
  }
  return std::abs(six_v) / 6.0;
}

ImportedMesh ImportMesh(const std::string& path, const Eigen::Vector3d& scale) {
  if (!scale.allFinite() || scale.minCoeff() <= 0.0) {
    throw Error(path + ": the mesh scale must be positive and finite");
  }
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw Error(path + ": cannot read the mesh (assimp: " + importer.GetErrorString() + ")");
  }
  ImportedMesh mesh;
  mesh.path = path;
  Collect(*scene, *scene->mRootNode, aiMatrix4x4(), &mesh);
  if (mesh.triangles.empty()) throw Error(path + ": the mesh holds no triangle");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (Eigen::Vector3d& v : mesh.vertices) {
    v = v.cwiseProduct(scale);
    if (!v.allFinite()) throw Error(path + ": the mesh has a vertex that is not finite");
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double span = (hi - lo).maxCoeff();
  if (span > kMaxMeshSpan) {
    std::ostringstream s;
    s << path << ": the mesh spans " << span
      << " m; a description's meshes are in metres (give <mesh scale=\"0.001 0.001 0.001\"/> for "
         "millimetres)";
    throw Error(s.str());
  }
  return mesh;
}

std::string ResolveMeshPath(const std::string& filename, const std::string& urdf_path,
                            const std::map<std::string, std::string>& packages) {
  const std::string package_scheme = "package://";
  const std::string file_scheme = "file://";
  fs::path resolved;
  if (filename.rfind(package_scheme, 0) == 0) {
    const std::string rest = filename.substr(package_scheme.size());
    const std::size_t slash = rest.find('/');
    if (slash == std::string::npos || slash == 0) {
      throw Error(urdf_path + ": mesh '" + filename + "' names no package");
    }
    const std::string package = rest.substr(0, slash);
    const std::string inside = rest.substr(slash + 1);
    if (const auto it = packages.find(package); it != packages.end()) {
      resolved = fs::path(it->second) / inside;
    } else if (const char* env = std::getenv("ROS_PACKAGE_PATH"); env != nullptr) {
      for (const std::string& dir : Split(env, ':')) {
        for (const fs::path& candidate : {fs::path(dir) / package, fs::path(dir)}) {
          if (candidate.filename() == package &&
              io::PathProblem(candidate, io::PathKind::kDirectory).empty()) {
            resolved = candidate / inside;
            break;
          }
        }
        if (!resolved.empty()) break;
      }
    }
    if (resolved.empty()) {
      throw Error(urdf_path + ": mesh '" + filename + "': package '" + package +
                  "' is neither in the cell file's \"packages\" nor on ROS_PACKAGE_PATH");
    }
  } else if (filename.rfind(file_scheme, 0) == 0) {
    resolved = filename.substr(file_scheme.size());
  } else {
    resolved = filename;
    if (resolved.is_relative()) resolved = fs::path(urdf_path).parent_path() / resolved;
  }
  if (const std::string problem = io::PathProblem(resolved, io::PathKind::kFile);
      !problem.empty()) {
    throw Error(urdf_path + ": mesh '" + filename + "' resolves to " + resolved.string() +
                ", which " + problem);
  }
  return resolved.string();
}

}  // namespace bodyspace::hw
