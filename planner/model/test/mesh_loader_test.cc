#include "tendril/model/io/mesh_loader.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

namespace tendril::planner {
namespace {

const std::string kData =
    std::string(TENDRIL_SOURCE_DIR) + "/planner/model/test/data";
const std::string kModels = "/usr/share/assimp/models";

Eigen::AlignedBox3d Bounds(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v);
  return box;
}

// Holds TENDRIL_DATA_PATH at a value for one test and restores it after.
class ScopedDataPath {
 public:
  explicit ScopedDataPath(const char* value) {
    const char* old = std::getenv("TENDRIL_DATA_PATH");
    had_ = old != nullptr;
    if (had_) old_ = old;
    if (value == nullptr) {
      unsetenv("TENDRIL_DATA_PATH");
    } else {
      setenv("TENDRIL_DATA_PATH", value, 1);
    }
  }
  ~ScopedDataPath() {
    if (had_) {
      setenv("TENDRIL_DATA_PATH", old_.c_str(), 1);
    } else {
      unsetenv("TENDRIL_DATA_PATH");
    }
  }

 private:
  bool had_ = false;
  std::string old_;
};

// A fresh folder under /tmp for files a test writes; removed at the end.
class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/tendril_mesh_test_XXXXXX";
    const char* dir = mkdtemp(pattern);
    EXPECT_NE(dir, nullptr);
    path_ = dir != nullptr ? dir : "/tmp";
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string ErrorOf(const MeshRequest& request) {
  try {
    LoadMesh(request);
  } catch (const MeshError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no MeshError for " << request.path;
  return "";
}

TEST(MeshLoaderTest, LoadsTetrahedronAsIs) {
  MeshRequest request;
  request.path = kData + "/tetra.obj";
  std::string resolved;
  const TriangleMesh mesh = LoadMesh(request, &resolved);
  EXPECT_EQ(resolved, request.path);
  ASSERT_EQ(mesh.num_vertices(), 4);
  ASSERT_EQ(mesh.num_triangles(), 4);
  ASSERT_EQ(mesh.visible.size(), 4u);
  for (auto v : mesh.visible) EXPECT_EQ(v, 1);
  // Every corner of the unit right tetrahedron is there exactly once.
  const Eigen::Vector3d expected[4] = {
      {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& e : expected) {
    int hits = 0;
    for (const auto& v : mesh.vertices) hits += (v == e) ? 1 : 0;
    EXPECT_EQ(hits, 1) << e.transpose();
  }
  // Total area: three right triangles of 1/2 and the slanted face sqrt(3)/2.
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                      .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                      .norm();
  }
  EXPECT_NEAR(area, 1.5 + std::sqrt(3.0) / 2.0, 1e-12);
}

TEST(MeshLoaderTest, WeldsPerCornerDuplicatesAndDropsDegenerates) {
  // 36 corner vertices with per-face normals (Assimp keeps 24 + 4), a
  // collinear triangle and one with a repeated corner.
  MeshRequest request;
  request.path = kData + "/cube_corners.obj";
  const TriangleMesh mesh = LoadMesh(request);
  EXPECT_EQ(mesh.num_vertices(), 8);
  EXPECT_EQ(mesh.num_triangles(), 12);
  // Properly indexed: every edge of a closed cube is shared by two triangles.
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}]++;
    }
  }
  EXPECT_EQ(edges.size(), 18u);
  for (const auto& [edge, count] : edges) EXPECT_EQ(count, 2);
}

TEST(MeshLoaderTest, ScaleAppliesBeforePose) {
  MeshRequest request;
  request.path = kData + "/tetra.obj";
  request.scale = Eigen::Vector3d(2.0, 3.0, 4.0);
  request.X_WO.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  request.X_WO.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  const TriangleMesh mesh = LoadMesh(request);
  ASSERT_EQ(mesh.num_vertices(), 4);
  const Eigen::Vector3d local[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& p : local) {
    const Eigen::Vector3d p_W =
        request.X_WO.linear() * p.cwiseProduct(request.scale) +
        request.X_WO.translation();
    double best = 1e9;
    for (const auto& v : mesh.vertices) best = std::min(best, (v - p_W).norm());
    EXPECT_LT(best, 1e-12) << p.transpose();
  }
}

TEST(MeshLoaderTest, MeshIndexIsOneBased) {
  MeshRequest request;
  request.path = kData + "/two_objects.obj";
  const TriangleMesh all = LoadMesh(request);
  EXPECT_EQ(all.num_triangles(), 3);
  request.mesh_index = 1;
  const TriangleMesh first = LoadMesh(request);
  EXPECT_EQ(first.num_triangles(), 1);
  EXPECT_EQ(Bounds(first).max().z(), 0.0);
  request.mesh_index = 2;
  const TriangleMesh second = LoadMesh(request);
  EXPECT_EQ(second.num_triangles(), 2);
  EXPECT_EQ(Bounds(second).min().z(), 1.0);
  EXPECT_EQ(Bounds(second).max().x(), 2.0);

  for (int bad : {0, 3, -1}) {
    request.mesh_index = bad;
    const std::string what = ErrorOf(request);
    EXPECT_NE(what.find("two_objects.obj"), std::string::npos) << what;
    EXPECT_NE(what.find("mesh_index " + std::to_string(bad)), std::string::npos)
        << what;
  }
}

// Collada/teapot_instancenodes.DAE: one mesh, instanced by two nodes; the
// root node holds the file's unit (0.0254 m per inch) and z-up to y-up turn.
// Raw mesh extents (from the file): x [-65.3032, 74.6225], y +-43.5355,
// z [0, 68.5684]. The second instance sits -117 inches along the file's x
// and the instances' shared offset (2.58064 inches) along its y.
TEST(MeshLoaderTest, TeapotMeshIndexIsOneMeshInFileCoordinates) {
  MeshRequest request;
  request.path = "Collada/teapot_instancenodes.DAE";
  request.mesh_index = 1;
  ScopedDataPath path(nullptr);
  std::string resolved;
  const TriangleMesh one = LoadMesh(request, &resolved);
  EXPECT_EQ(resolved, kModels + "/Collada/teapot_instancenodes.DAE");
  const Eigen::AlignedBox3d box = Bounds(one);
  const double in = 0.0254;
  EXPECT_NEAR(box.min().x(), -65.3032 * in, 1e-5);
  EXPECT_NEAR(box.max().x(), 74.6225 * in, 1e-5);
  EXPECT_NEAR(box.min().y(), 0.0, 1e-5);  // File z is up: our y.
  EXPECT_NEAR(box.max().y(), 68.5684 * in, 1e-5);
  EXPECT_NEAR(box.min().z(), -43.5355 * in, 1e-5);
  EXPECT_NEAR(box.max().z(), 43.5355 * in, 1e-5);
  // Collada keeps per-corner vertices; welding leaves far fewer than the
  // 3 per triangle of a soup.
  EXPECT_LT(one.num_vertices(), one.num_triangles());

  request.mesh_index.reset();
  const TriangleMesh both = LoadMesh(request);
  EXPECT_EQ(both.num_triangles(), 2 * one.num_triangles());
  EXPECT_EQ(both.num_vertices(), 2 * one.num_vertices());
  const Eigen::AlignedBox3d box2 = Bounds(both);
  // Both instances carry the first node's offset; the second 117 inches more.
  EXPECT_NEAR(box2.max().x(), (74.6225 - 3.80132) * in, 1e-5);
  EXPECT_NEAR(box2.min().x(), (-65.3032 - 3.80132 - 120.801) * in, 1e-5);
}

// The loader's own reader of plain OBJ files gives exactly Assimp's mesh:
// the same vertices bit for bit, the same triangles, in the same order,
// scaled and posed. Numbers written every way OBJ files write them (the
// shortest round trip, fixed, scientific, signs, integers), with
// normals, texture coordinates, i/t/n faces, CRLF ends, repeated corners
// and a degenerate triangle for the welder; then files the reader must
// hand to Assimp (a quad, a number without a leading digit, groups and
// materials, a negative index), which load as before.
TEST(MeshLoaderTest, PlainObjReaderGivesAssimpsMesh) {
  const TempDir dir;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);  // Test data only.
  std::string text = "# random soup\r\nmtllib none.mtl\no soup\n";
  const int nv = 400;
  for (int i = 0; i < nv; ++i) {
    char line[200];
    const double x = u(rng), y = 1e-3 * u(rng), z = 50.0 * u(rng);
    switch (i % 4) {
      case 0:
        std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", x, y, z);
        break;
      case 1:
        std::snprintf(line, sizeof line, "v  %.6f\t%.3e %+.9g\r\n", x, y, z);
        break;
      case 2:
        std::snprintf(line, sizeof line, "v %.4E %.12g %.2f\n", x, y, z);
        break;
      default:
        std::snprintf(line, sizeof line, "v %d %.8g %.8g\n",
                      static_cast<int>(10 * x), 1e-6 * y, z);
    }
    text += line;
  }
  text += "vn 0 0 1\nvt 0.5 0.5\ns off\n";
  std::uniform_int_distribution<int> pick(1, nv);
  for (int t = 0; t < 600; ++t) {
    const int a = pick(rng), b = pick(rng), c = t % 50 == 0 ? a : pick(rng);
    if (t % 3 == 0) {
      text += "f " + std::to_string(a) + "/1/1 " + std::to_string(b) + "/1/1 " +
              std::to_string(c) + "/1/1\n";
    } else if (t % 3 == 1) {
      text += "f " + std::to_string(a) + "//1 " + std::to_string(b) + "//1 " +
              std::to_string(c) + "//1 \r\n";
    } else {
      text += "f " + std::to_string(a) + " " + std::to_string(b) + " " +
              std::to_string(c) + "\n";
    }
  }
  MeshRequest request;
  request.scale = Eigen::Vector3d(0.5, 2.0, 0.01);
  request.X_WO = Eigen::Translation3d(0.1, -0.2, 0.3) *
                 Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  auto expect_same = [&](const std::string& name,
                         const std::string& body) -> int {
    SCOPED_TRACE(name);
    request.path = dir.path() + "/" + name;
    WriteFile(request.path, body);
    request.fast_obj = true;
    const TriangleMesh fast = LoadMesh(request);
    request.fast_obj = false;
    const TriangleMesh assimp = LoadMesh(request);
    EXPECT_EQ(fast.vertices.size(), assimp.vertices.size());
    EXPECT_EQ(fast.triangles.size(), assimp.triangles.size());
    if (fast.vertices.size() != assimp.vertices.size() ||
        fast.triangles.size() != assimp.triangles.size()) {
      return 0;
    }
    for (std::size_t i = 0; i < fast.vertices.size(); ++i) {
      EXPECT_EQ(fast.vertices[i], assimp.vertices[i]) << "vertex " << i;
    }
    for (std::size_t i = 0; i < fast.triangles.size(); ++i) {
      EXPECT_EQ(fast.triangles[i], assimp.triangles[i]) << "triangle " << i;
    }
    EXPECT_EQ(fast.visible, assimp.visible);
    return static_cast<int>(fast.triangles.size());
  };
  // Most triangles survive (the repeated-corner ones are dropped).
  EXPECT_GT(expect_same("plain.obj", text), 550);
  // The reader maps a file that ends in a newline and copies one that does
  // not (a number may then run to the last byte, here at a page boundary);
  // positions given twice, and faces before some of their vertices' first
  // use, weld as Assimp's corners do.
  std::string twice = text;
  for (int i = 0; i < 40; ++i) {
    twice += "v 0.25 -0.5 " + std::to_string(i % 4) + "\n";
  }
  for (int i = 0; i < 40; ++i) {
    twice += "f " + std::to_string(nv + 1 + i) + " " +
             std::to_string(nv + 1 + (i + 1) % 40) + " " +
             std::to_string(1 + i) + "\n";
  }
  EXPECT_GT(expect_same("twice.obj", twice), 580);
  EXPECT_GT(expect_same("no_final_newline.obj", text + "f 1 2 3"), 550);
  std::string paged = text + "#";
  paged += std::string(4096 - (paged.size() + 8) % 4096, 'x') + "\nf 1 2 3";
  ASSERT_EQ(paged.size() % 4096, 0u);
  EXPECT_GT(expect_same("page_boundary.obj", paged), 550);
  std::string paged_newline = text + "#";
  paged_newline +=
      std::string(4096 - (paged_newline.size() + 1) % 4096, 'x') + "\n";
  ASSERT_EQ(paged_newline.size() % 4096, 0u);
  EXPECT_GT(expect_same("page_boundary_newline.obj", paged_newline), 550);
  // Through Assimp.
  expect_same("quad.obj", text + "f 1 2 3 4\n");
  expect_same("leading_dot.obj", "v .5 0 0\n" + text);
  expect_same("groups.obj", text + "g second\nusemtl red\nf 4 5 6\n");
  expect_same("negative.obj", text + "f -1 -2 -3\n");
}

TEST(MeshLoaderTest, LinesAndPointsOnlyFilesHaveNoTriangles) {
  for (const std::string& file :
       {kData + "/lines_only.obj", kModels + "/OBJ/testline.obj",
        kModels + "/OBJ/testpoints.obj"}) {
    MeshRequest request;
    request.path = file;
    const std::string what = ErrorOf(request);
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find("no triangles"), std::string::npos) << what;
  }
}

TEST(MeshLoaderTest, EmptyFileIsAnError) {
  MeshRequest request;
  request.path = kData + "/empty.obj";
  const std::string what = ErrorOf(request);
  EXPECT_NE(what.find("empty.obj"), std::string::npos) << what;
  EXPECT_NE(what.find("is empty"), std::string::npos) << what;
}

TEST(MeshLoaderTest, UnreadableFileIsAnError) {
  const TempDir dir;
  const std::string file = dir.path() + "/garbage.xyz";
  WriteFile(file, "this is not a mesh file in any format\n");
  MeshRequest request;
  request.path = file;
  const std::string what = ErrorOf(request);
  EXPECT_NE(what.find(file), std::string::npos) << what;
  EXPECT_NE(what.find("cannot be read"), std::string::npos) << what;
}

TEST(MeshLoaderTest, MissingFileNamesFileAndFolders) {
  ScopedDataPath path("/nonexistent/a:/nonexistent/b");
  MeshRequest request;
  request.path = "no_such_mesh.stl";
  request.base_dir = kData;
  const std::string what = ErrorOf(request);
  EXPECT_NE(what.find("no_such_mesh.stl"), std::string::npos) << what;
  EXPECT_NE(what.find("not found"), std::string::npos) << what;
  EXPECT_NE(what.find(kData), std::string::npos) << what;
  EXPECT_NE(what.find("/nonexistent/a"), std::string::npos) << what;
  EXPECT_NE(what.find("/nonexistent/b"), std::string::npos) << what;

  request.path = "/nonexistent/abs.obj";
  EXPECT_NE(ErrorOf(request).find("/nonexistent/abs.obj"), std::string::npos);
  // A folder is not a mesh file.
  request.path = kData;
  EXPECT_NE(ErrorOf(request).find("not found"), std::string::npos);
}

TEST(MeshLoaderTest, BadScaleIsAnError) {
  MeshRequest request;
  request.path = kData + "/tetra.obj";
  for (double s : {0.0, -1.0, std::nan("")}) {
    request.scale = Eigen::Vector3d(1.0, s, 1.0);
    const std::string what = ErrorOf(request);
    EXPECT_NE(what.find("tetra.obj"), std::string::npos) << what;
    EXPECT_NE(what.find("scale"), std::string::npos) << what;
  }
}

TEST(MeshLoaderTest, DefaultSearchPathEndsWithAssimpModels) {
  ScopedDataPath path(nullptr);
  const auto folders = MeshSearchFolders();
  ASSERT_FALSE(folders.empty());
  EXPECT_EQ(folders.back(), kModels);
  ScopedDataPath empty("");
  EXPECT_EQ(MeshSearchFolders().back(), kModels);
}

TEST(MeshLoaderTest, DataPathIsColonSeparatedAndSkipsEmptyEntries) {
  ScopedDataPath path("/a::/b/:");
  const auto folders = MeshSearchFolders();
  ASSERT_EQ(folders.size(), 2u);
  EXPECT_EQ(folders[0], "/a");
  EXPECT_EQ(folders[1], "/b/");
}

TEST(MeshLoaderTest, SceneFolderComesBeforeDataPath) {
  const TempDir scene_tmp, a_tmp, b_tmp;
  const std::string& scene_dir = scene_tmp.path();
  const std::string& data_a = a_tmp.path();
  const std::string& data_b = b_tmp.path();
  // The same name in all three folders; and one name only in data_b.
  WriteFile(scene_dir + "/m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  WriteFile(data_a + "/m.obj", "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n");
  WriteFile(data_b + "/m.obj", "v 0 0 0\nv 3 0 0\nv 0 3 0\nf 1 2 3\n");
  WriteFile(data_b + "/only_b.obj", "v 0 0 0\nv 4 0 0\nv 0 4 0\nf 1 2 3\n");
  ScopedDataPath path((data_a + ":" + data_b).c_str());

  EXPECT_EQ(ResolveMeshPath("m.obj", scene_dir), scene_dir + "/m.obj");
  MeshRequest request;
  request.path = "m.obj";
  request.base_dir = scene_dir;
  EXPECT_EQ(Bounds(LoadMesh(request)).max().x(), 1.0);
  // No scene folder copy: the first data folder wins over the second.
  request.base_dir = data_b + "/nothing_here";
  EXPECT_EQ(Bounds(LoadMesh(request)).max().x(), 2.0);
  request.path = "only_b.obj";
  std::string resolved;
  EXPECT_EQ(Bounds(LoadMesh(request, &resolved)).max().x(), 4.0);
  EXPECT_EQ(resolved, data_b + "/only_b.obj");
}

}  // namespace
}  // namespace tendril::planner
