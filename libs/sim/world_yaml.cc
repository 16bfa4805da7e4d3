// World YAML reader/writer. The reader walks the document with an explicit
// field path ("doors[2].plate.lines") and remembers the line of every field,
// so that both type errors and ValidateWorld's semantic errors point at a line.
// yaml-cpp throws; every call into it is inside a try block here.
#include "libs/sim/world_yaml.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "libs/common/status_macros.h"

namespace signmap::sim {
namespace {

enum class Want { kAny, kPositive, kNonNegative, kUnit };

const char* Describe(Want w) {
  switch (w) {
    case Want::kAny:
      return "a number";
    case Want::kPositive:
      return "a number > 0";
    case Want::kNonNegative:
      return "a number >= 0";
    case Want::kUnit:
      return "a number in [0, 1]";
  }
  return "a number";
}

bool Satisfies(Want w, double v) {
  if (!std::isfinite(v)) return false;
  switch (w) {
    case Want::kAny:
      return true;
    case Want::kPositive:
      return v > 0;
    case Want::kNonNegative:
      return v >= 0;
    case Want::kUnit:
      return v >= 0 && v <= 1;
  }
  return false;
}

std::string Got(const YAML::Node& n) {
  if (n.IsScalar()) return absl::StrCat("\"", n.Scalar(), "\"");
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

// Shared state of one parse: the source name and the line of every field path.
class Context {
 public:
  explicit Context(std::string source) : source_(std::move(source)) {}

  void Note(const std::string& path, const YAML::Node& n) {
    if (n.Mark().line >= 0) lines_.emplace(path, n.Mark().line + 1);
  }
  absl::Status Error(const YAML::Node& n, const std::string& path, const std::string& msg) const {
    const int line = n.Mark().line >= 0 ? n.Mark().line + 1 : LineOf(path);
    return Format(line, absl::StrCat(path, ": ", msg));
  }
  absl::Status Format(int line, const std::string& msg) const {
    if (line <= 0) return absl::InvalidArgumentError(absl::StrCat(source_, ": ", msg));
    return absl::InvalidArgumentError(absl::StrCat(source_, ":", line, ": ", msg));
  }
  // The line of `path` or of its nearest recorded ancestor; 0 if unknown.
  int LineOf(std::string path) const {
    while (!path.empty()) {
      if (auto it = lines_.find(path); it != lines_.end()) return it->second;
      const size_t cut = path.find_last_of(".[");
      if (cut == std::string::npos || cut == 0) break;
      path.resize(cut);
    }
    return 0;
  }

 private:
  std::string source_;
  std::map<std::string, int> lines_;
};

// One YAML mapping at a known path.
class Obj {
 public:
  Obj(Context* ctx, YAML::Node node, std::string path)
      : ctx_(ctx), node_(std::move(node)), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  std::string Sub(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  // The node must be a mapping whose keys are all in `allowed` and include all
  // of `required`.
  absl::Status Check(const std::vector<std::string>& allowed,
                     const std::vector<std::string>& required) {
    const std::string where = path_.empty() ? "document" : path_;
    if (!node_.IsMap()) return ctx_->Error(node_, where, "expected a mapping, got " + Got(node_));
    ctx_->Note(where, node_);
    std::set<std::string> seen;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        return ctx_->Error(
            it->first, Sub(key),
            absl::StrCat("unknown key (expected one of: ", absl::StrJoin(allowed, ", "), ")"));
      }
      if (!seen.insert(key).second) return ctx_->Error(it->first, Sub(key), "duplicate key");
      ctx_->Note(Sub(key), it->second);
    }
    for (const std::string& key : required) {
      if (!seen.count(key)) {
        return ctx_->Error(node_, where, absl::StrCat("missing required field \"", key, "\""));
      }
    }
    return absl::OkStatus();
  }

  bool Has(const std::string& key) const { return node_[key].IsDefined(); }
  YAML::Node Get(const std::string& key) const { return node_[key]; }

  absl::Status Number(const std::string& key, Want want, double* out) const {
    if (!Has(key)) return absl::OkStatus();
    return ParseNumber(node_[key], Sub(key), want, out);
  }
  absl::Status ParseNumber(const YAML::Node& n, const std::string& path, Want want,
                           double* out) const {
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !Satisfies(want, v)) {
      return ctx_->Error(n, path, absl::StrCat("expected ", Describe(want), ", got ", Got(n)));
    }
    *out = v;
    return absl::OkStatus();
  }
  absl::Status Uint64(const std::string& key, uint64_t* out) const {
    if (!Has(key)) return absl::OkStatus();
    const YAML::Node n = node_[key];
    uint64_t v = 0;
    if (!n.IsScalar() || !YAML::convert<uint64_t>::decode(n, v)) {
      return ctx_->Error(n, Sub(key), "expected an integer >= 0, got " + Got(n));
    }
    *out = v;
    return absl::OkStatus();
  }
  absl::Status String(const std::string& key, std::string* out) const {
    if (!Has(key)) return absl::OkStatus();
    const YAML::Node n = node_[key];
    if (!n.IsScalar()) return ctx_->Error(n, Sub(key), "expected a string, got " + Got(n));
    *out = n.Scalar();
    return absl::OkStatus();
  }
  absl::Status Vec2(const std::string& key, Eigen::Vector2d* out) const {
    if (!Has(key)) return absl::OkStatus();
    return ParseVec2(node_[key], Sub(key), out);
  }
  absl::Status ParseVec2(const YAML::Node& n, const std::string& path, Eigen::Vector2d* out) const {
    if (!n.IsSequence() || n.size() != 2) {
      return ctx_->Error(n, path, "expected a list of two numbers [x, y], got " + Got(n));
    }
    for (int i = 0; i < 2; ++i) {
      RETURN_IF_ERROR(ParseNumber(n[i], absl::StrCat(path, "[", i, "]"), Want::kAny, &(*out)[i]));
    }
    return absl::OkStatus();
  }
  absl::Status Color(const std::string& key, Rgb* out) const {
    if (!Has(key)) return absl::OkStatus();
    const YAML::Node n = node_[key];
    int c[3];
    bool ok = n.IsSequence() && n.size() == 3;
    for (int i = 0; ok && i < 3; ++i) {
      ok = n[i].IsScalar() && YAML::convert<int>::decode(n[i], c[i]) && c[i] >= 0 && c[i] <= 255;
    }
    if (!ok)
      return ctx_->Error(n, Sub(key), "expected [r, g, b] with integers 0..255, got " + Got(n));
    *out = Rgb{static_cast<uint8_t>(c[0]), static_cast<uint8_t>(c[1]), static_cast<uint8_t>(c[2])};
    return absl::OkStatus();
  }
  absl::Status Lines(const std::string& key, std::vector<std::string>* out) const {
    if (!Has(key)) return absl::OkStatus();
    const YAML::Node n = node_[key];
    if (!n.IsSequence())
      return ctx_->Error(n, Sub(key), "expected a list of strings, got " + Got(n));
    out->clear();
    for (size_t i = 0; i < n.size(); ++i) {
      if (!n[i].IsScalar()) {
        return ctx_->Error(n[i], absl::StrCat(Sub(key), "[", i, "]"),
                           "expected a string, got " + Got(n[i]));
      }
      out->push_back(n[i].Scalar());
    }
    return absl::OkStatus();
  }
  absl::Status RectField(const std::string& key, Rect* out) const {
    if (!Has(key)) return absl::OkStatus();
    Obj r(ctx_, node_[key], Sub(key));
    RETURN_IF_ERROR(
        r.Check({"x_min", "y_min", "x_max", "y_max"}, {"x_min", "y_min", "x_max", "y_max"}));
    RETURN_IF_ERROR(r.Number("x_min", Want::kAny, &out->x_min));
    RETURN_IF_ERROR(r.Number("y_min", Want::kAny, &out->y_min));
    RETURN_IF_ERROR(r.Number("x_max", Want::kAny, &out->x_max));
    return r.Number("y_max", Want::kAny, &out->y_max);
  }
  // Calls fn(Obj element) for every element of the list at `key`.
  template <typename Fn>
  absl::Status List(const std::string& key, Fn fn) const {
    if (!Has(key)) return absl::OkStatus();
    const YAML::Node n = node_[key];
    if (n.IsNull()) return absl::OkStatus();
    if (!n.IsSequence()) return ctx_->Error(n, Sub(key), "expected a list, got " + Got(n));
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string path = absl::StrCat(Sub(key), "[", i, "]");
      ctx_->Note(path, n[i]);
      RETURN_IF_ERROR(fn(Obj(ctx_, n[i], path)));
    }
    return absl::OkStatus();
  }

  Context* ctx() const { return ctx_; }
  const YAML::Node& node() const { return node_; }

 private:
  Context* ctx_;
  YAML::Node node_;
  std::string path_;
};

absl::Status ReadStyle(const Obj& parent, TextStyle* style) {
  if (!parent.Has("style")) return absl::OkStatus();
  Obj o(parent.ctx(), parent.Get("style"), parent.Sub("style"));
  RETURN_IF_ERROR(o.Check({"font", "text_color", "background", "border", "border_m"}, {}));
  RETURN_IF_ERROR(o.String("font", &style->font));
  RETURN_IF_ERROR(o.Color("text_color", &style->text_color));
  RETURN_IF_ERROR(o.Color("background", &style->background));
  RETURN_IF_ERROR(o.Color("border", &style->border));
  return o.Number("border_m", Want::kNonNegative, &style->border_m);
}

absl::Status ReadPlate(const Obj& door, Plate* plate) {
  Obj o(door.ctx(), door.Get("plate"), door.Sub("plate"));
  RETURN_IF_ERROR(o.Check({"lines", "width_m", "height_m", "center_height_m", "offset_m", "style",
                           "laser_reflectivity"},
                          {"lines"}));
  RETURN_IF_ERROR(o.Lines("lines", &plate->lines));
  RETURN_IF_ERROR(o.Number("width_m", Want::kPositive, &plate->width_m));
  RETURN_IF_ERROR(o.Number("height_m", Want::kPositive, &plate->height_m));
  RETURN_IF_ERROR(o.Number("center_height_m", Want::kPositive, &plate->center_height_m));
  RETURN_IF_ERROR(o.Number("offset_m", Want::kAny, &plate->offset_m));
  RETURN_IF_ERROR(o.Number("laser_reflectivity", Want::kUnit, &plate->laser_reflectivity));
  return ReadStyle(o, &plate->style);
}

absl::Status ReadDoor(Obj o, World* w) {
  Door d;
  RETURN_IF_ERROR(
      o.Check({"id", "center", "normal", "width_m", "height_m", "recess_depth_m", "color", "plate"},
              {"id", "center", "normal"}));
  RETURN_IF_ERROR(o.String("id", &d.id));
  RETURN_IF_ERROR(o.Vec2("center", &d.center));
  RETURN_IF_ERROR(o.Vec2("normal", &d.normal));
  RETURN_IF_ERROR(o.Number("width_m", Want::kPositive, &d.width_m));
  RETURN_IF_ERROR(o.Number("height_m", Want::kPositive, &d.height_m));
  RETURN_IF_ERROR(o.Number("recess_depth_m", Want::kPositive, &d.recess_depth_m));
  RETURN_IF_ERROR(o.Color("color", &d.color));
  if (o.Has("plate")) {
    d.plate = Plate();
    RETURN_IF_ERROR(ReadPlate(o, &*d.plate));
  }
  w->doors.push_back(std::move(d));
  return absl::OkStatus();
}

absl::Status ReadSign(Obj o, World* w) {
  Sign s;
  RETURN_IF_ERROR(o.Check({"id", "kind", "position", "normal", "center_height_m", "width_m",
                           "height_m", "lines", "style"},
                          {"id", "position", "normal", "lines"}));
  RETURN_IF_ERROR(o.String("id", &s.id));
  std::string kind = SignKindName(s.kind);
  RETURN_IF_ERROR(o.String("kind", &kind));
  const auto k = ParseSignKind(kind);
  if (!k) {
    return o.ctx()->Error(
        o.Get("kind"), o.Sub("kind"),
        absl::StrCat("expected one of exit, fire_extinguisher, poster, label, got \"", kind, "\""));
  }
  s.kind = *k;
  RETURN_IF_ERROR(o.Vec2("position", &s.position));
  RETURN_IF_ERROR(o.Vec2("normal", &s.normal));
  RETURN_IF_ERROR(o.Number("center_height_m", Want::kPositive, &s.center_height_m));
  RETURN_IF_ERROR(o.Number("width_m", Want::kPositive, &s.width_m));
  RETURN_IF_ERROR(o.Number("height_m", Want::kPositive, &s.height_m));
  RETURN_IF_ERROR(o.Lines("lines", &s.lines));
  RETURN_IF_ERROR(ReadStyle(o, &s.style));
  w->signs.push_back(std::move(s));
  return absl::OkStatus();
}

absl::Status ReadWorld(Obj root, World* w) {
  RETURN_IF_ERROR(root.Check({"name", "description", "wall_height_m", "texture_seed", "start",
                              "spaces", "doors", "signs", "zones", "tour"},
                             {"name", "spaces"}));
  RETURN_IF_ERROR(root.String("name", &w->name));
  RETURN_IF_ERROR(root.String("description", &w->description));
  RETURN_IF_ERROR(root.Number("wall_height_m", Want::kPositive, &w->wall_height_m));
  RETURN_IF_ERROR(root.Uint64("texture_seed", &w->texture_seed));
  if (root.Has("start")) {
    Obj s(root.ctx(), root.Get("start"), "start");
    RETURN_IF_ERROR(s.Check({"x_m", "y_m", "yaw_rad"}, {}));
    RETURN_IF_ERROR(s.Number("x_m", Want::kAny, &w->start.x_m));
    RETURN_IF_ERROR(s.Number("y_m", Want::kAny, &w->start.y_m));
    RETURN_IF_ERROR(s.Number("yaw_rad", Want::kAny, &w->start.yaw_rad));
  }
  RETURN_IF_ERROR(root.List("spaces", [&](Obj o) -> absl::Status {
    Space s;
    RETURN_IF_ERROR(o.Check({"id", "kind", "rect"}, {"id", "rect"}));
    RETURN_IF_ERROR(o.String("id", &s.id));
    std::string kind = SpaceKindName(s.kind);
    RETURN_IF_ERROR(o.String("kind", &kind));
    const auto k = ParseSpaceKind(kind);
    if (!k) {
      return o.ctx()->Error(
          o.Get("kind"), o.Sub("kind"),
          absl::StrCat("expected one of corridor, hall, room, got \"", kind, "\""));
    }
    s.kind = *k;
    RETURN_IF_ERROR(o.RectField("rect", &s.rect));
    w->spaces.push_back(std::move(s));
    return absl::OkStatus();
  }));
  RETURN_IF_ERROR(root.List("doors", [&](Obj o) { return ReadDoor(std::move(o), w); }));
  RETURN_IF_ERROR(root.List("signs", [&](Obj o) { return ReadSign(std::move(o), w); }));
  RETURN_IF_ERROR(root.List("zones", [&](Obj o) -> absl::Status {
    Zone z;
    RETURN_IF_ERROR(o.Check({"id", "label", "rect"}, {"id", "label", "rect"}));
    RETURN_IF_ERROR(o.String("id", &z.id));
    RETURN_IF_ERROR(o.String("label", &z.label));
    RETURN_IF_ERROR(o.RectField("rect", &z.rect));
    w->zones.push_back(std::move(z));
    return absl::OkStatus();
  }));
  if (root.Has("tour") && !root.Get("tour").IsNull()) {
    const YAML::Node t = root.Get("tour");
    if (!t.IsSequence())
      return root.ctx()->Error(t, "tour", "expected a list of [x, y], got " + Got(t));
    for (size_t i = 0; i < t.size(); ++i) {
      const std::string path = absl::StrCat("tour[", i, "]");
      root.ctx()->Note(path, t[i]);
      Eigen::Vector2d p;
      RETURN_IF_ERROR(root.ParseVec2(t[i], path, &p));
      w->tour.push_back(p);
    }
  }
  return absl::OkStatus();
}

// Shortest decimal that reads back as exactly `v`.
std::string Num(double v) {
  char buf[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

void EmitVec2(YAML::Emitter& e, const Eigen::Vector2d& v) {
  e << YAML::Flow << YAML::BeginSeq << Num(v.x()) << Num(v.y()) << YAML::EndSeq;
}
void EmitColor(YAML::Emitter& e, const Rgb& c) {
  e << YAML::Flow << YAML::BeginSeq << int{c.r} << int{c.g} << int{c.b} << YAML::EndSeq;
}
void EmitRect(YAML::Emitter& e, const Rect& r) {
  e << YAML::Flow << YAML::BeginMap << YAML::Key << "x_min" << YAML::Value << Num(r.x_min)
    << YAML::Key << "y_min" << YAML::Value << Num(r.y_min) << YAML::Key << "x_max" << YAML::Value
    << Num(r.x_max) << YAML::Key << "y_max" << YAML::Value << Num(r.y_max) << YAML::EndMap;
}
void EmitLines(YAML::Emitter& e, const std::vector<std::string>& lines) {
  e << YAML::Flow << YAML::BeginSeq;
  for (const std::string& l : lines) e << YAML::DoubleQuoted << l;
  e << YAML::EndSeq;
}
void EmitStyle(YAML::Emitter& e, const TextStyle& s) {
  e << YAML::Key << "style" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "font" << YAML::Value << s.font;
  e << YAML::Key << "text_color" << YAML::Value;
  EmitColor(e, s.text_color);
  e << YAML::Key << "background" << YAML::Value;
  EmitColor(e, s.background);
  e << YAML::Key << "border" << YAML::Value;
  EmitColor(e, s.border);
  e << YAML::Key << "border_m" << YAML::Value << Num(s.border_m);
  e << YAML::EndMap;
}

}  // namespace

absl::StatusOr<World> ParseWorldYaml(const std::string& text, const std::string& source_name) {
  Context ctx(source_name);
  World world;
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsDefined() || root.IsNull()) return ctx.Format(0, "empty world file");
    RETURN_IF_ERROR(ReadWorld(Obj(&ctx, root, ""), &world));
  } catch (const YAML::Exception& e) {
    return ctx.Format(e.mark.line >= 0 ? e.mark.line + 1 : 0, absl::StrCat("YAML error: ", e.msg));
  }
  const absl::Status valid = ValidateWorld(world);
  if (!valid.ok()) {
    const std::string msg(valid.message());
    const size_t colon = msg.find(": ");
    return ctx.Format(colon == std::string::npos ? 0 : ctx.LineOf(msg.substr(0, colon)), msg);
  }
  return world;
}

absl::StatusOr<World> ReadWorldYamlFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read world file ", path));
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseWorldYaml(buffer.str(), path);
}

std::string WorldToYaml(const World& w) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << w.name;
  e << YAML::Key << "description" << YAML::Value << YAML::DoubleQuoted << w.description;
  e << YAML::Key << "wall_height_m" << YAML::Value << Num(w.wall_height_m);
  e << YAML::Key << "texture_seed" << YAML::Value << w.texture_seed;
  e << YAML::Key << "start" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x_m"
    << YAML::Value << Num(w.start.x_m) << YAML::Key << "y_m" << YAML::Value << Num(w.start.y_m)
    << YAML::Key << "yaw_rad" << YAML::Value << Num(w.start.yaw_rad) << YAML::EndMap;
  e << YAML::Key << "spaces" << YAML::Value << YAML::BeginSeq;
  for (const Space& s : w.spaces) {
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << s.id << YAML::Key << "kind"
      << YAML::Value << SpaceKindName(s.kind) << YAML::Key << "rect" << YAML::Value;
    EmitRect(e, s.rect);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "doors" << YAML::Value << YAML::BeginSeq;
  for (const Door& d : w.doors) {
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << d.id;
    e << YAML::Key << "center" << YAML::Value;
    EmitVec2(e, d.center);
    e << YAML::Key << "normal" << YAML::Value;
    EmitVec2(e, d.normal);
    e << YAML::Key << "width_m" << YAML::Value << Num(d.width_m);
    e << YAML::Key << "height_m" << YAML::Value << Num(d.height_m);
    e << YAML::Key << "recess_depth_m" << YAML::Value << Num(d.recess_depth_m);
    e << YAML::Key << "color" << YAML::Value;
    EmitColor(e, d.color);
    if (d.plate) {
      const Plate& p = *d.plate;
      e << YAML::Key << "plate" << YAML::Value << YAML::BeginMap;
      e << YAML::Key << "lines" << YAML::Value;
      EmitLines(e, p.lines);
      e << YAML::Key << "width_m" << YAML::Value << Num(p.width_m);
      e << YAML::Key << "height_m" << YAML::Value << Num(p.height_m);
      e << YAML::Key << "center_height_m" << YAML::Value << Num(p.center_height_m);
      e << YAML::Key << "offset_m" << YAML::Value << Num(p.offset_m);
      e << YAML::Key << "laser_reflectivity" << YAML::Value << Num(p.laser_reflectivity);
      EmitStyle(e, p.style);
      e << YAML::EndMap;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "signs" << YAML::Value << YAML::BeginSeq;
  for (const Sign& s : w.signs) {
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << s.id;
    e << YAML::Key << "kind" << YAML::Value << SignKindName(s.kind);
    e << YAML::Key << "position" << YAML::Value;
    EmitVec2(e, s.position);
    e << YAML::Key << "normal" << YAML::Value;
    EmitVec2(e, s.normal);
    e << YAML::Key << "center_height_m" << YAML::Value << Num(s.center_height_m);
    e << YAML::Key << "width_m" << YAML::Value << Num(s.width_m);
    e << YAML::Key << "height_m" << YAML::Value << Num(s.height_m);
    e << YAML::Key << "lines" << YAML::Value;
    EmitLines(e, s.lines);
    EmitStyle(e, s.style);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "zones" << YAML::Value << YAML::BeginSeq;
  for (const Zone& z : w.zones) {
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << z.id << YAML::Key << "label"
      << YAML::Value << z.label << YAML::Key << "rect" << YAML::Value;
    EmitRect(e, z.rect);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "tour" << YAML::Value << YAML::BeginSeq;
  for (const Eigen::Vector2d& p : w.tour) EmitVec2(e, p);
  e << YAML::EndSeq;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

absl::Status WriteWorldYamlFile(const World& world, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return absl::PermissionDeniedError(absl::StrCat("cannot write ", path));
  out << WorldToYaml(world);
  out.close();
  if (!out) return absl::DataLossError(absl::StrCat("error writing ", path));
  return absl::OkStatus();
}

}  // namespace signmap::sim
