#include "tendril/perception/fused_mesh_ply.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace tendril::perception {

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

namespace {

// The header WriteFusedMeshPly writes, line by line, with the two counts
// in place of "%zu".
constexpr const char* kHeader[] = {"ply",
                                   "format ascii 1.0",
                                   nullptr,  // A comment: any text.
                                   "element vertex %zu",
                                   "property float x",
                                   "property float y",
                                   "property float z",
                                   "property uint observations",
                                   "element face %zu",
                                   "property list uchar int vertex_indices",
                                   "end_header"};

class PlyLines {
 public:
  explicit PlyLines(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw std::runtime_error(path + ": cannot open for reading");
  }
  // The next line; throws when the file ends before it.
  std::string Next(const char* what) {
    std::string line;
    ++number_;
    if (!std::getline(in_, line)) Fail(std::string("ends before ") + what);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return line;
  }
  bool AtEnd() {
    std::string line;
    while (std::getline(in_, line)) {
      ++number_;
      if (line.find_first_not_of(" \t\r") != std::string::npos) return false;
    }
    return true;
  }
  [[noreturn]] void Fail(const std::string& why) const {
    throw std::runtime_error(path_ + ":" + std::to_string(number_) + ": " +
                             why);
  }

 private:
  std::string path_;
  std::ifstream in_;
  int number_ = 0;
};

// A count in the header (element lines), strictly decimal.
std::size_t HeaderCount(PlyLines* lines, const std::string& line,
                        const std::string& prefix) {
  if (line.compare(0, prefix.size(), prefix) != 0) {
    lines->Fail("expected \"" + prefix + "N\", got \"" + line + "\"");
  }
  const std::string digits = line.substr(prefix.size());
  if (digits.empty() || digits.size() > 10 ||
      digits.find_first_not_of("0123456789") != std::string::npos) {
    lines->Fail("\"" + line + "\" has no count");
  }
  return static_cast<std::size_t>(std::stoull(digits));
}

}  // namespace

FusedMeshFile ReadFusedMeshPly(const std::string& path) {
  PlyLines lines(path);
  std::size_t num_vertices = 0, num_faces = 0;
  for (const char* expected : kHeader) {
    const std::string line = lines.Next("the end of the header");
    if (expected == nullptr) {
      if (line.compare(0, 8, "comment ") != 0 && line != "comment") {
        lines.Fail("expected a comment line, got \"" + line + "\"");
      }
      continue;
    }
    const std::string pattern = expected;
    const std::size_t count_at = pattern.find("%zu");
    if (count_at != std::string::npos) {
      const std::size_t n =
          HeaderCount(&lines, line, pattern.substr(0, count_at));
      (pattern.find("vertex") != std::string::npos ? num_vertices : num_faces) =
          n;
      continue;
    }
    if (line != pattern) {
      lines.Fail("expected \"" + pattern + "\", got \"" + line +
                 "\" (only "
                 "the PLY that WriteFusedMeshPly writes is read)");
    }
  }
  FusedMeshFile out;
  out.mesh_W.vertices.reserve(num_vertices);
  out.observations.reserve(num_vertices);
  for (std::size_t v = 0; v < num_vertices; ++v) {
    std::istringstream fields(lines.Next("the last vertex"));
    double x, y, z;
    long long count;
    std::string rest;
    if (!(fields >> x >> y >> z >> count) || (fields >> rest)) {
      lines.Fail("vertex " + std::to_string(v) +
                 " is not \"x y z observations\"");
    }
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      lines.Fail("vertex " + std::to_string(v) + " is not finite");
    }
    if (count < 0 || count > 0xffffffffLL) {
      lines.Fail("vertex " + std::to_string(v) +
                 " has an observation count out of range");
    }
    out.mesh_W.vertices.emplace_back(x, y, z);
    out.observations.push_back(static_cast<std::uint32_t>(count));
  }
  out.mesh_W.triangles.reserve(num_faces);
  for (std::size_t f = 0; f < num_faces; ++f) {
    std::istringstream fields(lines.Next("the last face"));
    long long n, a, b, c;
    std::string rest;
    if (!(fields >> n >> a >> b >> c) || (fields >> rest) || n != 3) {
      lines.Fail("face " + std::to_string(f) + " is not \"3 a b c\"");
    }
    for (long long i : {a, b, c}) {
      if (i < 0 || i >= static_cast<long long>(num_vertices)) {
        lines.Fail("face " + std::to_string(f) + " names vertex " +
                   std::to_string(i) + " of " + std::to_string(num_vertices));
      }
    }
    out.mesh_W.triangles.emplace_back(static_cast<int>(a), static_cast<int>(b),
                                      static_cast<int>(c));
  }
  if (!lines.AtEnd()) lines.Fail("more lines than the header announces");
  out.mesh_W.visible.resize(num_vertices);
  for (std::size_t v = 0; v < num_vertices; ++v) {
    out.mesh_W.visible[v] = out.observations[v] > 0 ? 1 : 0;
  }
  return out;
}

}  // namespace tendril::perception
