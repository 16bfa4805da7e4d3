#include "libs/text/alignment.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/text/unicode.h"

namespace signmap::text {
namespace {

enum Move : uint8_t { kDiagonal = 0, kUp = 1 /* consume a only */, kLeft = 2 /* consume b only */ };

std::u32string FoldIf(std::u32string_view s, bool fold) {
  std::u32string out(s);
  if (fold) {
    for (char32_t& c : out) c = FoldCase(c);
  }
  return out;
}

// Cost of a gap consuming a character of one string while the other string
// stands at `position` of `length`: an end gap when nothing of the other
// string precedes (position 0) or follows (position == length) it.
inline int GapScore(size_t position, size_t length, const AlignmentOptions& o) {
  return (position == 0 || position == length) ? o.end_gap_score : o.gap_score;
}

// Distance of index i from the nearer end of a string of length n.
inline int DistanceFromEnd(int i, int n) { return std::min(i, n - 1 - i); }

}  // namespace

absl::Status ValidateScores(int match_score, int mismatch_score, int gap_score) {
  if (match_score <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("match_score must be > 0, got ", match_score));
  }
  if (mismatch_score >= match_score) {
    return absl::InvalidArgumentError(absl::StrCat("mismatch_score must be < match_score (",
                                                   match_score, "), got ", mismatch_score));
  }
  if (gap_score > 0) {
    return absl::InvalidArgumentError(absl::StrCat("gap_score must be <= 0, got ", gap_score));
  }
  return absl::OkStatus();
}

absl::Status AlignmentOptions::Validate() const {
  RETURN_IF_ERROR(ValidateScores(match_score, mismatch_score, gap_score));
  if (end_gap_score > 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("end_gap_score must be <= 0, got ", end_gap_score));
  }
  return absl::OkStatus();
}

AlignmentOptions AlignmentOptions::PaperText() { return AlignmentOptions{}; }

AlignmentOptions AlignmentOptions::PaperFootnote5() {
  AlignmentOptions options;
  options.end_gap_score = -2;
  return options;
}

Alignment AlignSemiGlobal(std::u32string_view a_in, std::u32string_view b_in,
                          const AlignmentOptions& options) {
  const std::u32string a = FoldIf(a_in, !options.case_sensitive);
  const std::u32string b = FoldIf(b_in, !options.case_sensitive);
  const size_t n = a.size(), m = b.size();
  const size_t stride = m + 1;
  std::vector<uint8_t> moves((n + 1) * stride, kDiagonal);
  std::vector<int> prev(m + 1), curr(m + 1);

  // Row 0: only b consumed, all leading gaps.
  prev[0] = 0;
  for (size_t j = 1; j <= m; ++j) {
    prev[j] = prev[j - 1] + GapScore(0, n, options);
    moves[j] = kLeft;
  }
  for (size_t i = 1; i <= n; ++i) {
    curr[0] = prev[0] + GapScore(0, m, options);
    moves[i * stride] = kUp;
    const int left_gap = GapScore(i, n, options);  // consuming b with a at position i
    for (size_t j = 1; j <= m; ++j) {
      const int sub = (a[i - 1] == b[j - 1]) ? options.match_score : options.mismatch_score;
      int best = prev[j - 1] + sub;
      uint8_t move = kDiagonal;
      const int up = prev[j] + GapScore(j, m, options);
      if (up > best) {
        best = up;
        move = kUp;
      }
      const int left = curr[j - 1] + left_gap;
      if (left > best) {
        best = left;
        move = kLeft;
      }
      curr[j] = best;
      moves[i * stride + j] = move;
    }
    std::swap(prev, curr);
  }

  Alignment result;
  result.score = prev[m];
  // Traceback from (n, m); columns are collected backwards.
  size_t i = n, j = m;
  while (i > 0 || j > 0) {
    const uint8_t move = moves[i * stride + j];
    if (move == kDiagonal) {
      result.pairs.push_back({static_cast<int>(--i), static_cast<int>(--j)});
    } else if (move == kUp) {
      result.pairs.push_back({static_cast<int>(--i), kGap});
    } else {
      result.pairs.push_back({kGap, static_cast<int>(--j)});
    }
  }
  std::reverse(result.pairs.begin(), result.pairs.end());
  for (const AlignedPair& p : result.pairs) {
    AppendUtf8(p.a == kGap ? U'-' : a_in[p.a], &result.gapped_a);
    AppendUtf8(p.b == kGap ? U'-' : b_in[p.b], &result.gapped_b);
  }
  return result;
}

Alignment AlignSemiGlobal(std::string_view a, std::string_view b, const AlignmentOptions& options) {
  return AlignSemiGlobal(DecodeUtf8(a), DecodeUtf8(b), options);
}

int SemiGlobalScore(std::u32string_view a_in, std::u32string_view b_in,
                    const AlignmentOptions& options) {
  // The recurrence is symmetric in a and b, so the shorter string can be the
  // one the rolling rows run along.
  if (b_in.size() > a_in.size()) std::swap(a_in, b_in);
  const std::u32string a = FoldIf(a_in, !options.case_sensitive);
  const std::u32string b = FoldIf(b_in, !options.case_sensitive);
  const size_t n = a.size(), m = b.size();
  std::vector<int> prev(m + 1), curr(m + 1);
  prev[0] = 0;
  for (size_t j = 1; j <= m; ++j) prev[j] = prev[j - 1] + GapScore(0, n, options);
  for (size_t i = 1; i <= n; ++i) {
    curr[0] = prev[0] + GapScore(0, m, options);
    const int left_gap = GapScore(i, n, options);
    for (size_t j = 1; j <= m; ++j) {
      const int sub = (a[i - 1] == b[j - 1]) ? options.match_score : options.mismatch_score;
      curr[j] =
          std::max({prev[j - 1] + sub, prev[j] + GapScore(j, m, options), curr[j - 1] + left_gap});
    }
    std::swap(prev, curr);
  }
  return prev[m];
}

int SemiGlobalScore(std::string_view a, std::string_view b, const AlignmentOptions& options) {
  return SemiGlobalScore(DecodeUtf8(a), DecodeUtf8(b), options);
}

std::u32string MergeAligned(std::u32string_view a, std::u32string_view b,
                            const Alignment& alignment) {
  const int n = static_cast<int>(a.size()), m = static_cast<int>(b.size());
  std::u32string merged;
  merged.reserve(alignment.pairs.size());
  for (const AlignedPair& p : alignment.pairs) {
    if (p.b == kGap) {
      merged.push_back(a[p.a]);
    } else if (p.a == kGap) {
      merged.push_back(b[p.b]);
    } else if (a[p.a] == b[p.b]) {
      merged.push_back(a[p.a]);
    } else {
      // Paper 001: keep "whichever character is furthest from the end of its
      // original string (as these characters tend to be more reliable)". A
      // read can be cut at either image border, so both ends count.
      merged.push_back(DistanceFromEnd(p.a, n) >= DistanceFromEnd(p.b, m) ? a[p.a] : b[p.b]);
    }
  }
  return merged;
}

MergedString MergeStrings(std::string_view a, std::string_view b, const AlignmentOptions& options) {
  const std::u32string a32 = DecodeUtf8(a), b32 = DecodeUtf8(b);
  const Alignment alignment = AlignSemiGlobal(a32, b32, options);
  return {EncodeUtf8(MergeAligned(a32, b32, alignment)), alignment.score};
}

}  // namespace signmap::text
