#include "tendril/perception/fused_mesh_ply.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

namespace tendril::perception {
namespace {

// A file in the test's temporary directory, removed at the end.
class TempFile {
 public:
  explicit TempFile(const std::string& name)
      : path_(::testing::TempDir() + name + "_" + std::to_string(::getpid()) +
              ".ply") {}
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }
  void Write(const std::string& text) const { std::ofstream(path_) << text; }

 private:
  std::string path_;
};

// A ragged patch: vertices at random places, some never observed.
planner::TriangleMesh RandomMesh(int n, std::uint64_t seed,
                                 std::vector<std::uint32_t>* counts) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::uniform_int_distribution<int> c(0, 300);
  planner::TriangleMesh m;
  counts->clear();
  for (int v = 0; v < n; ++v) {
    m.vertices.emplace_back(u(rng), u(rng), u(rng));
    counts->push_back(v % 3 == 0 ? 0u : static_cast<std::uint32_t>(c(rng)));
  }
  std::uniform_int_distribution<int> pick(0, n - 1);
  for (int t = 0; t < 2 * n; ++t) {
    m.triangles.emplace_back(pick(rng), pick(rng), pick(rng));
  }
  return m;
}

TEST(FusedMeshPlyTest, ReadsBackWhatWasWritten) {
  std::vector<std::uint32_t> counts;
  const planner::TriangleMesh mesh = RandomMesh(500, 7, &counts);
  TempFile file("round_trip");
  WriteFusedMeshPly(mesh, counts, file.path());
  const FusedMeshFile back = ReadFusedMeshPly(file.path());
  ASSERT_EQ(back.mesh_W.vertices.size(), mesh.vertices.size());
  ASSERT_EQ(back.mesh_W.triangles.size(), mesh.triangles.size());
  ASSERT_EQ(back.mesh_W.visible.size(), mesh.vertices.size());
  EXPECT_EQ(back.observations, counts);
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    // Written with 7 significant digits: within a micrometre here.
    EXPECT_NEAR((back.mesh_W.vertices[v] - mesh.vertices[v]).norm(), 0.0, 1e-6)
        << v;
    EXPECT_EQ(back.mesh_W.visible[v], counts[v] > 0 ? 1 : 0) << v;
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    EXPECT_EQ(back.mesh_W.triangles[t], mesh.triangles[t]) << t;
  }
}

TEST(FusedMeshPlyTest, AnEmptyMeshReadsBackEmpty) {
  TempFile file("empty");
  WriteFusedMeshPly({}, {}, file.path());
  const FusedMeshFile back = ReadFusedMeshPly(file.path());
  EXPECT_TRUE(back.mesh_W.vertices.empty());
  EXPECT_TRUE(back.mesh_W.triangles.empty());
  EXPECT_TRUE(back.observations.empty());
}

// The message of ReadFusedMeshPly's error on `text`, or "" when it reads.
std::string ReadError(const std::string& text) {
  TempFile file("bad");
  file.Write(text);
  try {
    ReadFusedMeshPly(file.path());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string Header(const std::string& vertices, const std::string& faces) {
  return "ply\nformat ascii 1.0\ncomment test\nelement vertex " + vertices +
         "\nproperty float x\nproperty float y\nproperty float z\n"
         "property uint observations\nelement face " +
         faces + "\nproperty list uchar int vertex_indices\nend_header\n";
}

TEST(FusedMeshPlyTest, RefusesBadFilesNamingTheLine) {
  const std::string good_vertices = "0 0 0 1\n1 0 0 0\n0 1 0 5\n";
  ASSERT_EQ(ReadError(Header("3", "1") + good_vertices + "3 0 1 2\n"), "");
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {"", ":1: ends before the end of the header"},
      {"ply\nformat binary_little_endian 1.0\n", ":2: expected \"format"},
      {Header("x", "1"), ":4: \"element vertex x\" has no count"},
      {Header("-1", "1"), ":4: \"element vertex -1\" has no count"},
      {Header("3", "1") + "0 0 0 1\n1 0 0\n0 1 0 5\n3 0 1 2\n",
       ":13: vertex 1 is not \"x y z observations\""},
      {Header("3", "1") + "0 0 0 1\nnan 0 0 0\n0 1 0 5\n3 0 1 2\n",
       ":13: vertex 1 is not \"x y z observations\""},
      {Header("3", "1") + "0 0 0 1\n1e999 0 0 0\n0 1 0 5\n3 0 1 2\n",
       ":13: vertex 1 is not"},
      {Header("3", "1") + "0 0 0 1\n1 0 0 -2\n0 1 0 5\n3 0 1 2\n",
       ":13: vertex 1 has an observation count out of range"},
      {Header("3", "1") + "0 0 0 1\n1 0 0 1.5\n0 1 0 5\n3 0 1 2\n",
       ":13: vertex 1 is not"},
      {Header("3", "1") + good_vertices + "4 0 1 2 0\n",
       ":15: face 0 is not \"3 a b c\""},
      {Header("3", "1") + good_vertices + "3 0 1 3\n",
       ":15: face 0 names vertex 3 of 3"},
      {Header("3", "2") + good_vertices + "3 0 1 2\n",
       ":16: ends before the last face"},
      {Header("4", "1") + good_vertices, ":15: ends before the last vertex"},
      {Header("3", "1") + good_vertices + "3 0 1 2\n3 0 1 2\n",
       ":16: more lines than the header announces"},
  };
  for (const Case& c : cases) {
    const std::string error = ReadError(c.text);
    EXPECT_NE(error.find(c.expect), std::string::npos)
        << "got \"" << error << "\", expected \"" << c.expect << "\"";
  }
  EXPECT_NE(ReadError("").find("bad_"), std::string::npos)
      << "the error names the file";
}

TEST(FusedMeshPlyTest, RefusesAMissingFile) {
  try {
    ReadFusedMeshPly("/nonexistent/partial.ply");
    FAIL() << "read a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/partial.ply"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace tendril::perception
