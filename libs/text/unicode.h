// Unicode plumbing shared by the string algorithms in signmap::text.
//
// Every algorithm in this library (alignment, merging, search, metrics)
// operates on Unicode code points, not on bytes: "Müller" has six characters,
// an OCR error that turns 'ü' into 'u' is one substitution, and a merge never
// splits a multi-byte sequence. Public APIs take and return UTF-8
// (`std::string` / `std::string_view`); internally text is decoded to
// `std::u32string` with `DecodeUtf8()`.
//
// Case folding and character classes are deliberately small, table-free
// approximations of the Unicode database covering what doorplates in Europe
// and North America carry: ASCII, Latin-1, Latin Extended-A, Greek and
// Cyrillic. Characters outside these blocks are left unchanged by
// `FoldCase()` and are neither whitespace nor punctuation.
//
// All functions are pure and thread-safe.
#pragma once

#include <string>
#include <string_view>

namespace signmap::text {

// The replacement character substituted for malformed UTF-8.
inline constexpr char32_t kReplacementCharacter = 0xFFFD;

// Decodes UTF-8 into code points. Malformed input (invalid lead or
// continuation bytes, truncated sequences, overlong encodings, surrogates,
// values above U+10FFFF) never fails: each maximal invalid subsequence becomes
// one U+FFFD, so OCR output with stray bytes still aligns. O(bytes).
std::u32string DecodeUtf8(std::string_view utf8);

// Encodes code points as UTF-8. Surrogates and values above U+10FFFF are
// written as U+FFFD. O(code points).
std::string EncodeUtf8(std::u32string_view code_points);
// Appends one code point (same rules) to `out`.
void AppendUtf8(char32_t code_point, std::string* out);

// Number of code points in `utf8` (as DecodeUtf8 would produce).
size_t CodePointCount(std::string_view utf8);

// Simple (one-to-one) lower-case folding: 'A'→'a', 'Ü'→'ü', 'Ł'→'ł', 'Σ'→'σ',
// 'Д'→'д'. 'ß' and characters outside the covered blocks map to themselves,
// so folding never changes the length of a string.
char32_t FoldCase(char32_t c);

// True for ASCII whitespace (space, \t, \n, \v, \f, \r), U+0085, no-break
// space U+00A0, U+1680, U+2000–U+200A, U+2028, U+2029, U+202F, U+205F, U+3000.
bool IsWhitespace(char32_t c);

// True for ASCII punctuation and symbols (!"#$%&'()*+,-./:;<=>?@[\]^_`{|}~),
// Latin-1 punctuation (¡ § « ¶ · » ¿ and similar) and General Punctuation
// (U+2010–U+2027, U+2030–U+205E: dashes, curly quotes, bullets, …).
bool IsPunctuation(char32_t c);

// How text is canonicalised before it is compared. The defaults suit
// comparing OCR output with ground truth: case and spacing do not matter,
// punctuation does ("0.20" stays distinct from "020").
struct NormalizeOptions {
  // Apply FoldCase() to every character.
  bool fold_case = true;
  // Drop punctuation characters (IsPunctuation) entirely: "Dr." → "Dr",
  // "5-12" → "512". Dropping (rather than replacing by a blank) keeps
  // "Smith,John" searchable as one token; whitespace is handled separately.
  bool remove_punctuation = false;
  // Replace every run of whitespace by one U+0020 and trim both ends, so
  // line breaks and double blanks from the OCR layout do not count.
  bool collapse_whitespace = true;

  // Every option off: text is compared exactly as given.
  static NormalizeOptions Verbatim() { return {false, false, false}; }
};

// Applies `options` to decoded text. O(length); the result is never longer.
std::u32string Normalize(std::u32string_view text, const NormalizeOptions& options);
// Convenience: DecodeUtf8 → Normalize → EncodeUtf8.
std::string NormalizeUtf8(std::string_view utf8, const NormalizeOptions& options);

}  // namespace signmap::text
