// RenderMapImage: the PNG picture of a map (exports.h). Drawing order, back
// to front: grid, graph edges, trajectory, nodes, landmark dots, labels,
// then the title and legend strips, so labels are never hidden.
#include <algorithm>
#include <cmath>
#include <opencv2/freetype.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/semantic_map/exports.h"

namespace signmap::semantic_map {
namespace {

// Colours (BGR). Grid greys follow map_saver's reading: free white,
// occupied near-black, unknown light grey.
const cv::Scalar kFree(255, 255, 255), kOccupied(40, 40, 40), kUnknown(205, 205, 205);
const cv::Scalar kTrajectory(190, 110, 30);  // blue
const cv::Scalar kEdge(0, 150, 255);         // orange
const cv::Scalar kDoor(50, 160, 40), kIntersection(170, 60, 150), kCorridorEnd(90, 90, 90);
const cv::Scalar kRoomNumber(40, 40, 220), kName(150, 0, 200), kOtherSign(0, 90, 140);
const cv::Scalar kText(20, 20, 20), kPanel(245, 245, 245);
constexpr int kMinWidthPx = 760;  // the legend's two rows fit

cv::Scalar NodeColour(TopoNodeKind kind) {
  switch (kind) {
    case TopoNodeKind::kDoor:
      return kDoor;
    case TopoNodeKind::kIntersection:
      return kIntersection;
    default:
      return kCorridorEnd;
  }
}

cv::Scalar LandmarkColour(LandmarkKind kind) {
  switch (kind) {
    case LandmarkKind::kRoomNumber:
      return kRoomNumber;
    case LandmarkKind::kName:
      return kName;
    default:
      return kOtherSign;
  }
}

// TrueType text when the font loads, Hershey otherwise. `origin` is the
// top-left corner of the text box.
class TextPainter {
 public:
  explicit TextPainter(const std::string& font_path) {
    if (font_path.empty()) return;
    try {
      ft_ = cv::freetype::createFreeType2();
      ft_->loadFontData(font_path, 0);
    } catch (const cv::Exception&) {
      ft_.release();
    }
  }
  // Width of `text` and the height of a line (ascent of "H" + descent of
  // "g"), the same for every text so that boxes and baselines line up.
  cv::Size Measure(const std::string& text, int height) const {
    return {Raw(text, height).width, Raw("H", height).height + Descent(height)};
  }
  void Draw(cv::Mat& img, const std::string& text, cv::Point origin, int height,
            const cv::Scalar& colour) const {
    const cv::Point baseline(origin.x, origin.y + Raw("H", height).height);
    if (ft_) {
      ft_->putText(img, text, baseline, height, colour, -1, cv::LINE_AA, true);
    } else {
      const double scale = cv::getFontScaleFromHeight(cv::FONT_HERSHEY_SIMPLEX, height, 1);
      cv::putText(img, text, baseline, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
    }
  }

 private:
  cv::Size Raw(const std::string& text, int height) const {
    int baseline = 0;
    if (ft_) return ft_->getTextSize(text, height, -1, &baseline);
    const double scale = cv::getFontScaleFromHeight(cv::FONT_HERSHEY_SIMPLEX, height, 1);
    return cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  }
  int Descent(int height) const {
    return std::max(1, Raw("g", height).height - Raw("o", height).height);
  }

  cv::Ptr<cv::freetype::FreeType2> ft_;
};

// World (map frame) ↔ picture pixels.
struct Layout {
  double min_x = 0, max_y = 0, ppm = 1;
  double left = 0, top = 0;  // picture pixel of (min_x, max_y)
  cv::Rect map_area;
  cv::Size size;

  cv::Point2d Px(double x, double y) const {
    return {left + (x - min_x) * ppm, top + (max_y - y) * ppm};
  }
  cv::Point P(double x, double y) const {
    const cv::Point2d p = Px(x, y);
    return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
  }
};

Layout ComputeLayout(const MapSnapshot& map, const MapImageOptions& o) {
  double min_x = INFINITY, min_y = INFINITY, max_x = -INFINITY, max_y = -INFINITY;
  auto add = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    min_x = std::min(min_x, x), max_x = std::max(max_x, x);
    min_y = std::min(min_y, y), max_y = std::max(max_y, y);
  };
  if (map.grid && map.grid->width > 0 && map.grid->height > 0) {
    const OccupancyGrid& g = *map.grid;
    for (const double cx : {0.0, g.width * g.resolution_m}) {
      for (const double cy : {0.0, g.height * g.resolution_m}) {
        const Eigen::Vector2d w = g.origin.Apply({cx, cy});
        add(w.x(), w.y());
      }
    }
  }
  for (const Keyframe& k : map.keyframes) add(k.pose.position_m.x(), k.pose.position_m.y());
  for (const TextLandmark& l : map.landmarks) add(l.position_m.x(), l.position_m.y());
  for (const TopoNode& n : map.graph.nodes) add(n.position_m.x(), n.position_m.y());
  if (!(min_x <= max_x)) min_x = min_y = -5, max_x = max_y = 5;
  min_x -= o.margin_m, min_y -= o.margin_m, max_x += o.margin_m, max_y += o.margin_m;
  const double ext_x = std::max(max_x - min_x, 1e-3), ext_y = std::max(max_y - min_y, 1e-3);

  Layout l;
  l.ppm = o.pixels_per_m > 0 ? o.pixels_per_m
                             : std::clamp(o.target_size_px / std::max(ext_x, ext_y), 5.0, 80.0);
  const int map_w = std::max(o.min_map_size_px, static_cast<int>(std::ceil(ext_x * l.ppm)));
  const int map_h = std::max(o.min_map_size_px, static_cast<int>(std::ceil(ext_y * l.ppm)));
  const int width = std::max(map_w, kMinWidthPx);
  l.size = cv::Size(width, o.header_height_px + map_h + o.legend_height_px);
  l.map_area = cv::Rect(0, o.header_height_px, width, map_h);
  l.min_x = min_x;
  l.max_y = max_y;
  // Centre the content in the map area.
  l.left = (width - ext_x * l.ppm) / 2;
  l.top = o.header_height_px + (map_h - ext_y * l.ppm) / 2;
  return l;
}

void DrawGrid(cv::Mat& img, const OccupancyGrid& g, const Layout& l) {
  cv::Mat cells(g.height, g.width, CV_8UC3);
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const int v = g.cells[static_cast<size_t>(r) * g.width + c];
      cv::Scalar s = kUnknown;
      if (v >= 0) {
        const double t = std::min(v, 100) / 100.0;
        s = kFree * (1 - t) + kOccupied * t;
      }
      cells.at<cv::Vec3b>(r, c) = cv::Vec3b(s[0], s[1], s[2]);
    }
  }
  // Cell (c, r) centre → world → picture: one affine map for warpAffine.
  const double cs = std::cos(g.origin.yaw_rad) * g.resolution_m;
  const double sn = std::sin(g.origin.yaw_rad) * g.resolution_m;
  const cv::Point2d o = l.Px(g.origin.x_m, g.origin.y_m);
  // d(px)/dc = ( cs, -sn) * ppm; d(px)/dr = (-sn, -cs) * ppm (y flips).
  const double a = cs * l.ppm, b = -sn * l.ppm, d = -sn * l.ppm, e = -cs * l.ppm;
  cv::Mat m =
      (cv::Mat_<double>(2, 3) << a, b, o.x + 0.5 * (a + b) - 0.5, d, e, o.y + 0.5 * (d + e) - 0.5);
  cv::warpAffine(cells, img, m, img.size(), cv::INTER_NEAREST, cv::BORDER_TRANSPARENT);
}

struct Placed {
  std::vector<cv::Rect> rects;
  double Overlap(const cv::Rect& r) const {
    double sum = 0;
    for (const cv::Rect& o : rects) sum += (r & o).area();
    return sum;
  }
};

// A boxed label near `anchor`; returns whether it was placed (edge labels
// are skipped rather than overlapping).
bool DrawLabel(cv::Mat& img, const TextPainter& painter, const std::string& text, cv::Point anchor,
               int height, const cv::Scalar& border, const cv::Rect& area, Placed* placed,
               bool must_place) {
  const cv::Size ts = painter.Measure(text, height);
  const int pad = 3, w = ts.width + 2 * pad, h = ts.height + 2 * pad + 2;
  struct Candidate {
    int dx, dy;
  };
  std::vector<cv::Rect> candidates;
  for (const int ring : {1, 2, 3, 5}) {
    const int g = 7 * ring;
    for (const Candidate c :
         {Candidate{g, -g - h}, Candidate{g, g}, Candidate{-g - w, -g - h}, Candidate{-g - w, g},
          Candidate{-w / 2, -g - h - 2}, Candidate{-w / 2, g + 2}, Candidate{g + 2, -h / 2},
          Candidate{-g - w - 2, -h / 2}}) {
      candidates.emplace_back(anchor.x + c.dx, anchor.y + c.dy, w, h);
    }
  }
  double best_cost = INFINITY;
  cv::Rect best;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const cv::Rect& r = candidates[i];
    const double outside = r.area() - (r & area).area();
    // Nearer rings first: a small cost per candidate rank breaks ties.
    const double cost = placed->Overlap(r) + 4.0 * outside + 0.5 * static_cast<double>(i);
    if (cost < best_cost) best_cost = cost, best = candidates[i];
  }
  if (!must_place && best_cost >= 0.5 * candidates.size()) return false;
  const cv::Point centre(best.x + best.width / 2, best.y + best.height / 2);
  if (std::hypot(centre.x - anchor.x, centre.y - anchor.y) > 1.8 * (7 + h)) {
    cv::line(img, anchor, centre, border, 1, cv::LINE_AA);  // leader line
  }
  cv::rectangle(img, best, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, best, border, 1, cv::LINE_AA);
  painter.Draw(img, text, {best.x + pad, best.y + pad}, height, kText);
  placed->rects.push_back(best);
  return true;
}

std::string FormatLength(double m) {
  return m >= 10 ? absl::StrFormat("%.0f m", m) : absl::StrFormat("%.1f m", m);
}

void DrawLegend(cv::Mat& img, const TextPainter& painter, const Layout& l,
                const MapImageOptions& o) {
  const int y0 = l.map_area.y + l.map_area.height;
  cv::rectangle(img, cv::Rect(0, y0, img.cols, o.legend_height_px), kPanel, cv::FILLED);
  cv::line(img, {0, y0}, {img.cols, y0}, cv::Scalar(160, 160, 160), 1);
  const int fh = 14, row1 = y0 + 18, row2 = y0 + 44;
  // Scale bar: the largest of 1-2-5 steps that stays ≤ 180 px.
  double bar_m = 0.1;
  for (const double step : {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0}) {
    if (step * l.ppm <= 180) bar_m = step;
  }
  const int bar_px = static_cast<int>(std::lround(bar_m * l.ppm));
  int x = 14;
  cv::rectangle(img, cv::Rect(x, row1 - 3, bar_px, 6), kText, cv::FILLED);
  cv::rectangle(img, cv::Rect(x + bar_px / 2, row1 - 2, bar_px - bar_px / 2, 4),
                cv::Scalar(255, 255, 255), cv::FILLED);
  painter.Draw(img, FormatLength(bar_m), {x + bar_px + 6, row1 - fh / 2 - 1}, fh, kText);
  x += bar_px + 70;
  // Axes: x to the right, y up.
  cv::arrowedLine(img, {x, row1 + 6}, {x + 26, row1 + 6}, kText, 1, cv::LINE_AA, 0, 0.3);
  cv::arrowedLine(img, {x, row1 + 6}, {x, row1 - 14}, kText, 1, cv::LINE_AA, 0, 0.3);
  painter.Draw(img, "x", {x + 28, row1 - 2}, 12, kText);
  painter.Draw(img, "y", {x + 4, row1 - 18}, 12, kText);
  x += 60;
  auto item = [&](int row, const std::string& text, auto draw_symbol) {
    draw_symbol(cv::Point(x + 9, row));
    painter.Draw(img, text, {x + 24, row - fh / 2 - 1}, fh, kText);
    x += 24 + painter.Measure(text, fh).width + 18;
  };
  item(row1, "trajectory (o = start)", [&](cv::Point p) {
    cv::line(img, p - cv::Point(9, 0), p + cv::Point(9, 0), kTrajectory, 2, cv::LINE_AA);
  });
  item(row1, "route edge (length)", [&](cv::Point p) {
    cv::line(img, p - cv::Point(9, 0), p + cv::Point(9, 0), kEdge, 3, cv::LINE_AA);
  });
  x = 14;
  for (const auto& [name, colour] : std::vector<std::pair<std::string, cv::Scalar>>{
           {"door", kDoor}, {"intersection", kIntersection}, {"corridor end", kCorridorEnd}}) {
    item(row2, name, [&](cv::Point p) {
      cv::circle(img, p, 6, colour, cv::FILLED, cv::LINE_AA);
      cv::circle(img, p, 6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    });
  }
  for (const auto& [name, colour] : std::vector<std::pair<std::string, cv::Scalar>>{
           {"sign: room number", kRoomNumber}, {"name", kName}, {"other", kOtherSign}}) {
    item(row2, name, [&](cv::Point p) { cv::circle(img, p, 4, colour, cv::FILLED, cv::LINE_AA); });
  }
}

}  // namespace

cv::Size MapImageSize(const MapSnapshot& map, const MapImageOptions& options) {
  return ComputeLayout(map, options).size;
}

absl::StatusOr<cv::Mat> RenderMapImage(const MapSnapshot& map, const MapImageOptions& o) {
  if (!(o.pixels_per_m >= 0) || o.target_size_px <= 0 || o.min_map_size_px <= 0 ||
      !(o.margin_m >= 0) || o.font_height_px < 6 || o.header_height_px < 0 ||
      o.legend_height_px < 0) {
    return absl::InvalidArgumentError("map image options out of range");
  }
  const Layout l = ComputeLayout(map, o);
  if (static_cast<int64_t>(l.size.width) * l.size.height > o.max_pixels) {
    return absl::ResourceExhaustedError(absl::StrCat("map picture of ", l.size.width, "x",
                                                     l.size.height, " px exceeds the limit of ",
                                                     o.max_pixels, " px; lower pixels_per_m"));
  }
  try {
    cv::Mat img(l.size, CV_8UC3, kUnknown);
    const TextPainter painter(o.font_path);
    if (map.grid && map.grid->width > 0 &&
        map.grid->cells.size() == static_cast<size_t>(map.grid->width) * map.grid->height) {
      DrawGrid(img, *map.grid, l);
    }
    // Graph edges under everything else.
    auto node = [&](int64_t id) -> const TopoNode* {
      for (const TopoNode& n : map.graph.nodes) {
        if (n.id == id) return &n;
      }
      return nullptr;
    };
    for (const TopoEdge& e : map.graph.edges) {
      const TopoNode *a = node(e.from_node_id), *b = node(e.to_node_id);
      if (a && b) {
        cv::line(img, l.P(a->position_m.x(), a->position_m.y()),
                 l.P(b->position_m.x(), b->position_m.y()), kEdge, 3, cv::LINE_AA);
      }
    }
    std::vector<cv::Point> path;
    for (const Keyframe& k : map.keyframes) {
      path.push_back(l.P(k.pose.position_m.x(), k.pose.position_m.y()));
    }
    if (path.size() > 1) cv::polylines(img, path, false, kTrajectory, 2, cv::LINE_AA);
    for (const TopoNode& n : map.graph.nodes) {
      const cv::Point p = l.P(n.position_m.x(), n.position_m.y());
      cv::circle(img, p, 7, NodeColour(n.kind), cv::FILLED, cv::LINE_AA);
      cv::circle(img, p, 7, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
    }
    // The start ring goes around a node drawn at the same place.
    if (!path.empty()) cv::circle(img, path.front(), 11, kTrajectory, 2, cv::LINE_AA);
    // Dots first, labels after, so no label hides a dot's position.
    Placed placed;
    for (const TextLandmark& lm : map.landmarks) {
      const cv::Point p = l.P(lm.position_m.x(), lm.position_m.y());
      const cv::Scalar c = LandmarkColour(lm.kind);
      if (lm.normal.head<2>().norm() > 1e-6) {  // which way the sign faces
        const Eigen::Vector2d n = lm.normal.head<2>().normalized() * 12.0;
        cv::line(img, p, p + cv::Point(std::lround(n.x()), -std::lround(n.y())), c, 2, cv::LINE_AA);
      }
      cv::circle(img, p, 5, c, cv::FILLED, cv::LINE_AA);
      cv::circle(img, p, 5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      placed.rects.emplace_back(p.x - 6, p.y - 6, 12, 12);
    }
    for (const TextLandmark& lm : map.landmarks) {
      const std::string text =
          lm.observation_count > 1 ? absl::StrCat(lm.text, "  ×", lm.observation_count) : lm.text;
      DrawLabel(img, painter, text, l.P(lm.position_m.x(), lm.position_m.y()), o.font_height_px,
                LandmarkColour(lm.kind), l.map_area, &placed, true);
    }
    for (const TopoEdge& e : map.graph.edges) {
      const TopoNode *a = node(e.from_node_id), *b = node(e.to_node_id);
      if (!a || !b) continue;
      const cv::Point pa = l.P(a->position_m.x(), a->position_m.y());
      const cv::Point pb = l.P(b->position_m.x(), b->position_m.y());
      if (cv::norm(pa - pb) < 90) continue;  // too short to label legibly
      DrawLabel(img, painter, FormatLength(e.length_m), (pa + pb) / 2, 12, kEdge, l.map_area,
                &placed, false);
    }
    // Title strip.
    cv::rectangle(img, cv::Rect(0, 0, img.cols, o.header_height_px), kPanel, cv::FILLED);
    cv::line(img, {0, o.header_height_px - 1}, {img.cols, o.header_height_px - 1},
             cv::Scalar(160, 160, 160), 1);
    std::string title = map.info.display_name.empty()
                            ? absl::StrCat("maps/", map.info.map_id)
                            : absl::StrCat(map.info.display_name, "  (maps/", map.info.map_id, ")");
    std::string stats = map.grid ? absl::StrFormat("grid v%d, %.2f m/cell", map.grid->version,
                                                   map.grid->resolution_m)
                                 : std::string("no grid");
    absl::StrAppend(&stats, "  |  ", map.landmarks.size(), " signs  |  ", map.keyframes.size(),
                    " keyframes  |  ", map.graph.nodes.size(), " nodes, ", map.graph.edges.size(),
                    " edges");
    const int title_h = std::min(20, std::max(8, o.header_height_px - 20));
    painter.Draw(img, title, {12, (o.header_height_px - title_h) / 2 - 2}, title_h, kText);
    const cv::Size stats_size = painter.Measure(stats, 14);
    painter.Draw(img, stats, {img.cols - stats_size.width - 12, (o.header_height_px - 14) / 2}, 14,
                 cv::Scalar(80, 80, 80));
    DrawLegend(img, painter, l, o);
    return img;
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("rendering the map picture failed: ", e.what()));
  }
}

absl::Status WriteMapPng(const MapSnapshot& map, const std::string& path,
                         const MapImageOptions& options) {
  absl::StatusOr<cv::Mat> img = RenderMapImage(map, options);
  if (!img.ok()) return img.status();
  try {
    if (!cv::imwrite(path, *img)) return absl::PermissionDeniedError("cannot write " + path);
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("cannot write ", path, ": ", e.what()));
  }
  return absl::OkStatus();
}

}  // namespace signmap::semantic_map
