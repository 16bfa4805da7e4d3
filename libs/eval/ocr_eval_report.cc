// report.md of `signmap eval ocr`: the papers' tables from the tallies of
// the frame and real-data stages, and the summary's headline figures.
#include <cstdlib>
#include <opencv2/core/utility.hpp>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "libs/eval/ocr_eval_internal.h"

namespace signmap::eval::internal {
namespace {

double BlocksPerFrame(const std::pair<int, long long>& b) {
  return b.first > 0 ? double(b.second) / b.first : 0.0;
}

void AppendData(const ReportContext& c, const SimTallies& t, const OcrEvalSummary& summary, std::string* md) {
  absl::StrAppend(md, "## Data\n\n", summary.frames,
                  " simulator door-area frames (640x480, fx = fy = 525; paper 000: 150 images from "
                  "30 door areas, five per door from different perspectives). Each plated door is seen "
                  "from up to ", c.gen->options().views_per_door,
                  " viewpoints: standoff 0.8–1.6 m, view angle ±35° from the plate normal "
                  "(lateral and longitudinal offset), pan jitter ±10°, tilt jitter ±3°, robot heading "
                  "either way along the wall; every target plate is ≥ 90 % visible and inside the "
                  "image. Ground truth: the renderer's plate corners and the true lines; per-line quads "
                  "come from the plate layout (the plate texture drawn as the renderer draws it, ink "
                  "rows per line, padded by 12 % of the line height, mapped through the plate "
                  "homography).\n\n");
  Table table{{"world", "easy", "medium", "hard", "total"}, {}};
  for (const std::string w : {"hotel5", "office"}) {
    int total = 0;
    std::vector<std::string> row = {w};
    for (const std::string d : {"easy", "medium", "hard"}) {
      const auto it = t.frames_per_cell.find(absl::StrCat(w, "/", d));
      const int n = it == t.frames_per_cell.end() ? 0 : it->second;
      total += n;
      row.push_back(absl::StrCat(n));
    }
    row.push_back(absl::StrCat(total));
    table.rows.push_back(row);
  }
  absl::StrAppend(md, table.Render(), "\n");
}

void AppendTable1(const ReportContext& c, SimTallies& t, OcrEvalSummary* summary, std::string* md) {
  absl::StrAppend(md,
                  "## Paper 000 Table 1 — average detected boxes per image\n\n"
                  "Boxes per frame on all door-area frames (hotel5 = the paper's hotel corridor). "
                  "Precision / recall / F1 at IoU ≥ 0.5, one-to-one greedy matching, against the true "
                  "text lines of every plate and sign that is ≥ 50 % visible, inside the image and "
                  "has lines ≥ 6 px tall (the doorplate detector finds plates: against the true "
                  "plates). Detections mostly on a partly visible plate are ignored. Baseline: the "
                  "text lines of `tesseract frame.png - --psm 3` (TSV). `db` is the service's "
                  "configuration (DB input ", c.engines->db_config, ", services/ocr defaults)",
                  t.det_all.count(kDbLarge)
                      ? "; `db_640x480` the same network at 640x480 without the second look"
                      : "",
                  ". Lines = detector boxes; blocks = the boxes grouped into plates as "
                  "ReadSigns groups lines (vertical gap ≤ 1.2 line heights, horizontal overlap).\n\n");
  const std::map<std::string, std::string> paper = {{"morph", "7.4"}, {"mser", "9.2"},
                                                    {"mser_nms", "6.9"}, {"db", "1.1 (\"Ours\", cloud deep learning)"}};
  const std::map<std::string, std::string> label = {
      {"morph", "Morphological"}, {"mser", "MSER"}, {"mser_nms", "MSER + NMS"},
      {"patch_lr", "Patch LR (paper 001)"}, {"doorplate", "Doorplate filter (paper 003)"},
      {"db", absl::StrCat("PP-OCRv4 DB (deep), ", c.engines->db_config)},
      {kDbLarge, "PP-OCRv4 DB (deep), 640x480"}, {kCandidate, "Patch LR, retrained on sim frames"}};
  Table table{{"method", "paper 000", "signmap hotel5", "signmap office", "signmap all", "blocks hotel5",
               "blocks office", "precision", "recall", "F1", "P / R / F1 at IoU ≥ 0.3",
               "median ms/frame (wall)", "median CPU ms/frame"},
              {}};
  for (const NamedDetector& d : c.engines->detectors) {
    const std::string& name = d.name;
    const DetectionTally& a = t.det_all[name];
    auto pit = paper.find(name);
    auto lit = label.find(name);
    table.rows.push_back({lit != label.end() ? lit->second : name, pit != paper.end() ? pit->second : "—",
                          F2d(t.det_world[name]["hotel5"].BoxesPerFrame()),
                          F2d(t.det_world[name]["office"].BoxesPerFrame()), F2d(a.BoxesPerFrame()),
                          F2d(BlocksPerFrame(t.blocks_world[name]["hotel5"])),
                          F2d(BlocksPerFrame(t.blocks_world[name]["office"])), F3d(a.Precision()),
                          F3d(a.Recall()), F3d(a.F1()),
                          absl::StrCat(F2d(t.det_all30[name].Precision()), " / ", F2d(t.det_all30[name].Recall()),
                                       " / ", F2d(t.det_all30[name].F1())),
                          F1d(Median(a.ms)), F1d(Median(t.det_cpu[name]))});
    summary->boxes_per_frame[name] = a.BoxesPerFrame();
    summary->detection_f1[name] = a.F1();
    for (const std::string w : {"hotel5", "office"}) {
      summary->boxes_per_frame_world[name][w] = t.det_world[name][w].BoxesPerFrame();
      summary->blocks_per_frame_world[name][w] = BlocksPerFrame(t.blocks_world[name][w]);
    }
  }
  if (t.cli_det_all.frames > 0) {
    table.rows.push_back({"baseline: tesseract CLI --psm 3 lines", "—",
                          F2d(t.cli_det_world["hotel5"].BoxesPerFrame()),
                          F2d(t.cli_det_world["office"].BoxesPerFrame()), F2d(t.cli_det_all.BoxesPerFrame()),
                          "—", "—", F3d(t.cli_det_all.Precision()), F3d(t.cli_det_all.Recall()),
                          F3d(t.cli_det_all.F1()), "—", F1d(Median(t.cli_det_all.ms)) + " (batch mean)", "—"});
    summary->boxes_per_frame["tesseract_cli_psm3"] = t.cli_det_all.BoxesPerFrame();
  }
  absl::StrAppend(md, table.Render(), "\n");
  if (t.det_all.count("db")) {
    const double hotel = t.det_world["db"]["hotel5"].BoxesPerFrame();
    const double office = t.det_world["db"]["office"].BoxesPerFrame();
    const double office_blocks = BlocksPerFrame(t.blocks_world["db"]["office"]);
    absl::StrAppend(
        md, "What paper 000 counts: §4.2 collects 150 images at 30 doorway areas of a hotel corridor and "
            "counts \"the average detected text boxes per image\" of each detector; its plates carry a "
            "room number only, so a box there is one text line and one plate at once. The comparable "
            "signmap figure is therefore the hotel5 line count. Office plates carry two lines (number, "
            "name), so their line count is about twice the plate count by construction; for them the "
            "plate-level blocks are the comparable unit.\n\n"
            "Goal (issue 3): ≤ 1.5 detected boxes per frame with the deployed detector (db): hotel5 "
            "(paper 000's setting, lines = plates) ",
        hotel <= 1.5 ? "**met**" : "**not met**", " (", F2d(hotel), "); office lines ", F2d(office),
        office <= 1.5 ? " (≤ 1.5)" : " (> 1.5: two-line plates)", ", office plate-level blocks ", F2d(office_blocks),
        office_blocks <= 1.5 ? " (met)" : " (not met)", "; all frames, lines ", F2d(t.det_all["db"].BoxesPerFrame()),
        ".\n\n");
  }
  // Paper 001 Table I for reference (patch-level in the paper, box-level here).
  absl::StrAppend(md, "Paper 001 Table I reports patch-level precision / recall 0.73 / 0.80 (test) for its "
                      "classifier; the patch LR row above is box-level, a stricter measure.\n\n");
}

void AppendPatchLr(const ReportContext& c, SimTallies& t, std::string* md) {
  const OcrEvalOptions& options = *c.options;
  if (options.patch_lr_candidate.empty()) return;
  const DetectionTally& b = t.det_all["patch_lr"];
  const DetectionTally& a = t.det_all[kCandidate];
  Table table{{"patch LR weights", "boxes/frame hotel5", "boxes/frame office", "boxes/frame all", "precision",
               "recall", "F1", "F1 at IoU ≥ 0.3", "median CPU ms/frame"},
              {}};
  table.rows.push_back({"shipped (libs/ocr/models/patch_lr_v1.txt)", F2d(t.det_world["patch_lr"]["hotel5"].BoxesPerFrame()),
                        F2d(t.det_world["patch_lr"]["office"].BoxesPerFrame()), F2d(b.BoxesPerFrame()),
                        F3d(b.Precision()), F3d(b.Recall()), F3d(b.F1()), F3d(t.det_all30["patch_lr"].F1()),
                        F1d(Median(t.det_cpu["patch_lr"]))});
  table.rows.push_back({Cell(absl::StrCat("retrained: ", fs::path(options.patch_lr_candidate).filename().string())),
                        F2d(t.det_world[kCandidate]["hotel5"].BoxesPerFrame()),
                        F2d(t.det_world[kCandidate]["office"].BoxesPerFrame()), F2d(a.BoxesPerFrame()),
                        F3d(a.Precision()), F3d(a.Recall()), F3d(a.F1()), F3d(t.det_all30[kCandidate].F1()),
                        F1d(Median(t.det_cpu[kCandidate]))});
  absl::StrAppend(md, "## Patch LR classifier before / after retraining on simulator frames\n\n",
                  "Retrained with `signmap eval textdet-list --out DIR --frames 174 --seed 1001` then "
                  "`signmap-train-textdet train --list=DIR/list.txt --out=WEIGHTS` (text-line quads from "
                  "the plate layout, signs included). Both weights on the same evaluation frames (seed ",
                  options.seed, "; the retraining frames use another seed). The decision uses the "
                  "box-level F1 at IoU ≥ 0.5.\n\n",
                  table.Render(), "\nBox-level F1 ", a.F1() > b.F1() ? "improves" : "does not improve",
                  " (", F3d(b.F1()), " → ", F3d(a.F1()), ")",
                  a.F1() > b.F1() ? ": the retrained weights qualify to replace the shipped ones.\n\n"
                                  : ": keep the shipped weights.\n\n");
}

void AppendTable2(const ReportContext& c, SimTallies& t, OcrEvalSummary* summary, std::string* md) {
  absl::StrAppend(md,
                  "## Paper 000 Table 2 — room numbers read exactly (hotel5)\n\n"
                  "Digits-only reading. End to end: DB detector (", c.engines->db_config,
                  ") → rectify (quiet zone 0.15 × height) → "
                  "recognizer on every DB box; the frame's reading is its most confident non-empty "
                  "line and is right when it equals the plate's number (\"any line\" = some line "
                  "equals it). True crop: the same recognizer on the true plate line. Baselines: "
                  "`tesseract frame.png - --psm 3` (right when some token's digits equal the number) "
                  "and `tesseract crop.png - --psm 7` on the true line crop padded by half its height "
                  "(its digits equal the number).\n\n");
  Table table{{"method", "recognitions", "correct", "accuracy", "any line", "easy", "medium", "hard",
               "median CPU ms (CLI: wall)"},
              {}};
  table.rows.push_back({"paper 000: Tesseract", "150", "83", "55.3 %", "—", "—", "—", "—", "—"});
  table.rows.push_back({"paper 000: Ours (cloud deep learning)", "150", "148", "98.7 %", "—", "—", "—", "—", "—"});
  const std::vector<std::pair<std::string, std::string>> methods = {
      {"e2e_tesseract", "signmap: DB → Tesseract (9 binarizations, digits)"},
      {"e2e_ppocr", "signmap: DB → PP-OCRv4 (digits)"},
      {"e2e_ppocr_db640", "signmap: DB at 640x480 → PP-OCRv4 (digits)"},
      {"crop_tesseract", "signmap: true crop → Tesseract (digits)"},
      {"crop_ppocr", "signmap: true crop → PP-OCRv4 (digits)"},
      {"cli_psm3", "baseline: tesseract CLI --psm 3, whole frame"},
      {"cli_psm7", "baseline: tesseract CLI --psm 7, true crop"}};
  for (const auto& [key, lab] : methods) {
    if (!t.room.count(key)) continue;
    const RoomAcc& a = t.room[key];
    table.rows.push_back({lab, absl::StrCat(a.n), absl::StrCat(a.correct), Pct(a.Accuracy()),
                          key.rfind("e2e", 0) == 0 ? Pct(a.n ? double(a.any) / a.n : 0) : "—", a.ByDiff("easy"),
                          a.ByDiff("medium"), a.ByDiff("hard"), F1d(Median(a.ms))});
    summary->room_number_accuracy[key] = a.Accuracy();
    for (const std::string d : {"easy", "medium", "hard"}) {
      const auto it = a.by_difficulty.find(d);
      if (it != a.by_difficulty.end() && it->second.first > 0) {
        summary->room_number_accuracy_by_difficulty[key][d] = double(it->second.second) / it->second.first;
      }
    }
  }
  const double best = std::max(t.room["e2e_ppocr"].Accuracy(), t.room["e2e_tesseract"].Accuracy());
  absl::StrAppend(md, table.Render(), "\nGoal (issue 3): room numbers read exactly on ≥ 98.7 % of hotel5 door-area frames: ",
                  best >= 0.987 ? "**met**" : "**not met**", " (best end-to-end with the service's configuration ",
                  Pct(best), ").\n\n");
  // Misses of the service's default (DB -> PP-OCR).
  Table miss{{"DB → PP-OCRv4 misses", "detection", "selection", "crop", "recognition"}, {}};
  int total = 0;
  for (const std::string d : {"easy", "medium", "hard"}) {
    std::vector<std::string> row = {d};
    for (const std::string cause : {"detection", "selection", "crop", "recognition"}) {
      const auto it = t.misses.find(absl::StrCat(d, "/", cause));
      const int n = it == t.misses.end() ? 0 : it->second;
      total += n;
      row.push_back(absl::StrCat(n));
    }
    miss.rows.push_back(row);
  }
  absl::StrAppend(md, "Why the service's default (DB → PP-OCRv4) missed (", total, " frames): "
                      "detection = no DB box overlaps the true line (IoU ≥ 0.3); selection = some box "
                      "read the number but a more confident one won; crop = the box on the line read "
                      "wrong while the true crop reads right; recognition = the true crop reads wrong "
                      "too. `frames.tsv` names the cause per frame (ppocr_miss).\n\n",
                  miss.Render(), "\n");
}

void AppendLatency(const ReportContext& c, SimTallies& t, OcrEvalSummary* summary, std::string* md) {
  summary->median_frame_ms_ppocr = Median(t.stage_ms["frame_ppocr"]);
  summary->median_frame_ms_tesseract = Median(t.stage_ms["frame_tesseract"]);
  summary->median_frame_cpu_ms_ppocr = Median(t.stage_cpu["frame_ppocr"]);
  summary->median_frame_cpu_ms_tesseract = Median(t.stage_cpu["frame_tesseract"]);
  summary->median_service_read_ms = Median(t.stage_ms["service_read"]);
  summary->median_service_read_cpu_ms = Median(t.stage_cpu["service_read"]);
  Table table{{"stage (one thread)", "median wall ms", "p90 wall ms", "median CPU ms", "p90 CPU ms", "samples"}, {}};
  const std::vector<std::pair<std::string, std::string>> stages = {
      {"render", "render a frame (simulator, not part of OCR)"},
      {"detect_db", absl::StrCat("detect: DB at ", c.engines->db_config)},
      {"recognize_tesseract", "recognize all DB boxes: Tesseract"},
      {"recognize_ppocr", "recognize all DB boxes: PP-OCRv4"},
      {"frame_tesseract", "door-area frame total: DB + Tesseract"},
      {"frame_ppocr", "door-area frame total: DB + PP-OCRv4"},
      {"crop_tesseract", "one true line crop: Tesseract"},
      {"crop_ppocr", "one true line crop: PP-OCRv4"},
      {"service_read", "**the service's read alone**: JPEG decode + ReadSigns (DB + PP-OCRv4), all frames"},
      {"service_read_hotel5", "the service's read alone, hotel5 frames"},
      {"service_read_office", "the service's read alone, office frames"}};
  for (const auto& [key, lab] : stages) {
    const std::vector<double>& v = t.stage_ms[key];
    const std::vector<double>& cpu = t.stage_cpu[key];
    table.rows.push_back({lab, F1d(Median(v)), F1d(Percentile(v, 90)), cpu.empty() ? "—" : F1d(Median(cpu)),
                          cpu.empty() ? "—" : F1d(Percentile(cpu, 90)), absl::StrCat(v.size())});
  }
  for (const auto& [key, ms] : t.cli_ms_per_image) {
    table.rows.push_back({absl::StrCat("baseline tesseract CLI ", key, " (batch wall time / images)"), F1d(ms), "—",
                          "—", "—", "—"});
  }
  const double cpu = summary->median_service_read_cpu_ms;
  const double wall = summary->median_service_read_ms;
  const auto [n_read, n_ok] = t.service_read_hotel5;
  double load[3] = {0, 0, 0};
  const bool have_load = getloadavg(load, 3) == 3;
  absl::StrAppend(md, "## Per-stage latency\n\n",
                  "Wall time and CPU time of the evaluation thread (all OCR work runs on it). On a "
                  "shared machine the CPU time is the cost on one core; the wall time includes "
                  "waiting for the CPU",
                  have_load ? absl::StrFormat(" (load average %.1f / %.1f / %.1f on %d cores at the end of the run)",
                                              load[0], load[1], load[2], cv::getNumberOfCPUs())
                            : "",
                  ". The first rows come from the frame loop, where the service's read is interleaved "
                  "with Tesseract, the true-crop reads and the other detectors, and DB and recognition "
                  "are timed as separate calls. The rows \"the service's read alone\" come from a second pass over the same frames that runs only what one "
                  "ReadSigns call runs on a worker (the frame JPEG-encoded at quality 85 as a robot sends "
                  "it, decoded, DB, PP-OCRv4 digits-only on room-number plates; no gRPC transport); on "
                  "its hotel5 frames it read ", n_ok, " of ", n_read, " room numbers exactly.\n\n",
                  table.Render(),
                  "\nGoal (issue 3): median ≤ 150 ms per door-area frame on one core, the service's read "
                  "alone: CPU time ", cpu <= 150 ? "**met**" : "**not met**", " (", F1d(cpu),
                  " ms over all frames); wall time ", wall <= 150 ? "met" : "not met", " (", F1d(wall),
                  " ms). Interleaved in the frame loop: DB + PP-OCRv4 ", F1d(summary->median_frame_cpu_ms_ppocr),
                  " ms CPU, DB + Tesseract ", F1d(summary->median_frame_cpu_ms_tesseract), " ms.\n\n");
}

}  // namespace

std::string RenderReport(const ReportContext& c, SimTallies& t, const RealResults& real,
                         OcrEvalSummary* summary) {
  const OcrEvalOptions& options = *c.options;
  std::string md;
  absl::StrAppend(&md, "# signmap OCR evaluation\n\n");
  absl::StrAppend(&md, "Command: `", options.command_line.empty() ? "signmap eval ocr" : options.command_line,
                  "`  \nRuntime: ", absl::StrFormat("%.0f", summary->seconds), " s on one thread ",
                  "(cv::setNumThreads(1), OMP_THREAD_LIMIT=", c.omp_thread_limit, "); seed ", options.seed,
                  "; models ", c.engines->model_dir, "\n\n");
  AppendData(c, t, *summary, &md);
  AppendTable1(c, t, summary, &md);
  AppendPatchLr(c, t, &md);
  AppendTable2(c, t, summary, &md);
  AppendLatency(c, t, summary, &md);
  AppendTableII(t, real, &md);
  AppendPaper003(t, &md);
  AppendIcdar(c, real, &md);
  // Overlays.
  if (!summary->overlay_paths.empty()) {
    absl::StrAppend(&md, "## Examples\n\nGreen: true text lines; red: DB boxes, their PP-OCRv4 read to the "
                         "right; top left: the target plate magnified; bottom: the truth and the frame's "
                         "reading by each recognizer.\n\n");
    for (const std::string& p : summary->overlay_paths) absl::StrAppend(&md, "![", p, "](", p, ")\n\n");
  }
  absl::StrAppend(&md, "## Files\n\n- `frames.tsv`: every frame's viewpoint, truth and reads.\n"
                       "- `scratch/`: the PNGs and list files given to the tesseract CLI.\n",
                  options.miss_overlays ? "- `misses/`: an overlay of every hotel5 room-number miss of DB → PP-OCRv4.\n" : "",
                  "\n");
  const std::vector<std::string>& notes = summary->notes;
  if (!notes.empty()) {
    absl::StrAppend(&md, "## Notes\n\n");
    for (size_t k = 0; k < notes.size() && k < 40; ++k) absl::StrAppend(&md, "- ", Cell(notes[k]), "\n");
    if (notes.size() > 40) absl::StrAppend(&md, "- … ", notes.size() - 40, " more\n");
    absl::StrAppend(&md, "\n");
  }
  return md;
}

}  // namespace signmap::eval::internal
