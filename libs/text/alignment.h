// Semi-global Needleman–Wunsch alignment of two text readings and the merge
// rule of paper 001 §IV-C ("Map annotation and post-processing").
//
// A doorplate is photographed several times while the robot drives past, so
// the map receives duplicate reads ("Anna Weber", "Anna Weber") and reads cut
// at the image border ("John Sn", "in Smith"). Aligning two reads with free
// (or cheap) gaps at the string ends lets a suffix of one overlap a prefix of
// the other; the aligned columns are then merged into one string.
//
// Scoring (paper 001 footnote 5): match +2, mismatch −1, interior insertion or
// deletion −1 per character. The paper disagrees with itself about gaps at the
// ends of the strings: the text says "no penalties for gaps at the beginnings
// or ends", footnote 5 says −2. `AlignmentOptions::end_gap_score` selects the
// reading (0 by default, see PaperText() / PaperFootnote5()); with −2 a read
// cut at the border cannot overlap another read, so partial reads are no
// longer merged (measured in alignment_test.cc and text_bench.cc).
//
// All strings are UTF-8 and aligned per Unicode code point (see unicode.h);
// indices in the results count code points, not bytes.
//
// Thread safety: all functions are pure and may be called concurrently.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"

namespace signmap::text {

// The score checks every alignment here shares (AlignmentOptions and
// search.h's SearchOptions): match_score > 0, mismatch_score < match_score,
// gap_score <= 0. OK, or INVALID_ARGUMENT naming the first field out of range.
absl::Status ValidateScores(int match_score, int mismatch_score, int gap_score);

// Scores of the alignment. Scores are integers so that results, ties and the
// merge threshold are exact and platform independent.
struct AlignmentOptions {
  // Score of two equal characters (paper 001 footnote 5: +2). Must be > 0.
  int match_score = 2;
  // Score of two different characters (footnote 5: −1). Must be < match_score.
  int mismatch_score = -1;
  // Score per character of an insertion/deletion inside the alignment, i.e.
  // with characters of the other string on both sides (footnote 5: −1). ≤ 0.
  int gap_score = -1;
  // Score per character of a leading or trailing gap run, i.e. a character of
  // one string aligned before the first or after the last character of the
  // other. 0 = the paper's text ("no penalties for gaps at the beginnings or
  // ends"), which is what lets partial reads overlap; −2 = footnote 5. ≤ 0.
  int end_gap_score = 0;
  // false: 'S' and 's' match (doorplates mix case freely and OCR confuses
  // case); merging keeps the original case of the chosen character.
  bool case_sensitive = false;

  // OK, or INVALID_ARGUMENT naming the first field out of range.
  absl::Status Validate() const;

  // The paper's text: end gaps free (the default).
  static AlignmentOptions PaperText();
  // Footnote 5: end gaps cost −2 per character.
  static AlignmentOptions PaperFootnote5();
};

// Marks the gapped side of an alignment column.
inline constexpr int kGap = -1;

// One column of an alignment: code-point indices into a and b, or kGap.
// Never both kGap.
struct AlignedPair {
  int a = kGap;
  int b = kGap;
  bool operator==(const AlignedPair& o) const { return a == o.a && b == o.b; }
};

// An optimal semi-global alignment.
struct Alignment {
  int score = 0;
  // Columns from left to right; every index of a and of b appears exactly once,
  // in increasing order.
  std::vector<AlignedPair> pairs;
  // a and b with '-' inserted at the gaps, for display and logs (a real '-'
  // in the text is indistinguishable there; `pairs` is authoritative).
  std::string gapped_a;
  std::string gapped_b;
};

// Computes an optimal alignment of a and b under `options` (which should pass
// Validate(); invalid options give a well-defined but meaningless result).
// Among equally good alignments the traceback from the end prefers, per
// column, a match/mismatch over a gap in b over a gap in a, so results are
// deterministic. Empty strings are fine (score = end gaps of the other).
// Complexity: O(|a|·|b|) time and O(|a|·|b|) bytes for the traceback
// (1 byte per cell: 4 MB for two 2,000-character strings).
Alignment AlignSemiGlobal(std::string_view a, std::string_view b,
                          const AlignmentOptions& options = {});
Alignment AlignSemiGlobal(std::u32string_view a, std::u32string_view b,
                          const AlignmentOptions& options = {});

// Only the optimal score of AlignSemiGlobal: O(|a|·|b|) time, O(min(|a|,|b|))
// memory. Use it to screen merge candidates before aligning.
int SemiGlobalScore(std::string_view a, std::string_view b, const AlignmentOptions& options = {});
int SemiGlobalScore(std::u32string_view a, std::u32string_view b,
                    const AlignmentOptions& options = {});

// Result of merging two reads.
struct MergedString {
  std::string text;  // UTF-8
  int score = 0;     // score of the alignment the merge followed
};

// Merges two reads of the same sign along their optimal alignment
// (paper 001 §IV-C). Per column:
//  * both characters equal (case-sensitively): that character;
//  * otherwise (a mismatch, or a case-insensitive match in different case):
//    the character farther from the nearer end of its own string, since
//    characters near a crop border are the unreliable ones — distance of
//    index i in a string of length n is min(i, n − 1 − i); ties keep a's;
//  * a gap: the character of the string that has one, so the overlap of two
//    partial reads becomes their union ("John Sn" + "in Smith" → "John Smith").
// Merging a string with itself returns it unchanged. The merge is always
// performed; deciding whether two reads belong together (score ≥ 4 in the
// paper) is the caller's job, using the returned score.
// Complexity: that of AlignSemiGlobal.
MergedString MergeStrings(std::string_view a, std::string_view b,
                          const AlignmentOptions& options = {});
// The column rule above applied to a precomputed alignment of a and b.
std::u32string MergeAligned(std::u32string_view a, std::u32string_view b,
                            const Alignment& alignment);

}  // namespace signmap::text
