#include "libs/text/search.h"

#include <algorithm>
#include <cstdint>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/text/alignment.h"

namespace signmap::text {
namespace {

uint8_t ConfusionClass(char32_t c) {
  switch (FoldCase(c)) {
    case 'l':
    case '1':
    case 'i':
    case '|':
      return 1;
    case 'o':
    case '0':
      return 2;
    case 's':
    case '5':
      return 3;
    case 'b':
    case '8':
      return 4;
    default:
      return 0;
  }
}

std::vector<uint8_t> Classes(std::u32string_view text, bool enabled) {
  std::vector<uint8_t> classes(text.size(), 0);
  if (enabled) {
    for (size_t i = 0; i < text.size(); ++i) classes[i] = ConfusionClass(text[i]);
  }
  return classes;
}

// Substitution scores of one query against every text character, laid out
// so that the row for text character t is contiguous: the DP inner loop then
// reads one int per cell instead of comparing characters and classes.
// ASCII rows are precomputed (room numbers and most names are ASCII); rows
// for other characters are filled on demand into `scratch`.
class QueryProfile {
 public:
  QueryProfile(std::u32string_view query, const std::vector<uint8_t>& classes,
               const SearchOptions& o)
      : query_(query),
        classes_(classes),
        options_(o),
        ascii_(kAscii * query.size()),
        scratch_(kMaxLanes * query.size()) {
    for (char32_t t = 0; t < kAscii; ++t) Fill(t, ConfusionClassIf(t), ascii_.data() + t * size());
  }

  size_t size() const { return query_.size(); }

  // The scores of text character t against every query character; `lane`
  // (< kMaxLanes) selects the scratch row used for non-ASCII characters.
  const int* Row(char32_t t, uint8_t t_class, int lane) const {
    if (t < kAscii) return ascii_.data() + t * size();
    int* row = scratch_.data() + lane * size();
    Fill(t, t_class, row);
    return row;
  }

  static constexpr int kMaxLanes = 4;

 private:
  static constexpr char32_t kAscii = 128;

  uint8_t ConfusionClassIf(char32_t t) const {
    return options_.use_ocr_confusions ? ConfusionClass(t) : 0;
  }

  void Fill(char32_t t, uint8_t t_class, int* row) const {
    for (size_t j = 0; j < size(); ++j) {
      if (query_[j] == t) {
        row[j] = options_.match_score;
      } else if (t_class != 0 && classes_[j] == t_class) {
        row[j] = options_.confusion_score;
      } else {
        row[j] = options_.mismatch_score;
      }
    }
  }

  std::u32string_view query_;
  const std::vector<uint8_t>& classes_;
  const SearchOptions& options_;
  std::vector<int> ascii_;
  mutable std::vector<int> scratch_;
};

// Smith–Waterman with linear gaps, one row of the DP matrix kept per text
// (along the query, which is short), so a 20-character landmark costs
// 20·|query| cells. Each cell depends on its left neighbour, which makes one
// text latency-bound; RunRows4 advances four texts in the same loop so that
// their independent dependency chains overlap (about 2× faster on x86-64).
struct Lane {
  const char32_t* text = nullptr;
  const uint8_t* classes = nullptr;
  size_t size = 0;
  int* h = nullptr;  // DP row, |query| + 1 entries, h[0] == 0
  int best = 0;
};

inline void Cell(int sub, int gap_score, int* h, int* diagonal, int* left, int* best) {
  const int up = *h;
  const int value = std::max(std::max(*diagonal + sub, std::max(up, *left) + gap_score), 0);
  *diagonal = up;
  *h = value;
  *left = value;
  *best = std::max(*best, value);
}

// Advances one lane through text rows [begin, end).
void RunRows(const QueryProfile& profile, int gap_score, size_t begin, size_t end, Lane* lane) {
  const size_t m = profile.size();
  for (size_t i = begin; i < end; ++i) {
    const int* sub = profile.Row(lane->text[i], lane->classes[i], 0) - 1;  // 1-based like h
    int diagonal = 0, left = 0;
    for (size_t j = 1; j <= m; ++j)
      Cell(sub[j], gap_score, &lane->h[j], &diagonal, &left, &lane->best);
  }
}

// Advances four lanes through text rows [0, end), end ≤ every lane's size.
void RunRows4(const QueryProfile& profile, int gap_score, size_t end, Lane* lanes) {
  const size_t m = profile.size();
  int b0 = lanes[0].best, b1 = lanes[1].best, b2 = lanes[2].best, b3 = lanes[3].best;
  int *h0 = lanes[0].h, *h1 = lanes[1].h, *h2 = lanes[2].h, *h3 = lanes[3].h;
  for (size_t i = 0; i < end; ++i) {
    const int* s0 = profile.Row(lanes[0].text[i], lanes[0].classes[i], 0) - 1;
    const int* s1 = profile.Row(lanes[1].text[i], lanes[1].classes[i], 1) - 1;
    const int* s2 = profile.Row(lanes[2].text[i], lanes[2].classes[i], 2) - 1;
    const int* s3 = profile.Row(lanes[3].text[i], lanes[3].classes[i], 3) - 1;
    int d0 = 0, d1 = 0, d2 = 0, d3 = 0, l0 = 0, l1 = 0, l2 = 0, l3 = 0;
    for (size_t j = 1; j <= m; ++j) {
      Cell(s0[j], gap_score, &h0[j], &d0, &l0, &b0);
      Cell(s1[j], gap_score, &h1[j], &d1, &l1, &b1);
      Cell(s2[j], gap_score, &h2[j], &d2, &l2, &b2);
      Cell(s3[j], gap_score, &h3[j], &d3, &l3, &b3);
    }
  }
  lanes[0].best = b0;
  lanes[1].best = b1;
  lanes[2].best = b2;
  lanes[3].best = b3;
}

int LocalScore(const QueryProfile& profile, const char32_t* text, const uint8_t* text_classes,
               size_t text_size, int gap_score, std::vector<int>* row) {
  if (profile.size() == 0 || text_size == 0) return 0;
  row->assign(profile.size() + 1, 0);
  Lane lane{text, text_classes, text_size, row->data(), 0};
  RunRows(profile, gap_score, 0, text_size, &lane);
  return lane.best;
}

}  // namespace

absl::Status SearchOptions::Validate() const {
  RETURN_IF_ERROR(ValidateScores(match_score, mismatch_score, gap_score));
  if (confusion_score < mismatch_score || confusion_score > match_score) {
    return absl::InvalidArgumentError(
        absl::StrCat("confusion_score must be in [mismatch_score, match_score] = [", mismatch_score,
                     ", ", match_score, "], got ", confusion_score));
  }
  return absl::OkStatus();
}

bool AreOcrConfusable(char32_t a, char32_t b) {
  if (FoldCase(a) == FoldCase(b)) return false;
  const uint8_t c = ConfusionClass(a);
  return c != 0 && c == ConfusionClass(b);
}

int LocalAlignmentScore(std::string_view query, std::string_view text,
                        const SearchOptions& options) {
  const std::u32string q = Normalize(DecodeUtf8(query), options.normalize);
  const std::u32string t = Normalize(DecodeUtf8(text), options.normalize);
  const std::vector<uint8_t> q_classes = Classes(q, options.use_ocr_confusions);
  const std::vector<uint8_t> t_classes = Classes(t, options.use_ocr_confusions);
  const QueryProfile profile(q, q_classes, options);
  std::vector<int> row;
  return LocalScore(profile, t.data(), t_classes.data(), t.size(), options.gap_score, &row);
}

PlaceIndex::PlaceIndex(const std::vector<std::string>& texts, const SearchOptions& options)
    : options_(options) {
  offsets_.reserve(texts.size() + 1);
  offsets_.push_back(0);
  for (const std::string& text : texts) {
    chars_ += Normalize(DecodeUtf8(text), options_.normalize);
    offsets_.push_back(chars_.size());
  }
  classes_ = Classes(chars_, options_.use_ocr_confusions);
}

std::vector<PlaceMatch> PlaceIndex::Rank(std::string_view query, int max_results) const {
  const std::u32string q = Normalize(DecodeUtf8(query), options_.normalize);
  const std::vector<uint8_t> q_classes = Classes(q, options_.use_ocr_confusions);
  const double max_score = static_cast<double>(options_.match_score) * q.size();
  const QueryProfile profile(q, q_classes, options_);
  std::vector<PlaceMatch> matches(size());
  for (size_t k = 0; k < matches.size(); ++k) matches[k].index = static_cast<int>(k);
  if (!q.empty()) {
    const size_t m = q.size();
    std::vector<int> rows(QueryProfile::kMaxLanes * (m + 1));
    Lane lanes[QueryProfile::kMaxLanes];
    for (size_t k = 0; k < matches.size(); k += QueryProfile::kMaxLanes) {
      const size_t count = std::min<size_t>(QueryProfile::kMaxLanes, matches.size() - k);
      std::fill(rows.begin(), rows.end(), 0);
      size_t common = SIZE_MAX;
      for (size_t l = 0; l < count; ++l) {
        const size_t begin = offsets_[k + l];
        lanes[l] = {chars_.data() + begin, classes_.data() + begin, offsets_[k + l + 1] - begin,
                    rows.data() + l * (m + 1), 0};
        common = std::min(common, lanes[l].size);
      }
      if (count < QueryProfile::kMaxLanes) common = 0;  // tail: one lane at a time
      if (common > 0) RunRows4(profile, options_.gap_score, common, lanes);
      for (size_t l = 0; l < count; ++l) {
        RunRows(profile, options_.gap_score, common, lanes[l].size, &lanes[l]);
        matches[k + l].score = lanes[l].best;
        matches[k + l].normalized_score = std::min(1.0, lanes[l].best / max_score);
      }
    }
  }
  const auto better = [](const PlaceMatch& x, const PlaceMatch& y) {
    return x.score != y.score ? x.score > y.score : x.index < y.index;
  };
  if (max_results > 0 && static_cast<size_t>(max_results) < matches.size()) {
    std::partial_sort(matches.begin(), matches.begin() + max_results, matches.end(), better);
    matches.resize(max_results);
  } else {
    std::sort(matches.begin(), matches.end(), better);
  }
  return matches;
}

std::vector<PlaceMatch> RankPlaces(std::string_view query,
                                   const std::vector<std::string>& candidates,
                                   const SearchOptions& options, int max_results) {
  return PlaceIndex(candidates, options).Rank(query, max_results);
}

}  // namespace signmap::text
