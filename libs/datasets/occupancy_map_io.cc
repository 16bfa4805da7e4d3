#include "libs/datasets/occupancy_map_io.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/datasets/text_io.h"

namespace signmap::datasets {
namespace {

// ---- PGM ------------------------------------------------------------------

// Reads whitespace-separated header tokens, skipping '#' comments, while
// tracking the line number for error messages.
class PgmTokenizer {
 public:
  explicit PgmTokenizer(absl::string_view data) : data_(data) {}

  absl::string_view Next() {
    while (pos_ < data_.size()) {
      const char c = data_[pos_];
      if (c == '#') {
        while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        if (c == '\n') ++line_;
        ++pos_;
      } else {
        break;
      }
    }
    const size_t start = pos_;
    while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    return data_.substr(start, pos_ - start);
  }
  size_t pos() const { return pos_; }
  void Skip(size_t n) { pos_ += n; }
  int line() const { return line_; }

 private:
  absl::string_view data_;
  size_t pos_ = 0;
  int line_ = 1;
};

absl::StatusOr<int> HeaderInt(PgmTokenizer& tokens, const std::string& path,
                              absl::string_view field, int min, int max) {
  const absl::string_view token = tokens.Next();
  if (token.empty()) return ParseError(path, tokens.line(), field, "missing (file truncated)");
  ASSIGN_OR_RETURN(const int value, ParseInt(token, path, tokens.line(), field));
  if (value < min || value > max) {
    return ParseError(path, tokens.line(), field,
                      absl::StrCat(value, " is outside [", min, ", ", max, "]"));
  }
  return value;
}

absl::StatusOr<double> YamlDouble(const YAML::Node& node, const std::string& path,
                                  absl::string_view field) {
  const int line = node.Mark().line + 1;
  if (!node.IsScalar()) return ParseError(path, line, field, "expected a number");
  return ParseFiniteDouble(absl::StripAsciiWhitespace(node.Scalar()), path, line, field);
}

uint8_t SaverValue(int8_t cell, const MapSaverOptions& options) {
  if (cell >= 0 && cell <= options.free_max) return 254;
  if (cell >= options.occupied_min) return 0;
  return 205;
}

}  // namespace

absl::StatusOr<cv::Mat> ReadPgm(const std::string& path, int64_t max_pixels) {
  ASSIGN_OR_RETURN(const std::string data, ReadFileToString(path));
  PgmTokenizer tokens(data);
  const absl::string_view magic = tokens.Next();
  if (magic != "P5" && magic != "P2") {
    return ParseError(
        path, 1, "magic",
        absl::StrCat("expected P5 (binary) or P2 (ASCII) PGM, got '", magic.substr(0, 8), "'"));
  }
  ASSIGN_OR_RETURN(const int width, HeaderInt(tokens, path, "width", 1, 1 << 20));
  ASSIGN_OR_RETURN(const int height, HeaderInt(tokens, path, "height", 1, 1 << 20));
  ASSIGN_OR_RETURN(const int maxval, HeaderInt(tokens, path, "maxval", 1, 65535));
  const int64_t pixels = int64_t{width} * height;
  if (pixels > max_pixels) {
    return absl::ResourceExhaustedError(absl::StrCat(
        path, ": ", width, "x", height, " exceeds the limit of ", max_pixels, " pixels"));
  }
  cv::Mat image(height, width, CV_8UC1);
  auto store = [&](int64_t i, int sample) {
    image.data[i] =
        static_cast<uint8_t>(maxval == 255 ? sample : (sample * 255 + maxval / 2) / maxval);
  };
  if (magic == "P5") {
    tokens.Skip(1);  // exactly one whitespace byte separates maxval from the raster
    const int bytes_per_sample = maxval > 255 ? 2 : 1;
    const int64_t expected = pixels * bytes_per_sample;
    const int64_t available =
        static_cast<int64_t>(data.size()) - static_cast<int64_t>(tokens.pos());
    if (available < expected) {
      return ParseError(path, 0, "raster",
                        absl::StrCat("truncated: expected ", expected, " bytes of pixel data, got ",
                                     std::max<int64_t>(available, 0)));
    }
    const auto* raster = reinterpret_cast<const uint8_t*>(data.data() + tokens.pos());
    for (int64_t i = 0; i < pixels; ++i) {
      const int sample =
          bytes_per_sample == 1 ? raster[i] : (raster[2 * i] << 8) | raster[2 * i + 1];
      if (sample > maxval) {
        return ParseError(path, 0, absl::StrCat("pixel ", i),
                          absl::StrCat("sample ", sample, " exceeds maxval ", maxval));
      }
      store(i, sample);
    }
    return image;
  }
  for (int64_t i = 0; i < pixels; ++i) {
    const absl::string_view token = tokens.Next();
    if (token.empty()) {
      return ParseError(path, tokens.line(), "raster",
                        absl::StrCat("truncated: expected ", pixels, " samples, got ", i));
    }
    ASSIGN_OR_RETURN(const int sample,
                     ParseInt(token, path, tokens.line(), absl::StrCat("pixel ", i)));
    if (sample < 0 || sample > maxval) {
      return ParseError(path, tokens.line(), absl::StrCat("pixel ", i),
                        absl::StrCat("sample ", sample, " outside [0, ", maxval, "]"));
    }
    store(i, sample);
  }
  if (!tokens.Next().empty()) {
    return ParseError(
        path, tokens.line(), "raster",
        absl::StrCat("more than the ", pixels, " samples of a ", width, "x", height, " image"));
  }
  return image;
}

absl::Status WritePgm(const std::string& path, const cv::Mat& image) {
  if (image.empty() || image.type() != CV_8UC1) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": WritePgm needs a non-empty CV_8UC1 image"));
  }
  std::string out =
      absl::StrCat("P5\n# CREATOR: signmap\n", image.cols, " ", image.rows, "\n255\n");
  for (int r = 0; r < image.rows; ++r) {
    out.append(reinterpret_cast<const char*>(image.ptr<uint8_t>(r)),
               static_cast<size_t>(image.cols));
  }
  return WriteStringToFile(path, out);
}

absl::StatusOr<MapServerYaml> ReadMapServerYaml(const std::string& yaml_path) {
  ASSIGN_OR_RETURN(const std::string content, ReadFileToString(yaml_path, int64_t{1} << 20));
  YAML::Node root;
  try {
    root = YAML::Load(content);
  } catch (const YAML::Exception& e) {
    return ParseError(yaml_path, e.mark.line + 1, "", absl::StrCat("invalid YAML: ", e.msg));
  }
  if (!root.IsMap()) return ParseError(yaml_path, 0, "", "expected a YAML mapping");
  // yaml-cpp throws on type mismatches; every access below checks first, and
  // the try block is a last line of defence against malformed documents.
  try {
    auto require = [&](const char* key) -> absl::StatusOr<YAML::Node> {
      const YAML::Node node = root[key];
      if (!node) return ParseError(yaml_path, 0, key, "missing");
      return node;
    };
    MapServerYaml yaml;
    ASSIGN_OR_RETURN(const YAML::Node image, require("image"));
    if (!image.IsScalar() || image.Scalar().empty()) {
      return ParseError(yaml_path, image.Mark().line + 1, "image", "expected a file name");
    }
    yaml.image_path = JoinPath(DirName(yaml_path), image.Scalar());

    ASSIGN_OR_RETURN(const YAML::Node resolution, require("resolution"));
    ASSIGN_OR_RETURN(yaml.resolution_m, YamlDouble(resolution, yaml_path, "resolution"));
    if (!(yaml.resolution_m > 0.0)) {
      return ParseError(yaml_path, resolution.Mark().line + 1, "resolution", "must be > 0");
    }

    ASSIGN_OR_RETURN(const YAML::Node origin, require("origin"));
    if (!origin.IsSequence() || origin.size() != 3) {
      return ParseError(yaml_path, origin.Mark().line + 1, "origin", "expected [x, y, yaw]");
    }
    ASSIGN_OR_RETURN(yaml.origin.x_m, YamlDouble(origin[0], yaml_path, "origin[0]"));
    ASSIGN_OR_RETURN(yaml.origin.y_m, YamlDouble(origin[1], yaml_path, "origin[1]"));
    ASSIGN_OR_RETURN(yaml.origin.yaw_rad, YamlDouble(origin[2], yaml_path, "origin[2]"));

    ASSIGN_OR_RETURN(const YAML::Node negate, require("negate"));
    const std::string negate_text = negate.IsScalar() ? absl::AsciiStrToLower(negate.Scalar()) : "";
    if (negate_text == "0" || negate_text == "false") {
      yaml.negate = false;
    } else if (negate_text == "1" || negate_text == "true") {
      yaml.negate = true;
    } else {
      return ParseError(yaml_path, negate.Mark().line + 1, "negate", "expected 0 or 1");
    }

    ASSIGN_OR_RETURN(const YAML::Node occ, require("occupied_thresh"));
    ASSIGN_OR_RETURN(yaml.occupied_thresh, YamlDouble(occ, yaml_path, "occupied_thresh"));
    ASSIGN_OR_RETURN(const YAML::Node free, require("free_thresh"));
    ASSIGN_OR_RETURN(yaml.free_thresh, YamlDouble(free, yaml_path, "free_thresh"));
    if (!(yaml.free_thresh >= 0.0 && yaml.free_thresh < yaml.occupied_thresh &&
          yaml.occupied_thresh <= 1.0)) {
      return ParseError(yaml_path, free.Mark().line + 1, "free_thresh",
                        absl::StrCat("need 0 <= free_thresh (", yaml.free_thresh,
                                     ") < occupied_thresh (", yaml.occupied_thresh, ") <= 1"));
    }

    if (const YAML::Node mode = root["mode"]) {
      const std::string m = mode.IsScalar() ? mode.Scalar() : "";
      if (m == "trinary") {
        yaml.mode = MapServerYaml::Mode::kTrinary;
      } else if (m == "scale") {
        yaml.mode = MapServerYaml::Mode::kScale;
      } else if (m == "raw") {
        yaml.mode = MapServerYaml::Mode::kRaw;
      } else {
        return ParseError(yaml_path, mode.Mark().line + 1, "mode",
                          absl::StrCat("expected trinary, scale or raw, got '", m, "'"));
      }
    }
    return yaml;
  } catch (const YAML::Exception& e) {
    return ParseError(yaml_path, e.mark.line + 1, "", absl::StrCat("invalid YAML: ", e.msg));
  }
}

absl::StatusOr<OccupancyGrid> OccupancyGridFromImage(const cv::Mat& image,
                                                     const MapServerYaml& yaml) {
  if (image.empty() || image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
    return absl::InvalidArgumentError(
        absl::StrCat(yaml.image_path, ": expected a non-empty 8-bit grey, BGR or BGRA image"));
  }
  OccupancyGrid grid;
  grid.width = image.cols;
  grid.height = image.rows;
  grid.resolution_m = yaml.resolution_m;
  grid.origin = yaml.origin;
  grid.cells.resize(static_cast<size_t>(grid.width) * grid.height);
  const int colour_channels = std::min(image.channels(), 3);  // alpha is ignored
  for (int r = 0; r < image.rows; ++r) {
    const uint8_t* px = image.ptr<uint8_t>(r);
    // Image row 0 is the top of the map; grid row 0 is the bottom.
    int8_t* out = &grid.cells[static_cast<size_t>(grid.height - 1 - r) * grid.width];
    for (int c = 0; c < image.cols; ++c, px += image.channels()) {
      int sum = 0;
      for (int k = 0; k < colour_channels; ++k) sum += px[k];
      double avg = static_cast<double>(sum) / colour_channels;
      if (yaml.negate) avg = 255.0 - avg;
      if (yaml.mode == MapServerYaml::Mode::kRaw) {
        out[c] = static_cast<int8_t>(static_cast<uint8_t>(avg));
        continue;
      }
      const double occ = (255.0 - avg) / 255.0;
      if (occ > yaml.occupied_thresh) {
        out[c] = OccupancyGrid::kOccupied;
      } else if (occ < yaml.free_thresh) {
        out[c] = OccupancyGrid::kFree;
      } else if (yaml.mode == MapServerYaml::Mode::kTrinary) {
        out[c] = OccupancyGrid::kUnknown;
      } else {
        const double ratio = (occ - yaml.free_thresh) / (yaml.occupied_thresh - yaml.free_thresh);
        out[c] = static_cast<int8_t>(1 + 98 * ratio);
      }
    }
  }
  return grid;
}

absl::StatusOr<OccupancyGrid> ReadMapServerMap(const std::string& yaml_path) {
  ASSIGN_OR_RETURN(const MapServerYaml yaml, ReadMapServerYaml(yaml_path));
  cv::Mat image;
  if (absl::EndsWithIgnoreCase(yaml.image_path, ".pgm")) {
    ASSIGN_OR_RETURN(image, ReadPgm(yaml.image_path));
  } else {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(yaml.image_path, ec)) {
      return absl::NotFoundError(
          absl::StrCat(yaml.image_path, ": no such image file (from ", yaml_path, ")"));
    }
    try {
      image = cv::imread(yaml.image_path, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
      return absl::DataLossError(absl::StrCat(yaml.image_path, ": cannot decode: ", e.what()));
    }
    if (image.empty()) return absl::DataLossError(absl::StrCat(yaml.image_path, ": cannot decode"));
  }
  return OccupancyGridFromImage(image, yaml);
}

absl::Status WriteMapServerMap(const OccupancyGrid& grid, const std::string& yaml_path,
                               const MapSaverOptions& options) {
  if (grid.width <= 0 || grid.height <= 0 ||
      grid.cells.size() != static_cast<size_t>(grid.width) * grid.height) {
    return absl::InvalidArgumentError(absl::StrCat(yaml_path, ": grid is ", grid.width, "x",
                                                   grid.height, " but has ", grid.cells.size(),
                                                   " cells"));
  }
  if (!(grid.resolution_m > 0.0) || !std::isfinite(grid.resolution_m) ||
      !std::isfinite(grid.origin.x_m) || !std::isfinite(grid.origin.y_m) ||
      !std::isfinite(grid.origin.yaw_rad)) {
    return absl::InvalidArgumentError(
        absl::StrCat(yaml_path, ": grid resolution must be > 0 and the origin finite"));
  }
  cv::Mat image(grid.height, grid.width, CV_8UC1);
  for (int r = 0; r < grid.height; ++r) {
    uint8_t* px = image.ptr<uint8_t>(r);
    for (int c = 0; c < grid.width; ++c)
      px[c] = SaverValue(grid.At(c, grid.height - 1 - r), options);
  }
  const std::filesystem::path pgm_path = std::filesystem::path(yaml_path).replace_extension(".pgm");
  RETURN_IF_ERROR(WritePgm(pgm_path.string(), image));
  const std::string yaml = absl::StrCat(
      "image: ", pgm_path.filename().string(), "\nresolution: ", FormatDouble(grid.resolution_m),
      "\norigin: [", FormatDouble(grid.origin.x_m), ", ", FormatDouble(grid.origin.y_m), ", ",
      FormatDouble(grid.origin.yaw_rad),
      "]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  return WriteStringToFile(yaml_path, yaml);
}

}  // namespace signmap::datasets
