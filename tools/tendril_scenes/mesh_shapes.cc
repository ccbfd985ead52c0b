#include "tendril_scenes/mesh_shapes.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace tendril::tools::scenes {
namespace {

using planner::TriangleMesh;

// A surface of revolution about z: one ring per profile point (r, z), r > 0,
// bottom to top, x scaled by sx and y by sy, closed by fans to the axis
// points at the first and last z.
TriangleMesh Revolve(const std::vector<std::pair<double, double>>& profile,
                     double z_bottom, double z_top, int sides, double sx,
                     double sy) {
  TriangleMesh m;
  const int rings = static_cast<int>(profile.size());
  for (const auto& [r, z] : profile) {
    for (int k = 0; k < sides; ++k) {
      const double a = 2.0 * M_PI * k / sides;
      m.vertices.emplace_back(sx * r * std::cos(a), sy * r * std::sin(a), z);
    }
  }
  const int bottom = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0.0, 0.0, z_bottom);
  const int top = bottom + 1;
  m.vertices.emplace_back(0.0, 0.0, z_top);
  auto at = [sides](int ring, int k) { return ring * sides + (k % sides); };
  for (int j = 0; j + 1 < rings; ++j) {
    for (int k = 0; k < sides; ++k) {
      const int a = at(j, k), b = at(j, k + 1), c = at(j + 1, k + 1),
                d = at(j + 1, k);
      m.triangles.emplace_back(a, b, c);
      m.triangles.emplace_back(a, c, d);
    }
  }
  for (int k = 0; k < sides; ++k) {
    m.triangles.emplace_back(bottom, at(0, k + 1), at(0, k));
    m.triangles.emplace_back(top, at(rings - 1, k), at(rings - 1, k + 1));
  }
  m.SetAllVisible();
  return m;
}

struct FileCloser {
  void operator()(FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};

}  // namespace

double Uniform01(std::mt19937_64* rng) {
  return static_cast<double>((*rng)() >> 11) * 0x1.0p-53;
}

double UniformIn(std::mt19937_64* rng, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(rng);
}

int UniformIndex(std::mt19937_64* rng, int n) {
  return std::min(n - 1, static_cast<int>(Uniform01(rng) * n));
}

TriangleMesh MakeBox(const Eigen::Vector3d& size) {
  TriangleMesh m;
  const Eigen::Vector3d h = 0.5 * size;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                            (i & 4) ? h.z() : -h.z());
  }
  // Two triangles per face, counter-clockwise seen from outside.
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.emplace_back(f[0], f[1], f[2]);
    m.triangles.emplace_back(f[0], f[2], f[3]);
  }
  m.SetAllVisible();
  return m;
}

TriangleMesh MakeCylinder(double radius, double length, int sides, int rings) {
  if (sides < 3 || rings < 1) {
    throw std::invalid_argument("MakeCylinder: needs sides >= 3, rings >= 1");
  }
  std::vector<std::pair<double, double>> profile;
  for (int j = 0; j <= rings; ++j) {
    profile.emplace_back(radius, -0.5 * length + length * j / rings);
  }
  return Revolve(profile, -0.5 * length, 0.5 * length, sides, 1.0, 1.0);
}

TriangleMesh MakeEllipsoid(const Eigen::Vector3d& radii, int sides,
                           int stacks) {
  if (sides < 3 || stacks < 2) {
    throw std::invalid_argument("MakeEllipsoid: needs sides >= 3, stacks >= 2");
  }
  std::vector<std::pair<double, double>> profile;
  for (int j = 1; j < stacks; ++j) {
    const double t = M_PI * j / stacks;
    profile.emplace_back(std::sin(t), -radii.z() * std::cos(t));
  }
  return Revolve(profile, -radii.z(), radii.z(), sides, radii.x(), radii.y());
}

TriangleMesh MakeBottle(double radius, double height, int sides, int rings) {
  if (sides < 3 || rings < 4) {
    throw std::invalid_argument("MakeBottle: needs sides >= 3, rings >= 4");
  }
  auto r_of = [radius](double t) {  // t = z / height.
    if (t <= 0.55) return radius;
    if (t >= 0.78) return 0.38 * radius;
    const double u = (t - 0.55) / 0.23;
    return radius * (0.38 + 0.62 * 0.5 * (1.0 + std::cos(M_PI * u)));
  };
  std::vector<std::pair<double, double>> profile;
  for (int j = 0; j <= rings; ++j) {
    const double t = static_cast<double>(j) / rings;
    profile.emplace_back(r_of(t), height * t);
  }
  return Revolve(profile, 0.0, height, sides, 1.0, 1.0);
}

TriangleMesh MakeConvexPolyhedron(const Eigen::Vector3d& radii, int points,
                                  std::mt19937_64* rng) {
  std::vector<coordT> coords;
  for (int i = 0; i < points; ++i) {
    // A uniform direction from the rejection-free cylinder-area method.
    const double z = UniformIn(rng, -1.0, 1.0);
    const double a = UniformIn(rng, 0.0, 2.0 * M_PI);
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    coords.push_back(radii.x() * s * std::cos(a));
    coords.push_back(radii.y() * s * std::sin(a));
    coords.push_back(radii.z() * z);
  }
  TriangleMesh m;
  std::unique_ptr<FILE, FileCloser> sink(std::fopen("/dev/null", "w"));
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, sink.get());
  char options[] = "qhull Qt";
  const int code = qh_new_qhull(qh, 3, points, coords.data(), False, options,
                                nullptr, sink.get());
  if (code == 0) {
    std::map<int, int> index_of;  // Qhull point id -> mesh vertex.
    facetT* facet;
    FORALLfacets {
      int ids[3];
      int k = 0;
      vertexT* vertex;
      vertexT** vertexp;
      FOREACHvertex_(facet->vertices) {
        if (k < 3) ids[k] = qh_pointid(qh, vertex->point);
        ++k;
      }
      if (k != 3) continue;
      Eigen::Vector3i t;
      for (int j = 0; j < 3; ++j) {
        auto [it, added] =
            index_of.emplace(ids[j], static_cast<int>(m.vertices.size()));
        if (added) {
          m.vertices.emplace_back(coords[3 * ids[j]], coords[3 * ids[j] + 1],
                                  coords[3 * ids[j] + 2]);
        }
        t[j] = it->second;
      }
      m.triangles.push_back(t);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (code != 0 || m.triangles.size() < 4) {
    throw std::runtime_error("MakeConvexPolyhedron: Qhull failed (code " +
                             std::to_string(code) + ")");
  }
  // Outward: the hull holds the origin-ish centroid, so each face turns away.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : m.vertices) c += v;
  c /= static_cast<double>(m.vertices.size());
  for (Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3d& a = m.vertices[t[0]];
    const Eigen::Vector3d n =
        (m.vertices[t[1]] - a).cross(m.vertices[t[2]] - a);
    if (n.dot(a - c) < 0.0) std::swap(t[1], t[2]);
  }
  m.SetAllVisible();
  return m;
}

TriangleMesh SubdivideToAtLeast(const TriangleMesh& mesh, int min_triangles) {
  TriangleMesh m = mesh;
  while (m.num_triangles() < min_triangles && m.num_triangles() > 0) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto [it, added] = mid.emplace(key, static_cast<int>(m.vertices.size()));
      if (added) {
        const Eigen::Vector3d p = 0.5 * (m.vertices[a] + m.vertices[b]);
        m.vertices.push_back(p);
      }
      return it->second;
    };
    std::vector<Eigen::Vector3i> out;
    out.reserve(4 * m.triangles.size());
    for (const Eigen::Vector3i& t : m.triangles) {
      const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]),
                ca = midpoint(t[2], t[0]);
      out.emplace_back(t[0], ab, ca);
      out.emplace_back(ab, t[1], bc);
      out.emplace_back(ca, bc, t[2]);
      out.emplace_back(ab, bc, ca);
    }
    m.triangles = std::move(out);
  }
  m.SetAllVisible();
  return m;
}

int CountBoundaryEdges(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> uses;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int j = 0; j < 3; ++j) ++uses[std::minmax(t[j], t[(j + 1) % 3])];
  }
  int boundary = 0;
  for (const auto& [edge, n] : uses) boundary += n == 1 ? 1 : 0;
  return boundary;
}

std::string ShortestDouble(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

std::string MeshObjText(const TriangleMesh& mesh,
                        const std::string& object_name) {
  std::string out = "# tendril-scenes mesh\no " + object_name + "\n";
  for (const auto& v : mesh.vertices) {
    out += "v " + ShortestDouble(v.x()) + " " + ShortestDouble(v.y()) + " " +
           ShortestDouble(v.z()) + "\n";
  }
  for (const auto& t : mesh.triangles) {
    out += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) +
           " " + std::to_string(t[2] + 1) + "\n";
  }
  return out;
}

}  // namespace tendril::tools::scenes
