// Free-text place queries against the text landmarks of a map
// (paper 001 §IV-D; DESIGN.md "Queries and navigation").
//
// A user types part of a sign ("smith", "room 512", "anna weber"); every
// landmark is scored by a local Smith–Waterman alignment of the query against
// its text and the best score wins. Local alignment is used because the query
// is usually a substring of the sign; an exact substring always gets the
// maximal score match_score × |query|, so allowing errors never ranks an
// exact hit below an inexact one.
//
// Both sides are normalised first (default: case folded, punctuation dropped,
// whitespace runs collapsed; see unicode.h) and compared per code point.
// Optionally, characters that OCR engines commonly confuse — l/1/I/|, O/0,
// S/5, B/8 — score as partial matches, so a query "room 5l2" (or an OCR read
// "Room 5l2" for a query "room 512") still prefers room 512 over 502 and 522.
//
// Thread safety: free functions are pure; PlaceIndex is immutable after
// construction and safe to query from many threads.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "libs/text/unicode.h"

namespace signmap::text {

struct SearchOptions {
  // Smith–Waterman scores per code point, as in paper 001 footnote 5.
  int match_score = 2;      // > 0
  int mismatch_score = -1;  // < match_score
  int gap_score = -1;       // per inserted/deleted character, ≤ 0
  // Score OCR confusions (l/1/I/|, O/0, S/5, B/8, compared after case
  // folding) as `confusion_score` instead of mismatch_score. On by default:
  // a misread digit is the most common failure on room numbers.
  bool use_ocr_confusions = true;
  int confusion_score = 1;  // in [mismatch_score, match_score]
  // Canonicalisation of query and landmark texts before scoring.
  NormalizeOptions normalize = {/*fold_case=*/true, /*remove_punctuation=*/true,
                                /*collapse_whitespace=*/true};

  // OK, or INVALID_ARGUMENT naming the first field out of range.
  absl::Status Validate() const;
};

// True when `a` and `b` differ but belong to the same OCR confusion class
// (after FoldCase): {l, 1, i, |}, {o, 0}, {s, 5}, {b, 8}.
bool AreOcrConfusable(char32_t a, char32_t b);

// Best local alignment score of `query` against `text` (both UTF-8), ≥ 0.
// Complexity: O(|query|·|text|) time, O(|query|) memory.
int LocalAlignmentScore(std::string_view query, std::string_view text,
                        const SearchOptions& options = {});

// One ranked landmark.
struct PlaceMatch {
  int index = 0;  // into the candidate list
  int score = 0;  // LocalAlignmentScore, ≥ 0
  // score / (match_score × |normalised query|) in [0, 1]: 1 = the query
  // occurs exactly; 0 for an empty query. A caller-side acceptance threshold
  // (e.g. ≥ 0.6) belongs here, since raw scores grow with query length.
  double normalized_score = 0.0;
  bool operator==(const PlaceMatch& o) const { return index == o.index && score == o.score; }
};

// Scores every candidate and returns them best first (higher score, then
// lower index — deterministic). `max_results` > 0 keeps only the best ones;
// 0 returns all candidates, including those scoring 0.
// Complexity: O(|query|·Σ|candidate|) plus normalising the candidates; use
// PlaceIndex to normalise them once for repeated queries.
std::vector<PlaceMatch> RankPlaces(std::string_view query,
                                   const std::vector<std::string>& candidates,
                                   const SearchOptions& options = {}, int max_results = 0);

// The candidate texts of a map, normalised once, for repeated queries.
class PlaceIndex {
 public:
  // `options` should pass Validate(). O(Σ|text|).
  explicit PlaceIndex(const std::vector<std::string>& texts, const SearchOptions& options = {});

  // As RankPlaces(query, texts, options, max_results).
  std::vector<PlaceMatch> Rank(std::string_view query, int max_results = 0) const;

  size_t size() const { return offsets_.size() - 1; }
  const SearchOptions& options() const { return options_; }

 private:
  SearchOptions options_;
  // All normalised texts back to back; text k is [offsets_[k], offsets_[k+1]).
  std::u32string chars_;
  std::vector<uint8_t> classes_;  // OCR confusion class per char (0 = none)
  std::vector<size_t> offsets_;
};

}  // namespace signmap::text
