// Sharpening word extents with the crop's ink: a CTC recognizer locates a
// word only to about one output step (8 network pixels, ~0.2 x the text
// height), because it emits each character on one or two steps somewhere
// inside the glyph. SnapWordsToInk moves the edges to the ink near them
// (word gaps, the line's outer ink), so that word boxes fit the printed
// words.
//
// Thread safety: a free function without shared state.
#pragma once

#include <opencv2/core/mat.hpp>
#include <vector>

#include "libs/ocr/text_types.h"

namespace signmap::ocr {

// Moves the word edges (x-ranges in crop pixels, left to right, as a
// recognizer located them) to the crop's ink:
//  - between two words, to the widest ink-free gap (the space) within
//    `max_shift_px` of the located boundary: the left word ends where the
//    gap starts, the right one begins where it ends;
//  - the first word's begin and the last word's end, to the outermost ink
//    column within `max_shift_px` (which can grow or shrink them).
// An edge without such ink keeps its located position. Ink = pixels of the
// text polarity after an Otsu threshold (the polarity rarer on the crop's
// border), in connected components that touch neither the top nor the
// bottom row (a neighbouring line, a plate edge) and are not long thin
// rules.
//   crop: 8-bit, 1, 3 or 4 channels (the crop the words were located in).
// Returns how many words were changed. Does nothing (returns 0) for an
// empty, tiny or otherwise typed crop.
int SnapWordsToInk(const cv::Mat& crop, float max_shift_px, std::vector<RecognizedWord>* words);

}  // namespace signmap::ocr
