// Formatting, quad helpers and accumulators shared by the stages of
// `signmap eval ocr` (ocr_eval_internal.h).
#include <algorithm>
#include <ctime>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "libs/eval/ocr_eval_internal.h"
#include "libs/text/unicode.h"

namespace signmap::eval::internal {

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string Pct(double x) { return absl::StrFormat("%.1f %%", 100.0 * x); }
std::string F1d(double x) { return absl::StrFormat("%.1f", x); }
std::string F2d(double x) { return absl::StrFormat("%.2f", x); }
std::string F3d(double x) { return absl::StrFormat("%.3f", x); }

std::string Cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r' || c == '\t' || c == '\f') {
      out += ' ';
    } else {
      out.push_back(c);
    }
  }
  return out;
}

std::string TsvCell(const std::string& s) {
  std::string out;
  for (char c : s) out.push_back(c == '\t' || c == '\n' || c == '\r' || c == '\f' ? ' ' : c);
  return out;
}

std::string Table::Render() const {
  std::string s = absl::StrCat("| ", absl::StrJoin(header, " | "), " |\n|");
  for (size_t i = 0; i < header.size(); ++i) s += " --- |";
  s += "\n";
  for (const auto& r : rows) s += absl::StrCat("| ", absl::StrJoin(r, " | "), " |\n");
  return s;
}

absl::Status WriteFile(const std::string& path, const std::string& content) {
  std::ofstream f(path, std::ios::binary);
  f << content;
  f.close();
  if (!f) return absl::InternalError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

EvalQuad ToEval(const Quad& q) { return {q[0], q[1], q[2], q[3]}; }

std::vector<EvalQuad> ToEval(const std::vector<Quad>& quads) {
  std::vector<EvalQuad> e;
  for (const Quad& q : quads) e.push_back(ToEval(q));
  return e;
}

std::vector<Quad> ToQuads(const std::vector<ocr::TextRegion>& regions) {
  std::vector<Quad> q;
  for (const ocr::TextRegion& r : regions) q.push_back(r.quad_px);
  return q;
}

cv::Point2f Centre(const Quad& q) { return 0.25f * (q[0] + q[1] + q[2] + q[3]); }

bool InsideQuad(const Quad& q, cv::Point2f p) {
  const std::vector<cv::Point2f> poly(q.begin(), q.end());
  return cv::pointPolygonTest(poly, p, false) >= 0;
}

std::string AlnumFold(const std::string& s) {
  std::string n = text::NormalizeUtf8(s, {/*fold_case=*/true, /*remove_punctuation=*/true,
                                          /*collapse_whitespace=*/true});
  n.erase(std::remove(n.begin(), n.end(), ' '), n.end());
  return n;
}

bool TokenDigitsEqual(const std::string& output, const std::string& number) {
  for (absl::string_view tok : absl::StrSplit(output, absl::ByAnyChar(" \t\n\r\f"), absl::SkipEmpty())) {
    if (DigitsOf(std::string(tok)) == number) return true;
  }
  return false;
}

bool IsRoomNumberTarget(const TextTruth& target) {
  return target.lines.size() == 1 && DigitsOf(target.lines[0]) == target.lines[0];
}

const std::vector<std::string>& Recognizers() {
  static const std::vector<std::string> kRecs = {"tesseract", "ppocr"};
  return kRecs;
}

std::string RecognizerLabel(const std::string& r) {
  if (r == "tesseract") return "Tesseract";
  if (r == "ppocr") return "PP-OCRv4";
  return r;
}

void RoomAcc::Add(bool ok, bool any_ok, const std::string& difficulty, double m) {
  ++n;
  correct += ok;
  any += any_ok;
  auto& d = by_difficulty[difficulty];
  ++d.first;
  d.second += ok;
  if (m >= 0) ms.push_back(m);
}

std::string RoomAcc::ByDiff(const std::string& d) const {
  auto it = by_difficulty.find(d);
  if (it == by_difficulty.end() || it->second.first == 0) return "—";
  return Pct(double(it->second.second) / it->second.first);
}

FrameTruth TruthOf(const DoorFrame& f) {
  FrameTruth t;
  for (const TextTruth& x : f.texts) {
    if (x.care) {
      t.plates.push_back(ToEval(x.plate_quad));
      if (x.line_quads.empty()) {
        t.lines.push_back(ToEval(x.plate_quad));
      } else {
        for (const Quad& q : x.line_quads) t.lines.push_back(ToEval(q));
      }
    } else {
      t.line_dc.push_back(ToEval(x.plate_quad));
      t.plate_dc.push_back(ToEval(x.plate_quad));
    }
  }
  return t;
}

std::vector<EvalQuad> CliBoxes(const std::vector<CliLine>& lines) {
  std::vector<EvalQuad> out;
  for (const CliLine& l : lines) {
    const cv::Rect& r = l.box;
    out.push_back({cv::Point2f(r.x, r.y), cv::Point2f(r.x + r.width, r.y),
                   cv::Point2f(r.x + r.width, r.y + r.height), cv::Point2f(r.x, r.y + r.height)});
  }
  return out;
}

std::string ReadsInside(const Quad& plate, const std::vector<Quad>& quads,
                        const std::vector<std::string>& reads) {
  std::vector<std::pair<float, std::string>> in;
  for (size_t i = 0; i < quads.size() && i < reads.size(); ++i) {
    if (!reads[i].empty() && InsideQuad(plate, Centre(quads[i]))) in.push_back({Centre(quads[i]).y, reads[i]});
  }
  std::sort(in.begin(), in.end());
  std::vector<std::string> parts;
  for (auto& p : in) parts.push_back(p.second);
  return absl::StrJoin(parts, " ");
}

}  // namespace signmap::eval::internal
