// resolution_bench: the planning cost against mesh resolution (issue 12).
// One object and one clutter: a bottle-like surface of revolution standing
// where teapot_u's teapot stands, in teapot_u's U-channel, with teapot_u's
// arm and C0; the same bottle at several mesh resolutions, generated here.
// For each it prints the time to load the scene and build what planning
// needs (BVH, cross-section mesh, normals), and one whole plan (nearest,
// every vertex visible; the plan is handed what was built, so it builds
// nothing again): knots, ms/knot, total s, checks/knot, force closure and
// epsilon, the process's peak RSS so far (resolutions run from coarse to
// fine, so it is each one's peak), and a hash of the plan (status and every
// knot's configuration, bit for bit).
//
// usage: resolution_bench SOURCE_DIR OUT_DIR [MAX_TRIANGLES [MIN_TRIANGLES
//        [load-only|parallel]]]
// Rows outside [MIN_TRIANGLES, MAX_TRIANGLES] are skipped; "load-only"
// builds and times the structures but does not plan (for profiling the
// load alone, e.g. under perf record), and prints for each row, and for
// teapot_u's own target, a hash of the cutter's welding, edge counts and
// the cross-sections by 96 planes (to check that a change to the cutter
// leaves its answers bit for bit); "parallel" builds the structures with
// PrepareScene on two threads, as a service would, and times that load
// (wall, and the process's CPU) instead of each structure alone.

#include <sys/resource.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "tendril/geometry/cross_section.h"
#include "tendril/geometry/feasibility_checker.h"
#include "tendril/geometry/surface_normals.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/planner/grasp_planner.h"
#include "tendril/planner/prepared_scene.h"
#include "tendril_scenes/mesh_shapes.h"

namespace {

using namespace tendril;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of the calling thread, seconds (what the machine's load does not
// inflate, unlike wall time).
double ThreadCpuS() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// CPU time of the whole process (every thread), seconds.
double ProcessCpuS() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

// FNV-1a over raw bytes.
struct Hasher {
  std::uint64_t h = 1469598103934665603ull;
  void Bytes(const void* p, std::size_t n) {
    const unsigned char* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  }
  template <typename T>
  void Add(const T& v) {
    Bytes(&v, sizeof(v));
  }
};

// A hash of what the cutter answers on `mesh`: its welding, its counts and
// the cross-sections (every polyline, every vertex's fields) by 96 planes
// through the mesh's box, their normals and origins from a fixed sequence.
std::uint64_t CutterHash(const planner::CrossSectionMesh& cutter,
                         const planner::TriangleMesh& mesh) {
  Hasher hash;
  for (int r : cutter.representatives()) hash.Add(r);
  hash.Add(cutter.num_welded_vertices());
  hash.Add(cutter.num_triangles());
  hash.Add(cutter.num_edges());
  hash.Add(cutter.num_boundary_edges());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  for (int i = 0; i < 96; ++i) {
    // Golden-ratio sequences: well spread, reproducible.
    const double a = std::fmod(0.618033988749895 * (i + 1), 1.0);
    const double b = std::fmod(0.754877666246693 * (i + 1), 1.0);
    const double c = std::fmod(0.569840290998053 * (i + 1), 1.0);
    planner::SectionPlane plane;
    plane.origin_W = lo + Eigen::Vector3d(a, b, c).cwiseProduct(hi - lo);
    const double phi = 2.0 * M_PI * b, z = 2.0 * a - 1.0;
    plane.normal_W = Eigen::Vector3d(std::sqrt(1.0 - z * z) * std::cos(phi),
                                     std::sqrt(1.0 - z * z) * std::sin(phi), z);
    if (i % 8 == 0) plane.normal_W = Eigen::Vector3d::UnitZ();  // Level cuts.
    plane.x_W = plane.normal_W.unitOrthogonal();
    plane.z_W = plane.normal_W.cross(plane.x_W);
    const planner::CrossSection section = cutter.Compute(plane);
    hash.Add(section.polylines.size());
    for (const planner::CrossSectionPolyline& poly : section.polylines) {
      hash.Add(poly.closed);
      hash.Add(poly.vertices.size());
      for (const planner::CrossSectionVertex& v : poly.vertices) {
        hash.Bytes(v.p_W.data(), 3 * sizeof(double));
        hash.Add(v.x);
        hash.Add(v.z);
        hash.Add(v.vertex_a);
        hash.Add(v.vertex_b);
        hash.Add(v.t);
        hash.Add(v.visible);
      }
    }
  }
  return hash.h;
}

// A hash of a plan's answer: its status and every knot's configuration, bit
// for bit (to tell whether a change to the planner left the plan as it was).
std::uint64_t PlanHash(const planner::PlanResult& r) {
  Hasher hash;
  hash.Add(r.status);
  for (const planner::PlannedKnot& knot : r.knots) {
    for (const planner::SectionConfig& q : knot.C) {
      hash.Add(q.length);
      hash.Add(q.curvature);
      hash.Add(q.phi);
    }
  }
  return hash.h;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: resolution_bench SOURCE_DIR OUT_DIR "
                 "[MAX_TRIANGLES [MIN_TRIANGLES [load-only|parallel]]]\n");
    return 2;
  }
  const std::filesystem::path src = argv[1], out = argv[2];
  const long max_triangles = argc > 3 ? std::atol(argv[3]) : 400000;
  const long min_triangles = argc > 4 ? std::atol(argv[4]) : 0;
  const bool load_only = argc > 5 && std::string(argv[5]) == "load-only";
  const bool parallel = argc > 5 && std::string(argv[5]) == "parallel";
  if (argc > 5 && !load_only && !parallel) {
    std::fprintf(stderr,
                 "resolution_bench: the sixth argument must be 'load-only' "
                 "or 'parallel', not '%s'\n",
                 argv[5]);
    return 2;
  }
  std::filesystem::create_directories(out);
  std::ifstream in(src / "deploy/scenes/teapot_u.yaml");
  if (!in) {
    std::fprintf(stderr, "resolution_bench: no teapot_u.yaml under %s\n",
                 argv[1]);
    return 2;
  }
  std::stringstream text;
  text << in.rdbuf();
  // load_s: wall; cpu columns: this thread's CPU time of loading the scene
  // (parse), building the checker, the cutter and the normals, the whole
  // load + build, and the plan (ms/knot and s/plan; the plan is handed the
  // structures built here, GraspProblem::prepared, and builds none).
  std::printf(
      "%10s %8s %8s %9s %9s %10s %7s %9s %8s %7s %7s %7s %7s %8s %9s %9s "
      "%16s\n",
      "triangles", "load_s", "knots", "ms/knot", "total_s", "checks/kn", "fc",
      "epsilon", "rss_MB", "parse", "checker", "cut", "normals", "load_cpu",
      "ms/kn_cpu", "plan_cpu", "plan_hash");
  // Bands round x bands along: about 2 x sides x rings triangles each.
  const int grid[][2] = {{12, 14}, {24, 28}, {64, 73}, {180, 207}, {360, 411}};
  for (const auto& g : grid) {
    // The generated mesh is written and dropped before the load, so the
    // peak RSS is the planner's (a service holds no second copy).
    int num_triangles = 0;
    std::string stem;
    std::filesystem::path obj;
    {
      const planner::TriangleMesh bottle =
          tools::scenes::MakeBottle(0.11, 0.22, g[0], g[1]);
      num_triangles = bottle.num_triangles();
      if (num_triangles > max_triangles) break;
      if (num_triangles < min_triangles) continue;
      stem = "bottle_u_" + std::to_string(num_triangles);
      obj = out / (stem + ".obj");
      std::ofstream(obj) << tools::scenes::MeshObjText(bottle, "bottle");
    }
    // teapot_u with its target replaced by the bottle, upright at the origin.
    std::string yaml = std::regex_replace(
        text.str(), std::regex("name: teapot_u"), "name: " + stem);
    yaml = std::regex_replace(
        yaml,
        std::regex("mesh: Collada/teapot_instancenodes.DAE\\n\\s*mesh_index: 1"
                   "\\n\\s*scale: 0.1\\n\\s*pose: \\{[^}]*\\}"),
        "mesh: " + obj.string() +
            "\n  pose: {position: [0, 0, 0], rpy: [0, 0, 0]}");
    const std::filesystem::path scene_path = out / (stem + ".yaml");
    std::ofstream(scene_path) << yaml;

    const Clock::time_point t0 = Clock::now();
    double cpu[5];
    cpu[0] = ThreadCpuS();
    planner::GraspProblem problem{planner::LoadScene(scene_path.string())};
    const planner::Scene& scene = problem.scene;
    problem.scene.target.mesh_W.SetAllVisible();
    planner::PlannerOptions options = planner::PlannerOptions::FromScene(scene);
    options.strategy = planner::VertexStrategy::kNearest;
    cpu[1] = ThreadCpuS();
    const double process_cpu0 = ProcessCpuS();
    if (parallel) {
      // As a service would load: PrepareScene on two threads. The split
      // columns are not measured (the threads overlap); load_cpu is the
      // whole process's CPU time of the load, both threads.
      planner::PrepareSceneRequest request;
      request.feasibility = options.feasibility;
      problem.prepared = planner::PrepareScene(scene, request);
      cpu[2] = cpu[3] = cpu[4] = NAN;
    } else {
      // Built once, timed one by one, and handed to the plan (which would
      // otherwise build them again).
      problem.prepared.checker =
          std::make_shared<const planner::FeasibilityChecker>(
              scene, options.feasibility);
      cpu[2] = ThreadCpuS();
      problem.prepared.cross_sections =
          std::make_shared<const planner::CrossSectionMesh>(
              scene.target.mesh_W);
      cpu[3] = ThreadCpuS();
      problem.prepared.normals =
          std::make_shared<const planner::SurfaceNormals>(scene.target.mesh_W);
      cpu[4] = ThreadCpuS();
    }
    const double load_s = Since(t0);
    const double load_cpu = parallel
                                ? cpu[1] - cpu[0] + ProcessCpuS() - process_cpu0
                                : cpu[4] - cpu[0];
    const double plan_cpu0 = ThreadCpuS();
    const planner::PlanResult r = load_only
                                      ? planner::PlanResult{}
                                      : planner::PlanGrasp(problem, options);
    const double plan_cpu = ThreadCpuS() - plan_cpu0;
    std::printf(
        "%10d %8.3f %8d %9.3f %9.3f %10.1f %7s %9.4f %8.1f %7.3f %7.3f %7.3f "
        "%7.3f %8.3f %9.3f %9.3f %016llx\n",
        num_triangles, load_s, r.metrics.knots,
        r.metrics.planning_time_per_knot_ms, r.metrics.total_planning_time_s,
        r.metrics.avg_collision_checks_per_knot,
        r.status == planner::PlanResult::Status::kForceClosure ? "yes" : "no",
        r.metrics.epsilon, PeakRssMb(), cpu[1] - cpu[0], cpu[2] - cpu[1],
        cpu[3] - cpu[2], cpu[4] - cpu[3], load_cpu,
        r.metrics.knots > 0 ? 1e3 * plan_cpu / r.metrics.knots : 0.0, plan_cpu,
        static_cast<unsigned long long>(PlanHash(r)));
    if (load_only) {
      std::printf("cutter hash %d triangles: %016llx\n", num_triangles,
                  static_cast<unsigned long long>(CutterHash(
                      *problem.prepared.cross_sections, scene.target.mesh_W)));
    }
    std::fflush(stdout);
  }
  if (load_only) {
    planner::Scene teapot =
        planner::LoadScene((src / "deploy/scenes/teapot_u.yaml").string());
    teapot.target.mesh_W.SetAllVisible();
    const planner::CrossSectionMesh cutter(teapot.target.mesh_W);
    std::printf("cutter hash teapot_u (%d triangles): %016llx\n",
                teapot.target.mesh_W.num_triangles(),
                static_cast<unsigned long long>(
                    CutterHash(cutter, teapot.target.mesh_W)));
  }
  return 0;
}
