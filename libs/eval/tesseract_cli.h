// The plain `tesseract` command-line tool as the evaluation's baseline
// (issue 3: "states the plain tesseract command-line tool's result on the
// same images"). Images are written as PNG to a scratch folder and read by
// one `tesseract <list> - --psm N` process per batch (Tesseract's list-file
// input; pages in stdout are separated by form feeds), run through popen
// with OMP_THREAD_LIMIT=1. Batching keeps the ~0.1-1 s process start-up out
// of the per-image figure: the reported time per image is the batch's wall
// time divided by its size.
//
// Thread safety: functions without shared state (the scratch folder must
// not be shared between concurrent calls).
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace signmap::eval {

struct TesseractCliOptions {
  std::string executable = "tesseract";
  int psm = 3;                  // --psm
  std::string language = "eng";  // -l
  std::string extra_args;       // appended verbatim, e.g. "-c tessedit_char_whitelist=0123456789"
  int batch_size = 200;         // images per process (>= 1)
  // Ask for Tesseract's TSV output (word and line boxes with confidences)
  // instead of plain text; TesseractCliResult::lines is then filled and
  // texts are rebuilt from the words (spaces between words, '\n' between
  // lines).
  bool tsv = false;
};

// One text line of the TSV output (level 4) with the words Tesseract read
// on it (level 5, confidence >= 0).
struct CliLine {
  cv::Rect box;          // image pixels
  std::string text;      // words joined by single spaces
  double confidence = 0; // mean word confidence [0, 100]
};

struct TesseractCliResult {
  std::vector<std::string> texts;  // stdout per image, raw (lines, trailing newline)
  std::vector<std::vector<CliLine>> lines;  // per image, non-empty lines; tsv mode only
  double total_ms = 0.0;           // wall time of all processes
  double MsPerImage() const { return texts.empty() ? 0.0 : total_ms / texts.size(); }
};

// True when `executable --version` runs.
bool TesseractCliAvailable(const std::string& executable = "tesseract");

// Runs the CLI on `images` (BGR or grey 8-bit), writing them under
// `scratch_dir` (created). Errors: FAILED_PRECONDITION when the tool is not
// installed; INTERNAL when a file cannot be written or the output does not
// split into one page per image (then nothing is returned).
absl::StatusOr<TesseractCliResult> RunTesseractCli(const std::vector<cv::Mat>& images,
                                                   const std::string& scratch_dir,
                                                   const TesseractCliOptions& options);

// The same for images already on disk.
absl::StatusOr<TesseractCliResult> RunTesseractCliOnFiles(const std::vector<std::string>& paths,
                                                          const std::string& scratch_dir,
                                                          const TesseractCliOptions& options);

}  // namespace signmap::eval
