// Text images for doorplates and signs, drawn with real fonts through
// OpenCV's FreeType module (cv::freetype), so that OCR engines read them the
// way they read printed plates.
//
// Thread safety: a FontLibrary is not thread-safe (FreeType faces carry
// state); use it from one thread, e.g. while building a renderer.
#pragma once

#include <map>
#include <opencv2/core.hpp>
#include <opencv2/freetype.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/sim/world.h"

namespace signmap::sim {

// The directories searched for font files by default, in order.
std::vector<std::string> DefaultFontDirs();

// Loads fonts by file stem ("DejaVuSans-Bold" → <dir>/DejaVuSans-Bold.ttf or
// .otf) from the first directory that has it, once per stem.
class FontLibrary {
 public:
  explicit FontLibrary(std::vector<std::string> dirs) : dirs_(std::move(dirs)) {}

  // The loaded font; NOT_FOUND when no directory has the file, INTERNAL when
  // FreeType cannot load it. The pointer is owned by the library.
  absl::StatusOr<cv::freetype::FreeType2*> Get(const std::string& stem);

 private:
  std::vector<std::string> dirs_;
  std::map<std::string, cv::Ptr<cv::freetype::FreeType2>> fonts_;
};

// Draws a plate or sign `width_m` x `height_m` at `px_per_m`: background,
// border of `style.border_m`, and `lines` centred and auto-fitted inside a
// margin. With several lines the first (the room number) is drawn larger
// than the rest. Text is anti-aliased in `style.text_color`. Returns a
// CV_8UC3 BGR image; INVALID_ARGUMENT for a non-positive size, the font's
// error when it cannot be loaded.
absl::StatusOr<cv::Mat> MakeTextTexture(const std::vector<std::string>& lines,
                                        const TextStyle& style, double width_m, double height_m,
                                        double px_per_m, FontLibrary* fonts);

}  // namespace signmap::sim
