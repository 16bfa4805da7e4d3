#include "libs/sim/ground_truth.h"

#include <yaml-cpp/yaml.h>

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "libs/sim/text_file.h"

namespace signmap::sim {
namespace {

// Corners of a wall rectangle centred at (c, z) with normal n, TL TR BR BL as
// seen from the front (the viewer's right is the wall tangent t).
std::array<Eigen::Vector3d, 4> Corners(const Eigen::Vector2d& c, double z, const Eigen::Vector2d& n,
                                       double w, double h) {
  const Eigen::Vector2d t = WallTangent(n);
  auto at = [&](double s, double dz) {
    const Eigen::Vector2d p = c + s * t;
    return Eigen::Vector3d(p.x(), p.y(), z + dz);
  };
  return {at(-0.5 * w, 0.5 * h), at(0.5 * w, 0.5 * h), at(0.5 * w, -0.5 * h),
          at(-0.5 * w, -0.5 * h)};
}

std::string F(double v) { return absl::StrFormat("%.4f", v); }

void EmitVec3(YAML::Emitter& e, const Eigen::Vector3d& v) {
  e << YAML::Flow << YAML::BeginSeq << F(v.x()) << F(v.y()) << F(v.z()) << YAML::EndSeq;
}

}  // namespace

std::vector<PlateGroundTruth> PlateGroundTruths(const World& world) {
  std::vector<PlateGroundTruth> out;
  for (size_t i = 0; i < world.doors.size(); ++i) {
    const Door& d = world.doors[i];
    if (!d.plate) continue;
    PlateGroundTruth g;
    g.door_index = static_cast<int>(i);
    g.door_id = d.id;
    g.lines = d.plate->lines;
    const Eigen::Vector2d c = PlateCenter(d, *d.plate);
    g.center_map = {c.x(), c.y(), d.plate->center_height_m};
    g.normal_map = {d.normal.x(), d.normal.y(), 0};
    g.corners_map =
        Corners(c, d.plate->center_height_m, d.normal, d.plate->width_m, d.plate->height_m);
    g.width_m = d.plate->width_m;
    g.height_m = d.plate->height_m;
    out.push_back(std::move(g));
  }
  return out;
}

std::vector<SignGroundTruth> SignGroundTruths(const World& world) {
  std::vector<SignGroundTruth> out;
  for (size_t i = 0; i < world.signs.size(); ++i) {
    const Sign& s = world.signs[i];
    SignGroundTruth g;
    g.sign_index = static_cast<int>(i);
    g.id = s.id;
    g.kind = s.kind;
    g.lines = s.lines;
    g.center_map = {s.position.x(), s.position.y(), s.center_height_m};
    g.normal_map = {s.normal.x(), s.normal.y(), 0};
    g.corners_map = Corners(s.position, s.center_height_m, s.normal, s.width_m, s.height_m);
    out.push_back(std::move(g));
  }
  return out;
}

std::vector<DoorGroundTruth> DoorGroundTruths(const World& world, double standoff_m) {
  std::vector<DoorGroundTruth> out;
  for (size_t i = 0; i < world.doors.size(); ++i) {
    const Door& d = world.doors[i];
    DoorGroundTruth g;
    g.door_index = static_cast<int>(i);
    g.id = d.id;
    g.center_map = d.center;
    g.normal_map = d.normal;
    g.width_m = d.width_m;
    g.recess_depth_m = d.recess_depth_m;
    const Eigen::Vector2d p = d.center + standoff_m * d.normal;
    g.facing_pose = {p.x(), p.y(), std::atan2(-d.normal.y(), -d.normal.x())};
    out.push_back(std::move(g));
  }
  return out;
}

std::string ZoneLabelAt(const World& world, const Eigen::Vector2d& p) {
  for (const Zone& z : world.zones) {
    if (z.rect.Contains(p)) return z.label;
  }
  return "";
}

std::string PlatesToYaml(const World& world) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "world" << YAML::Value << world.name;
  e << YAML::Key << "frame" << YAML::Value << "map";
  e << YAML::Key << "corner_order" << YAML::Value
    << "top_left, top_right, bottom_right, bottom_left";
  e << YAML::Key << "plates" << YAML::Value << YAML::BeginSeq;
  for (const PlateGroundTruth& g : PlateGroundTruths(world)) {
    e << YAML::BeginMap;
    e << YAML::Key << "door_id" << YAML::Value << g.door_id;
    e << YAML::Key << "lines" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const std::string& l : g.lines) e << YAML::DoubleQuoted << l;
    e << YAML::EndSeq;
    e << YAML::Key << "center" << YAML::Value;
    EmitVec3(e, g.center_map);
    e << YAML::Key << "normal" << YAML::Value;
    EmitVec3(e, g.normal_map);
    e << YAML::Key << "width_m" << YAML::Value << F(g.width_m);
    e << YAML::Key << "height_m" << YAML::Value << F(g.height_m);
    e << YAML::Key << "corners" << YAML::Value << YAML::BeginSeq;
    for (const Eigen::Vector3d& c : g.corners_map) EmitVec3(e, c);
    e << YAML::EndSeq << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "signs" << YAML::Value << YAML::BeginSeq;
  for (const SignGroundTruth& g : SignGroundTruths(world)) {
    e << YAML::BeginMap;
    e << YAML::Key << "id" << YAML::Value << g.id;
    e << YAML::Key << "kind" << YAML::Value << SignKindName(g.kind);
    e << YAML::Key << "lines" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const std::string& l : g.lines) e << YAML::DoubleQuoted << l;
    e << YAML::EndSeq;
    e << YAML::Key << "center" << YAML::Value;
    EmitVec3(e, g.center_map);
    e << YAML::Key << "normal" << YAML::Value;
    EmitVec3(e, g.normal_map);
    e << YAML::Key << "corners" << YAML::Value << YAML::BeginSeq;
    for (const Eigen::Vector3d& c : g.corners_map) EmitVec3(e, c);
    e << YAML::EndSeq << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

std::string PlatesToText(const World& world) {
  std::string out =
      "# door_id cx cy cz nx ny nz tl_x tl_y tl_z tr_x tr_y tr_z br_x br_y br_z bl_x bl_y bl_z "
      "text (lines joined by \" | \"); frame map, metres\n";
  for (const PlateGroundTruth& g : PlateGroundTruths(world)) {
    std::vector<std::string> f = {g.door_id};
    for (int i = 0; i < 3; ++i) f.push_back(F(g.center_map[i]));
    for (int i = 0; i < 3; ++i) f.push_back(F(g.normal_map[i]));
    for (const Eigen::Vector3d& c : g.corners_map) {
      for (int i = 0; i < 3; ++i) f.push_back(F(c[i]));
    }
    f.push_back(absl::StrJoin(g.lines, " | "));
    absl::StrAppend(&out, absl::StrJoin(f, " "), "\n");
  }
  return out;
}

absl::Status WriteGroundTruth(const World& world, const std::string& dir) {
  if (absl::Status s = WriteTextFile(dir + "/plates.yaml", PlatesToYaml(world)); !s.ok()) return s;
  if (absl::Status s = WriteTextFile(dir + "/plates.txt", PlatesToText(world)); !s.ok()) return s;
  std::string doors = "# door_id cx cy nx ny width_m recess_depth_m; frame map, metres\n";
  for (const DoorGroundTruth& g : DoorGroundTruths(world)) {
    absl::StrAppend(&doors, g.id, " ", F(g.center_map.x()), " ", F(g.center_map.y()), " ",
                    F(g.normal_map.x()), " ", F(g.normal_map.y()), " ", F(g.width_m), " ",
                    F(g.recess_depth_m), "\n");
  }
  if (absl::Status s = WriteTextFile(dir + "/doors.txt", doors); !s.ok()) return s;
  std::string zones = "# zone_id label x_min y_min x_max y_max; frame map, metres\n";
  for (const Zone& z : world.zones) {
    absl::StrAppend(&zones, z.id, " ", z.label, " ", F(z.rect.x_min), " ", F(z.rect.y_min), " ",
                    F(z.rect.x_max), " ", F(z.rect.y_max), "\n");
  }
  return WriteTextFile(dir + "/zones.txt", zones);
}

}  // namespace signmap::sim
