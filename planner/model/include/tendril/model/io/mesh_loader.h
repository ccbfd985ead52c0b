#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tendril/model/triangle_mesh.h"

namespace tendril::planner {

/// A mesh file could not be found, read, or held no triangles.
///
/// what() always names the file (as written and, once found, as resolved).
class MeshError : public std::runtime_error {
 public:
  /// What went wrong, for callers that point at a particular key.
  enum class Reason {
    kNotFound,     ///< No such file in any folder searched.
    kUnreadable,   ///< Cannot be opened, is empty, or Assimp cannot read it.
    kNoTriangles,  ///< Read, but no triangle is left.
    kBadIndex,     ///< mesh_index out of range.
    kBadScale,     ///< A scale factor not finite and positive.
  };

  MeshError(Reason reason, const std::string& what)
      : std::runtime_error(what), reason_(reason) {}

  Reason reason() const { return reason_; }

 private:
  Reason reason_;
};

/// What to load from a mesh file and where to put it (scene-format.md).
struct MeshRequest {
  /// The path as the scene writes it; absolute, or relative to base_dir and
  /// then to each folder of the data path (see MeshSearchFolders).
  std::string path;
  /// The folder of the scene file; empty stands for the working directory.
  std::string base_dir;
  /// 1-BASED index of one mesh of the file: mesh 1 is aiScene::mMeshes[0]
  /// (after Assimp's triangulation and sorting by primitive type). With it,
  /// that one mesh is taken in the file's own coordinates: the root node's
  /// transform (the file's unit scale and up-axis conversion, e.g. Collada's
  /// <unit> and <up_axis>) is applied, the transforms of the nodes that
  /// instance the mesh are not, so a mesh instanced twice comes once. Without
  /// it, every triangle mesh of the file is taken once per node that
  /// instances it, with that node's full transform.
  ///
  /// Why 1-based: the spec's own example asks for `mesh_index: 1` of
  /// Collada/teapot_instancenodes.DAE, a file with exactly one mesh.
  std::optional<int> mesh_index;
  /// Per-axis scale, applied in the file's coordinates before the pose.
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  /// The pose of the mesh's frame in W.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  /// Read plain OBJ files (triangles, one object, no groups or materials)
  /// with the loader's own reader instead of Assimp: the same mesh, bit for
  /// bit, several times faster. false: always Assimp (the reference the
  /// fast reader is tested against).
  bool fast_obj = true;
};

/// The folders searched after base_dir: the colon-separated environment
/// variable TENDRIL_DATA_PATH, or, when it is unset or empty, the compiled-in
/// default (which ends with /usr/share/assimp/models). Empty entries skipped.
std::vector<std::string> MeshSearchFolders();

/// The existing file `path` names: itself when absolute, else the first of
/// base_dir/path (./path when base_dir is empty), then FOLDER/path for each
/// of MeshSearchFolders().
///
/// Throws MeshError naming the path and every folder tried when none exists.
std::string ResolveMeshPath(const std::string& path,
                            const std::string& base_dir);

/// Loads the triangles a request asks for, scaled and posed into W.
///
/// Reads with aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
/// aiProcess_SortByPType (a plain OBJ file, see fast_obj, with the loader's
/// own reader, which gives the same triangles) and keeps triangles only (lines
/// and points are ignored). The result is welded: vertices whose positions in W
/// agree to within 1e-7 of the mesh's bounding-box diagonal (float precision)
/// become one, since Collada keeps a vertex per corner, and triangles that are
/// then degenerate (a repeated vertex or zero area) are dropped. Every vertex
/// is marked visible. When resolved_path is given it receives the file actually
/// read.
///
/// Throws MeshError (naming the file) when the file is missing or unreadable,
/// the scale is not finite and positive, mesh_index is out of range, or no
/// triangle is left.
TriangleMesh LoadMesh(const MeshRequest& request,
                      std::string* resolved_path = nullptr);

}  // namespace tendril::planner
