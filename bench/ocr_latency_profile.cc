// ocr_latency_profile: where the per-frame CPU time of the ocr-service's
// default read (DB 480x352 + second look + ink fallback, digits-only PP-OCRv4
// with re-reads) goes, on the door-area frames `signmap eval ocr` renders
// for a seed (same DoorFrameOptions: 58 plated doors x 6 views = 348
// frames, hotel5 and office).
//
// For every frame and every configuration it runs DbDetector::
// DetectWithStats (first pass, second-look windows, ink fallback: counts and
// CPU ms) and OcrPipeline::RecognizeRegions on the DB boxes, counting the
// recognizer calls and their network widths. Two configurations (--a, --b)
// run interleaved frame by frame in one process, so that both see the same
// machine load (the machine is shared); the summary gives each one's
// medians, the paired per-frame differences, the exact room numbers on
// hotel5 (most confident line, as `signmap eval ocr`) and boxes per frame.
//
//   OMP_THREAD_LIMIT=1 ocr_latency_profile --seed 3 [--frames 348]
//       [--a "key=value,..."] [--b "key=value,..."] [--csv FILE] [--world hotel5]
//   keys: see ApplyKey() (option names of DbSecondLookOptions and
//   PipelineOptions).
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "libs/common/thread_cpu_time.h"
#include "libs/eval/door_frames.h"
#include "libs/ocr/db_detector.h"
#include "libs/ocr/model_paths.h"
#include "libs/ocr/ocr_pipeline.h"
#include "libs/ocr/ppocr_recognizer.h"

namespace signmap::ocr {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

// Forwards to a PpocrRecognizer and counts the calls (per network width).
class CountingRecognizer final : public TextRecognizer {
 public:
  explicit CountingRecognizer(std::unique_ptr<PpocrRecognizer> inner) : inner_(std::move(inner)) {}
  absl::StatusOr<RecognizedText> Recognize(const cv::Mat& crop,
                                           const RecognizeOptions& options) const override {
    ++calls_;
    const int resized = static_cast<int>(
        std::ceil(PpocrRecognizer::kInputHeightPx * static_cast<double>(crop.cols) / crop.rows));
    int net = inner_->options().model_widths_px.back();
    std::vector<int> widths = inner_->options().model_widths_px;
    std::sort(widths.begin(), widths.end());
    for (int w : widths) {
      if (w >= resized) {
        net = w;
        break;
      }
    }
    ++calls_by_width_[net];
    const double c0 = ThreadCpuMs();
    absl::StatusOr<RecognizedText> r = inner_->Recognize(crop, options);
    if (r.ok()) trace_.push_back({r->text, r->confidence, net, ThreadCpuMs() - c0});
    return r;
  }
  struct Call {
    std::string text;
    float confidence = 0;
    int net_width = 0;
    double cpu_ms = 0;
  };
  const std::vector<Call>& trace() const { return trace_; }
  std::string_view name() const override { return inner_->name(); }
  void Reset() const {
    trace_.clear();
    calls_ = 0;
    calls_by_width_.clear();
  }
  int calls() const { return calls_; }
  const std::map<int, int>& calls_by_width() const { return calls_by_width_; }

 private:
  std::unique_ptr<PpocrRecognizer> inner_;
  mutable int calls_ = 0;
  mutable std::map<int, int> calls_by_width_;
  mutable std::vector<Call> trace_;
};

struct Config {
  std::string label;
  DbDetectorOptions db;
  PipelineOptions pipeline;
  PpocrRecognizerOptions ppocr;
};

std::vector<float> ParseFloats(const std::string& v) {
  std::vector<float> out;
  for (absl::string_view p : absl::StrSplit(v, '/', absl::SkipEmpty())) {
    float f = 0;
    if (absl::SimpleAtof(p, &f)) out.push_back(f);
  }
  return out;
}

// key=value; lists separated by '/' ("1.25/1.5"); empty list: "none".
absl::Status ApplyKey(const std::string& key, const std::string& value, Config* c) {
  DbSecondLookOptions& look = c->db.second_look;
  PipelineOptions& po = c->pipeline;
  double d = 0;
  const bool num = absl::SimpleAtod(value, &d);
  const std::vector<float> list = value == "none" ? std::vector<float>{} : ParseFloats(value);
  if (key == "second_look") {
    look.enabled = d != 0;
  } else if (key == "max_windows") {
    look.max_windows = static_cast<int>(d);
  } else if (key == "ink_fallback_beside_boxes") {
    look.ink_fallback_beside_boxes = d != 0;
  } else if (key == "ink_fallback_max_plate_height_px") {
    look.ink_fallback_max_plate_height_px = static_cast<float>(d);
  } else if (key == "second_input") {
    const std::vector<float> wh = ParseFloats(value);
    if (wh.size() != 2) return absl::InvalidArgumentError("second_input=W/H");
    look.input_width_px = static_cast<int>(wh[0]);
    look.input_height_px = static_cast<int>(wh[1]);
  } else if (key == "db_input") {
    const std::vector<float> wh = ParseFloats(value);
    if (wh.size() != 2) return absl::InvalidArgumentError("db_input=W/H");
    c->db.input_width_px = static_cast<int>(wh[0]);
    c->db.input_height_px = static_cast<int>(wh[1]);
  } else if (key == "weak_cues") {
    look.weak_cues = d != 0;
  } else if (key == "reread_below_confidence") {
    po.reread_below_confidence = static_cast<float>(d);
  } else if (key == "reread_margin_ratios") {
    po.reread_margin_ratios = list;
  } else if (key == "reread_contrast_stretch") {
    po.reread_contrast_stretch = d != 0;
  } else if (key == "reread_horizontal_stretches") {
    po.reread_horizontal_stretches = list;
  } else if (key == "reread_only_without_confident_line") {
    po.reread_only_without_confident_line = d != 0;
  } else if (key == "reread_agreeing_reads") {
    po.reread_agreeing_reads = static_cast<int>(d);
  } else if (key == "ppocr_widths") {
    c->ppocr.model_widths_px.clear();
    for (float w : list) c->ppocr.model_widths_px.push_back(static_cast<int>(w));
  } else {
    return absl::InvalidArgumentError(absl::StrCat("unknown key ", key));
  }
  if (!num && key != "reread_margin_ratios" && key != "reread_horizontal_stretches" &&
      key != "second_input" && key != "db_input" && key != "ppocr_widths") {
    return absl::InvalidArgumentError(absl::StrCat(key, ": not a number: ", value));
  }
  return absl::OkStatus();
}

absl::Status ParseConfig(const std::string& label, const std::string& spec, Config* c) {
  c->label = label;
  c->pipeline.default_recognizer = "ppocr";
  for (absl::string_view kv : absl::StrSplit(spec, ',', absl::SkipEmpty())) {
    std::vector<std::string> p = absl::StrSplit(kv, absl::MaxSplits('=', 1));
    if (p.size() != 2) return absl::InvalidArgumentError(absl::StrCat("bad key=value: ", kv));
    if (absl::Status s = ApplyKey(p[0], p[1], c); !s.ok()) return s;
  }
  return absl::OkStatus();
}

struct Engine {
  Config config;
  const DbDetector* db = nullptr;
  const CountingRecognizer* rec = nullptr;
  std::unique_ptr<OcrPipeline> pipeline;
  // Per frame.
  std::vector<double> det_ms, rec_ms, frame_ms, first_net_ms, post_ms, cues_ms, look_ms, ink_ms;
  std::vector<double> windows, rec_calls, boxes;
  std::map<int, int> calls_by_width;
  std::map<std::string, int> window_sizes;
  int hotel = 0, hotel_ok = 0;
  int other_lines = 0, other_lines_ok = 0;  // lines of non-room-number targets read exactly
  std::vector<std::string> reads;  // per frame, for the paired comparison
};

absl::Status MakeEngine(const Config& config, Engine* e) {
  e->config = config;
  absl::StatusOr<std::unique_ptr<DbDetector>> db =
      DbDetector::Create(JoinModelPath(ResolveModelDir(), kPpocrDetModelFile), config.db);
  if (!db.ok()) return db.status();
  absl::StatusOr<std::unique_ptr<PpocrRecognizer>> ppocr =
      PpocrRecognizer::Create(ResolveModelDir(), config.ppocr);
  if (!ppocr.ok()) return ppocr.status();
  auto rec = std::make_unique<CountingRecognizer>(std::move(*ppocr));
  e->db = db->get();
  e->rec = rec.get();
  OcrEngines engines;
  engines.detectors["db"] = std::move(*db);
  engines.recognizers["ppocr"] = std::move(rec);
  absl::StatusOr<std::unique_ptr<OcrPipeline>> p = OcrPipeline::Create(std::move(engines),
                                                                      config.pipeline);
  if (!p.ok()) return p.status();
  e->pipeline = std::move(*p);
  return absl::OkStatus();
}

// Room-number read of a frame: the most confident non-empty line (eval's PickRoomNumber).
std::string PickRoom(const std::vector<Line>& lines) {
  int best = -1;
  for (size_t k = 0; k < lines.size(); ++k) {
    if (lines[k].text.empty()) continue;
    if (best < 0 || lines[k].confidence > lines[best].confidence) best = static_cast<int>(k);
  }
  if (best < 0) return "";
  std::string s;
  for (char ch : lines[best].text) {
    if (ch != ' ') s += ch;
  }
  return s;
}

absl::Status RunFrame(const eval::DoorFrame& f, int i, Engine* e, FILE* csv) {
  const eval::TextTruth& target = f.Target();
  const bool room = target.lines.size() == 1 &&
                    std::all_of(target.lines[0].begin(), target.lines[0].end(),
                                [](char ch) { return ch >= '0' && ch <= '9'; });
  DbDetectStats st;
  const double c0 = ThreadCpuMs();
  absl::StatusOr<std::vector<TextRegion>> regions = e->db->DetectWithStats(f.bgr, &st);
  if (!regions.ok()) return regions.status();
  const double c1 = ThreadCpuMs();
  e->rec->Reset();
  std::vector<Line> lines;
  if (!regions->empty()) {
    std::vector<Quad> quads;
    for (const TextRegion& r : *regions) quads.push_back(r.quad_px);
    ReadOptions ro;
    ro.digits_only = room;
    absl::StatusOr<RecognizeResult> rr = e->pipeline->RecognizeRegions(f.bgr, quads, ro);
    if (!rr.ok()) return rr.status();
    lines = std::move(rr->lines);
  }
  const double c2 = ThreadCpuMs();
  e->det_ms.push_back(c1 - c0);
  e->rec_ms.push_back(c2 - c1);
  e->frame_ms.push_back(c2 - c0);
  e->first_net_ms.push_back(st.first_pass_net_ms);
  e->post_ms.push_back(st.first_pass_post_ms);
  e->cues_ms.push_back(st.cues_ms);
  e->look_ms.push_back(st.second_look_ms);
  e->ink_ms.push_back(st.ink_fallback_ms);
  e->windows.push_back(st.second_look_inferences);
  e->rec_calls.push_back(e->rec->calls());
  e->boxes.push_back(static_cast<double>(regions->size()));
  for (const auto& [w, n] : e->rec->calls_by_width()) e->calls_by_width[w] += n;
  for (const cv::Size& s : st.window_sizes_px) ++e->window_sizes[absl::StrCat(s.width, "x", s.height)];
  std::string read = room ? PickRoom(lines) : "";
  const bool hotel = f.spec.world == "hotel5" && room;
  const bool ok = hotel && read == target.lines[0];
  if (hotel) {
    ++e->hotel;
    e->hotel_ok += ok;
  }
  e->reads.push_back(hotel ? read : "-");
  if (!room) {
    for (const std::string& truth : target.lines) {
      ++e->other_lines;
      e->other_lines_ok += std::any_of(lines.begin(), lines.end(), [&](const Line& l) {
        return l.text == truth;
      });
    }
  }
  if (csv != nullptr) {
    std::fprintf(csv,
                 "%s\t%d\t%s\t%s\t%.1f\t%.1f\t%.1f\t%.1f\t%.1f\t%.1f\t%.1f\t%d\t%d\t%d\t%d\t%d\t%zu"
                 "\t%d\t%s\t%s\t%d\n",
                 e->config.label.c_str(), i, f.spec.world.c_str(),
                 eval::DifficultyName(f.spec.difficulty), c2 - c0, c1 - c0, st.first_pass_net_ms,
                 st.cues_ms, st.second_look_ms, st.ink_fallback_ms, c2 - c1, st.plate_cues,
                 st.small_box_cues, st.weak_cues, st.second_look_inferences,
                 st.ink_fallback_lines, regions->size(), e->rec->calls(),
                 hotel ? target.lines[0].c_str() : "-", hotel ? read.c_str() : "-", ok ? 1 : 0);
  }
  return absl::OkStatus();
}

// --trace: every recognizer call of every DB box of a hotel5 room-number
// frame, with re-reads forced on every line (reread_below_confidence = 1),
// one line per call: frame, truth, box, call, text, confidence, network
// width, CPU ms, the DB box's score. For simulating re-read policies offline.
absl::Status TraceFrame(const eval::DoorFrame& f, int i, Engine* e, FILE* out) {
  const eval::TextTruth& target = f.Target();
  if (f.spec.world != "hotel5" || target.lines.size() != 1) return absl::OkStatus();
  absl::StatusOr<std::vector<TextRegion>> regions = e->db->Detect(f.bgr);
  if (!regions.ok()) return regions.status();
  if (regions->empty()) std::fprintf(out, "%d\t%s\t-1\t0\t\t0\t0\t0\t0\n", i, target.lines[0].c_str());
  for (size_t k = 0; k < regions->size(); ++k) {
    e->rec->Reset();
    ReadOptions ro;
    ro.digits_only = true;
    absl::StatusOr<RecognizeResult> rr =
        e->pipeline->RecognizeRegions(f.bgr, {(*regions)[k].quad_px}, ro);
    if (!rr.ok()) return rr.status();
    const auto& calls = e->rec->trace();
    for (size_t c = 0; c < calls.size(); ++c) {
      std::fprintf(out, "%d\t%s\t%zu\t%zu\t%s\t%.4f\t%d\t%.2f\t%.3f\n", i,
                   target.lines[0].c_str(), k, c, calls[c].text.c_str(), calls[c].confidence,
                   calls[c].net_width, calls[c].cpu_ms, (*regions)[k].score);
    }
  }
  return absl::OkStatus();
}

void Summary(const Engine& e) {
  std::printf("[%s] frames %zu  median CPU ms: frame %.1f  DB %.1f (first net %.1f, post %.1f, "
              "cues %.1f, second look %.1f, ink %.1f)  recognition %.1f\n",
              e.config.label.c_str(), e.frame_ms.size(), Median(e.frame_ms), Median(e.det_ms),
              Median(e.first_net_ms), Median(e.post_ms), Median(e.cues_ms), Median(e.look_ms),
              Median(e.ink_ms), Median(e.rec_ms));
  std::printf("[%s] mean CPU ms: frame %.1f  DB %.1f (first net %.1f, second look %.1f, ink %.1f)"
              "  recognition %.1f\n",
              e.config.label.c_str(), Mean(e.frame_ms), Mean(e.det_ms), Mean(e.first_net_ms),
              Mean(e.look_ms), Mean(e.ink_ms), Mean(e.rec_ms));
  std::printf("[%s] per frame: second-look inferences %.2f, recognizer calls %.2f, boxes %.3f; "
              "hotel5 room numbers exact %d/%d = %.1f %%\n",
              e.config.label.c_str(), Mean(e.windows), Mean(e.rec_calls), Mean(e.boxes),
              e.hotel_ok, e.hotel, e.hotel ? 100.0 * e.hotel_ok / e.hotel : 0.0);
  std::printf("[%s] lines of the other targets (office plates) read exactly: %d/%d = %.1f %%\n",
              e.config.label.c_str(), e.other_lines_ok, e.other_lines,
              e.other_lines ? 100.0 * e.other_lines_ok / e.other_lines : 0.0);
  std::printf("[%s] recognizer calls by network width:", e.config.label.c_str());
  for (const auto& [w, n] : e.calls_by_width) std::printf(" w%d: %d", w, n);
  int windows_hist[8] = {};
  for (double w : e.windows) ++windows_hist[std::min(7, static_cast<int>(w))];
  std::printf("\n[%s] frames with 0/1/2/3+ second-look inferences: %d/%d/%d/%d\n",
              e.config.label.c_str(), windows_hist[0], windows_hist[1], windows_hist[2],
              windows_hist[3] + windows_hist[4] + windows_hist[5] + windows_hist[6] +
                  windows_hist[7]);
}

int Main(int argc, char** argv) {
  int64_t seed = 3;
  int frames = 348;
  std::vector<std::string> specs(1);
  std::string csv_path, world, trace_path;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--seed") {
      seed = std::atoll(v.c_str());
    } else if (k == "--frames") {
      frames = std::atoi(v.c_str());
    } else if (k == "--a") {
      specs[0] = v;
    } else if (k == "--b" || k == "--c" || k == "--d") {
      specs.push_back(v);
    } else if (k == "--csv") {
      csv_path = v;
    } else if (k == "--trace") {
      trace_path = v;
    } else if (k == "--world") {
      world = v;
    } else {
      std::fprintf(stderr, "unknown flag %s\n", k.c_str());
      return 2;
    }
  }
  cv::setNumThreads(1);
  std::vector<Engine> engines(specs.size());
  for (size_t k = 0; k < engines.size(); ++k) {
    Config c;
    const std::string label(1, static_cast<char>('A' + k));
    if (absl::Status s = ParseConfig(label, specs[k], &c); !s.ok()) {
      std::fprintf(stderr, "config %s: %s\n", label.c_str(), std::string(s.message()).c_str());
      return 2;
    }
    if (absl::Status s = MakeEngine(c, &engines[k]); !s.ok()) {
      std::fprintf(stderr, "engines: %s\n", std::string(s.message()).c_str());
      return 1;
    }
  }
  eval::DoorFrameOptions fo;
  fo.seed = static_cast<uint64_t>(seed);
  fo.views_per_door = std::max(1, (frames + 57) / 58);  // as `signmap eval ocr` (58 plated doors)
  fo.max_frames = frames;
  absl::StatusOr<std::unique_ptr<eval::DoorFrameGenerator>> gen = eval::DoorFrameGenerator::Create(fo);
  if (!gen.ok()) {
    std::fprintf(stderr, "frames: %s\n", std::string(gen.status().message()).c_str());
    return 1;
  }
  FILE* csv = csv_path.empty() ? nullptr : std::fopen(csv_path.c_str(), "w");
  if (csv != nullptr) {
    std::fprintf(csv, "config\tframe\tworld\tdifficulty\tframe_ms\tdet_ms\tfirst_net_ms\tcues_ms\t"
                      "second_look_ms\tink_ms\trec_ms\tplate_cues\tsmall_cues\tweak_cues\t"
                      "second_inferences\tink_lines\tboxes\trec_calls\ttruth\tread\tok\n");
  }
  if (!trace_path.empty()) {
    FILE* out = std::fopen(trace_path.c_str(), "w");
    if (out == nullptr) return 1;
    for (int i = 0; i < (*gen)->size(); ++i) {
      if ((*gen)->spec(i).world != "hotel5") continue;
      absl::StatusOr<eval::DoorFrame> f = (*gen)->Render(i);
      if (!f.ok()) return 1;
      if (absl::Status s = TraceFrame(*f, i, &engines[0], out); !s.ok()) {
        std::fprintf(stderr, "frame %d: %s\n", i, std::string(s.message()).c_str());
        return 1;
      }
    }
    std::fclose(out);
    return 0;
  }
  double load[3] = {0, 0, 0};
  for (int i = 0; i < (*gen)->size(); ++i) {
    if (!world.empty() && (*gen)->spec(i).world != world) continue;
    absl::StatusOr<eval::DoorFrame> f = (*gen)->Render(i);
    if (!f.ok()) {
      std::fprintf(stderr, "frame %d: %s\n", i, std::string(f.status().message()).c_str());
      return 1;
    }
    // Alternate which configuration goes first (cache warmth, load drift).
    for (size_t k = 0; k < engines.size(); ++k) {
      Engine& e = engines[(k + i) % engines.size()];
      if (absl::Status s = RunFrame(*f, i, &e, csv); !s.ok()) {
        std::fprintf(stderr, "frame %d [%s]: %s\n", i, e.config.label.c_str(),
                     std::string(s.message()).c_str());
        return 1;
      }
    }
  }
  if (csv != nullptr) std::fclose(csv);
  getloadavg(load, 3);
  std::printf("seed %lld, load average at the end %.2f %.2f %.2f\n",
              static_cast<long long>(seed), load[0], load[1], load[2]);
  for (const Engine& e : engines) Summary(e);
  for (size_t k = 1; k < engines.size(); ++k) {
    std::vector<double> d_frame, d_det, d_rec;
    int changed = 0, a_only = 0, b_only = 0;
    const Engine &a = engines[0], &b = engines[k];
    for (size_t i = 0; i < a.frame_ms.size(); ++i) {
      d_frame.push_back(b.frame_ms[i] - a.frame_ms[i]);
      d_det.push_back(b.det_ms[i] - a.det_ms[i]);
      d_rec.push_back(b.rec_ms[i] - a.rec_ms[i]);
      if (a.reads[i] != b.reads[i]) ++changed;
    }
    (void)a_only;
    (void)b_only;
    std::printf("paired %s - A per frame: median frame %+.1f ms, DB %+.1f, recognition %+.1f; "
                "mean frame %+.1f; hotel5 reads that differ: %d\n",
                b.config.label.c_str(), Median(d_frame), Median(d_det), Median(d_rec),
                Mean(d_frame), changed);
  }
  return 0;
}

}  // namespace
}  // namespace signmap::ocr

int main(int argc, char** argv) { return signmap::ocr::Main(argc, argv); }
