#include "tendril/model/io/mesh_loader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <sys/stat.h>

#include <array>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "tendril/model/vertex_welder.h"

#ifndef TENDRIL_DEFAULT_DATA_PATH
#define TENDRIL_DEFAULT_DATA_PATH "/usr/share/assimp/models"
#endif

namespace tendril::planner {
namespace {

bool IsRegularFile(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string JoinPath(const std::string& dir, const std::string& rel) {
  if (dir.empty()) return rel;
  if (dir.back() == '/') return dir + rel;
  return dir + "/" + rel;
}

Eigen::Matrix4d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4,
      m.d1, m.d2, m.d3, m.d4;
  return out;
}

bool IsTriangleMesh(const aiMesh* mesh) {
  return mesh != nullptr && (mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE);
}

// Triangle soup in W, before welding.
struct Soup {
  std::vector<Eigen::Vector3d> corners;  // 3 per triangle.
};

// Appends the triangles of `mesh`, each vertex mapped by X_WM (homogeneous).
void AppendMesh(const aiMesh* mesh, const Eigen::Matrix4d& X_WM, Soup* soup) {
  for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
    const aiFace& face = mesh->mFaces[f];
    if (face.mNumIndices != 3) continue;  // Points and lines are ignored.
    for (int k = 0; k < 3; ++k) {
      const aiVector3D& v = mesh->mVertices[face.mIndices[k]];
      const Eigen::Vector4d p(v.x, v.y, v.z, 1.0);
      soup->corners.push_back((X_WM * p).head<3>());
    }
  }
}

// Collects every triangle mesh once per instancing node, with that node's
// full transform.
void CollectNode(const aiScene* scene, const aiNode* node,
                 const Eigen::Matrix4d& X_WParent, Soup* soup,
                 std::vector<bool>* referenced) {
  const Eigen::Matrix4d X_WN = X_WParent * ToEigen(node->mTransformation);
  for (unsigned i = 0; i < node->mNumMeshes; ++i) {
    const unsigned index = node->mMeshes[i];
    if (index >= scene->mNumMeshes) continue;
    (*referenced)[index] = true;
    if (IsTriangleMesh(scene->mMeshes[index])) {
      AppendMesh(scene->mMeshes[index], X_WN, soup);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) {
    CollectNode(scene, node->mChildren[c], X_WN, soup, referenced);
  }
}

// Welds near-identical corners and drops degenerate triangles.
TriangleMesh Weld(const Soup& soup) {
  TriangleMesh out;
  if (soup.corners.empty()) return out;
  Eigen::AlignedBox3d box;
  for (const auto& p : soup.corners) box.extend(p);
  const double diag = box.diagonal().norm();
  const double tol = diag > 0.0 ? 1e-7 * diag : 1e-300;

  // The project's one welder; its representatives, renumbered densely in
  // the order they first appear, are the mesh's vertices.
  const std::vector<int> rep =
      WeldVertices(soup.corners, diag > 0.0 ? tol : 0.0);
  std::vector<int> index_of(soup.corners.size());
  for (std::size_t i = 0; i < soup.corners.size(); ++i) {
    if (rep[i] == static_cast<int>(i)) {
      index_of[i] = out.num_vertices();
      out.vertices.push_back(soup.corners[i]);
    } else {
      index_of[i] = index_of[rep[i]];
    }
  }

  // Zero area: the cross product vanishes to rounding.
  const double min_cross = 1e-14 * diag * diag;
  std::vector<Eigen::Vector3i> tris;
  std::vector<bool> used(out.vertices.size(), false);
  for (std::size_t t = 0; t + 2 < index_of.size(); t += 3) {
    const Eigen::Vector3i tri(index_of[t], index_of[t + 1], index_of[t + 2]);
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
    const Eigen::Vector3d& a = out.vertices[tri[0]];
    const Eigen::Vector3d& b = out.vertices[tri[1]];
    const Eigen::Vector3d& c = out.vertices[tri[2]];
    if ((b - a).cross(c - a).norm() <= min_cross) continue;
    tris.push_back(tri);
    for (int k = 0; k < 3; ++k) used[tri[k]] = true;
  }

  // Drop vertices no triangle uses (e.g. those only degenerate ones had).
  std::vector<int> remap(out.vertices.size(), -1);
  std::vector<Eigen::Vector3d> kept;
  for (std::size_t v = 0; v < out.vertices.size(); ++v) {
    if (!used[v]) continue;
    remap[v] = static_cast<int>(kept.size());
    kept.push_back(out.vertices[v]);
  }
  out.vertices = std::move(kept);
  for (auto& tri : tris) {
    for (int k = 0; k < 3; ++k) tri[k] = remap[tri[k]];
  }
  out.triangles = std::move(tris);
  out.SetAllVisible();
  return out;
}

}  // namespace

std::vector<std::string> MeshSearchFolders() {
  const char* env = std::getenv("TENDRIL_DATA_PATH");
  std::string list =
      (env != nullptr && env[0] != '\0') ? env : TENDRIL_DEFAULT_DATA_PATH;
  std::vector<std::string> folders;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ':')) {
    if (!item.empty()) folders.push_back(item);
  }
  return folders;
}

std::string ResolveMeshPath(const std::string& path,
                            const std::string& base_dir) {
  if (path.empty())
    throw MeshError(MeshError::Reason::kNotFound, "mesh path is empty");
  if (path.front() == '/') {
    if (IsRegularFile(path)) return path;
    throw MeshError(MeshError::Reason::kNotFound,
                    "mesh file '" + path + "' not found");
  }
  std::vector<std::string> tried;
  if (!base_dir.empty()) tried.push_back(base_dir);
  for (const auto& folder : MeshSearchFolders()) tried.push_back(folder);
  if (base_dir.empty()) {
    // No scene folder: the working directory stands in for it.
    tried.insert(tried.begin(), ".");
  }
  for (const auto& folder : tried) {
    const std::string candidate = JoinPath(folder, path);
    if (IsRegularFile(candidate)) return candidate;
  }
  std::string where;
  for (const auto& folder : tried)
    where += (where.empty() ? "" : ", ") + folder;
  throw MeshError(
      MeshError::Reason::kNotFound,
      "mesh file '" + path + "' not found (looked in: " + where + ")");
}

TriangleMesh LoadMesh(const MeshRequest& request, std::string* resolved_path) {
  const std::string file = ResolveMeshPath(request.path, request.base_dir);
  const std::string named = file == request.path
                                ? "'" + file + "'"
                                : "'" + request.path + "' (" + file + ")";
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(request.scale[k]) || request.scale[k] <= 0.0) {
      throw MeshError(
          MeshError::Reason::kBadScale,
          "mesh file " + named + ": scale must be finite and positive");
    }
  }
  {
    std::ifstream probe(file, std::ios::binary);
    if (!probe)
      throw MeshError(MeshError::Reason::kUnreadable,
                      "mesh file " + named + " cannot be opened");
    if (probe.peek() == std::ifstream::traits_type::eof()) {
      throw MeshError(MeshError::Reason::kUnreadable,
                      "mesh file " + named + " is empty");
    }
  }

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw MeshError(
        MeshError::Reason::kUnreadable,
        "mesh file " + named + " cannot be read: " + importer.GetErrorString());
  }

  const Eigen::Matrix4d X_root = ToEigen(scene->mRootNode->mTransformation);
  Eigen::Matrix4d X_WF = request.X_WO.matrix();  // File frame in W, scaled.
  X_WF = X_WF * Eigen::Vector4d(request.scale.x(), request.scale.y(),
                                request.scale.z(), 1.0)
                    .asDiagonal();

  Soup soup;
  if (request.mesh_index.has_value()) {
    const int index = *request.mesh_index;
    if (index < 1 || index > static_cast<int>(scene->mNumMeshes)) {
      throw MeshError(
          MeshError::Reason::kBadIndex,
          "mesh file " + named + ": mesh_index " + std::to_string(index) +
              " out of range; the file has " +
              std::to_string(scene->mNumMeshes) + " mesh(es), numbered from 1");
    }
    const aiMesh* mesh = scene->mMeshes[index - 1];
    if (IsTriangleMesh(mesh)) AppendMesh(mesh, X_WF * X_root, &soup);
  } else {
    std::vector<bool> referenced(scene->mNumMeshes, false);
    CollectNode(scene, scene->mRootNode, X_WF, &soup, &referenced);
    // A mesh no node instances still belongs to the file: take it in the
    // file's own coordinates.
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
      if (!referenced[i] && IsTriangleMesh(scene->mMeshes[i])) {
        AppendMesh(scene->mMeshes[i], X_WF * X_root, &soup);
      }
    }
  }

  TriangleMesh mesh = Weld(soup);
  if (mesh.triangles.empty()) {
    throw MeshError(MeshError::Reason::kNoTriangles,
                    "mesh file " + named +
                        (request.mesh_index.has_value()
                             ? ": mesh " + std::to_string(*request.mesh_index) +
                                   " holds no triangles"
                             : std::string(" holds no triangles")) +
                        " (lines and points are ignored)");
  }
  if (resolved_path != nullptr) *resolved_path = file;
  return mesh;
}

}  // namespace tendril::planner
