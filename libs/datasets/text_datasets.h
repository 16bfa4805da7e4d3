// Ground truth of the scene-text data sets used to evaluate detection and
// recognition:
//
//  * Word-label lists, one "image_path WORD" per line: IIIT 5K-Word
//    (test.tags: "test/1002_1.png PRIVATE", paths relative to the data-set
//    folder) and mmocr's rec_toy_dataset (old_label.txt: "1223731.jpg GRAND",
//    paths relative to imgs/). The label is everything after the first run of
//    whitespace, so labels may contain inner spaces.
//  * ICDAR 2015 Incidental Scene Text ground truth, one word per line:
//    "x1,y1,x2,y2,x3,y3,x4,y4,transcription" in pixels (x right, y down, the
//    four corners clockwise from top-left as annotated); "###" marks a
//    don't-care region; files may start with a UTF-8 BOM and use CRLF. The
//    transcription is everything after the 8th comma (it may contain commas).
//
// Text is returned as the file's UTF-8 bytes, unmodified.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace signmap::datasets {

// One cropped word image and its ground-truth text.
struct WordLabel {
  std::string image_path;  // resolved against the image folder; not checked to exist
  std::string text;        // UTF-8, case preserved, never empty
};

// Reads a "path WORD" list. Relative paths are joined to `image_dir`.
// Errors: NOT_FOUND; INVALID_ARGUMENT "<file>:<line>: <field>: …" for a line
// with a path but no label. Blank lines are skipped.
absl::StatusOr<std::vector<WordLabel>> ReadWordLabels(const std::string& path,
                                                      const std::string& image_dir);

// IIIT 5K-Word: `tags_path` is test.tags or train.tags; image paths are
// relative to its folder.
absl::StatusOr<std::vector<WordLabel>> ReadIiit5kTags(const std::string& tags_path);

// mmocr rec_toy_dataset: `label_path` is old_label.txt; images live in the
// imgs/ folder beside it.
absl::StatusOr<std::vector<WordLabel>> ReadMmocrWordLabels(const std::string& label_path);

// One ICDAR 2015 word: a quadrilateral and its transcription.
struct IcdarWord {
  std::array<Eigen::Vector2d, 4> corners_px;  // (x1,y1) … (x4,y4) in file order
  std::string transcription;                  // "###" for don't-care regions
  bool dont_care = false;                     // transcription == "###"
};

// Reads one gt_img_N.txt (or a res_img_N.txt without transcriptions when
// `require_transcription` is false). An empty file gives an empty vector.
// Errors: NOT_FOUND; INVALID_ARGUMENT naming file, line and field (x1 … y4)
// for fewer than 8 coordinates or a non-finite coordinate.
absl::StatusOr<std::vector<IcdarWord>> ReadIcdar2015GroundTruth(const std::string& path,
                                                                bool require_transcription = true);

// One image of an ICDAR 2015 folder with its ground truth.
struct IcdarImage {
  std::string image_path;  // <image_dir>/img_N.jpg
  std::string gt_path;     // <gt_dir>/gt_img_N.txt
  std::vector<IcdarWord> words;
};

// Reads every gt_img_N.txt in `gt_dir`, sorted by N, pairing each with
// `image_dir`/img_N.jpg (not opened). NOT_FOUND when `gt_dir` is missing or
// holds no gt_img_*.txt; errors of the per-file reader otherwise.
absl::StatusOr<std::vector<IcdarImage>> ReadIcdar2015Folder(const std::string& gt_dir,
                                                            const std::string& image_dir);

// Writes words in the same format (the official evaluation's res_img_N.txt
// when `with_transcription` is false: "x1,y1,…,y4" only). Coordinates are
// rounded to integers as the evaluation script expects. INVALID_ARGUMENT for
// non-finite corners or a transcription containing a line break.
absl::Status WriteIcdar2015(const std::string& path, const std::vector<IcdarWord>& words,
                            bool with_transcription = true);

}  // namespace signmap::datasets
