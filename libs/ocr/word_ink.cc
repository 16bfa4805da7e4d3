#include "libs/ocr/word_ink.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace signmap::ocr {
namespace {

// Columns [0, cols) that hold ink of the line (see the header).
std::vector<bool> InkColumns(const cv::Mat& crop) {
  cv::Mat grey;
  if (crop.channels() == 3) {
    cv::cvtColor(crop, grey, cv::COLOR_BGR2GRAY);
  } else if (crop.channels() == 4) {
    cv::cvtColor(crop, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = crop;
  }
  cv::Mat dark;  // 255 = darker than the Otsu threshold
  cv::threshold(grey, dark, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
  // Text polarity: the class that is rarer on the border (the background
  // fills the quiet zone).
  int border_dark = 0, border = 0;
  for (int x = 0; x < dark.cols; ++x) {
    border_dark += (dark.at<uchar>(0, x) != 0) + (dark.at<uchar>(dark.rows - 1, x) != 0);
    border += 2;
  }
  for (int y = 0; y < dark.rows; ++y) {
    border_dark += (dark.at<uchar>(y, 0) != 0) + (dark.at<uchar>(y, dark.cols - 1) != 0);
    border += 2;
  }
  cv::Mat ink = dark;
  if (2 * border_dark > border) cv::bitwise_not(dark, ink);  // light text on a dark plate
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(ink, labels, stats, centroids, 8, CV_32S);
  std::vector<bool> keep(n, false);
  for (int i = 1; i < n; ++i) {
    const int top = stats.at<int>(i, cv::CC_STAT_TOP);
    const int h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH);
    const bool touches_edge = top == 0 || top + h == ink.rows;
    const bool rule = w > 0.6 * ink.cols && h < 0.12 * ink.rows;
    const bool speck = stats.at<int>(i, cv::CC_STAT_AREA) < 2;
    keep[i] = !touches_edge && !rule && !speck;
  }
  std::vector<bool> columns(ink.cols, false);
  for (int y = 0; y < labels.rows; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (row[x] > 0 && keep[row[x]]) columns[x] = true;
    }
  }
  return columns;
}

}  // namespace

int SnapWordsToInk(const cv::Mat& crop, float max_shift_px, std::vector<RecognizedWord>* words) {
  if (crop.empty() || crop.depth() != CV_8U || crop.rows < 3 || crop.cols < 3 ||
      (crop.channels() != 1 && crop.channels() != 3 && crop.channels() != 4) || words->empty()) {
    return 0;
  }
  const std::vector<bool> ink = InkColumns(crop);
  const int cols = crop.cols;
  const auto column = [cols](float x) {
    return std::clamp(static_cast<int>(std::lround(x)), 0, cols);
  };
  const std::vector<RecognizedWord> located = *words;  // search windows from the located ranges
  const size_t n = located.size();
  std::vector<int> begin(n), end(n);
  for (size_t k = 0; k < n; ++k) {
    begin[k] = column(located[k].x_begin_px);
    end[k] = column(located[k].x_end_px);
  }
  const int shift = static_cast<int>(std::ceil(max_shift_px));
  // Between two words: the widest ink-free run of columns near the located
  // boundary (the space); word k ends where it starts, word k + 1 begins
  // where it ends.
  for (size_t k = 0; k + 1 < n; ++k) {
    const int a = located[k].x_end_px <= located[k + 1].x_begin_px ? end[k] : begin[k + 1];
    const int b = located[k].x_end_px <= located[k + 1].x_begin_px ? begin[k + 1] : end[k];
    const int lo = std::max({0, begin[k] + 1, a - shift});
    const int hi = std::min({cols, end[k + 1] - 1, b + shift});
    int best_start = -1, best_len = 0;
    for (int x = lo; x < hi;) {
      if (ink[x]) {
        ++x;
        continue;
      }
      int y = x;
      while (y < hi && !ink[y]) ++y;
      // A run that reaches the window's edge may continue outside it: only
      // runs bounded by ink on both sides inside the window are word gaps.
      const bool bounded = x > 0 && ink[x - 1] && y < cols && ink[y];
      if (bounded && y - x > best_len) best_start = x, best_len = y - x;
      x = y;
    }
    if (best_start >= 0) {
      end[k] = best_start;
      begin[k + 1] = best_start + best_len;
    }
  }
  // The line's outer edges: the outermost ink within the shift.
  {
    int x = std::max(0, begin[0] - shift);
    const int stop = std::min(end[0], begin[0] + shift);
    while (x < stop && !ink[x]) ++x;
    if (x < stop) begin[0] = x;
    int y = std::min(cols, end[n - 1] + shift);
    const int floor = std::max(begin[n - 1], end[n - 1] - shift);
    while (y > floor && !ink[y - 1]) --y;
    if (y > floor) end[n - 1] = y;
  }
  int changed = 0;
  for (size_t k = 0; k < n; ++k) {
    if (end[k] <= begin[k]) continue;  // nothing sensible found: keep the located range
    RecognizedWord& w = (*words)[k];
    if (w.x_begin_px != begin[k] || w.x_end_px != end[k]) ++changed;
    w.x_begin_px = static_cast<float>(begin[k]);
    w.x_end_px = static_cast<float>(end[k]);
  }
  return changed;
}

}  // namespace signmap::ocr
