// OcrPipeline: detection -> rectification -> recognition on one frame, with
// results shaped like Cloud Vision's (blocks -> lines -> words, each with a
// quadrilateral in full-image pixels and a confidence in [0, 1]).
//
// A pipeline owns one set of engines (OcrEngines: detectors and recognizers
// by request name, loaded once) and is used by ONE thread at a time — the
// engines are not thread-safe (TesseractRecognizer) or serialize internally
// (DbDetector). EnginePool (engine_pool.h) gives each worker thread its own
// pipeline.
//
// Every call takes a StopCheck, polled between stages and between regions,
// so that work for a cancelled or expired call stops early (the status it
// returns is returned by the call).
#pragma once

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/ocr/rectify.h"
#include "libs/ocr/text_detector.h"
#include "libs/ocr/text_recognizer.h"
#include "libs/ocr/text_types.h"

namespace signmap::ocr {

using Quad = std::array<cv::Point2f, 4>;  // TextRegion order: TL, TR, BR, BL [px]

// The engines of one pipeline, keyed by the names requests use ("db",
// "tesseract", "ppocr", ...). Owned; not shared between threads.
struct OcrEngines {
  std::map<std::string, std::unique_ptr<TextDetector>, std::less<>> detectors;
  std::map<std::string, std::unique_ptr<TextRecognizer>, std::less<>> recognizers;
};

// Returns OK to go on, or the status to stop with (CANCELLED,
// DEADLINE_EXCEEDED). An empty function never stops.
using StopCheck = std::function<absl::Status()>;

// Per-request options (mirrors signmap.v1.ReadOptions; the field names are
// used in error messages as "options.<field>").
struct ReadOptions {
  std::string detector;    // request name; empty = PipelineOptions::default_detector
  std::string recognizer;  // request name; empty = PipelineOptions::default_recognizer
  bool digits_only = false;  // read only 0-9 (room numbers)
  // Region of interest in image pixels; detection only looks inside it (the
  // result is still in full-image pixels). Unset = the whole image.
  std::optional<cv::Rect> roi;
};

struct Word {
  std::string text;  // UTF-8, no spaces
  // The part of the line quad the word occupies [px], full line height: from
  // where the recognizer saw its first character begin to where it saw its
  // last one end (WordsFromPositions). Only when the recognizer gives no
  // positions: the line quad cut in proportion to characters (SplitWords).
  Quad quad_px;
  // [0, 1]: the word's own confidence from the recognizer (PP-OCR: mean of
  // its characters' probabilities; Tesseract: its word confidence); the
  // line's confidence for the proportional fallback.
  float confidence = 0.0f;
};

struct Line {
  std::string text;             // UTF-8, single spaces between words
  Quad quad_px;                 // the detected (or given) region
  float confidence = 0.0f;      // [0, 1] recognizer confidence
  float detection_score = 0.0f; // [0, 1] detector score; 0 for given regions
  std::vector<Word> words;
};

struct Block {
  Quad quad_px;              // axis-aligned box around the block's lines
  float confidence = 0.0f;   // [0, 1] mean of the lines' confidences
  std::vector<Line> lines;   // top to bottom
};

// Wall-clock time per stage [ms] on the worker thread.
struct StageTimings {
  double detect_ms = 0.0;
  double recognize_ms = 0.0;  // rectification included
  double total_ms = 0.0;      // the whole pipeline call
};

struct ReadResult {
  std::vector<Block> blocks;       // top to bottom, then left to right
  std::string detector_engine;     // TextDetector::name() of the engine that ran
  std::string recognizer_engine;   // TextRecognizer::name()
  StageTimings timings;
};

struct DetectResult {
  std::vector<TextRegion> regions;  // full-image pixels, top to bottom
  std::string detector_engine;
  StageTimings timings;
};

struct RecognizeResult {
  std::vector<Line> lines;  // one per given region, same order; text may be empty
  std::string recognizer_engine;
  StageTimings timings;
};

struct PipelineOptions {
  std::string default_detector = "db";
  std::string default_recognizer = "tesseract";
  // Crop preparation before recognition (quiet zone taken from the image;
  // the Tesseract recognizer adds its own white padding on top).
  RectifyOptions rectify = {/*margin_ratio=*/0.15f, /*output_height_px=*/0,
                            /*max_side_px=*/4096};
  // Second reads of uncertain lines. A line read with a confidence below
  // `reread_below_confidence` [0, 1] (or read as empty) is read again from
  // alternative crops of the same quad — each quiet zone of
  // `reread_margin_ratios` (fractions of the text height, like
  // rectify.margin_ratio), plus the first crop contrast-stretched
  // (StretchContrast) when `reread_contrast_stretch` — and the most
  // confident non-empty read is kept. A DB quad that is a little too tight
  // or too loose, or a dark, flat-contrast plate (corridor light falloff),
  // is what makes a read uncertain; a clean read above the threshold costs
  // nothing extra. 1.0 re-reads every line; 0 disables.
  float reread_below_confidence = 0.9f;  // [0, 1]
  std::vector<float> reread_margin_ratios = {0.05f, 0.35f};  // each >= 0
  bool reread_contrast_stretch = true;
  // Re-reads also try each crop above (the first crop and each margin's)
  // stretched horizontally by each of these factors (> 0; 1 = unchanged),
  // after the plain alternatives. PP-OCR emits one CTC step per 8 px of its
  // 48 px high input, so a small room number gets about 4 steps per digit,
  // and a blurred digit can lose its step to a neighbour ("0" for 502,
  // "520" for 529 on hard simulator frames); stretched, each digit spans
  // more steps. Word positions of a stretched read are mapped back to the
  // unstretched crop. Costs up to 6 more reads (~25 ms each for a room
  // number on one core), only on lines still uncertain after the others.
  std::vector<float> reread_horizontal_stretches = {1.25f, 1.5f};
  // Re-read only digits-only (room-number) lines: they are short and cheap
  // to read again, while an uncertain general-text line through Tesseract
  // already tries all nine binarizations (~0.1 s) and would cost that again
  // per alternative crop.
  bool reread_digits_only = true;
  // Re-reads stop early once this many reads of the line (the first one
  // included) gave the same non-empty text and the kept read is that text
  // with a confidence of at least reread_agreeing_min_confidence [0, 1]: a
  // further alternative would have to out-score an answer the recognizer
  // has already given twice. 0 disables (re-read until confident or out of
  // alternatives); otherwise >= 2. Off by default: on the hotel5 door-area
  // frames (seeds 1, 2, 3, 5; bench/ocr_latency_profile --trace) 2 reads at
  // >= 0.5 saved only 2-5 % of the recognition time and lost one room number
  // (seed 3) that a later, more confident alternative had read right.
  int reread_agreeing_reads = 0;                 // 0 or [2, 16]
  float reread_agreeing_min_confidence = 0.5f;   // [0, 1]
  // Digits-only calls (ReadSigns, RecognizeRegions) read every line once
  // first, and re-read uncertain lines only when no line of the call read
  // confidently (>= reread_below_confidence) at once. A room-number frame
  // whose number read cleanly then pays nothing for the junk lines beside
  // it (a notice board, a door window, an ink-fallback line read as digits:
  // each of those costs every alternative, up to 10 reads), while a frame
  // with no confident line still gets every re-read. On the hotel5
  // door-area frames of seeds 1, 2, 3 and 5 this cut the recognition CPU
  // per frame by 36-58 % on average (mean 89-118 -> 48-61 ms, loaded
  // machine) with the same room numbers read exactly on every seed. A
  // frame with two plates, one read cleanly, leaves the other one's
  // uncertain read as it is: set false to re-read every uncertain line.
  bool reread_only_without_confident_line = true;
  // At most this many detected regions are recognized per frame (the
  // highest-scoring ones): a textured wall must not cost seconds.
  int max_regions = 24;  // > 0
  // Lines whose vertical gap is at most this times the taller line's height,
  // and which overlap horizontally, form one block (one doorplate).
  float block_gap_ratio = 1.2f;  // >= 0
  // Given regions (RecognizeRegions): at most this many per call.
  int max_given_regions = 64;  // > 0

  absl::Status Validate() const;
};

class OcrPipeline {
 public:
  // Errors: INVALID_ARGUMENT for bad options or when a default engine is
  // not among `engines`.
  static absl::StatusOr<std::unique_ptr<OcrPipeline>> Create(OcrEngines engines,
                                                             const PipelineOptions& options = {});

  // Detect, rectify, recognize, group into blocks. Lines that read as empty
  // are dropped.
  //   bgr: CV_8UC3 frame (see image_decode.h).
  // Errors: INVALID_ARGUMENT naming "options.detector" / "options.recognizer"
  // (unknown name) or "options.roi" (empty or not inside the image); the
  // StopCheck's status; INTERNAL from an engine.
  absl::StatusOr<ReadResult> ReadSigns(const cv::Mat& bgr, const ReadOptions& options,
                                       const StopCheck& stop = {}) const;

  // Detection only (options.recognizer and digits_only are ignored).
  absl::StatusOr<DetectResult> Detect(const cv::Mat& bgr, const ReadOptions& options,
                                      const StopCheck& stop = {}) const;

  // Recognizes given quads (full-image pixels), one Line per quad.
  // Errors additionally: INVALID_ARGUMENT "regions[i]: ..." for a
  // degenerate or non-finite quad, "regions: ..." for none or too many.
  absl::StatusOr<RecognizeResult> RecognizeRegions(const cv::Mat& bgr,
                                                   const std::vector<Quad>& regions,
                                                   const ReadOptions& options,
                                                   const StopCheck& stop = {}) const;

  // The option checks the calls above start with, for callers that want to
  // fail fast before queueing work: the named engines exist (when
  // `check_detector` / `check_recognizer`) and options.roi lies inside an
  // image of `image_size` (when check_detector). INVALID_ARGUMENT naming
  // the field. Reads only immutable state: safe to call from any thread,
  // also while another thread runs the pipeline.
  absl::Status ValidateReadOptions(const ReadOptions& options, cv::Size image_size,
                                   bool check_detector, bool check_recognizer) const;

  // Request names of the loaded engines, sorted.
  std::vector<std::string> detector_names() const;
  std::vector<std::string> recognizer_names() const;
  const PipelineOptions& options() const { return options_; }

 private:
  OcrPipeline(OcrEngines engines, const PipelineOptions& options);

  absl::StatusOr<const TextDetector*> FindDetector(const std::string& name) const;
  absl::StatusOr<const TextRecognizer*> FindRecognizer(const std::string& name) const;
  // Detection inside options.roi, offset to full-image pixels.
  absl::StatusOr<std::vector<TextRegion>> RunDetector(const cv::Mat& bgr,
                                                      const ReadOptions& options,
                                                      const TextDetector& detector) const;
  // A line read once, before any re-read.
  struct PendingLine {
    Quad quad;
    cv::Mat crop;          // the first crop (options_.rectify)
    RecognizedText read;   // the kept read so far (word x in unstretched crop px)
    RectifyOptions read_rectify;  // the crop geometry of `read`
  };
  absl::StatusOr<PendingLine> FirstRead(const cv::Mat& bgr, const Quad& quad,
                                        const TextRecognizer& recognizer, bool digits_only) const;
  // Whether `line` is to be re-read (uncertain, re-reads on for this mode).
  bool WantsReread(const PendingLine& line, bool digits_only) const;
  // Re-reads `line` from alternative crops (PipelineOptions::reread_*).
  absl::Status Reread(const cv::Mat& bgr, const TextRecognizer& recognizer, bool digits_only,
                      PendingLine* line) const;
  Line FinishLine(PendingLine line) const;
  // FirstRead + (when allowed and wanted) Reread + FinishLine.
  absl::StatusOr<Line> ReadLine(const cv::Mat& bgr, const Quad& quad,
                                const TextRecognizer& recognizer, bool digits_only) const;
  // Reads `quads` in order; lines[i] empty-optional when quads[i] was
  // degenerate (INVALID_ARGUMENT from rectification; *bad_index set to the
  // first such i when bad_index is not null and fail_on_bad: then returns
  // that error). Applies reread_only_without_confident_line.
  absl::StatusOr<std::vector<std::optional<Line>>> ReadLines(
      const cv::Mat& bgr, const std::vector<Quad>& quads, const TextRecognizer& recognizer,
      bool digits_only, const StopCheck& stop, bool fail_on_bad, size_t* bad_index) const;
  // One recognizer call on a prepared crop (cv::Exception -> INTERNAL).
  absl::StatusOr<RecognizedText> ReadCrop(const cv::Mat& crop, const TextRecognizer& recognizer,
                                          bool digits_only) const;

  const OcrEngines engines_;
  const PipelineOptions options_;
};

// Groups lines into blocks (see PipelineOptions::block_gap_ratio).
std::vector<Block> GroupIntoBlocks(std::vector<Line> lines, float block_gap_ratio);

// The words of `read` (RecognizedText::words, crop pixels) as sub-quads of
// `quad_px`: each word's x-range in the crop, clamped to the quad's part of
// it (geometry.text_rect), is mapped back through the rectification to the
// quad's top and bottom edges. Empty when `read` has no word positions or
// they do not make up read.text.
//   geometry: ComputeRectifyGeometry of the crop `read` came from.
std::vector<Word> WordsFromPositions(const RecognizedText& read, const RectifyGeometry& geometry);

// Fallback for engines that give no word positions: splits `text` at
// spaces into words with sub-quads cut in proportion to their character
// counts (a rough estimate: "iii" gets as much room as "WWW"), each with
// the line's `confidence`.
std::vector<Word> SplitWords(const std::string& text, const Quad& quad_px, float confidence);

}  // namespace signmap::ocr
