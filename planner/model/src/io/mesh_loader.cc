#include "tendril/model/io/mesh_loader.h"

#include <assimp/fast_atof.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>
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

// Triangles in W before welding: corner k of the soup is
// points[corners[k]], three corners a triangle. Assimp's meshes give every
// corner its own point (corners[k] = k); a plain OBJ file gives each point
// once, in the order of the corners that first use it. Welding either gives
// the same mesh: the welder maps a repeated position to its first
// occurrence's representative, so only first occurrences (in order) decide.
struct Soup {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> corners;
};

// Appends the triangles of `mesh`, each vertex mapped by X_WM (homogeneous).
void AppendMesh(const aiMesh* mesh, const Eigen::Matrix4d& X_WM, Soup* soup) {
  for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
    const aiFace& face = mesh->mFaces[f];
    if (face.mNumIndices != 3) continue;  // Points and lines are ignored.
    for (int k = 0; k < 3; ++k) {
      const aiVector3D& v = mesh->mVertices[face.mIndices[k]];
      const Eigen::Vector4d p(v.x, v.y, v.z, 1.0);
      soup->corners.push_back(static_cast<int>(soup->points.size()));
      soup->points.push_back((X_WM * p).head<3>());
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

// A file's bytes: mapped read-only when the file ends in a newline (the OBJ
// reader then never reads past its last byte), copied otherwise (with a
// terminating NUL after them). data() is null when it cannot be read.
class FileText {
 public:
  explicit FileText(const std::string& file) {
    const int fd = ::open(file.c_str(), O_RDONLY);
    if (fd < 0) return;
    struct stat st;
    if (::fstat(fd, &st) == 0 && st.st_size > 0) {
      size_ = static_cast<std::size_t>(st.st_size);
      void* map =
          ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (map != MAP_FAILED &&
          static_cast<const char*>(map)[size_ - 1] == '\n') {
        mapped_ = static_cast<const char*>(map);
      } else {
        if (map != MAP_FAILED) ::munmap(map, size_);
        copy_.resize(size_);
        std::size_t got = 0;
        while (got < size_) {
          const ssize_t n = ::pread(fd, copy_.data() + got, size_ - got,
                                    static_cast<off_t>(got));
          if (n <= 0) break;
          got += static_cast<std::size_t>(n);
        }
        if (got != size_) copy_.clear();
      }
    }
    ::close(fd);
  }
  ~FileText() {
    if (mapped_ != nullptr) ::munmap(const_cast<char*>(mapped_), size_);
  }
  FileText(const FileText&) = delete;
  FileText& operator=(const FileText&) = delete;

  const char* data() const {
    if (mapped_ != nullptr) return mapped_;
    return copy_.empty() ? nullptr : copy_.c_str();
  }
  std::size_t size() const { return size_; }

 private:
  const char* mapped_ = nullptr;
  std::string copy_;
  std::size_t size_ = 0;
};

// What Assimp's number parser throws here (DeadlyImportError's base is
// not exported by the library): a number it cannot read.
struct ObjNumberError {
  template <typename... Args>
  explicit ObjNumberError(Args&&...) {}
};

// Reads a plain OBJ file's triangles into `soup`, mapped by X_WF, exactly
// as Assimp's OBJ importer followed by AppendMesh would (the same number
// parser, the same corners in the same order). Plain: lines are comments,
// `v` with 3 coordinates (each starting with a digit after any sign), `vn`,
// `vt`, `s`, `mtllib`, at most one `o` before the first face, and `f` with 3
// positive vertex indices (optionally `i/t`, `i//n`, `i/t/n`) in range. Returns
// false, with `soup` untouched, for anything else (quads, groups, materials,
// lines, negative indices...), which then goes through Assimp.
bool ReadPlainObj(const std::string& file, const Eigen::Matrix4d& X_WF,
                  Soup* soup) {
  const FileText text(file);
  if (text.data() == nullptr) return false;
  // At most one vertex or face per line: capacity reserved (not touched)
  // for that many, so neither array is copied as it grows.
  std::size_t lines = 1;
  for (const char* p = text.data();
       (p = static_cast<const char*>(
            std::memchr(p, '\n', text.data() + text.size() - p))) != nullptr;
       ++p) {
    ++lines;
  }
  std::vector<Eigen::Vector3d> positions;  // In the file's frame, as floats.
  std::vector<int> corners;                // 3 vertex indices per triangle.
  positions.reserve(lines);
  corners.reserve(3 * lines);
  bool named = false;
  const char* c = text.data();
  const char* const end = c + text.size();
  auto blank = [](char ch) { return ch == ' ' || ch == '\t' || ch == '\r'; };
  try {
    while (c < end) {
      const char* eol = static_cast<const char*>(std::memchr(c, '\n', end - c));
      if (eol == nullptr) eol = end;
      while (c < eol && blank(*c)) ++c;
      if (c == eol || *c == '#') {
        c = eol + 1;
        continue;
      }
      const char* word = c;
      while (c < eol && !blank(*c)) ++c;
      const std::string_view key(word, c - word);
      auto next = [&]() {
        while (c < eol && blank(*c)) ++c;
        return c < eol;
      };
      if (key == "v") {
        Eigen::Vector3d p;
        for (int k = 0; k < 3; ++k) {
          if (!next()) return false;
          // A digit first, after any sign: Assimp's OBJ parser does not
          // read ".5" as a number.
          const char* digit = (*c == '-' || *c == '+') ? c + 1 : c;
          if (digit >= eol || *digit < '0' || *digit > '9') return false;
          ai_real x = 0;
          c = Assimp::fast_atoreal_move<ai_real, ObjNumberError>(c, x);
          if (c < eol && !blank(*c)) return false;
          p[k] = x;
        }
        if (next()) return false;  // w or colours: Assimp reads those apart.
        positions.push_back(p);
      } else if (key == "f") {
        for (int k = 0; k < 3; ++k) {
          if (!next() || *c < '0' || *c > '9') return false;
          long index = 0;
          while (c < eol && *c >= '0' && *c <= '9') {
            index = 10 * index + (*c - '0');
            if (index > (1L << 30)) return false;
            ++c;
          }
          if (index < 1 || index > static_cast<long>(positions.size())) {
            return false;
          }
          // Texture and normal indices are not needed.
          while (c < eol && (*c == '/' || (*c >= '0' && *c <= '9'))) ++c;
          if (c < eol && !blank(*c)) return false;
          corners.push_back(static_cast<int>(index - 1));
        }
        if (next()) return false;  // A polygon: Assimp triangulates it.
      } else if (key == "o") {
        if (named || !corners.empty()) return false;
        named = true;
      } else if (key != "vn" && key != "vt" && key != "s" && key != "mtllib") {
        return false;
      }
      c = eol + 1;
    }
  } catch (const ObjNumberError&) {
    return false;
  }
  if (corners.empty()) return false;  // Assimp has the messages for that.
  // Each position once, in the order of the corners that first use it.
  std::vector<int> point_of(positions.size(), -1);
  soup->corners.reserve(soup->corners.size() + corners.size());
  for (const int i : corners) {
    if (point_of[i] < 0) {
      point_of[i] = static_cast<int>(soup->points.size());
      // The very expression AppendMesh evaluates, for the same bits.
      const Eigen::Vector4d p(positions[i].x(), positions[i].y(),
                              positions[i].z(), 1.0);
      soup->points.push_back((X_WF * p).head<3>());
    }
    soup->corners.push_back(point_of[i]);
  }
  return true;
}

// Welds near-identical corners and drops degenerate triangles.
TriangleMesh Weld(const Soup& soup) {
  TriangleMesh out;
  if (soup.corners.empty()) return out;
  Eigen::AlignedBox3d box;
  for (const auto& p : soup.points) box.extend(p);
  const double diag = box.diagonal().norm();
  const double tol = diag > 0.0 ? 1e-7 * diag : 1e-300;

  // The project's one welder; its representatives, renumbered densely in
  // the order they first appear, are the mesh's vertices.
  const std::vector<int> rep =
      WeldVertices(soup.points, diag > 0.0 ? tol : 0.0);
  std::vector<int> index_of(soup.points.size());
  out.vertices.reserve(soup.points.size());
  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    if (rep[i] == static_cast<int>(i)) {
      index_of[i] = out.num_vertices();
      out.vertices.push_back(soup.points[i]);
    } else {
      index_of[i] = index_of[rep[i]];
    }
  }

  // Zero area: the cross product vanishes to rounding.
  const double min_cross = 1e-14 * diag * diag;
  std::vector<Eigen::Vector3i> tris;
  tris.reserve(soup.corners.size() / 3);
  std::vector<bool> used(out.vertices.size(), false);
  for (std::size_t t = 0; t + 2 < soup.corners.size(); t += 3) {
    const Eigen::Vector3i tri(index_of[soup.corners[t]],
                              index_of[soup.corners[t + 1]],
                              index_of[soup.corners[t + 2]]);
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
  kept.reserve(out.vertices.size());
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

// Whether the file name ends in ".obj" (any case).
bool HasObjExtension(const std::string& file) {
  if (file.size() < 4) return false;
  std::string ext = file.substr(file.size() - 4);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(ch));
  return ext == ".obj";
}

// The loaded mesh, or MeshError when no triangle is left.
TriangleMesh Finish(TriangleMesh mesh, const MeshRequest& request,
                    const std::string& named, const std::string& file,
                    std::string* resolved_path) {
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

  Eigen::Matrix4d X_WF = request.X_WO.matrix();  // File frame in W, scaled.
  X_WF = X_WF * Eigen::Vector4d(request.scale.x(), request.scale.y(),
                                request.scale.z(), 1.0)
                    .asDiagonal();

  Soup soup;
  if (request.fast_obj && HasObjExtension(file) &&
      (!request.mesh_index.has_value() || *request.mesh_index == 1) &&
      ReadPlainObj(file, X_WF, &soup)) {
    return Finish(Weld(soup), request, named, file, resolved_path);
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

  return Finish(Weld(soup), request, named, file, resolved_path);
}

}  // namespace tendril::planner
