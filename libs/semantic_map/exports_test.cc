// Exports: GeoJSON parses as JSON with the right features, PGM+YAML
// round-trips through libs/datasets, PCD header fields, TUM through the
// datasets reader, PNG decodes with the expected size.
#include "libs/semantic_map/exports.h"

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "libs/semantic_map/test_util.h"

namespace signmap::semantic_map {
namespace {

// --- a tiny strict JSON parser (RFC 8259 subset: no \u surrogate checks) ----------
struct Json {
  enum Type { kNull, kBool, kNumber, kString, kArray, kObject } type = kNull;
  double number = 0;
  bool boolean = false;
  std::string string;
  std::vector<Json> array;
  std::map<std::string, Json> object;

  const Json& operator[](const std::string& key) const {
    static const Json kMissing;
    auto it = object.find(key);
    return it == object.end() ? kMissing : it->second;
  }
};

class JsonParser {
 public:
  explicit JsonParser(const std::string& text) : s_(text) {}
  // False when `text` is not exactly one JSON value (plus whitespace).
  bool Parse(Json* out) {
    *out = Json();
    if (!Value(out)) return false;
    Space();
    return i_ == s_.size();
  }

 private:
  void Space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool Eat(char c) {
    Space();
    if (i_ < s_.size() && s_[i_] == c) return ++i_, true;
    return false;
  }
  bool Literal(const char* word) {
    const std::string w(word);
    if (s_.compare(i_, w.size(), w) != 0) return false;
    i_ += w.size();
    return true;
  }
  bool String(std::string* out) {
    if (!Eat('"')) return false;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (static_cast<unsigned char>(s_[i_]) < 0x20) return false;
      if (s_[i_] == '\\') {
        if (++i_ >= s_.size()) return false;
        const char e = s_[i_];
        if (e == 'u') {
          if (i_ + 4 >= s_.size()) return false;
          for (int k = 1; k <= 4; ++k) {
            if (!std::isxdigit(static_cast<unsigned char>(s_[i_ + k]))) return false;
          }
          out->push_back('?');
          i_ += 4;
        } else if (std::string("\"\\/bfnrt").find(e) != std::string::npos) {
          out->push_back(e == 'n' ? '\n' : e == 't' ? '\t' : e);
        } else {
          return false;
        }
        ++i_;
      } else {
        out->push_back(s_[i_++]);
      }
    }
    return i_ < s_.size() && s_[i_++] == '"';
  }
  bool Value(Json* out) {
    Space();
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      out->type = Json::kObject;
      if (Eat('}')) return true;
      do {
        std::string key;
        Json value;
        if (!String(&key) || !Eat(':') || !Value(&value)) return false;
        if (!out->object.emplace(key, std::move(value)).second) return false;  // duplicate key
      } while (Eat(','));
      return Eat('}');
    }
    if (c == '[') {
      ++i_;
      out->type = Json::kArray;
      if (Eat(']')) return true;
      do {
        Json value;
        if (!Value(&value)) return false;
        out->array.push_back(std::move(value));
      } while (Eat(','));
      return Eat(']');
    }
    if (c == '"') {
      out->type = Json::kString;
      return String(&out->string);
    }
    if (Literal("true")) return out->type = Json::kBool, out->boolean = true, true;
    if (Literal("false")) return out->type = Json::kBool, true;
    if (Literal("null")) return out->type = Json::kNull, true;
    // Number: -?(0|[1-9]d*)(.d+)?([eE][+-]?d+)?
    const size_t start = i_;
    if (s_[i_] == '-') ++i_;
    if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) return false;
    if (s_[i_] == '0' && i_ + 1 < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_ + 1])))
      return false;
    auto digits = [&] {
      const size_t d = i_;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
      return i_ > d;
    };
    digits();
    if (i_ < s_.size() && s_[i_] == '.' && (++i_, !digits())) return false;
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      if (!digits()) return false;
    }
    out->type = Json::kNumber;
    out->number = std::strtod(s_.substr(start, i_ - start).c_str(), nullptr);
    return true;
  }

  const std::string& s_;
  size_t i_ = 0;
};

TEST(JsonParserTest, RejectsMalformedJson) {
  Json j;
  for (const char* bad : {"", "{", "{\"a\": 1,}", "[1 2]", "{\"a\": 01}", "\"\x01\"", "nul",
                          "{\"a\": 1, \"a\": 2}", "[1] x"}) {
    EXPECT_FALSE(JsonParser(bad).Parse(&j)) << bad;
  }
  EXPECT_TRUE(JsonParser(R"({"a": [1, -2.5e3, "x\"y", true, null]})").Parse(&j));
}

// --- a small corridor map -------------------------------------------------------------
MapSnapshot Corridor() {
  MapSnapshot m;
  m.info.map_id = "corridor";
  m.info.display_name = "Test corridor";
  OccupancyGrid g;
  g.version = 3;
  g.width = 200;  // 10 m × 3 m at 5 cm
  g.height = 60;
  g.resolution_m = 0.05;
  g.origin = {-1.0, -1.5, 0.0};
  g.cells.assign(static_cast<size_t>(g.width) * g.height, 0);
  for (int c = 0; c < g.width; ++c) {
    for (int r : {0, 1, g.height - 2, g.height - 1}) g.cells[r * g.width + c] = 100;
  }
  for (int c = 150; c < g.width; ++c) g.cells[30 * g.width + c] = -1;
  m.grid = g;
  for (int i = 0; i < 5; ++i) {
    Keyframe k;
    k.id = 10 + i;
    k.stamp = absl::FromUnixSeconds(1'700'000'000) + absl::Milliseconds(500 * i);
    k.pose.position_m = {2.0 * i, 0.0, 0.3};
    m.keyframes.push_back(k);
  }
  auto landmark = [](int64_t id, const std::string& text, double x, double y) {
    TextLandmark l;
    l.id = id;
    l.text = text;
    l.kind = ClassifyLandmarkText(text);
    l.position_m = {x, y, 1.5};
    l.normal = {0, y > 0 ? -1.0 : 1.0, 0};
    l.observation_count = 3;
    l.confidence_sum = 2.4;
    return l;
  };
  m.landmarks = {landmark(101, "512", 2.0, 1.4), landmark(105, "Dr. \"Anna\" Weber", 4.0, -1.4),
                 landmark(109, "Exit", 8.0, 1.4)};
  m.graph.nodes = {{1, TopoNodeKind::kCorridorEnd, PlaceType::kCorridorEnd, {0, 0}, {10}, 0, ""},
                   {2, TopoNodeKind::kDoor, PlaceType::kDoorArea, {2, 0}, {11}, 101, "512"},
                   {3, TopoNodeKind::kCorridorEnd, PlaceType::kCorridorEnd, {8, 0}, {14}, 0, ""}};
  m.graph.edges = {{1, 2, 2.0}, {2, 3, 6.0}};
  for (int i = 0; i < 4; ++i) {
    MapPoint p;
    p.id = i + 1;
    p.position_m = {0.5 * i, 1.5, 0.25 * i};
    m.points.push_back(p);
  }
  return m;
}

class ExportsTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir(); }
  void TearDown() override { testing::RemoveTree(dir_); }
  std::string dir_;
};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST_F(ExportsTest, GeoJsonIsValidWithTheRightFeatures) {
  const MapSnapshot map = Corridor();
  Json root;
  ASSERT_TRUE(JsonParser(ToGeoJson(map)).Parse(&root)) << ToGeoJson(map);
  EXPECT_EQ(root["type"].string, "FeatureCollection");
  EXPECT_EQ(root["map_id"].string, "corridor");
  std::map<std::string, int> layers;
  std::set<double> ids;
  for (const Json& f : root["features"].array) {
    EXPECT_EQ(f["type"].string, "Feature");
    const std::string layer = f["properties"]["layer"].string;
    ++layers[layer];
    EXPECT_TRUE(ids.insert(f["properties"]["id"].number).second) << "ids unique (Nav2)";
    const Json& coords = f["geometry"]["coordinates"];
    if (layer == "edge") {
      EXPECT_EQ(f["geometry"]["type"].string, "LineString");
      ASSERT_EQ(coords.array.size(), 2u);
    } else {
      EXPECT_EQ(f["geometry"]["type"].string, "Point");
    }
    if (layer == "landmark" && f["properties"]["landmark_id"].number == 105) {
      EXPECT_EQ(f["properties"]["text"].string, "Dr. \"Anna\" Weber");
      EXPECT_EQ(f["properties"]["kind"].string, "name");
      EXPECT_EQ(f["properties"]["observation_count"].number, 3);
      EXPECT_DOUBLE_EQ(f["properties"]["mean_confidence"].number, 0.8);
      EXPECT_EQ(coords.array[0].number, 4.0);
      EXPECT_EQ(coords.array[1].number, -1.4);
      EXPECT_EQ(coords.array[2].number, 1.5);
      EXPECT_EQ(f["properties"]["normal"].array[1].number, 1.0);
    }
    if (layer == "node" && f["properties"]["id"].number == 2) {
      EXPECT_EQ(f["properties"]["kind"].string, "door");
      EXPECT_EQ(f["properties"]["label"].string, "512");
      EXPECT_EQ(coords.array[0].number, 2.0);
    }
    if (layer == "edge" && f["properties"]["startid"].number == 3) {
      EXPECT_EQ(f["properties"]["endid"].number, 2);
      EXPECT_EQ(f["properties"]["from"].number, 2);
      EXPECT_EQ(f["properties"]["length_m"].number, 6.0);
      EXPECT_EQ(coords.array[0].array[0].number, 8.0);  // starts at node 3
    }
  }
  EXPECT_EQ(layers["landmark"], 3);
  EXPECT_EQ(layers["node"], 3);
  EXPECT_EQ(layers["edge"], 4);  // both directions of 2 edges

  GeoJsonOptions graph_only;
  graph_only.include_landmarks = false;
  graph_only.directed_edge_pairs = false;
  ASSERT_TRUE(JsonParser(ToGeoJson(map, graph_only)).Parse(&root));
  EXPECT_EQ(root["features"].array.size(), 5u);
}

TEST_F(ExportsTest, MapServerPgmRoundTripsThroughTheDatasetsReader) {
  const MapSnapshot map = Corridor();
  const std::string yaml = dir_ + "/corridor.yaml";
  ASSERT_TRUE(WriteMapServerMap(*map.grid, yaml).ok());
  absl::StatusOr<datasets::OccupancyGrid> back = datasets::ReadMapServerMap(yaml);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->width, map.grid->width);
  EXPECT_EQ(back->height, map.grid->height);
  EXPECT_DOUBLE_EQ(back->resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(back->origin.x_m, -1.0);
  EXPECT_EQ(back->cells, map.grid->cells);
  EXPECT_THAT(ReadAll(dir_ + "/corridor.pgm").substr(0, 2), "P5");
}

TEST_F(ExportsTest, PcdHeaderFieldsAndPoints) {
  const std::string pcd = ToPcd(Corridor().points);
  std::istringstream in(pcd);
  std::map<std::string, std::string> header;
  std::string line;
  std::vector<std::string> data;
  bool in_data = false;
  while (std::getline(in, line)) {
    if (in_data) {
      data.push_back(line);
    } else if (line[0] != '#') {
      const size_t space = line.find(' ');
      header[line.substr(0, space)] = line.substr(space + 1);
      in_data = line == "DATA ascii";
    }
  }
  EXPECT_EQ(header["VERSION"], "0.7");
  EXPECT_EQ(header["FIELDS"], "x y z");
  EXPECT_EQ(header["SIZE"], "4 4 4");
  EXPECT_EQ(header["TYPE"], "F F F");
  EXPECT_EQ(header["COUNT"], "1 1 1");
  EXPECT_EQ(header["WIDTH"], "4");
  EXPECT_EQ(header["HEIGHT"], "1");
  EXPECT_EQ(header["VIEWPOINT"], "0 0 0 1 0 0 0");
  EXPECT_EQ(header["POINTS"], "4");
  ASSERT_EQ(data.size(), 4u);
  EXPECT_EQ(data[3], "1.5 1.5 0.75");
  EXPECT_THAT(ToPcd({}), ::testing::HasSubstr("POINTS 0\nDATA ascii\n"));
}

TEST_F(ExportsTest, TumTrajectoryReadsBackInStampOrder) {
  MapSnapshot map = Corridor();
  std::swap(map.keyframes[0], map.keyframes[4]);  // the export sorts by stamp
  const std::string path = dir_ + "/keyframes.tum";
  ASSERT_TRUE(WriteTumKeyframes(map.keyframes, path).ok());
  absl::StatusOr<std::vector<datasets::StampedPose3D>> poses = datasets::ReadTumTrajectory(path);
  ASSERT_TRUE(poses.ok()) << poses.status();
  ASSERT_EQ(poses->size(), 5u);
  EXPECT_DOUBLE_EQ((*poses)[0].stamp_s, 1'700'000'000.0);
  EXPECT_DOUBLE_EQ((*poses)[4].stamp_s, 1'700'000'002.0);
  EXPECT_EQ((*poses)[4].position_m, Eigen::Vector3d(8, 0, 0.3));
}

TEST_F(ExportsTest, PngDecodesWithTheExpectedSize) {
  const MapSnapshot map = Corridor();
  MapImageOptions options;
  options.pixels_per_m = 100;
  // Bounds: grid x ∈ [-1, 9], y ∈ [-1.5, 1.5], plus 1 m margins → 12 m × 5 m.
  const cv::Size expected(1200, options.header_height_px + 500 + options.legend_height_px);
  EXPECT_EQ(MapImageSize(map, options), expected);
  const std::string path = dir_ + "/corridor.png";
  ASSERT_TRUE(WriteMapPng(map, path, options).ok());
  const cv::Mat png = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.size(), expected);
  EXPECT_EQ(png.channels(), 3);
  // A wall cell is dark (x = 0.2 m, y = 1.45 m: the top wall rows), a free
  // cell white (x = 6.5 m, y = 0.7 m), away from symbols and labels.
  const auto px = [&](double x, double y) {
    return png.at<cv::Vec3b>(options.header_height_px + static_cast<int>((2.5 - y) * 100),
                             static_cast<int>((x + 2) * 100));
  };
  EXPECT_LT(px(0.2, 1.45)[0], 80);
  EXPECT_EQ(px(6.5, 0.7), cv::Vec3b(255, 255, 255));
  if (const char* keep = std::getenv("SIGNMAP_KEEP_MAP_PNG")) {
    ASSERT_TRUE(WriteMapPng(map, keep).ok());
  }
  options.max_pixels = 1000;
  EXPECT_EQ(RenderMapImage(map, options).status().code(), absl::StatusCode::kResourceExhausted);
}

}  // namespace
}  // namespace signmap::semantic_map
