#include "libs/semantic_map/map_types.h"

#include <string>
#include <vector>

#include "libs/text/unicode.h"

namespace signmap::semantic_map {
namespace {

bool IsDigit(char32_t c) { return c >= U'0' && c <= U'9'; }
// Letters, approximately: characters that case folding changes or that fold
// to themselves while not being digits, spaces or punctuation.
bool IsLetter(char32_t c) {
  return !IsDigit(c) && !text::IsWhitespace(c) && !text::IsPunctuation(c);
}
bool IsUpper(char32_t c) { return text::FoldCase(c) != c; }

// "512", "512a", "0.20" (punctuation is dropped before this check).
bool IsNumberToken(const std::u32string& token) {
  size_t digits = 0;
  while (digits < token.size() && IsDigit(token[digits])) ++digits;
  return digits > 0 &&
         (digits == token.size() || (digits + 1 == token.size() && IsLetter(token.back())));
}

bool IsRoomWord(const std::u32string& token) {
  std::u32string folded;
  for (const char32_t c : token) folded.push_back(text::FoldCase(c));
  return folded == U"room" || folded == U"rm" || folded == U"no" || folded == U"nr" ||
         folded == U"raum" || folded == U"zimmer";
}

}  // namespace

LandmarkKind ClassifyLandmarkText(absl::string_view utf8) {
  // Tokens split at whitespace, punctuation removed.
  std::vector<std::u32string> tokens(1);
  for (const char32_t c : text::DecodeUtf8(std::string_view(utf8.data(), utf8.size()))) {
    if (text::IsWhitespace(c)) {
      if (!tokens.back().empty()) tokens.emplace_back();
    } else if (!text::IsPunctuation(c)) {
      tokens.back().push_back(c);
    }
  }
  if (tokens.back().empty()) tokens.pop_back();
  if (tokens.empty()) return LandmarkKind::kOther;
  int numbers = 0, room_words = 0, capitalised = 0;
  for (const std::u32string& token : tokens) {
    if (IsNumberToken(token)) {
      ++numbers;
    } else if (IsRoomWord(token)) {
      ++room_words;
    }
    if (IsLetter(token[0]) && IsUpper(token[0])) ++capitalised;
  }
  if (numbers > 0 && numbers + room_words == static_cast<int>(tokens.size())) {
    return LandmarkKind::kRoomNumber;
  }
  if (capitalised > 0) return LandmarkKind::kName;
  return LandmarkKind::kOther;
}

absl::string_view LandmarkKindName(LandmarkKind kind) {
  switch (kind) {
    case LandmarkKind::kRoomNumber:
      return "room_number";
    case LandmarkKind::kName:
      return "name";
    case LandmarkKind::kOther:
      return "other";
    default:
      return "unspecified";
  }
}

}  // namespace signmap::semantic_map
