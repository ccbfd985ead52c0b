// tendril-suite: generates procedural scenes, plans each with the offline
// plan path (tendril-plan's), checks every plan by brute force and prints a
// table of success rates and failure causes.
//
// Exit status: 0 when it ran (whatever the rate), 2 on bad usage, 1 when the
// scenes or the output could not be written.

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>

#include "tendril_suite/suite_runner.h"

namespace {

constexpr const char* kUsage =
    R"(usage: tendril-suite --scenes N --seed S [options]

Generates N scenes (tendril-scenes), plans each with every strategy and
visibility asked for on a pool of threads, checks every knot and every
straight-line interpolation by brute force, and prints success rates per
strategy, clutter family, object, arm and resolution, and failures by cause.
The last line is `suite: force closure X/N (P%), valid V/N` over N runs.

options:
  --strategy nearest|farthest|random|all   (default all)
  --visibility tip-camera|all|both         tip-camera (default): the tip
                                           camera's view; all: every vertex
                                           visible; both: one run of each
  --out DIR              scenes, RESULT.json + PNG per run, runs.csv
                         (default ./tendril-suite-out)
  --jobs J               worker threads (default: the number of cores)
  --pairs                N/2 coarse/fine resolution pairs of the same scenes
  --family F             only this clutter family (see tendril-scenes)
  --arm-sections 3|4|5   only arms of this many sections
  --regrasp-strategy nearest|farthest|random|none
                         after the regrasps, a second round swept with it
                         (the planner's regrasp_strategy; default farthest;
                         none: no second round)
  --only NAME[,NAME...]  plan only the generated scenes of these names
                         (e.g. an earlier run's failures)
  --explore-samples N    the planner's exploring-phase samples (default
                         the planner's, 40000; 0: off)
  --no-bend-in-fits      an exploring tree left open does not grow on
                         around the bend-in fits
  --no-png               skip the PNGs
  --quiet                no progress bar
  -h, --help             this text
)";

int Usage(const std::string& what) {
  std::fprintf(stderr, "tendril-suite: %s\n", what.c_str());
  return 2;
}

bool ParseUnsigned(const char* text, unsigned long long* v) {
  if (text == nullptr || *text == '\0' || *text == '-') return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtoull(text, &end, 10);
  return errno == 0 && *end == '\0';
}

}  // namespace

int main(int argc, char** argv) {
  namespace su = tendril::tools::suite;
  using tendril::tools::VisibilityMode;
  su::SuiteRequest request;
  bool have_scenes = false, have_seed = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const char* next = i + 1 < argc ? argv[i + 1] : nullptr;
    const std::string v = next ? next : "";
    unsigned long long n = 0;
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--scenes") {
      if (!ParseUnsigned(next, &n) || n < 1 || n > 100000) {
        return Usage("--scenes needs an integer in 1..100000");
      }
      request.scenes = static_cast<int>(n);
      have_scenes = true;
      ++i;
    } else if (arg == "--seed") {
      if (!ParseUnsigned(next, &n)) {
        return Usage("--seed needs a non-negative integer");
      }
      request.seed = n;
      have_seed = true;
      ++i;
    } else if (arg == "--strategy") {
      if (v == "all") {
        request.strategies = {"nearest", "random", "farthest"};
      } else if (v == "nearest" || v == "farthest" || v == "random") {
        request.strategies = {v};
      } else {
        return Usage("--strategy takes nearest, farthest, random or all");
      }
      ++i;
    } else if (arg == "--visibility") {
      if (v == "tip-camera") {
        request.visibilities = {VisibilityMode::kTipCamera};
      } else if (v == "all") {
        request.visibilities = {VisibilityMode::kAll};
      } else if (v == "both") {
        request.visibilities = {VisibilityMode::kTipCamera,
                                VisibilityMode::kAll};
      } else {
        return Usage("--visibility takes tip-camera, all or both");
      }
      ++i;
    } else if (arg == "--out") {
      if (v.empty()) return Usage("--out needs a folder");
      request.out_dir = v;
      ++i;
    } else if (arg == "--jobs") {
      if (!ParseUnsigned(next, &n) || n < 1 || n > 1024) {
        return Usage("--jobs needs an integer in 1..1024");
      }
      request.jobs = static_cast<int>(n);
      ++i;
    } else if (arg == "--family") {
      const auto f = tendril::tools::scenes::ParseClutterFamily(v);
      if (!f) return Usage("unknown --family '" + v + "'");
      request.family = f;
      ++i;
    } else if (arg == "--arm-sections") {
      if (!ParseUnsigned(next, &n) || n < 3 || n > 5) {
        return Usage("--arm-sections takes 3, 4 or 5");
      }
      request.arm_sections = static_cast<int>(n);
      ++i;
    } else if (arg == "--explore-samples") {
      if (!ParseUnsigned(next, &n) || n > 10000000) {
        return Usage("--explore-samples needs an integer in 0..10000000");
      }
      request.explore_samples = static_cast<int>(n);
      ++i;
    } else if (arg == "--no-bend-in-fits") {
      request.explore_bend_in_fits = false;
    } else if (arg == "--regrasp-strategy") {
      std::optional<tendril::planner::VertexStrategy> parsed;
      if (next == nullptr ||
          !tendril::tools::ParseRegraspStrategy(next, &parsed)) {
        return Usage(
            "--regrasp-strategy takes nearest, farthest, random or none");
      }
      request.regrasp_strategy = next;
      ++i;
    } else if (arg == "--only") {
      if (next == nullptr || *next == '\0') {
        return Usage("--only needs scene names, separated by commas");
      }
      std::string names = next;
      size_t from = 0;
      while (from <= names.size()) {
        const size_t comma = std::min(names.find(',', from), names.size());
        const std::string name = names.substr(from, comma - from);
        if (name.empty()) return Usage("--only: an empty scene name");
        request.only_scenes.push_back(name);
        from = comma + 1;
      }
      ++i;
    } else if (arg == "--pairs") {
      request.pairs = true;
    } else if (arg == "--no-png") {
      request.png = false;
    } else if (arg == "--quiet") {
      request.progress = false;
    } else {
      return Usage("unknown argument " + arg + " (see --help)");
    }
  }
  if (!have_scenes || !have_seed) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  try {
    const su::SuiteReport report = su::RunSuite(request);
    std::fputs(su::FormatReport(report).c_str(), stdout);
  } catch (const std::invalid_argument& e) {
    return Usage(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tendril-suite: %s\n", e.what());
    return 1;
  }
  return 0;
}
