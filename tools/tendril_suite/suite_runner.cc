#include "tendril_suite/suite_runner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

// The planner's independent brute-force geometry (not the engine's code).
#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/planner/knot_generator.h"
#include "tendril/planner/plan_result_json.h"
#include "tendril/test_support/brute_force_path_check.h"
#include "tendril/viz/plan_image.h"

namespace tendril::tools::suite {
namespace {

namespace fs = std::filesystem;
using planner::PlanResult;

}  // namespace

// Every knot and every straight line between successive knots, judged by
// the brute force of brute_force_geometry.h at the spacing, step and slack
// of brute_force_path_check.h (ExpectWholePathFeasible and Judge). A
// distance matters here only below w + tolerance + slack + 1 mm (a
// triangle, obstacle or section farther cannot make a violation), so each
// is capped there and the target's triangles are found through a grid
// (BruteMeshGrid, exact below its cap): a fine mesh and a plan of 30,000
// knots are then judged in seconds, not tens of minutes. Returns "" when
// all pass.
std::string CheckPlanValidity(const planner::Scene& scene, const PlanResult& r,
                              int* judged) {
  namespace pt = planner::testing;
  namespace brute = planner::brute;
  const brute::BruteMesh target(scene.target.mesh_W);
  const brute::BruteMeshGrid target_grid(target, 0.01);
  std::vector<brute::BruteObstacle> obstacles;
  for (const planner::Obstacle& o : scene.obstacles) obstacles.emplace_back(o);
  const double tol = scene.contact.penetration_tolerance;
  const int n = scene.arm.num_sections();
  *judged = 0;
  for (size_t j = 0; j < r.knots.size(); ++j) {
    const planner::Configuration& B = r.knots[j].C;
    std::string why;
    if (!planner::WithinLimits(scene.arm, B, &why)) {
      return "knot " + std::to_string(j) + " outside the limits: " + why;
    }
    int steps = 1;
    if (j > 0) {
      steps = std::max(
          1, static_cast<int>(std::ceil(planner::ConfigurationDistance(
                                            scene.arm, r.knots[j - 1].C, B) /
                                        1e-3)));
    }
    // samples[s][k]: section k's backbone at step s.
    std::vector<std::vector<brute::PointGroups>> samples;
    for (int s = 1; s <= steps; ++s) {
      const planner::Configuration C =
          j == 0 ? B
                 : planner::Interpolate(r.knots[j - 1].C, B,
                                        static_cast<double>(s) / steps);
      const planner::ArmFrames frames = planner::ComputeFrames(scene.arm, C);
      std::vector<brute::PointGroups> per_section;
      for (int k = 0; k < n; ++k) {
        per_section.emplace_back(
            brute::SampleArc(frames, C, k, 0.0, C[k].length, pt::kSpacing));
      }
      samples.push_back(std::move(per_section));
    }
    for (int s = 0; s < steps; ++s) {
      ++*judged;
      pt::BruteVerdict v;
      for (int k = 0; k < n; ++k) {
        const double w = scene.arm.sections[k].radius;
        const double cap = w + tol + pt::kSlack + 1e-3;
        v.target_gap = std::min(
            v.target_gap, target_grid.MinDistance(samples[s][k], cap) - w);
        for (const brute::BruteObstacle& o : obstacles) {
          v.obstacle_gap =
              std::min(v.obstacle_gap, o.MinDistance(samples[s][k], cap) - w);
        }
        for (int i = k + 2; i < n; ++i) {
          const double wi = scene.arm.sections[i].radius;
          const double d = brute::MinDistance(samples[s][k], samples[s][i],
                                              w + wi + pt::kSlack + 1e-3);
          v.self_margin = std::min(v.self_margin, d - w - wi);
        }
      }
      const std::string where =
          "knot " + std::to_string(j) + " step " + std::to_string(s + 1) + ": ";
      char buf[96];
      if (v.obstacle_gap <= -pt::kSlack) {
        std::snprintf(buf, sizeof(buf), "obstacle gap %.2f mm",
                      1e3 * v.obstacle_gap);
        return where + buf;
      }
      if (v.target_gap <= -tol - pt::kSlack) {
        std::snprintf(buf, sizeof(buf), "target penetration %.2f mm",
                      -1e3 * v.target_gap);
        return where + buf;
      }
      if (v.self_margin <= -pt::kSlack) {
        std::snprintf(buf, sizeof(buf), "self-collision %.2f mm",
                      1e3 * v.self_margin);
        return where + buf;
      }
    }
  }
  return "";
}

namespace {

// The moves each section may make (as PlanGrasp counts its budget).
std::vector<int> MoveBudget(const planner::Scene& scene) {
  std::vector<int> budget;
  for (const planner::SectionLimits& lim : scene.arm.sections) {
    budget.push_back(planner::StepBudget(lim, scene.planner.step));
  }
  return budget;
}

}  // namespace

std::string FailureCause(const planner::Scene& scene, const PlanResult& r) {
  if (r.status == PlanResult::Status::kForceClosure) return "";
  if (r.status == PlanResult::Status::kFailed) return "failed: " + r.message;
  std::string fc;
  const std::string& m = r.force_closure.message;
  const size_t span = m.find("span only ");
  if (m == "no contacts" || r.contacts.empty()) {
    fc = "no contacts";
  } else if (span != std::string::npos) {
    int k = 0;
    std::sscanf(m.c_str() + span, "span only %d", &k);
    fc = "wrench rank short (" + std::to_string(k) + "/6)";
  } else if (m.find("origin is not strictly inside") != std::string::npos) {
    fc = "origin outside the wrench hull";
  } else {
    fc = m.empty() ? "no force closure" : m;
  }
  // Why the sweep ended: every budget spent, else the most common pause.
  const std::vector<int> budget = MoveBudget(scene);
  std::vector<int> moves(budget.size(), 0);
  for (const planner::PlannedKnot& k : r.knots) {
    if (k.moved_section >= 0) ++moves[k.moved_section];
  }
  bool spent = true;
  for (size_t i = 0; i < budget.size(); ++i) spent &= moves[i] >= budget[i];
  std::string stop;
  if (spent) {
    stop = "budget exhausted";
  } else {
    int best = -1, best_count = 0;
    for (size_t o = 1; o < r.outcome_counts.size(); ++o) {
      if (r.outcome_counts[o] > best_count) {
        best = static_cast<int>(o);
        best_count = r.outcome_counts[o];
      }
    }
    stop = best < 0 ? "no pause recorded"
                    : std::string(planner::KnotOutcomeName(
                          static_cast<planner::KnotOutcome>(best)));
    std::replace(stop.begin(), stop.end(), '_', ' ');
  }
  if (r.metrics.knots == 0) stop = "no knot; " + stop;
  return fc + "; " + stop;
}

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path + ": cannot write the file");
}

}  // namespace

SuiteReport RunSuite(const SuiteRequest& request) {
  if (request.scenes < 1) {
    throw std::invalid_argument("--scenes must be >= 1");
  }
  if (request.strategies.empty() || request.visibilities.empty()) {
    throw std::invalid_argument("no strategy or visibility to run");
  }
  for (const std::string& s : request.strategies) {
    if (!planner::ParseVertexStrategy(s)) {
      throw std::invalid_argument("unknown strategy '" + s + "'");
    }
  }
  const auto t_start = std::chrono::steady_clock::now();
  const fs::path out(request.out_dir);
  const fs::path scene_dir = out / "scenes", run_dir = out / "runs";
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) {
    throw std::runtime_error(run_dir.string() +
                             ": cannot create: " + ec.message());
  }
  scenes::SceneGenRequest gen;
  gen.count = request.pairs ? std::max(1, request.scenes / 2) : request.scenes;
  gen.seed = request.seed;
  gen.out_dir = scene_dir.string();
  gen.family = request.family;
  gen.arm_sections = request.arm_sections;
  gen.pairs = request.pairs;
  const std::vector<scenes::GeneratedScene> generated =
      scenes::GenerateScenes(gen);
  std::vector<planner::Scene> loaded;
  loaded.reserve(generated.size());
  for (const auto& g : generated)
    loaded.push_back(planner::LoadScene(g.yaml_path));

  const std::set<std::string> wanted(request.only_scenes.begin(),
                                     request.only_scenes.end());
  std::set<std::string> missing = wanted;
  for (const auto& g : generated) missing.erase(g.name);
  if (!missing.empty()) {
    throw std::runtime_error("--only: no generated scene is named " +
                             *missing.begin() + " (seed " +
                             std::to_string(request.seed) + ", " +
                             std::to_string(generated.size()) + " scenes)");
  }
  SuiteReport report;
  for (size_t k = 0; k < generated.size(); ++k) {
    if (!wanted.empty() && !wanted.count(generated[k].name)) continue;
    for (const std::string& strategy : request.strategies) {
      for (VisibilityMode vis : request.visibilities) {
        SuiteRun run;
        run.scene = generated[k];
        run.strategy = strategy;
        run.visibility = vis;
        report.runs.push_back(run);
      }
    }
  }
  const int n_runs = static_cast<int>(report.runs.size());
  int threads = request.jobs > 0
                    ? request.jobs
                    : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, std::max(1, n_runs));
  report.threads = threads;

  std::atomic<int> next{0};
  std::mutex mutex;  // Guards the counters below and the bar.
  int done = 0, closed = 0, valid = 0;
  auto draw_bar = [&]() {
    if (!request.progress) return;
    const int width = 30;
    const int filled = n_runs > 0 ? width * done / n_runs : width;
    const double el = std::chrono::duration<double>(
                          std::chrono::steady_clock::now() - t_start)
                          .count();
    std::fprintf(
        stderr,
        "\rsuite [%-*s] %d/%d runs  force closure %d  valid %d  %.0f s ", width,
        std::string(filled, '#').c_str(), done, n_runs, closed, valid, el);
    std::fflush(stderr);
  };
  {
    std::lock_guard<std::mutex> lock(mutex);
    draw_bar();
  }
  auto worker = [&]() {
    while (true) {
      const int i = next.fetch_add(1);
      if (i >= n_runs) return;
      SuiteRun& run = report.runs[i];
      const size_t k = std::find_if(generated.begin(), generated.end(),
                                    [&](const auto& g) {
                                      return g.name == run.scene.name;
                                    }) -
                       generated.begin();
      const planner::Scene& scene = loaded[k];
      try {
        PlanRunRequest pr;
        pr.strategy = run.strategy;
        pr.visibility = run.visibility;
        pr.explore_samples = request.explore_samples;
        pr.regrasp_strategy = request.regrasp_strategy;
        pr.explore_bend_in_fits = request.explore_bend_in_fits;
        const PlanRun plan = RunPlan(scene, pr);
        const PlanResult& r = plan.result;
        run.status = planner::PlanStatusName(r.status);
        run.force_closure = r.status == PlanResult::Status::kForceClosure;
        run.message = r.message;
        run.cause = FailureCause(scene, r);
        run.knots = r.metrics.knots;
        run.contacts = static_cast<int>(r.contacts.size());
        run.ms_per_knot = r.metrics.planning_time_per_knot_ms;
        run.plan_s = r.metrics.total_planning_time_s;
        run.checks_per_knot = r.metrics.avg_collision_checks_per_knot;
        run.epsilon = r.metrics.epsilon;
        run.cost = r.cost;
        const std::string stem = run.scene.name + "__" + run.strategy + "__" +
                                 VisibilityModeName(run.visibility);
        run.result_path = (run_dir / (stem + ".json")).string();
        planner::WritePlanResultJson(scene, r, {plan.strategy, plan.seed},
                                     run.result_path);
        if (request.png) {
          run.png_path = (run_dir / (stem + ".png")).string();
          viz::WritePlanImage(scene, r, run.png_path);
        }
        run.validity = CheckPlanValidity(scene, r, &run.judged);
        run.valid = run.validity.empty();
      } catch (const std::exception& e) {
        // A run that could not finish counts as neither closed nor valid.
        run.status = "error";
        run.cause = std::string("error: ") + e.what();
        run.validity = "not checked (the run failed)";
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++done;
      closed += run.force_closure ? 1 : 0;
      valid += run.valid ? 1 : 0;
      draw_bar();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (request.progress) std::fprintf(stderr, "\n");
  WriteText((out / "runs.csv").string(), RunsCsv(report));
  report.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start)
          .count();
  return report;
}

namespace {

// The planner's CPU time in a plan: its phases' sum (no observer's).
double PlanCpuSeconds(const planner::PlanCost& c) {
  return c.prepare_s + c.turn_s + c.sweep_s + c.squeeze_s + c.tighten_s +
         c.close_gap_s + c.approach_fit_s + c.conform_s + c.explore_s +
         c.regrasp_s + c.final_s;
}

// The CSV columns of a plan's cost, from plan_cpu_s on.
std::string PlanCostCsv(const planner::PlanCost& c) {
  char text[512];
  std::snprintf(text, sizeof(text),
                "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,"
                "%lld,%lld,%.6f,%.6f",
                PlanCpuSeconds(c), c.prepare_s, c.turn_s, c.sweep_s,
                c.squeeze_s, c.tighten_s, c.close_gap_s, c.approach_fit_s,
                c.conform_s, c.explore_s, c.regrasp_s, c.final_s,
                static_cast<long long>(c.force_closure_tests),
                static_cast<long long>(c.hulls), c.hull_cpu_s, c.observer_s);
  return text;
}

}  // namespace

std::string RunsCsv(const SuiteReport& report) {
  std::ostringstream csv;
  csv << "scene,family,object,resolution,arm_sections,target_triangles,"
         "girth_over_reach,target_gap_mm,slot_gap_mm,strategy,visibility,"
         "status,force_closure,valid,knots,contacts,ms_per_knot,plan_s,"
         "checks_per_knot,epsilon,judged,cause,message,validity,plan_cpu_s,"
         "prepare_cpu_s,turn_cpu_s,sweep_cpu_s,squeeze_cpu_s,tighten_cpu_s,"
         "close_gap_cpu_s,approach_fit_cpu_s,conform_cpu_s,explore_cpu_s,"
         "regrasp_cpu_s,final_cpu_s,force_closure_tests,hulls,hull_cpu_s,"
         "observer_cpu_s\n";
  for (const SuiteRun& r : report.runs) {
    const auto& s = r.scene;
    char nums[256];
    std::snprintf(nums, sizeof(nums), "%.4f,%.2f,%.2f", s.girth / s.reach,
                  1e3 * s.target_gap, 1e3 * s.slot_gap);
    char metrics[256];
    std::snprintf(metrics, sizeof(metrics), "%d,%d,%.5f,%.6f,%.3f,%.6g,%d",
                  r.knots, r.contacts, r.ms_per_knot, r.plan_s,
                  r.checks_per_knot, r.epsilon, r.judged);
    csv << s.name << "," << scenes::ClutterFamilyName(s.family) << ","
        << s.object << "," << s.resolution << "," << s.arm_sections << ","
        << s.target_triangles << "," << nums << "," << r.strategy << ","
        << VisibilityModeName(r.visibility) << "," << r.status << ","
        << (r.force_closure ? 1 : 0) << "," << (r.valid ? 1 : 0) << ","
        << metrics << "," << CsvField(r.cause) << "," << CsvField(r.message)
        << "," << CsvField(r.validity) << "," << PlanCostCsv(r.cost) << "\n";
  }
  return csv.str();
}

std::string FormatReport(const SuiteReport& report) {
  std::ostringstream o;
  auto table = [&](const std::string& title, auto key_of) {
    std::map<std::string, std::vector<const SuiteRun*>> groups;
    for (const SuiteRun& r : report.runs) groups[key_of(r)].push_back(&r);
    char line[256];
    std::snprintf(line, sizeof(line), "%-16s %6s %6s %7s %7s %9s %9s %9s %9s\n",
                  title.c_str(), "runs", "fc", "rate", "knots", "ms/knot",
                  "ms/plan", "chk/knot", "eps(fc)");
    o << line;
    for (const auto& [key, runs] : groups) {
      int fc = 0;
      std::vector<double> knots, mspk, msp, cpk, eps;
      for (const SuiteRun* r : runs) {
        fc += r->force_closure ? 1 : 0;
        knots.push_back(r->knots);
        msp.push_back(1e3 * r->plan_s);
        if (r->knots > 0) {
          mspk.push_back(r->ms_per_knot);
          cpk.push_back(r->checks_per_knot);
        }
        if (r->force_closure) eps.push_back(r->epsilon);
      }
      std::snprintf(line, sizeof(line),
                    "%-16s %6zu %6d %6.1f%% %7.0f %9.3f %9.1f %9.1f %9.4f\n",
                    key.c_str(), runs.size(), fc, 100.0 * fc / runs.size(),
                    Median(knots), Median(mspk), Median(msp), Median(cpk),
                    Median(eps));
      o << line;
    }
    o << "\n";
  };
  table("strategy", [](const SuiteRun& r) {
    return r.strategy + "/" + VisibilityModeName(r.visibility);
  });
  table("family", [](const SuiteRun& r) {
    return std::string(scenes::ClutterFamilyName(r.scene.family));
  });
  table("object", [](const SuiteRun& r) { return r.scene.object; });
  table("arm", [](const SuiteRun& r) {
    return std::to_string(r.scene.arm_sections) + " sections";
  });
  table("resolution", [](const SuiteRun& r) { return r.scene.resolution; });

  // Where the planner's CPU time went, summed over every run.
  planner::PlanCost sum;
  std::vector<double> cpu_ms;
  for (const SuiteRun& r : report.runs) {
    const planner::PlanCost& c = r.cost;
    sum.prepare_s += c.prepare_s;
    sum.turn_s += c.turn_s;
    sum.sweep_s += c.sweep_s;
    sum.squeeze_s += c.squeeze_s;
    sum.tighten_s += c.tighten_s;
    sum.close_gap_s += c.close_gap_s;
    sum.approach_fit_s += c.approach_fit_s;
    sum.conform_s += c.conform_s;
    sum.explore_s += c.explore_s;
    sum.regrasp_s += c.regrasp_s;
    sum.final_s += c.final_s;
    sum.hulls += c.hulls;
    sum.hull_cpu_s += c.hull_cpu_s;
    cpu_ms.push_back(1e3 * PlanCpuSeconds(c));
  }
  const double cpu_total = std::max(PlanCpuSeconds(sum), 1e-12);
  o << "planner CPU by phase, all runs (median " << std::fixed
    << std::setprecision(1) << Median(cpu_ms) << " ms/plan):";
  const std::pair<const char*, double> phases[] = {
      {"prepare", sum.prepare_s},
      {"turn", sum.turn_s},
      {"sweep", sum.sweep_s},
      {"squeeze", sum.squeeze_s},
      {"tighten", sum.tighten_s},
      {"close-gap", sum.close_gap_s},
      {"approach-fit", sum.approach_fit_s},
      {"conform", sum.conform_s},
      {"explore", sum.explore_s},
      {"regrasp", sum.regrasp_s},
      {"final", sum.final_s}};
  for (const auto& [name, seconds] : phases) {
    o << " " << name << " " << std::setprecision(1) << seconds << " s ("
      << std::setprecision(0) << 100.0 * seconds / cpu_total << "%)";
  }
  o << "; " << sum.hulls << " hulls, " << std::setprecision(1) << sum.hull_cpu_s
    << " s (" << std::setprecision(0) << 100.0 * sum.hull_cpu_s / cpu_total
    << "%)\n\n";
  o.unsetf(std::ios::floatfield);
  o << std::setprecision(6);

  std::map<std::string, int> causes;
  int failures = 0;
  for (const SuiteRun& r : report.runs) {
    if (r.force_closure) continue;
    ++failures;
    ++causes[r.cause.empty() ? r.status : r.cause];
  }
  o << "failures by cause (" << failures << "):\n";
  std::vector<std::pair<int, std::string>> sorted;
  for (const auto& [c, n] : causes) sorted.emplace_back(-n, c);
  std::sort(sorted.begin(), sorted.end());
  for (const auto& [n, c] : sorted) {
    char line[64];
    std::snprintf(line, sizeof(line), "  %5d  ", -n);
    o << line << c << "\n";
  }
  int invalid = 0;
  for (const SuiteRun& r : report.runs) {
    if (!r.valid) {
      ++invalid;
      if (invalid <= 10) {
        o << "  INVALID " << r.scene.name << " " << r.strategy << ": "
          << r.validity << "\n";
      }
    }
  }

  // Resolution pairs: both or neither reached force closure.
  std::map<std::string, std::vector<const SuiteRun*>> pairs;
  for (const SuiteRun& r : report.runs) {
    if (r.scene.pair_key.empty()) continue;
    pairs[r.scene.pair_key + "/" + r.strategy + "/" +
          VisibilityModeName(r.visibility)]
        .push_back(&r);
  }
  if (!pairs.empty()) {
    int agree = 0, total = 0;
    for (const auto& [key, runs] : pairs) {
      if (runs.size() != 2) continue;
      ++total;
      agree += runs[0]->force_closure == runs[1]->force_closure ? 1 : 0;
    }
    char line[128];
    std::snprintf(line, sizeof(line),
                  "resolution pairs: both or neither %d/%d (%.1f%%)\n", agree,
                  total, total ? 100.0 * agree / total : 0.0);
    o << line;
  }

  int fc = 0, valid = 0;
  for (const SuiteRun& r : report.runs) {
    fc += r.force_closure ? 1 : 0;
    valid += r.valid ? 1 : 0;
  }
  const int n = static_cast<int>(report.runs.size());
  char line[160];
  std::snprintf(line, sizeof(line), "%d runs on %d threads in %.1f s\n", n,
                report.threads, report.wall_s);
  o << line;
  std::snprintf(line, sizeof(line),
                "suite: force closure %d/%d (%.1f%%), valid %d/%d\n", fc, n,
                n ? 100.0 * fc / n : 0.0, valid, n);
  o << line;
  return o.str();
}

}  // namespace tendril::tools::suite
