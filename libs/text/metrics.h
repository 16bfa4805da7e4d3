// Recognition metrics for the OCR evaluation (DESIGN.md "Text recognition").
//
//  * EditDistance(): Levenshtein distance in code points.
//  * ExactMatch(): string-level accuracy after normalisation (paper 000
//    Table 2, paper 001 Tables III–IV "string-level accuracy").
//  * ComputeEditDistanceAccuracy(): share of reads within edit distance
//    0, 1, 2, … of the truth (paper 001 Table II).
//  * ComputeTokenCharacterAccuracy(): the token-level character accuracy of
//    paper 003 §4.3 (Table 2: 59/99 = 59.6 %).
//
// All strings are UTF-8 and measured in Unicode code points ("Müller" has 6
// characters; 'ü' → 'u' is one edit). Thread safety: all functions are pure.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/text/unicode.h"

namespace signmap::text {

// Levenshtein distance (unit-cost insertion, deletion, substitution) between
// the code points of a and b, compared exactly (normalise first if needed).
// Symmetric, 0 iff a == b, satisfies the triangle inequality.
// Complexity: O(|a|·|b|) time, O(min(|a|, |b|)) memory.
int EditDistance(std::string_view a, std::string_view b);
int EditDistance(std::u32string_view a, std::u32string_view b);

// True when `truth` and `prediction` are equal after Normalize(options). The
// default options ignore case and whitespace layout, not punctuation.
bool ExactMatch(std::string_view truth, std::string_view prediction,
                const NormalizeOptions& options = {});

// A ground-truth string and what the recogniser read for it.
struct RecognitionSample {
  std::string truth;       // UTF-8
  std::string prediction;  // UTF-8; empty when nothing was read
};

// Cumulative edit-distance accuracy over a set of samples (paper 001 Table II:
// "zero distance corresponds to the accuracy when requiring an exact match,
// and distance of one … when allowing one mistake").
struct EditDistanceAccuracy {
  int sample_count = 0;
  // within_count[k] = number of samples whose distance is ≤ k, for
  // k = 0 … max_distance; non-decreasing in k.
  std::vector<int> within_count;
  // Sum of all distances, for the mean edit distance.
  long long distance_sum = 0;

  // within_count[k] / sample_count in [0, 1]; 0 when there are no samples or
  // k is outside [0, max_distance].
  double Accuracy(int k) const;
  double MeanDistance() const {
    return sample_count > 0 ? static_cast<double>(distance_sum) / sample_count : 0.0;
  }
};

// Normalises truth and prediction with `options` (NormalizeOptions::Verbatim()
// for a strict comparison) and tallies their edit distances.
// Errors: INVALID_ARGUMENT when max_distance < 0.
absl::StatusOr<EditDistanceAccuracy> ComputeEditDistanceAccuracy(
    const std::vector<RecognitionSample>& samples, int max_distance = 2,
    const NormalizeOptions& options = {});

// Splits on runs of whitespace (IsWhitespace: blanks and line breaks),
// dropping empty tokens. Malformed UTF-8 becomes U+FFFD (see DecodeUtf8).
std::vector<std::string> SplitTokens(std::string_view text);

struct TokenCharacterAccuracyOptions {
  // Paper 003 compares "each token of the reference file … to each token in
  // the OCR output", so one output token may credit several equal reference
  // tokens (false, the paper's definition). true pairs tokens one-to-one: an
  // output token is consumed by the first reference token it matches, which
  // stops "Informatik" read once from crediting it twice.
  bool consume_matched_tokens = false;
};

// The verdict for one reference token.
struct TokenResult {
  std::string token;        // reference token, UTF-8
  bool found = false;       // an output token is exactly equal to it
  int character_count = 0;  // code points of the token + 1 for its blank
};

// Paper 003 §4.3, exactly: reference and output are split into tokens at
// blanks and line breaks; every reference token is worth its characters plus
// one for "the blank" — including the last token, which is why Table 2 has
// 99 characters although its reference text is 98 long — and is counted as
// correct when it equals (exactly, case- and punctuation-sensitive) some
// output token, otherwise not at all ("Bildverarbeitun" earns nothing for
// "Bildverarbeitung"). Output tokens that match nothing cost nothing.
struct TokenCharacterAccuracy {
  int correct_characters = 0;       // Σ character_count of found tokens
  int total_characters = 0;         // Σ character_count of all reference tokens
  std::vector<TokenResult> tokens;  // per reference token, in order

  // correct / total in [0, 1]; 0 when the reference has no tokens.
  double Accuracy() const {
    return total_characters > 0 ? static_cast<double>(correct_characters) / total_characters : 0.0;
  }
  // Accumulates another file's result (the paper's per-engine figures sum
  // characters over all test files); tokens are appended.
  TokenCharacterAccuracy& operator+=(const TokenCharacterAccuracy& other);
};

// Scores one OCR output against its reference. O(R·T) token comparisons for
// R reference and T output tokens (hash-free on purpose: both are tiny).
TokenCharacterAccuracy ComputeTokenCharacterAccuracy(
    std::string_view reference, std::string_view ocr_output,
    const TokenCharacterAccuracyOptions& options = {});

}  // namespace signmap::text
