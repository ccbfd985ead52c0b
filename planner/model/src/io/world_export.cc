#include "tendril/model/io/world_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace tendril::planner {
namespace {

// Adds triangle (a, b, c) of `mesh`, wound so its normal points along
// `outward` (counter-clockwise seen from outside).
void AddOriented(TriangleMesh* mesh, int a, int b, int c,
                 const Eigen::Vector3d& outward) {
  const auto& v = mesh->vertices;
  const Eigen::Vector3d n = (v[b] - v[a]).cross(v[c] - v[a]);
  if (n.dot(outward) >= 0.0) {
    mesh->triangles.emplace_back(a, b, c);
  } else {
    mesh->triangles.emplace_back(a, c, b);
  }
}

TriangleMesh BoxMesh(const Eigen::Vector3d& size, const Eigen::Isometry3d& X) {
  TriangleMesh mesh;
  const Eigen::Vector3d h = 0.5 * size;
  // Corner i has coordinate k at +h[k] when bit k of i is set.
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d c_O((i & 1) ? h.x() : -h.x(),
                              (i & 2) ? h.y() : -h.y(),
                              (i & 4) ? h.z() : -h.z());
    mesh.vertices.push_back(X * c_O);
  }
  for (int axis = 0; axis < 3; ++axis) {
    const int u = 1 << ((axis + 1) % 3);
    const int w = 1 << ((axis + 2) % 3);
    for (int side = 0; side < 2; ++side) {
      const int base = side ? (1 << axis) : 0;
      Eigen::Vector3d out_O = Eigen::Vector3d::Zero();
      out_O[axis] = side ? 1.0 : -1.0;
      const Eigen::Vector3d out_W = X.linear() * out_O;
      AddOriented(&mesh, base, base + u, base + u + w, out_W);
      AddOriented(&mesh, base, base + u + w, base + w, out_W);
    }
  }
  mesh.SetAllVisible();
  return mesh;
}

TriangleMesh CylinderMesh(double radius, double length, int n,
                          const Eigen::Isometry3d& X) {
  TriangleMesh mesh;
  const double h = 0.5 * length;
  // Vertices: bottom rim 0..n-1, top rim n..2n-1, bottom centre, top centre.
  for (int side = 0; side < 2; ++side) {
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * M_PI * k / n;
      mesh.vertices.push_back(X * Eigen::Vector3d(radius * std::cos(a),
                                                  radius * std::sin(a),
                                                  side ? h : -h));
    }
  }
  const int bottom = 2 * n;
  const int top = 2 * n + 1;
  mesh.vertices.push_back(X * Eigen::Vector3d(0, 0, -h));
  mesh.vertices.push_back(X * Eigen::Vector3d(0, 0, h));
  const Eigen::Vector3d up_W = X.linear() * Eigen::Vector3d::UnitZ();
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    const double mid = 2.0 * M_PI * (k + 0.5) / n;
    const Eigen::Vector3d out_W =
        X.linear() * Eigen::Vector3d(std::cos(mid), std::sin(mid), 0.0);
    AddOriented(&mesh, k, k1, n + k1, out_W);
    AddOriented(&mesh, k, n + k1, n + k, out_W);
    AddOriented(&mesh, bottom, k, k1, -up_W);
    AddOriented(&mesh, top, n + k, n + k1, up_W);
  }
  mesh.SetAllVisible();
  return mesh;
}

// The shortest decimal text that reads back as exactly v.
std::string Exact(double v) {
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

void WriteObject(const std::string& name, const TriangleMesh& mesh,
                 int* next_index, std::ostream& out) {
  out << "o " << name << "\n";
  for (const auto& p : mesh.vertices) {
    out << "v " << Exact(p.x()) << " " << Exact(p.y()) << " " << Exact(p.z())
        << "\n";
  }
  const int offset = *next_index;
  for (const auto& t : mesh.triangles) {
    out << "f " << offset + t[0] << " " << offset + t[1] << " " << offset + t[2]
        << "\n";
  }
  *next_index += mesh.num_vertices();
}

}  // namespace

int CylinderSegments(double radius, double max_deviation) {
  int n = 8;
  if (radius > max_deviation / 2.0) {
    const double c = 1.0 - max_deviation / radius;
    if (c > -1.0)
      n = std::max(n, static_cast<int>(std::ceil(M_PI / std::acos(c))));
  }
  // Guard the bound against rounding in acos.
  while (radius * (1.0 - std::cos(M_PI / n)) > max_deviation && n < (1 << 20)) {
    ++n;
  }
  return n;
}

TriangleMesh ObstacleMesh(const Obstacle& obstacle,
                          const WorldExportOptions& options) {
  switch (obstacle.shape) {
    case Obstacle::Shape::kBox:
      return BoxMesh(obstacle.box_size, obstacle.X_WO);
    case Obstacle::Shape::kCylinder:
      return CylinderMesh(
          obstacle.cylinder_radius, obstacle.cylinder_length,
          CylinderSegments(obstacle.cylinder_radius, options.max_deviation),
          obstacle.X_WO);
    case Obstacle::Shape::kMesh:
      return obstacle.mesh_W;
  }
  return {};
}

void WriteWorldObj(const Scene& scene, std::ostream& out,
                   const WorldExportOptions& options) {
  out << "# tendril world of scene " << scene.name
      << ": geometry in W, metres\n";
  int next_index = 1;
  WriteObject("target", scene.target.mesh_W, &next_index, out);
  for (const auto& obstacle : scene.obstacles) {
    WriteObject("obstacle:" + obstacle.name, ObstacleMesh(obstacle, options),
                &next_index, out);
  }
}

std::string WorldObjString(const Scene& scene,
                           const WorldExportOptions& options) {
  std::ostringstream out;
  WriteWorldObj(scene, out, options);
  return out.str();
}

void WriteWorldObj(const Scene& scene, const std::string& path,
                   const WorldExportOptions& options) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write world file " + path);
  WriteWorldObj(scene, out, options);
  out.flush();
  if (!out) throw std::runtime_error("cannot write world file " + path);
}

}  // namespace tendril::planner
