#include "libs/text/metrics.h"

#include <algorithm>
#include <numeric>

#include "absl/strings/str_cat.h"

namespace signmap::text {
namespace {

std::vector<std::u32string> SplitTokens32(std::u32string_view text) {
  std::vector<std::u32string> tokens;
  std::u32string current;
  for (char32_t c : text) {
    if (IsWhitespace(c)) {
      if (!current.empty()) tokens.push_back(std::move(current));
      current.clear();
    } else {
      current.push_back(c);
    }
  }
  if (!current.empty()) tokens.push_back(std::move(current));
  return tokens;
}

}  // namespace

int EditDistance(std::u32string_view a, std::u32string_view b) {
  if (a.size() < b.size()) std::swap(a, b);  // the row runs along the shorter one
  const size_t m = b.size();
  std::vector<int> row(m + 1);
  std::iota(row.begin(), row.end(), 0);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];  // D[i-1][j-1]
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= m; ++j) {
      const int up = row[j];  // D[i-1][j]
      row[j] = std::min({up + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[m];
}

int EditDistance(std::string_view a, std::string_view b) {
  return EditDistance(DecodeUtf8(a), DecodeUtf8(b));
}

bool ExactMatch(std::string_view truth, std::string_view prediction,
                const NormalizeOptions& options) {
  return Normalize(DecodeUtf8(truth), options) == Normalize(DecodeUtf8(prediction), options);
}

double EditDistanceAccuracy::Accuracy(int k) const {
  if (sample_count == 0 || k < 0 || k >= static_cast<int>(within_count.size())) return 0.0;
  return static_cast<double>(within_count[k]) / sample_count;
}

absl::StatusOr<EditDistanceAccuracy> ComputeEditDistanceAccuracy(
    const std::vector<RecognitionSample>& samples, int max_distance,
    const NormalizeOptions& options) {
  if (max_distance < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_distance must be >= 0, got ", max_distance));
  }
  EditDistanceAccuracy result;
  result.sample_count = static_cast<int>(samples.size());
  result.within_count.assign(max_distance + 1, 0);
  for (const RecognitionSample& sample : samples) {
    const int d = EditDistance(Normalize(DecodeUtf8(sample.truth), options),
                               Normalize(DecodeUtf8(sample.prediction), options));
    result.distance_sum += d;
    for (int k = d; k <= max_distance; ++k) ++result.within_count[k];
  }
  return result;
}

std::vector<std::string> SplitTokens(std::string_view text) {
  std::vector<std::string> tokens;
  for (const std::u32string& token : SplitTokens32(DecodeUtf8(text))) {
    tokens.push_back(EncodeUtf8(token));
  }
  return tokens;
}

TokenCharacterAccuracy& TokenCharacterAccuracy::operator+=(const TokenCharacterAccuracy& other) {
  correct_characters += other.correct_characters;
  total_characters += other.total_characters;
  tokens.insert(tokens.end(), other.tokens.begin(), other.tokens.end());
  return *this;
}

TokenCharacterAccuracy ComputeTokenCharacterAccuracy(std::string_view reference,
                                                     std::string_view ocr_output,
                                                     const TokenCharacterAccuracyOptions& options) {
  const std::vector<std::u32string> reference_tokens = SplitTokens32(DecodeUtf8(reference));
  const std::vector<std::u32string> output_tokens = SplitTokens32(DecodeUtf8(ocr_output));
  std::vector<bool> consumed(output_tokens.size(), false);
  TokenCharacterAccuracy result;
  result.tokens.reserve(reference_tokens.size());
  for (const std::u32string& token : reference_tokens) {
    TokenResult verdict;
    verdict.token = EncodeUtf8(token);
    // "all characters and the blank will be counted": the blank is counted
    // for every token, the last one included (Table 2 totals 99, not 98).
    verdict.character_count = static_cast<int>(token.size()) + 1;
    for (size_t k = 0; k < output_tokens.size(); ++k) {
      if (consumed[k] || output_tokens[k] != token) continue;
      verdict.found = true;
      if (options.consume_matched_tokens) consumed[k] = true;
      break;
    }
    result.total_characters += verdict.character_count;
    if (verdict.found) result.correct_characters += verdict.character_count;
    result.tokens.push_back(std::move(verdict));
  }
  return result;
}

}  // namespace signmap::text
