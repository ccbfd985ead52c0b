#include "tendril_plan/fused_mesh_ply.h"

#include <cstdio>
#include <memory>
#include <stdexcept>

namespace tendril::tools {

void WriteFusedMeshPly(const planner::TriangleMesh& mesh_W,
                       const std::vector<std::uint32_t>& observations,
                       const std::string& path) {
  if (observations.size() != mesh_W.vertices.size()) {
    throw std::invalid_argument(
        "WriteFusedMeshPly: " + std::to_string(observations.size()) +
        " observation counts for " + std::to_string(mesh_W.vertices.size()) +
        " vertices");
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(
      std::fopen(path.c_str(), "w"), &std::fclose);
  if (f == nullptr)
    throw std::runtime_error(path + ": cannot open for writing");
  std::fprintf(f.get(),
               "ply\nformat ascii 1.0\ncomment tendril fused partial mesh "
               "(frame W, metres)\nelement vertex %zu\nproperty float x\n"
               "property float y\nproperty float z\nproperty uint "
               "observations\nelement face %zu\nproperty list uchar int "
               "vertex_indices\nend_header\n",
               mesh_W.vertices.size(), mesh_W.triangles.size());
  for (size_t v = 0; v < mesh_W.vertices.size(); ++v) {
    const auto& p = mesh_W.vertices[v];
    std::fprintf(f.get(), "%.7g %.7g %.7g %u\n", p.x(), p.y(), p.z(),
                 observations[v]);
  }
  for (const auto& t : mesh_W.triangles) {
    std::fprintf(f.get(), "3 %d %d %d\n", t[0], t[1], t[2]);
  }
  if (std::fflush(f.get()) != 0 || std::ferror(f.get())) {
    throw std::runtime_error(path + ": write failed");
  }
}

}  // namespace tendril::tools
