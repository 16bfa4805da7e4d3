#include "libs/datasets/text_datasets.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/datasets/text_io.h"

namespace signmap::datasets {
namespace {

constexpr const char* kCornerFields[8] = {"x1", "y1", "x2", "y2", "x3", "y3", "x4", "y4"};

}  // namespace

absl::StatusOr<std::vector<WordLabel>> ReadWordLabels(const std::string& path,
                                                      const std::string& image_dir) {
  ASSIGN_OR_RETURN(const std::string content, ReadFileToString(path));
  std::vector<WordLabel> labels;
  for (const TextLine& line : SplitLines(content)) {
    const absl::string_view text = absl::StripAsciiWhitespace(line.text);
    if (text.empty()) continue;
    const size_t split = text.find_first_of(" \t");
    if (split == absl::string_view::npos) {
      return ParseError(path, line.number, "label",
                        absl::StrCat("missing after image path '", text.substr(0, 60), "'"));
    }
    WordLabel label;
    label.image_path = JoinPath(image_dir, std::string(text.substr(0, split)));
    label.text = std::string(absl::StripAsciiWhitespace(text.substr(split)));
    labels.push_back(std::move(label));
  }
  return labels;
}

absl::StatusOr<std::vector<WordLabel>> ReadIiit5kTags(const std::string& tags_path) {
  return ReadWordLabels(tags_path, DirName(tags_path));
}

absl::StatusOr<std::vector<WordLabel>> ReadMmocrWordLabels(const std::string& label_path) {
  return ReadWordLabels(label_path, JoinPath(DirName(label_path), "imgs"));
}

absl::StatusOr<std::vector<IcdarWord>> ReadIcdar2015GroundTruth(const std::string& path,
                                                                bool require_transcription) {
  ASSIGN_OR_RETURN(const std::string content, ReadFileToString(path));
  std::vector<IcdarWord> words;
  for (const TextLine& line : SplitLines(content)) {
    absl::string_view rest = line.text;
    if (absl::StripAsciiWhitespace(rest).empty()) continue;
    IcdarWord word;
    for (int i = 0; i < 8; ++i) {
      const size_t comma = rest.find(',');
      if (comma == absl::string_view::npos && i < 7) {
        return ParseError(path, line.number, kCornerFields[i + 1],
                          absl::StrCat("missing: expected 8 comma-separated coordinates",
                                       require_transcription ? " and a transcription" : ""));
      }
      const absl::string_view token = absl::StripAsciiWhitespace(rest.substr(0, comma));
      ASSIGN_OR_RETURN(const double value,
                       ParseFiniteDouble(token, path, line.number, kCornerFields[i]));
      word.corners_px[static_cast<size_t>(i / 2)][i % 2] = value;
      rest = comma == absl::string_view::npos ? absl::string_view() : rest.substr(comma + 1);
      if (i == 7 && comma == absl::string_view::npos && require_transcription) {
        return ParseError(path, line.number, "transcription", "missing after y4");
      }
    }
    word.transcription = std::string(rest);
    word.dont_care = word.transcription == "###";
    words.push_back(std::move(word));
  }
  return words;
}

absl::StatusOr<std::vector<IcdarImage>> ReadIcdar2015Folder(const std::string& gt_dir,
                                                            const std::string& image_dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(gt_dir, ec)) {
    return absl::NotFoundError(absl::StrCat(gt_dir, ": no such folder"));
  }
  std::vector<std::pair<int64_t, std::string>> numbered;  // N, file name
  for (const auto& entry : std::filesystem::directory_iterator(gt_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!absl::StartsWith(name, "gt_img_") || !absl::EndsWith(name, ".txt")) continue;
    int64_t n = 0;
    if (!absl::SimpleAtoi(name.substr(7, name.size() - 7 - 4), &n)) continue;
    numbered.emplace_back(n, name);
  }
  if (ec) return absl::UnavailableError(absl::StrCat(gt_dir, ": cannot list: ", ec.message()));
  if (numbered.empty()) {
    return absl::NotFoundError(absl::StrCat(gt_dir, ": no gt_img_<N>.txt files"));
  }
  std::sort(numbered.begin(), numbered.end());
  std::vector<IcdarImage> images;
  for (const auto& [n, name] : numbered) {
    IcdarImage image;
    image.gt_path = JoinPath(gt_dir, name);
    image.image_path = JoinPath(image_dir, absl::StrCat("img_", n, ".jpg"));
    ASSIGN_OR_RETURN(image.words, ReadIcdar2015GroundTruth(image.gt_path));
    images.push_back(std::move(image));
  }
  return images;
}

absl::Status WriteIcdar2015(const std::string& path, const std::vector<IcdarWord>& words,
                            bool with_transcription) {
  std::string out;
  for (size_t w = 0; w < words.size(); ++w) {
    for (size_t k = 0; k < 4; ++k) {
      const Eigen::Vector2d& p = words[w].corners_px[k];
      if (!p.allFinite()) {
        return absl::InvalidArgumentError(
            absl::StrCat(path, ": word ", w, ": corner ", k + 1, " is not finite"));
      }
      absl::StrAppend(&out, k == 0 ? "" : ",", static_cast<int64_t>(std::lround(p.x())), ",",
                      static_cast<int64_t>(std::lround(p.y())));
    }
    if (with_transcription) {
      if (words[w].transcription.find_first_of("\r\n") != std::string::npos) {
        return absl::InvalidArgumentError(
            absl::StrCat(path, ": word ", w, ": transcription contains a line break"));
      }
      absl::StrAppend(&out, ",", words[w].transcription);
    }
    out += '\n';
  }
  return WriteStringToFile(path, out);
}

}  // namespace signmap::datasets
