#include "tendril/model/io/scene_loader.h"

#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

#include "tendril/model/io/mesh_loader.h"

namespace tendril::planner {

SceneError::SceneError(const std::string& file, int line,
                       const std::string& key, const std::string& problem)
    : std::runtime_error(line > 0 ? file + ":" + std::to_string(line) + ": " +
                                        key + ": " + problem
                                  : file + ": " + problem),
      file_(file),
      line_(line),
      key_(key),
      problem_(problem) {}

namespace {

constexpr char kFormat[] = "tendril-scene/1";
// Angles written to a few digits (3.1416) still count as ±π.
constexpr double kPiSlack = 1e-4;

std::string Num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      return node.Tag() == "!" ? "the quoted string \"" + node.Scalar() + "\""
                               : "'" + node.Scalar() + "'";
    default:
      return "nothing";
  }
}

// A value in the document with the key path and line used to report on it.
struct Field {
  YAML::Node node;
  std::string path;
  int line = 1;      // 1-based line of the value (or of its key when unknown).
  int key_line = 1;  // Line of the key holding it: where a missing key goes.
};

int LineOf(const YAML::Node& node, int fallback) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : fallback;
}

class Parser {
 public:
  Parser(std::string file, std::string base_dir)
      : file_(std::move(file)), base_dir_(std::move(base_dir)) {}

  Scene Parse(const std::string& text);

 private:
  // Checks a mapping: its type, duplicate keys and unknown keys.
  class MapView {
   public:
    MapView(const Parser* parser, const Field& field,
            const std::vector<std::string>& allowed)
        : parser_(parser), field_(field) {
      if (!field.node.IsMap()) {
        parser->Fail(field, "expected a mapping, got " + Describe(field.node));
      }
      std::map<std::string, int> first_line;
      for (auto it = field.node.begin(); it != field.node.end(); ++it) {
        const std::string key = it->first.Scalar();
        const int key_line = LineOf(it->first, field.line);
        const std::string path = Child(key);
        if (first_line.count(key) != 0) {
          parser->FailAt(key_line, path,
                         "duplicate key (first at line " +
                             std::to_string(first_line[key]) + ")");
        }
        bool known = false;
        for (const auto& a : allowed) known = known || a == key;
        if (!known) {
          std::string list;
          for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
          parser->FailAt(key_line, path,
                         "unknown key; expected one of: " + list);
        }
        first_line[key] = key_line;
        // A value left empty may carry no mark of its own: use its key's.
        // A collection is reported at its key, not at its first element.
        const int line = (it->second.IsNull() || it->second.IsMap() ||
                          it->second.IsSequence())
                             ? key_line
                             : LineOf(it->second, key_line);
        entries_.emplace(key, Field{it->second, path, line, key_line});
      }
    }

    bool Has(const std::string& key) const { return entries_.count(key) != 0; }

    const Field& Required(const std::string& key) const {
      auto it = entries_.find(key);
      if (it == entries_.end()) {
        parser_->FailAt(field_.key_line, Child(key), "missing required key");
      }
      return it->second;
    }

    std::optional<Field> Optional(const std::string& key) const {
      auto it = entries_.find(key);
      if (it == entries_.end()) return std::nullopt;
      return it->second;
    }

    const Field& field() const { return field_; }

   private:
    std::string Child(const std::string& key) const {
      return field_.path.empty() ? key : field_.path + "." + key;
    }

    const Parser* parser_;
    Field field_;
    std::map<std::string, Field> entries_;
  };

  [[noreturn]] void FailAt(int line, const std::string& key,
                           const std::string& problem) const {
    throw SceneError(file_, line, key.empty() ? "(document)" : key, problem);
  }
  [[noreturn]] void Fail(const Field& f, const std::string& problem) const {
    FailAt(f.line, f.path, problem);
  }

  std::vector<Field> Items(const Field& f) const {
    if (!f.node.IsSequence()) {
      Fail(f, "expected a list, got " + Describe(f.node));
    }
    std::vector<Field> items;
    for (std::size_t i = 0; i < f.node.size(); ++i) {
      const YAML::Node item = f.node[i];
      const int line = LineOf(item, f.line);
      items.push_back(
          Field{item, f.path + "[" + std::to_string(i) + "]", line, line});
    }
    return items;
  }

  double Number(const Field& f) const {
    if (!f.node.IsScalar() || f.node.Tag() == "!") {
      Fail(f, "expected a number, got " + Describe(f.node));
    }
    double v = 0.0;
    try {
      v = f.node.as<double>();
    } catch (const YAML::Exception&) {
      Fail(f, "expected a number, got " + Describe(f.node));
    }
    if (!std::isfinite(v)) {
      Fail(f, "must be a finite number, got " + f.node.Scalar());
    }
    return v;
  }

  double Positive(const Field& f) const {
    const double v = Number(f);
    if (v <= 0.0) Fail(f, "must be positive, got " + Num(v));
    return v;
  }

  double NonNegative(const Field& f) const {
    const double v = Number(f);
    if (v < 0.0) Fail(f, "must not be negative, got " + Num(v));
    return v;
  }

  // A plain integer literal (optional sign, digits) in [lo, hi].
  long long Integer(const Field& f, long long lo, long long hi) const {
    const std::string what = "expected an integer, got " + Describe(f.node);
    if (!f.node.IsScalar() || f.node.Tag() == "!") Fail(f, what);
    const std::string s = f.node.Scalar();
    std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
    if (i == s.size() || s.size() > 19) Fail(f, what);
    for (std::size_t k = i; k < s.size(); ++k) {
      if (!std::isdigit(static_cast<unsigned char>(s[k]))) Fail(f, what);
    }
    long long v = 0;
    try {
      v = std::stoll(s);
    } catch (const std::out_of_range&) {
      Fail(f, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                  "], got " + s);
    }
    if (v < lo || v > hi) {
      Fail(f, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                  "], got " + s);
    }
    return v;
  }

  std::string Text(const Field& f) const {
    if (!f.node.IsScalar() || f.node.Scalar().empty()) {
      Fail(f, "expected a non-empty string, got " + Describe(f.node));
    }
    return f.node.Scalar();
  }

  // A name also becomes an OBJ object name, so it holds no white space.
  std::string Name(const Field& f) const {
    const std::string s = Text(f);
    for (char c : s) {
      if (std::isspace(static_cast<unsigned char>(c)) ||
          std::iscntrl(static_cast<unsigned char>(c))) {
        Fail(f, "a name may not contain white space, got \"" + s + "\"");
      }
    }
    return s;
  }

  std::vector<double> Numbers(const Field& f, std::size_t count) const {
    const std::string what =
        "expected a list of " + std::to_string(count) + " numbers, got ";
    if (!f.node.IsSequence()) Fail(f, what + Describe(f.node));
    if (f.node.size() != count) {
      Fail(f, what + "a list of " + std::to_string(f.node.size()));
    }
    std::vector<double> out;
    for (const Field& item : Items(f)) out.push_back(Number(item));
    return out;
  }

  Eigen::Vector3d Vec3(const Field& f) const {
    const auto v = Numbers(f, 3);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  }

  Eigen::Isometry3d Pose(const Field& f) const {
    MapView m(this, f, {"position", "rpy"});
    const Eigen::Vector3d p = Vec3(m.Required("position"));
    const Eigen::Vector3d rpy = Vec3(m.Required("rpy"));
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    X.translation() = p;
    return X;
  }

  Eigen::Vector3d Scale(const Field& f) const {
    Eigen::Vector3d s;
    if (f.node.IsSequence()) {
      s = Vec3(f);
    } else if (f.node.IsScalar()) {
      s.setConstant(Number(f));
    } else {
      Fail(f,
           "expected a number or a list of 3 numbers, got " + Describe(f.node));
    }
    for (int k = 0; k < 3; ++k) {
      if (s[k] <= 0.0) Fail(f, "must be positive, got " + Num(s[k]));
    }
    return s;
  }

  // Loads the mesh of a target or mesh obstacle given its mapping.
  TriangleMesh Mesh(const MapView& m, const Eigen::Isometry3d& X_WO,
                    std::string* resolved) const {
    const Field& mesh = m.Required("mesh");
    MeshRequest request;
    request.path = Text(mesh);
    request.base_dir = base_dir_;
    request.X_WO = X_WO;
    if (auto f = m.Optional("mesh_index")) {
      request.mesh_index = static_cast<int>(Integer(*f, 1, 1 << 30));
    }
    if (auto f = m.Optional("scale")) request.scale = Scale(*f);
    try {
      return LoadMesh(request, resolved);
    } catch (const MeshError& e) {
      if (e.reason() == MeshError::Reason::kBadIndex) {
        Fail(*m.Optional("mesh_index"), e.what());
      }
      Fail(mesh, e.what());
    }
  }

  void ParseArm(const Field& f, Scene* scene) const;
  SectionLimits ParseSectionLimits(const Field& f,
                                   const std::string& number) const;
  SectionConfig ParseInitialSection(const Field& f, const SectionLimits& lim,
                                    const std::string& number) const;
  void ParseTarget(const Field& f, Scene* scene) const;
  Eigen::Vector3d Rgb(const Field& f) const;
  std::pair<int, int> IntRange(const Field& f, int top, bool wrap) const;
  UnknownTarget Unknown(const Field& f) const;
  void ParseObstacles(const Field& f, Scene* scene) const;
  void ParseContact(const Field& f, Scene* scene) const;
  void ParsePlanner(const Field& f, Scene* scene) const;
  void ParseCamera(const Field& f, Scene* scene) const;

  std::string file_;
  std::string base_dir_;
};

void Parser::ParseArm(const Field& f, Scene* scene) const {
  MapView arm(this, f, {"base", "sections", "initial"});
  scene->arm.X_WBase = Pose(arm.Required("base"));

  const Field& sections = arm.Required("sections");
  const std::vector<Field> items = Items(sections);
  if (items.empty()) Fail(sections, "the arm needs at least one section");
  for (std::size_t i = 0; i < items.size(); ++i) {
    scene->arm.sections.push_back(ParseSectionLimits(
        items[i], " (section " + std::to_string(i + 1) + ")"));
  }

  const Field& initial = arm.Required("initial");
  const std::vector<Field> c0 = Items(initial);
  if (c0.size() != items.size()) {
    Fail(initial, "has " + std::to_string(c0.size()) +
                      " entries but the arm has " +
                      std::to_string(items.size()) + " sections");
  }
  for (std::size_t i = 0; i < c0.size(); ++i) {
    scene->initial.push_back(
        ParseInitialSection(c0[i], scene->arm.sections[i],
                            " (section " + std::to_string(i + 1) + ")"));
  }
}

// One entry of arm.sections: radius, length range, curvature_max, phi.
SectionLimits Parser::ParseSectionLimits(const Field& f,
                                         const std::string& number) const {
  MapView s(this, f, {"radius", "length", "curvature_max", "phi"});
  SectionLimits lim;
  lim.radius = Positive(s.Required("radius"));

  const Field& length = s.Required("length");
  const auto len = Numbers(length, 2);
  if (len[0] < 0.0 || len[1] < 0.0) {
    Fail(length, "lengths must not be negative, got [" + Num(len[0]) + ", " +
                     Num(len[1]) + "]" + number);
  }
  if (len[0] > len[1]) {
    Fail(length, "s_min " + Num(len[0]) + " is greater than s_max " +
                     Num(len[1]) + number);
  }
  if (len[1] <= 0.0) Fail(length, "s_max must be positive" + number);
  lim.length_min = len[0];
  lim.length_max = len[1];

  const Field& kmax = s.Required("curvature_max");
  lim.curvature_max = NonNegative(kmax);
  const double kw = lim.curvature_max * lim.radius;
  if (kw >= 1.0) {
    Fail(kmax, "curvature_max * radius = " + Num(kw) +
                   " must be < 1, or the inner side folds onto itself" +
                   number);
  }

  if (auto phi = s.Optional("phi")) {
    auto p = Numbers(*phi, 2);
    for (double& a : p) {
      if (std::abs(a) > M_PI + kPiSlack) {
        Fail(*phi, "phi limits must lie in [-pi, pi], got " + Num(a) + number);
      }
      a = std::max(-M_PI, std::min(M_PI, a));
    }
    if (p[0] > p[1]) {
      Fail(*phi, "phi_min " + Num(p[0]) + " is greater than phi_max " +
                     Num(p[1]) + number);
    }
    lim.phi_min = p[0];
    lim.phi_max = p[1];
  }
  return lim;
}

// One entry of arm.initial, within its section's limits.
SectionConfig Parser::ParseInitialSection(const Field& f,
                                          const SectionLimits& lim,
                                          const std::string& number) const {
  MapView c(this, f, {"length", "curvature", "phi"});
  SectionConfig q;
  const Field& s = c.Required("length");
  q.length = Number(s);
  if (q.length < lim.length_min || q.length > lim.length_max) {
    Fail(s, "length " + Num(q.length) + " outside the limits [" +
                Num(lim.length_min) + ", " + Num(lim.length_max) + "]" +
                number);
  }
  const Field& k = c.Required("curvature");
  q.curvature = Number(k);
  if (q.curvature < 0.0 || q.curvature > lim.curvature_max) {
    Fail(k, "curvature " + Num(q.curvature) + " outside the limits [0, " +
                Num(lim.curvature_max) + "]" + number);
  }
  if (q.curvature * q.length >= 2.0 * M_PI) {
    Fail(k, "curvature * length = " + Num(q.curvature * q.length) +
                " must be < 2*pi, or the section closes into a ring" + number);
  }
  const Field& phi = c.Required("phi");
  q.phi = Number(phi);
  if (q.phi < lim.phi_min - 1e-12 || q.phi > lim.phi_max + 1e-12) {
    Fail(phi, "phi " + Num(q.phi) + " outside the limits [" + Num(lim.phi_min) +
                  ", " + Num(lim.phi_max) + "]" + number);
  }
  return q;
}

void Parser::ParseTarget(const Field& f, Scene* scene) const {
  MapView t(
      this, f,
      {"name", "mesh", "unknown", "mesh_index", "scale", "pose", "color"});
  scene->target.name = "target";
  if (auto name = t.Optional("name")) scene->target.name = Name(*name);
  if (auto color = t.Optional("color")) scene->target.color = Rgb(*color);
  const auto unknown = t.Optional("unknown");
  const auto mesh = t.Optional("mesh");
  if (unknown && mesh) {
    Fail(unknown->line >= mesh->line ? *unknown : *mesh,
         "a target has exactly one of mesh and unknown");
  }
  if (unknown) {
    for (const char* key : {"mesh_index", "scale", "pose"}) {
      if (auto extra = t.Optional(key)) {
        Fail(*extra, "goes with mesh only; an unknown target has none");
      }
    }
    scene->target.unknown = Unknown(*unknown);
    return;
  }
  if (!mesh) {
    FailAt(t.field().key_line, t.field().path + ".mesh",
           "missing required key (a target needs mesh or unknown)");
  }
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  if (auto pose = t.Optional("pose")) X_WO = Pose(*pose);
  scene->target.mesh_W = Mesh(t, X_WO, &scene->target.mesh_path);
}

// An rgb colour, each channel in [0, 1].
Eigen::Vector3d Parser::Rgb(const Field& f) const {
  const Eigen::Vector3d c = Vec3(f);
  for (int k = 0; k < 3; ++k) {
    if (c[k] < 0.0 || c[k] > 1.0) {
      Fail(f, "colour channels must lie in [0, 1], got " + Num(c[k]));
    }
  }
  return c;
}

// A closed integer range [lo, hi] within [0, top]; lo > hi only if wrap.
std::pair<int, int> Parser::IntRange(const Field& f, int top, bool wrap) const {
  const std::string what = "expected a list of 2 integers, got ";
  if (!f.node.IsSequence()) Fail(f, what + Describe(f.node));
  if (f.node.size() != 2) {
    Fail(f, what + "a list of " + std::to_string(f.node.size()));
  }
  const std::vector<Field> items = Items(f);
  const int lo = static_cast<int>(Integer(items[0], 0, top));
  const int hi = static_cast<int>(Integer(items[1], 0, top));
  if (lo > hi && !wrap) {
    Fail(f, "min " + std::to_string(lo) + " is greater than max " +
                std::to_string(hi));
  }
  return {lo, hi};
}

UnknownTarget Parser::Unknown(const Field& f) const {
  MapView u(this, f, {"region", "color"});
  UnknownTarget out;
  MapView region(this, u.Required("region"), {"center", "size"});
  const Eigen::Vector3d center = Vec3(region.Required("center"));
  const Field& size_field = region.Required("size");
  const Eigen::Vector3d size = Vec3(size_field);
  for (int k = 0; k < 3; ++k) {
    if (size[k] <= 0.0) {
      Fail(size_field,
           "region size must be positive on every axis, got " + Num(size[k]));
    }
  }
  out.region_W = Eigen::AlignedBox3d(center - 0.5 * size, center + 0.5 * size);
  if (auto color = u.Optional("color")) {
    MapView c(this, *color, {"hue", "saturation", "value"});
    HsvRange hsv;
    std::tie(hsv.hue_min, hsv.hue_max) =
        IntRange(c.Required("hue"), 179, /*wrap=*/true);
    if (auto s = c.Optional("saturation")) {
      std::tie(hsv.saturation_min, hsv.saturation_max) =
          IntRange(*s, 255, false);
    }
    if (auto v = c.Optional("value")) {
      std::tie(hsv.value_min, hsv.value_max) = IntRange(*v, 255, false);
    }
    out.color = hsv;
  }
  return out;
}

void Parser::ParseObstacles(const Field& f, Scene* scene) const {
  std::map<std::string, int> name_line;
  for (const Field& item : Items(f)) {
    MapView o(this, item,
              {"name", "box", "cylinder", "mesh", "mesh_index", "scale", "pose",
               "color"});
    Obstacle obstacle;
    const Field& name = o.Required("name");
    obstacle.name = Name(name);
    if (name_line.count(obstacle.name) != 0) {
      Fail(name, "duplicate obstacle name \"" + obstacle.name +
                     "\" (first at line " +
                     std::to_string(name_line[obstacle.name]) + ")");
    }
    name_line[obstacle.name] = name.line;

    std::vector<Field> shapes;
    for (const char* key : {"box", "cylinder", "mesh"}) {
      if (auto s = o.Optional(key)) shapes.push_back(*s);
    }
    if (shapes.empty()) {
      Fail(item, "needs exactly one shape: box, cylinder or mesh");
    }
    if (shapes.size() > 1) {
      const Field& second =
          shapes[1].line >= shapes[0].line ? shapes[1] : shapes[0];
      Fail(second, "an obstacle has exactly one shape: box, cylinder or mesh");
    }
    const bool is_mesh = o.Has("mesh");
    for (const char* key : {"mesh_index", "scale"}) {
      if (auto extra = o.Optional(key); extra && !is_mesh) {
        Fail(*extra, "only a mesh obstacle takes this key");
      }
    }
    obstacle.X_WO = Pose(o.Required("pose"));
    if (auto color = o.Optional("color")) obstacle.color = Rgb(*color);

    if (auto box = o.Optional("box")) {
      obstacle.shape = Obstacle::Shape::kBox;
      obstacle.box_size = Vec3(*box);
      for (int k = 0; k < 3; ++k) {
        if (obstacle.box_size[k] <= 0.0) {
          Fail(*box, "box extents must be positive, got " +
                         Num(obstacle.box_size[k]));
        }
      }
    } else if (auto cyl = o.Optional("cylinder")) {
      obstacle.shape = Obstacle::Shape::kCylinder;
      MapView c(this, *cyl, {"radius", "length"});
      obstacle.cylinder_radius = Positive(c.Required("radius"));
      obstacle.cylinder_length = Positive(c.Required("length"));
    } else {
      obstacle.shape = Obstacle::Shape::kMesh;
      obstacle.mesh_W = Mesh(o, obstacle.X_WO, nullptr);
    }
    scene->obstacles.push_back(std::move(obstacle));
  }
}

void Parser::ParseContact(const Field& f, Scene* scene) const {
  MapView c(this, f, {"distance", "friction", "penetration_tolerance"});
  ContactParams& p = scene->contact;
  if (auto v = c.Optional("distance")) p.distance = Positive(*v);
  if (auto v = c.Optional("friction")) p.friction = NonNegative(*v);
  if (auto v = c.Optional("penetration_tolerance")) {
    p.penetration_tolerance = NonNegative(*v);
  }
}

void Parser::ParsePlanner(const Field& f, Scene* scene) const {
  MapView m(this, f, {"strategy", "seed", "step", "repair_tries"});
  PlannerParams& p = scene->planner;
  if (auto v = m.Optional("strategy")) {
    const std::string name = Text(*v);
    const std::optional<VertexStrategy> strategy = ParseVertexStrategy(name);
    if (!strategy) {
      Fail(*v, "unknown strategy \"" + name +
                   "\"; expected farthest, nearest or random");
    }
    p.strategy = *strategy;
  }
  if (auto v = m.Optional("seed")) {
    // Seeds above 2^63 - 1 are not needed; keep the parse simple.
    p.seed = static_cast<std::uint64_t>(Integer(*v, 0, INT64_MAX));
  }
  if (auto v = m.Optional("step")) {
    MapView s(this, *v, {"length", "curvature", "phi"});
    if (auto x = s.Optional("length")) p.step.length = Positive(*x);
    if (auto x = s.Optional("curvature")) p.step.curvature = Positive(*x);
    if (auto x = s.Optional("phi")) p.step.phi = Positive(*x);
  }
  if (auto v = m.Optional("repair_tries")) {
    p.repair_tries = static_cast<int>(Integer(*v, 0, 1000000));
  }
}

void Parser::ParseCamera(const Field& f, Scene* scene) const {
  MapView m(this, f, {"width", "height", "fov_y", "range"});
  CameraParams& c = scene->camera;
  c.present = true;
  if (auto v = m.Optional("width")) {
    c.width = static_cast<int>(Integer(*v, 1, 100000));
  }
  if (auto v = m.Optional("height")) {
    c.height = static_cast<int>(Integer(*v, 1, 100000));
  }
  if (auto v = m.Optional("fov_y")) {
    c.fov_y = Number(*v);
    if (c.fov_y <= 0.0 || c.fov_y >= M_PI) {
      Fail(*v, "fov_y must be in (0, pi), got " + Num(c.fov_y));
    }
  }
  if (auto v = m.Optional("range")) {
    const auto r = Numbers(*v, 2);
    if (r[0] <= 0.0 || r[1] <= r[0]) {
      Fail(*v, "range must be [near, far] with 0 < near < far, got [" +
                   Num(r[0]) + ", " + Num(r[1]) + "]");
    }
    c.range_min = r[0];
    c.range_max = r[1];
  }
}

Scene Parser::Parse(const std::string& text) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 1;
    FailAt(line, "yaml", "syntax error: " + e.msg);
  }
  if (docs.empty() || docs[0].IsNull()) {
    FailAt(1, "", "the file is empty; expected a tendril-scene/1 mapping");
  }
  if (docs.size() > 1) {
    FailAt(LineOf(docs[1], 1), "",
           "a scene file holds exactly one YAML document");
  }
  const Field root{docs[0], "", LineOf(docs[0], 1), 1};
  MapView top(this, root,
              {"format", "name", "arm", "target", "obstacles", "contact",
               "planner", "camera"});

  Scene scene;
  scene.source_path = file_;
  const Field& format = top.Required("format");
  if (!format.node.IsScalar() || format.node.Scalar() != kFormat) {
    Fail(format, std::string("must be exactly ") + kFormat + ", got " +
                     Describe(format.node));
  }
  scene.name = Name(top.Required("name"));
  ParseArm(top.Required("arm"), &scene);
  ParseTarget(top.Required("target"), &scene);
  if (auto f = top.Optional("obstacles")) ParseObstacles(*f, &scene);
  if (auto f = top.Optional("contact")) ParseContact(*f, &scene);
  if (auto f = top.Optional("planner")) ParsePlanner(*f, &scene);
  if (auto f = top.Optional("camera")) ParseCamera(*f, &scene);
  return scene;
}

}  // namespace

Scene ParseScene(const std::string& yaml_text, const std::string& source_name,
                 const std::string& base_dir) {
  return Parser(source_name, base_dir).Parse(yaml_text);
}

Scene LoadScene(const std::string& path) {
  struct stat st;
  std::ifstream in(path, std::ios::binary);
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || !in) {
    throw SceneError(path, 0, "", "cannot open the scene file");
  }
  const std::string text((std::istreambuf_iterator<char>(in)),
                         std::istreambuf_iterator<char>());
  if (in.bad()) throw SceneError(path, 0, "", "cannot read the scene file");
  const std::size_t slash = path.find_last_of('/');
  const std::string base_dir =
      slash == std::string::npos ? "." : path.substr(0, slash + 1);
  return ParseScene(text, path, base_dir);
}

}  // namespace tendril::planner
