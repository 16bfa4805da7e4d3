// Built-in worlds. Layout facts (door positions, numbering) are documented in
// builtin_worlds.h; tests rely on them.
#include "libs/sim/builtin_worlds.h"

#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "libs/sim/world_yaml.h"

namespace signmap::sim {
namespace {

const Eigen::Vector2d kFacingSouth(0, -1);  // door/sign normal on a north wall
const Eigen::Vector2d kFacingNorth(0, 1);   // ... on a south wall
const Eigen::Vector2d kFacingWest(-1, 0);   // ... on an east wall
const Eigen::Vector2d kFacingEast(1, 0);    // ... on a west wall

void AddSpace(World* w, std::string id, SpaceKind kind, Rect r) {
  w->spaces.push_back(Space{std::move(id), kind, r});
}

Door& AddDoor(World* w, const std::string& number, Eigen::Vector2d center, Eigen::Vector2d normal,
              std::vector<std::string> lines) {
  Door d;
  d.id = "d" + number;
  d.center = center;
  d.normal = normal;
  Plate p;
  p.lines = std::move(lines);
  d.plate = p;
  w->doors.push_back(d);
  return w->doors.back();
}

void AddSign(World* w, std::string id, SignKind kind, Eigen::Vector2d pos, Eigen::Vector2d normal,
             std::vector<std::string> lines, double width_m, double height_m, double center_m) {
  Sign s;
  s.id = std::move(id);
  s.kind = kind;
  s.position = pos;
  s.normal = normal;
  s.lines = std::move(lines);
  s.width_m = width_m;
  s.height_m = height_m;
  s.center_height_m = center_m;
  if (kind == SignKind::kExit) {
    s.style.font = "DejaVuSans-Bold";
    s.style.text_color = {255, 255, 255};
    s.style.background = {0, 140, 70};
    s.style.border_m = 0;
  } else if (kind == SignKind::kFireExtinguisher) {
    s.style.text_color = {255, 255, 255};
    s.style.background = {200, 30, 30};
    s.style.border_m = 0;
  } else if (kind == SignKind::kPoster) {
    s.style.font = "DejaVuSans";
    s.style.background = {250, 250, 245};
    s.style.text_color = {30, 40, 120};
  }
  w->signs.push_back(s);
}

World Hotel5() {
  World w;
  w.name = "hotel5";
  w.description =
      "Paper 000's hotel floor: a 45 m x 1.85 m corridor with 30 identical doors and room-number "
      "plates 501-530 (odd north, even south), symmetric under a 180-degree turn";
  w.texture_seed = 5;
  AddSpace(&w, "corridor", SpaceKind::kCorridor, {0.0, -0.925, 45.0, 0.925});
  for (int k = 0; k < 15; ++k) {
    const double x = 1.5 + 3.0 * k;
    AddDoor(&w, std::to_string(501 + 2 * k), {x, 0.925}, kFacingSouth,
            {std::to_string(501 + 2 * k)});
    AddDoor(&w, std::to_string(502 + 2 * k), {x, -0.925}, kFacingNorth,
            {std::to_string(502 + 2 * k)});
  }
  w.zones.push_back({"corridor", "corridor", {0.0, -0.925, 45.0, 0.925}});
  w.start = {0.75, 0.0, 0.0};
  w.tour = {{44.25, 0.0}, {0.75, 0.0}};
  return w;
}

World Office() {
  World w;
  w.name = "office";
  w.description =
      "Paper 001's office: 2 m corridors with a T junction at (18, 0) and an L junction at "
      "(18, 17), plates with room numbers and occupant names, EXIT / fire-extinguisher signs "
      "and posters";
  w.texture_seed = 11;
  AddSpace(&w, "corridor_main", SpaceKind::kCorridor, {0, -1, 36, 1});
  AddSpace(&w, "corridor_north", SpaceKind::kCorridor, {17, 1, 19, 18});
  AddSpace(&w, "corridor_east", SpaceKind::kCorridor, {19, 16, 33, 18});
  const std::vector<std::string> names = {
      "Kitchen",        "Dr. Anna Weber",   "John Smith",   "Prof. Maria Garcia", "Dr. Wei Chen",
      "Lisa Mueller",   "Meeting Room",     "Tom Becker",   "Dr. Sara Rossi",     "Ahmed Khan",
      "Printer Room",   "Prof. Hans Meier", "Julia Novak",  "Dr. Peter Brown",    "Emma Larsen",
      "Carlos Diaz",    "Dr. Yuki Tanaka",  "Olga Petrova", "Mark Wilson",        "Nina Schulz",
      "Dr. Ravi Patel", "Lena Fischer",     "Server Room",  "Paul Martin",        "Dr. Kim Lee",
      "Eva Horvat",     "Robotics Lab",     "Omar Haddad"};
  size_t next_name = 0;
  auto door = [&](int number, Eigen::Vector2d c, Eigen::Vector2d n) {
    Door& d = AddDoor(&w, std::to_string(number), c, n,
                      {std::to_string(number), names[next_name++ % names.size()]});
    d.plate->width_m = 0.24;
    d.plate->height_m = 0.14;
  };
  // Main corridor: north wall (y = 1) even numbers 510..524, south wall odd 511..525.
  const double north_x[] = {3, 7, 11, 15, 22, 26, 30, 34};
  const double south_x[] = {3, 7, 11, 15, 19, 23, 27, 31};
  for (int i = 0; i < 8; ++i) door(510 + 2 * i, {north_x[i], 1}, kFacingSouth);
  for (int i = 0; i < 8; ++i) door(511 + 2 * i, {south_x[i], -1}, kFacingNorth);
  // North branch: west wall (x = 17) 530.., east wall (x = 19) 531..
  for (int i = 0; i < 3; ++i) door(530 + 2 * i, {17, 4.0 + 4 * i}, kFacingEast);
  for (int i = 0; i < 3; ++i) door(531 + 2 * i, {19, 5.0 + 4 * i}, kFacingWest);
  // East corridor after the L junction: north wall 540.., south wall 541..
  for (int i = 0; i < 3; ++i) door(540 + 2 * i, {22.0 + 4 * i, 18}, kFacingSouth);
  for (int i = 0; i < 3; ++i) door(541 + 2 * i, {23.0 + 4 * i, 16}, kFacingNorth);

  AddSign(&w, "exit_west", SignKind::kExit, {0, 0}, kFacingEast, {"EXIT"}, 0.4, 0.15, 2.2);
  AddSign(&w, "exit_east", SignKind::kExit, {33, 17}, kFacingWest, {"EXIT"}, 0.4, 0.15, 2.2);
  AddSign(&w, "fire_main", SignKind::kFireExtinguisher, {17, -1}, kFacingNorth,
          {"FIRE EXTINGUISHER"}, 0.3, 0.1, 1.3);
  AddSign(&w, "fire_north", SignKind::kFireExtinguisher, {17, 10.5}, kFacingEast,
          {"FIRE EXTINGUISHER"}, 0.3, 0.1, 1.3);
  AddSign(&w, "poster_seminar", SignKind::kPoster, {20.2, 1}, kFacingSouth,
          {"Robotics Seminar", "Thursday 3 pm", "Room 512"}, 0.6, 0.8, 1.5);
  AddSign(&w, "poster_openhouse", SignKind::kPoster, {24.8, 16}, kFacingNorth,
          {"Lab Open House", "May 14"}, 0.6, 0.8, 1.5);
  AddSign(&w, "label_printer", SignKind::kLabel, {9, -1}, kFacingNorth, {"Printer ->"}, 0.3, 0.1,
          1.7);

  w.zones.push_back({"corridor_main", "corridor", {0, -1, 36, 1}});
  w.zones.push_back({"corridor_north", "corridor", {17, 1, 19, 18}});
  w.zones.push_back({"corridor_east", "corridor", {19, 16, 33, 18}});
  w.start = {1.0, 0.0, 0.0};
  w.tour = {{18, 0}, {18, 17}, {32, 17}, {18, 17}, {18, 0}, {35, 0}, {1, 0}};
  return w;
}

World Loop() {
  World w;
  w.name = "loop";
  w.description =
      "A square corridor loop like the ACES building: 20 m x 20 m outer, 2 m wide corridors, "
      "20 doors with plates 101-120";
  w.texture_seed = 21;
  AddSpace(&w, "south", SpaceKind::kCorridor, {0, 0, 20, 2});
  AddSpace(&w, "east", SpaceKind::kCorridor, {18, 2, 20, 18});
  AddSpace(&w, "north", SpaceKind::kCorridor, {0, 18, 20, 20});
  AddSpace(&w, "west", SpaceKind::kCorridor, {0, 2, 2, 18});
  int number = 101;
  auto door = [&](Eigen::Vector2d c, Eigen::Vector2d n) {
    AddDoor(&w, std::to_string(number), c, n, {std::to_string(number)});
    ++number;
  };
  for (double x : {5.0, 10.0, 15.0}) door({x, 0}, kFacingNorth);   // south outer
  for (double x : {6.0, 12.0}) door({x, 2}, kFacingSouth);         // south inner
  for (double y : {5.0, 10.0, 15.0}) door({20, y}, kFacingWest);   // east outer
  for (double y : {6.0, 12.0}) door({18, y}, kFacingEast);         // east inner
  for (double x : {15.0, 10.0, 5.0}) door({x, 20}, kFacingSouth);  // north outer
  for (double x : {14.0, 8.0}) door({x, 18}, kFacingNorth);        // north inner
  for (double y : {15.0, 10.0, 5.0}) door({0, y}, kFacingEast);    // west outer
  for (double y : {14.0, 8.0}) door({2, y}, kFacingWest);          // west inner
  for (const Space& s : w.spaces) w.zones.push_back({s.id, "corridor", s.rect});
  w.start = {1.0, 1.0, 0.0};
  w.tour = {{19, 1}, {19, 19}, {1, 19}, {1, 1}};
  return w;
}

World Scenes() {
  World w;
  w.name = "scenes";
  w.description =
      "Scene zones (paper 002): a corridor with a laboratory and a toilet behind open doorways "
      "and a hall at its east end";
  w.texture_seed = 31;
  AddSpace(&w, "corridor", SpaceKind::kCorridor, {0, -1, 24, 1});
  AddSpace(&w, "lab_doorway", SpaceKind::kRoom, {5, 1, 6.2, 1.2});
  AddSpace(&w, "laboratory", SpaceKind::kRoom, {2, 1.2, 10, 8});
  AddSpace(&w, "toilet_doorway", SpaceKind::kRoom, {14, -1.2, 15.2, -1});
  AddSpace(&w, "toilet", SpaceKind::kRoom, {12, -5, 17, -1.2});
  AddSpace(&w, "hall", SpaceKind::kHall, {24, -4, 32, 4});
  AddDoor(&w, "201", {12, 1}, kFacingSouth, {"201"});
  AddDoor(&w, "203", {18, 1}, kFacingSouth, {"203"});
  AddDoor(&w, "202", {4, -1}, kFacingNorth, {"202"});
  AddDoor(&w, "204", {8, -1}, kFacingNorth, {"204"});
  AddDoor(&w, "206", {20, -1}, kFacingNorth, {"206"});
  AddSign(&w, "label_lab", SignKind::kLabel, {7.0, 1}, kFacingSouth, {"LABORATORY"}, 0.4, 0.1, 1.8);
  AddSign(&w, "label_wc", SignKind::kLabel, {16.0, -1}, kFacingNorth, {"WC"}, 0.2, 0.15, 1.8);
  AddSign(&w, "poster_safety", SignKind::kPoster, {6, 8}, kFacingSouth,
          {"Safety first", "Wear goggles"}, 0.6, 0.8, 1.5);
  w.zones.push_back({"corridor", "corridor", {0, -1, 24, 1}});
  w.zones.push_back({"laboratory", "laboratory", {2, 1.2, 10, 8}});
  w.zones.push_back({"toilet", "toilet", {12, -5, 17, -1.2}});
  w.zones.push_back({"hall", "hall", {24, -4, 32, 4}});
  w.start = {1.0, 0.0, 0.0};
  w.tour = {{5.6, 0}, {5.6, 5}, {5.6, 0}, {14.6, 0}, {14.6, -3.5}, {14.6, 0}, {28, 0}};
  return w;
}

}  // namespace

std::vector<std::string> BuiltinWorldNames() { return {"hotel5", "office", "loop", "scenes"}; }

absl::StatusOr<World> BuiltinWorld(std::string_view name) {
  if (name == "hotel5") return Hotel5();
  if (name == "office") return Office();
  if (name == "loop") return Loop();
  if (name == "scenes") return Scenes();
  return absl::NotFoundError(
      absl::StrCat("no built-in world \"", std::string(name),
                   "\" (built-in: ", absl::StrJoin(BuiltinWorldNames(), ", "), ")"));
}

absl::StatusOr<World> LoadWorld(const std::string& name_or_path) {
  const bool is_file = absl::EndsWith(name_or_path, ".yaml") ||
                       absl::EndsWith(name_or_path, ".yml") ||
                       name_or_path.find('/') != std::string::npos;
  if (is_file) return ReadWorldYamlFile(name_or_path);
  return BuiltinWorld(name_or_path);
}

}  // namespace signmap::sim
