// ocr_rec_probe: a developer tool for recognition misses on the evaluation's
// door-area frames (`signmap eval ocr` renders the same frames for a seed).
// For the chosen frames it runs the service's DB detector (480x352, second
// look on), then prints, for every DB box and the true number line, the
// digits-only PP-OCR read through OcrPipeline::RecognizeRegions (the
// pipeline's re-reads included), the plain read of the first crop with each
// step's best digits, and the CPU time per frame; crops go to
// <out>/s<seed>_f<frame>_{db<k>,true}.png.
//
//   ocr_rec_probe --seed 1 --frames 96,128 --out /tmp/probe [--steps] [--tesseract 1]
//     --steps: each step's best digits and top classes (first crop).
//     --tesseract 1: also Tesseract digits-only on each crop, once per
//       binarization (every candidate's read and confidence).
//   ocr_rec_probe --seed 1 --all_hotel 1 --dump FILE [--difficulty hard] [--true_box 0]
//       [--variants 0]
//     JSON lines, one per (frame, box): truth, IoU, the pipeline's read and,
//     per crop variant (quiet zone 0.05/0.15/0.25/0.35, contrast-stretched,
//     sharpened, shifted by 2/4/6 canvas px, stretched 1.25x/1.5x
//     horizontally, rectified to 48 px), each step's blank / digit / digit
//     look-alike / other probabilities, and Tesseract's digits-only reads —
//     to compare decodes offline. Prints, over the DB boxes on the number,
//     how many the pipeline, the most confident variant, any variant and
//     Tesseract read exactly (--variants 0: the pipeline's reads only).
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "libs/common/thread_cpu_time.h"
#include "libs/eval/door_frames.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_engines.h"
#include "libs/ocr/ocr_pipeline.h"
#include "libs/ocr/ppocr_recognizer.h"
#include "libs/ocr/rectify.h"
#include "libs/ocr/tesseract_recognizer.h"

namespace signmap::ocr {
namespace {

double QuadIoU(const Quad& a, const Quad& b) {
  const cv::Rect2f ra = cv::boundingRect(std::vector<cv::Point2f>(a.begin(), a.end()));
  const cv::Rect2f rb = cv::boundingRect(std::vector<cv::Point2f>(b.begin(), b.end()));
  const float inter = (ra & rb).area();
  return inter / std::max(1e-6f, ra.area() + rb.area() - inter);
}

// Each step's best two digits and the blank probability.
void PrintSteps(const cv::Mat& p, const CtcCharset& cs) {
  for (int t = 0; t < p.rows; ++t) {
    const float* row = p.ptr<float>(t);
    int best = -1, second = -1;
    for (int c : cs.digit_classes) {
      if (best < 0 || row[c] > row[best]) {
        second = best;
        best = c;
      } else if (second < 0 || row[c] > row[second]) {
        second = c;
      }
    }
    const int arg = static_cast<int>(std::max_element(row, row + p.cols) - row);
    if (row[best] < 0.02f) continue;
    std::printf("      t=%2d blank=%.2f top=%s(%.2f) d1=%s %.3f d2=%s %.3f |", t,
                row[cs.blank_class], arg == 0 ? "_" : cs.symbols[arg].c_str(), row[arg],
                cs.symbols[best].c_str(), row[best], cs.symbols[second].c_str(), row[second]);
    std::vector<int> order(p.cols);
    for (int c = 0; c < p.cols; ++c) order[c] = c;
    std::partial_sort(order.begin(), order.begin() + 6, order.end(),
                      [row](int a, int b) { return row[a] > row[b]; });
    for (int k = 0; k < 6; ++k) {
      std::printf(" %s:%.3f", order[k] == 0 ? "_" : cs.symbols[order[k]].c_str(), row[order[k]]);
    }
    std::printf("\n");
  }
}


// Columns of a reduced step distribution: blank, the digits 0-9, for each
// digit the summed probability of its look-alike symbols, and everything else.
const char* const kLookAlikes[10] = {"O o D Q", "I l i | !", "Z z", "", "A", "S s $", "G b", "T", "B &", "g q"};

std::string Reduced(const cv::Mat& p, const CtcCharset& cs) {
  std::vector<std::vector<int>> look(10);
  for (int d = 0; d < 10; ++d) {
    for (absl::string_view sym : absl::StrSplit(kLookAlikes[d], ' ', absl::SkipEmpty())) {
      for (size_t c = 0; c < cs.symbols.size(); ++c) {
        if (cs.symbols[c] == sym) look[d].push_back(static_cast<int>(c));
      }
    }
  }
  std::string out = "[";
  for (int t = 0; t < p.rows; ++t) {
    const float* row = p.ptr<float>(t);
    double used = row[cs.blank_class];
    absl::StrAppend(&out, t ? "," : "", "[", row[cs.blank_class]);
    for (int d = 0; d < 10; ++d) {
      absl::StrAppend(&out, ",", row[cs.digit_classes[d]]);
      used += row[cs.digit_classes[d]];
    }
    for (int d = 0; d < 10; ++d) {
      double s = 0;
      for (int c : look[d]) s += row[c];
      used += s;
      absl::StrAppend(&out, ",", s);
    }
    absl::StrAppend(&out, ",", std::max(0.0, 1.0 - used), "]");
  }
  return out + "]";
}

cv::Mat Sharpen(const cv::Mat& crop, double sigma, double amount) {
  cv::Mat blur, out;
  cv::GaussianBlur(crop, blur, cv::Size(), sigma);
  cv::addWeighted(crop, 1.0 + amount, blur, -amount, 0, out);
  return out;
}

// DumpAll's counts over the DB boxes on the number line.
struct DumpTally {
  int boxes = 0;
  int pipeline_right = 0;
  int max_confidence_right = 0;
  int any_variant_right = 0;
  int tesseract_right = 0;
  int uncertain = 0;
  int uncertain_pipeline_right = 0;
  int uncertain_tesseract_right = 0;
  std::map<std::string, int> variant_right;
};

int DumpAll(uint64_t seed, std::vector<int> frames, const std::string& path,
            const std::string& difficulty, bool true_box, bool variants) {
  DumpTally tally;
  cv::setNumThreads(1);
  eval::DoorFrameOptions fo;
  fo.seed = seed;
  auto gen = eval::DoorFrameGenerator::Create(fo);
  if (!gen.ok()) return 1;
  EngineSetOptions eo;
  eo.model_dir = ResolveModelDir();
  eo.detectors = {"db"};
  eo.recognizers = {"ppocr"};
  eo.detector_registry.db.input_width_px = 480;
  eo.detector_registry.db.input_height_px = 352;
  auto engines = CreateEngines(eo);
  if (!engines.ok()) return 1;
  PipelineOptions po;
  po.default_recognizer = "ppocr";
  auto pipeline = OcrPipeline::Create(std::move(*engines), po);
  if (!pipeline.ok()) return 1;
  auto rec = PpocrRecognizer::Create(eo.model_dir);
  if (!rec.ok()) return 1;
  auto tess_or = TesseractRecognizer::Create();
  if (!tess_or.ok()) {
    std::cerr << tess_or.status() << "\n";
    return 1;
  }
  const TesseractRecognizer* tess = tess_or->get();
  FILE* fp = std::fopen(path.c_str(), "w");
  if (fp == nullptr) return 1;
  if (frames.empty()) {
    for (int i = 0; i < (*gen)->size(); ++i) {
      if ((*gen)->spec(i).world == "hotel5" &&
          (difficulty.empty() || difficulty == eval::DifficultyName((*gen)->spec(i).difficulty))) {
        frames.push_back(i);
      }
    }
  }
  ReadOptions ro;
  ro.recognizer = "ppocr";
  ro.digits_only = true;
  for (int i : frames) {
    auto f = (*gen)->Render(i);
    if (!f.ok()) continue;
    const eval::TextTruth& t = f->Target();
    if (t.line_quads.empty()) continue;
    auto det = (*pipeline)->Detect(f->bgr, ro);
    std::vector<std::pair<std::string, Quad>> quads;
    if (true_box) quads.push_back({"true", t.line_quads[0]});
    if (det.ok()) {
      for (size_t k = 0; k < det->regions.size(); ++k) {
        quads.push_back({absl::StrCat("db", k), det->regions[k].quad_px});
      }
    }
    for (const auto& [name, q] : quads) {
      const double iou = QuadIoU(q, t.line_quads[0]);
      // A DB box on the number: counted in the summary.
      const bool number_box = name != "true" && iou > 0.5;
      std::string pipe_read;
      float pipe_conf = 0;
      if (auto rr = (*pipeline)->RecognizeRegions(f->bgr, {q}, ro); rr.ok()) {
        pipe_read = rr->lines[0].text;
        pipe_conf = rr->lines[0].confidence;
      }
      std::fprintf(fp, "{\"seed\":%lu,\"frame\":%d,\"diff\":\"%s\",\"truth\":\"%s\",\"box\":\"%s\",\"iou\":%.3f,\"pipe\":\"%s\",\"pipe_conf\":%.4f,\"v\":{",
                   static_cast<unsigned long>(seed), i, eval::DifficultyName(f->spec.difficulty),
                   t.lines[0].c_str(), name.c_str(), iou, pipe_read.c_str(), pipe_conf);
      bool first = true;
      std::string best_read, tess_read;  // most confident over the variants / Tesseract's
      float best_conf = -1.0f, tess_conf = -1.0f;
      bool any_right = false;
      std::string tess_json;
      const auto emit = [&](const std::string& vname, const cv::Mat& c) {
        auto p = (*rec)->ClassProbabilities(c);
        if (!p.ok()) return;
        std::fprintf(fp, "%s\"%s\":%s", first ? "" : ",", vname.c_str(),
                     Reduced(*p, (*rec)->charset()).c_str());
        first = false;
        auto d = CtcGreedyDecodeWords(*p, (*rec)->charset(), (*rec)->options().decode, true);
        if (!d.ok() || !number_box) return;
        const bool right = d->text.text == t.lines[0];
        tally.variant_right[vname] += right;
        any_right |= right;
        if (!d->text.text.empty() && d->text.confidence > best_conf) {
          best_conf = d->text.confidence;
          best_read = d->text.text;
        }
      };
      for (float margin : {0.15f, 0.05f, 0.25f, 0.35f}) {
        if (!variants) break;
        RectifyOptions r = po.rectify;
        r.margin_ratio = margin;
        auto crop = RectifyQuad(f->bgr, q, r);
        if (!crop.ok()) continue;
        const std::string m = absl::StrCat("m", static_cast<int>(std::lround(margin * 100)));
        emit(m, *crop);
        if (margin != 0.15f && margin != 0.05f) continue;
        emit(m + "_st", StretchContrast(*crop));
        emit(m + "_sh", Sharpen(*crop, 1.0, 1.0));
        // The crop shifted right on the canvas by dx canvas px (the phase of
        // the CTC step grid: one step is 8 canvas px), and stretched
        // horizontally (more steps per character).
        for (int dx : {2, 4, 6}) {
          const int pad = std::max(1, static_cast<int>(std::lround(dx * crop->rows / 48.0)));
          cv::Mat shifted;
          cv::copyMakeBorder(*crop, shifted, 0, 0, pad, 0, cv::BORDER_REPLICATE);
          emit(absl::StrCat(m, "_dx", dx), shifted);
        }
        for (double sx : {1.25, 1.5}) {
          cv::Mat wide;
          cv::resize(*crop, wide, cv::Size(), sx, 1.0, cv::INTER_LINEAR);
          emit(absl::StrCat(m, "_sx", static_cast<int>(sx * 100)), wide);
        }
        if (margin == 0.15f) {
          RectifyOptions r48 = r;
          r48.output_height_px = 48;
          if (auto c48 = RectifyQuad(f->bgr, q, r48); c48.ok()) emit(m + "_h48", *c48);
        }
        // Tesseract as the service configures it (nine binarizations, the
        // most confident kept), digits-only.
        RecognizeOptions dro;
        dro.digits_only = true;
        auto tr = tess->Recognize(*crop, dro);
        const std::string tt = tr.ok() ? tr->text : "";
        const float tc = tr.ok() ? tr->confidence : 0.0f;
        absl::StrAppend(&tess_json, tess_json.empty() ? "" : ",", "\"", m, "\":[\"", tt, "\",", tc,
                        "]");
        if (!tt.empty() && tc > tess_conf) {
          tess_conf = tc;
          tess_read = tt;
        }
      }
      std::fprintf(fp, "},\"tess\":{%s}}\n", tess_json.c_str());
      std::fflush(fp);
      if (number_box) {
        ++tally.boxes;
        tally.pipeline_right += pipe_read == t.lines[0];
        tally.max_confidence_right += best_read == t.lines[0];
        tally.any_variant_right += any_right;
        tally.tesseract_right += tess_read == t.lines[0];
        if (pipe_conf < 0.9f) {
          ++tally.uncertain;
          tally.uncertain_pipeline_right += pipe_read == t.lines[0];
          tally.uncertain_tesseract_right += tess_read == t.lines[0];
        }
      }
    }
  }
  // Summary over the DB boxes on the number (IoU > 0.5 with the true line).
  std::printf("seed %lu: %d DB boxes on the number\n", static_cast<unsigned long>(seed),
              tally.boxes);
  std::printf("  pipeline (PP-OCRv4 digits-only, re-reads) exact: %d\n", tally.pipeline_right);
  std::printf("  most confident of the %zu crop variants exact: %d; some variant exact: %d\n",
              tally.variant_right.size(), tally.max_confidence_right, tally.any_variant_right);
  std::printf("  Tesseract digits-only (more confident of m15/m5) exact: %d\n",
              tally.tesseract_right);
  std::printf("  pipeline confidence < 0.9: %d boxes, pipeline exact %d, Tesseract exact %d\n",
              tally.uncertain, tally.uncertain_pipeline_right, tally.uncertain_tesseract_right);
  for (const auto& [v, n] : tally.variant_right) std::printf("    variant %s exact: %d\n", v.c_str(), n);
  std::fclose(fp);
  return 0;
}

int Main(int argc, char** argv) {
  uint64_t seed = 1;
  std::vector<int> frames;
  std::string out = "/tmp/ocr_rec_probe";
  bool steps = false;
  bool tesseract = false;  // also Tesseract digits-only per binarization
  bool true_box = true;    // --dump: also the true number line
  bool variants = true;    // --dump: the crop variants and Tesseract (else the pipeline only)
  std::string dump;  // JSON lines of reduced step distributions per variant
  bool all_hotel = false;
  std::string difficulty;  // --all_hotel: only frames of this difficulty
  for (int i = 1; i + 1 < argc || (i < argc && std::string(argv[i]) == "--steps"); ++i) {
    const std::string a = argv[i];
    if (a == "--steps") {
      steps = true;
    } else if (a == "--variants") {
      variants = std::string(argv[++i]) == "1";
    } else if (a == "--true_box") {
      true_box = std::string(argv[++i]) == "1";
    } else if (a == "--tesseract") {
      tesseract = std::string(argv[++i]) == "1";
    } else if (a == "--difficulty") {
      difficulty = argv[++i];
    } else if (a == "--dump") {
      dump = argv[++i];
    } else if (a == "--all_hotel") {
      all_hotel = std::string(argv[++i]) == "1";
    } else if (a == "--seed") {
      if (!absl::SimpleAtoi(argv[++i], &seed)) return 2;
    } else if (a == "--frames") {
      for (absl::string_view s : absl::StrSplit(argv[++i], ',')) {
        int f = 0;
        if (!absl::SimpleAtoi(s, &f)) return 2;
        frames.push_back(f);
      }
    } else if (a == "--out") {
      out = argv[++i];
    } else {
      std::cerr << "unknown flag " << a << "\n";
      return 2;
    }
  }
  if (all_hotel && !dump.empty()) return DumpAll(seed, frames, dump, difficulty, true_box, variants);
  if (frames.empty()) {
    std::cerr << "usage: ocr_rec_probe --seed S --frames A,B,... [--out DIR] [--steps]\n";
    return 2;
  }
  cv::setNumThreads(1);
  eval::DoorFrameOptions fo;
  fo.seed = seed;
  fo.max_frames = *std::max_element(frames.begin(), frames.end()) + 1;
  auto gen = eval::DoorFrameGenerator::Create(fo);
  if (!gen.ok()) {
    std::cerr << gen.status() << "\n";
    return 1;
  }
  EngineSetOptions eo;
  eo.model_dir = ResolveModelDir();
  eo.detectors = {"db"};
  eo.recognizers = {"ppocr"};
  eo.detector_registry.db.input_width_px = 480;
  eo.detector_registry.db.input_height_px = 352;
  auto engines = CreateEngines(eo);
  if (!engines.ok()) {
    std::cerr << engines.status() << "\n";
    return 1;
  }
  PipelineOptions po;
  po.default_recognizer = "ppocr";
  auto pipeline = OcrPipeline::Create(std::move(*engines), po);
  if (!pipeline.ok()) {
    std::cerr << pipeline.status() << "\n";
    return 1;
  }
  auto rec = PpocrRecognizer::Create(eo.model_dir);
  if (!rec.ok()) return 1;
  // One Tesseract per binarization (reads every candidate, for comparison).
  std::vector<std::unique_ptr<TesseractRecognizer>> tess;
  if (tesseract) {
    for (Binarization b : AllBinarizations()) {
      TesseractRecognizerOptions to;
      to.binarizations = {b};
      to.min_confidence = 0.0f;
      to.digits_min_word_confidence = 0.0f;
      auto t = TesseractRecognizer::Create(to);
      if (!t.ok()) return 1;
      tess.push_back(std::move(*t));
    }
  }
  std::system(absl::StrCat("mkdir -p ", out).c_str());
  ReadOptions ro;
  ro.recognizer = "ppocr";
  ro.digits_only = true;
  for (int i : frames) {
    auto f = (*gen)->Render(i);
    if (!f.ok()) {
      std::cerr << f.status() << "\n";
      continue;
    }
    const eval::TextTruth& t = f->Target();
    std::printf("seed %lu frame %d: %s %s %s standoff %.2f m angle %.1f deg truth \"%s\"\n",
                static_cast<unsigned long>(seed), i, f->spec.world.c_str(), f->spec.door_id.c_str(),
                eval::DifficultyName(f->spec.difficulty), f->spec.standoff_m,
                f->spec.view_angle_deg, t.lines.empty() ? "" : t.lines[0].c_str());
    cv::imwrite(absl::StrCat(out, "/s", seed, "_f", i, "_frame.png"), f->bgr);
    const double cpu0 = ThreadCpuMs();
    auto det = (*pipeline)->Detect(f->bgr, ro);
    const double det_cpu = ThreadCpuMs() - cpu0;
    std::vector<Quad> quads;
    if (det.ok()) {
      for (const TextRegion& r : det->regions) quads.push_back(r.quad_px);
    }
    const double cpu1 = ThreadCpuMs();
    std::vector<Line> lines;
    if (!quads.empty()) {
      auto rr = (*pipeline)->RecognizeRegions(f->bgr, quads, ro);
      if (rr.ok()) lines = rr->lines;
    }
    const double rec_cpu = ThreadCpuMs() - cpu1;
    std::printf("  cpu: detect %.1f ms recognize %.1f ms, %zu boxes\n", det_cpu, rec_cpu,
                quads.size());
    std::vector<std::pair<std::string, Quad>> all;
    for (size_t k = 0; k < quads.size(); ++k) all.push_back({absl::StrCat("db", k), quads[k]});
    if (!t.line_quads.empty()) all.push_back({"true", t.line_quads[0]});
    for (size_t k = 0; k < all.size(); ++k) {
      const auto& [name, q] = all[k];
      const double iou = t.line_quads.empty() ? 0.0 : QuadIoU(q, t.line_quads[0]);
      std::string pipe_read;
      float pipe_conf = 0;
      if (k < lines.size()) {
        pipe_read = lines[k].text;
        pipe_conf = lines[k].confidence;
      } else {
        auto rr = (*pipeline)->RecognizeRegions(f->bgr, {q}, ro);
        if (rr.ok()) {
          pipe_read = rr->lines[0].text;
          pipe_conf = rr->lines[0].confidence;
        }
      }
      std::printf("  %s iou %.2f quad (%.0f,%.0f)-(%.0f,%.0f): pipeline \"%s\" %.3f\n",
                  name.c_str(), iou, q[0].x, q[0].y, q[2].x, q[2].y, pipe_read.c_str(), pipe_conf);
      for (float margin : {0.15f, 0.05f, 0.35f}) {
        RectifyOptions r = po.rectify;
        r.margin_ratio = margin;
        auto crop = RectifyQuad(f->bgr, q, r);
        if (!crop.ok()) continue;
        if (margin == 0.15f) {
          cv::imwrite(absl::StrCat(out, "/s", seed, "_f", i, "_", name, ".png"), *crop);
          cv::Mat big;  // for looking at: 8x, nearest neighbour
          cv::resize(*crop, big, cv::Size(), 8, 8, cv::INTER_NEAREST);
          cv::imwrite(absl::StrCat(out, "/s", seed, "_f", i, "_", name, "_x8.png"), big);
        }
        for (bool stretch : {false, true}) {
          const cv::Mat c = stretch ? StretchContrast(*crop) : *crop;
          PpocrRecognizer::CanvasLayout layout;
          auto p = (*rec)->ClassProbabilities(c, &layout);
          if (!p.ok()) continue;
          auto d = CtcGreedyDecodeWords(*p, (*rec)->charset(), (*rec)->options().decode, true);
          auto g = CtcGreedyDecodeWords(*p, (*rec)->charset(), (*rec)->options().decode, false);
          std::printf("    margin %.2f%s %dx%d canvas %d: digits \"%s\" %.3f general \"%s\" %.3f\n",
                      margin, stretch ? " stretched" : "", c.cols, c.rows, layout.canvas_width_px,
                      d.ok() ? d->text.text.c_str() : "?", d.ok() ? d->text.confidence : 0.0f,
                      g.ok() ? g->text.text.c_str() : "?", g.ok() ? g->text.confidence : 0.0f);
          if (steps && margin == 0.15f && !stretch) PrintSteps(*p, (*rec)->charset());
          if (!tess.empty() && !stretch) {
            std::printf("      tesseract:");
            for (const auto& t : tess) {
              RecognizeOptions dro;
              dro.digits_only = true;
              auto tr = t->Recognize(c, dro);
              std::printf(" %s=\"%s\"%.2f", std::string(BinarizationName(t->options().binarizations[0])).c_str(),
                          tr.ok() ? tr->text.c_str() : "?", tr.ok() ? tr->confidence : 0.0f);
            }
            std::printf("\n");
          }
        }
      }
    }
  }
  return 0;
}

}  // namespace
}  // namespace signmap::ocr

int main(int argc, char** argv) { return signmap::ocr::Main(argc, argv); }
