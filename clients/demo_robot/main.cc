// signmap-demo-robot: the simulated robot of the main job (mission.h). It
// needs the three services running (scripts/demo.sh starts them):
//
//   signmap-demo-robot --world hotel5 --queries "room 512" --goal "room 512"
//
// Prints progress and the summary on stdout (also written to
// --summary_file when set). Every flag has an environment mirror
// SIGNMAP_DEMO_ROBOT_<FLAG>. Exit codes: 0 done, 1 bad flags, 2 the mission
// failed (the error is printed).
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "clients/demo_robot/mission.h"
#include "services/runtime/flags.h"

namespace {

namespace dr = signmap::demo_robot;

// "a,b[,c]" → numbers; false on a bad number or count.
bool ParseNumbers(const std::string& s, size_t min_n, size_t max_n, std::vector<double>* out) {
  out->clear();
  for (absl::string_view part : absl::StrSplit(s, ',')) {
    double v = 0;
    if (!absl::SimpleAtod(absl::StripAsciiWhitespace(part), &v)) return false;
    out->push_back(v);
  }
  return out->size() >= min_n && out->size() <= max_n;
}

bool ParsePose(const std::string& s, signmap::Pose2D* p) {
  std::vector<double> v;
  if (!ParseNumbers(s, 3, 3, &v)) return false;
  *p = {v[0], v[1], v[2]};
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  dr::MissionOptions o;
  std::string difficulty = "easy", mapping_from, mapping_to, queries = "room 512", localize_at,
              guess_error, summary_file;
  int64_t seed = static_cast<int64_t>(o.seed);
  signmap::runtime::FlagSet flags(
      "signmap-demo-robot",
      "A simulated robot maps a corridor with slam-service, ocr-service and map-service, finds a "
      "named room, localizes on the stored map and drives there.",
      "SIGNMAP_DEMO_ROBOT_");
  flags.AddString("ocr_address", &o.ocr_address, "ocr-service host:port.");
  flags.AddString("map_address", &o.map_address, "map-service host:port.");
  flags.AddString("slam_address", &o.slam_address, "slam-service host:port.");
  flags.AddString("world", &o.world, "Built-in world (signmap sim list) or a world YAML file.");
  flags.AddString("map_id", &o.map_id, "map-service map to (re)create.");
  flags.AddString("robot_id", &o.robot_id, "Robot id of the slam-service sessions.");
  flags.AddInt64("seed", &seed, "Simulator noise seed.");
  flags.AddString("difficulty", &difficulty,
                  "Sensor noise and image degradations: clean|easy|medium|hard.");
  flags.AddString("mapping_from", &mapping_from,
                  "Mapping start x,y,yaw [m, rad]; empty = the world's start.");
  flags.AddString("mapping_to", &mapping_to,
                  "Mapping waypoints x,y;x,y;… [m]; empty = the world's tour to its first turn.");
  flags.AddString("queries", &queries, "SearchPlaces queries, separated by ';'.");
  flags.AddString("goal", &o.goal_query, "The query whose place the robot drives to.");
  flags.AddString("localize_at", &localize_at,
                  "True start of the localization run x,y,yaw [m, rad].");
  flags.AddString("guess_error", &guess_error, "Initial-guess error dx,dy,dyaw [m, rad].");
  flags.AddInt("settle_scans", &o.settle_scans, "Scans standing still before planning.");
  flags.AddDouble("frame_rate_hz", &o.frame_rate_hz,
                  "Camera frames per second while looking at a plate.");
  flags.AddDouble("min_match_score", &o.min_match_score,
                  "Least SearchPlaces normalized score of a found place, [0, 1].");
  flags.AddDouble("goal_standoff_m", &o.goal_standoff_m, "Goal distance in front of the door [m].");
  flags.AddDouble("max_drive_s", &o.max_drive_s,
                  "Safety stop of each drive [s of simulator time].");
  flags.AddString("summary_file", &summary_file, "Also write the summary here.");
  const absl::Status parsed = flags.Parse(argc, argv);
  if (flags.help_requested()) {
    std::cout << flags.Usage();
    return 0;
  }
  auto bad = [](const std::string& m) {
    std::cerr << "signmap-demo-robot: " << m << "\n";
    return 1;
  };
  if (!parsed.ok()) return bad(std::string(parsed.message()));
  o.seed = static_cast<uint64_t>(seed);
  if (difficulty == "clean")
    o.difficulty = signmap::sim::Difficulty::kClean;
  else if (difficulty == "easy")
    o.difficulty = signmap::sim::Difficulty::kEasy;
  else if (difficulty == "medium")
    o.difficulty = signmap::sim::Difficulty::kMedium;
  else if (difficulty == "hard")
    o.difficulty = signmap::sim::Difficulty::kHard;
  else
    return bad("--difficulty: must be clean, easy, medium or hard");
  if (!mapping_from.empty()) {
    if (!ParsePose(mapping_from, &o.mapping_start)) return bad("--mapping_from: expected x,y,yaw");
    o.use_world_start = false;
  }
  if (!mapping_to.empty()) {
    for (absl::string_view wp : absl::StrSplit(mapping_to, ';', absl::SkipWhitespace())) {
      std::vector<double> v;
      if (!ParseNumbers(std::string(wp), 2, 2, &v)) return bad("--mapping_to: expected x,y;x,y;…");
      o.mapping_waypoints.emplace_back(v[0], v[1]);
    }
  }
  o.queries.clear();
  for (absl::string_view q : absl::StrSplit(queries, ';', absl::SkipWhitespace())) {
    o.queries.emplace_back(absl::StripAsciiWhitespace(q));
  }
  if (!localize_at.empty() && !ParsePose(localize_at, &o.localization_start)) {
    return bad("--localize_at: expected x,y,yaw");
  }
  if (!guess_error.empty() && !ParsePose(guess_error, &o.initial_guess_error)) {
    return bad("--guess_error: expected dx,dy,dyaw");
  }
  if (absl::Status s = o.Validate(); !s.ok()) return bad(std::string(s.message()));
  o.log = &std::cout;
  absl::StatusOr<dr::MissionResult> r = dr::RunMission(o);
  if (!r.ok()) {
    std::cerr << "signmap-demo-robot: " << r.status() << "\n";
    return 2;
  }
  const std::string summary = dr::FormatSummary(o, *r);
  std::cout << summary;
  if (!summary_file.empty()) {
    std::ofstream f(summary_file);
    f << summary;
    if (!f) std::cerr << "signmap-demo-robot: cannot write " << summary_file << "\n";
  }
  return 0;
}
