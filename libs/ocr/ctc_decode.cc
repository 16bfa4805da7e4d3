#include "libs/ocr/ctc_decode.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"

namespace signmap::ocr {
namespace {

bool IsAsciiLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool IsAsciiUpper(char c) { return c >= 'A' && c <= 'Z'; }
bool IsAsciiDigit(char c) { return c >= '0' && c <= '9'; }

// "R0om" -> "Room", "5O2" -> "502". Neighbours are bytes; multi-byte UTF-8
// never matches the ASCII tests, so non-Latin text is left alone.
void FixZeroOConfusion(std::string& text) {
  for (size_t i = 1; i + 1 < text.size(); ++i) {
    const char l = text[i - 1];
    const char r = text[i + 1];
    if (text[i] == '0' && IsAsciiLetter(l) && IsAsciiLetter(r)) {
      text[i] = IsAsciiUpper(l) && IsAsciiUpper(r) ? 'O' : 'o';
    } else if ((text[i] == 'o' || text[i] == 'O') && IsAsciiDigit(l) && IsAsciiDigit(r)) {
      text[i] = '0';
    }
  }
}

// The ASCII character of a fullwidth form ("５" U+FF15 -> '5', "Ｓ" -> 'S'),
// or 0 when `symbol` is not one code point of U+FF01..U+FF5E.
char FullwidthToAscii(const std::string& symbol) {
  if (symbol.size() != 3) return 0;
  const auto b = [&symbol](int i) { return static_cast<unsigned char>(symbol[i]); };
  if (b(0) != 0xEF || (b(1) & 0xC0) != 0x80 || (b(2) & 0xC0) != 0x80) return 0;
  const int code = ((b(0) & 0x0F) << 12) | ((b(1) & 0x3F) << 6) | (b(2) & 0x3F);
  if (code < 0xFF01 || code > 0xFF5E) return 0;
  return static_cast<char>(code - 0xFEE0);
}

}  // namespace

const char* const kDigitLookAlikes[10] = {
    "O o D Q",    // 0
    "I l i | !",  // 1
    "Z z",        // 2
    "",           // 3
    "",           // 4
    "S s $",      // 5
    "G b",        // 6
    "T",          // 7
    "B &",        // 8
    "g q",        // 9
};

void IndexDigitClasses(CtcCharset* charset) {
  charset->digit_classes.clear();
  charset->digit_lookalike_classes.clear();
  std::vector<int> digit_of_class(charset->symbols.size(), -1);
  for (char d = '0'; d <= '9'; ++d) {
    for (size_t c = 1; c < charset->symbols.size(); ++c) {
      if (static_cast<int>(c) == charset->space_class) continue;
      if (charset->symbols[c].size() == 1 && charset->symbols[c][0] == d) {
        digit_of_class[c] = static_cast<int>(charset->digit_classes.size());
        charset->digit_classes.push_back(static_cast<int>(c));
        break;
      }
    }
  }
  charset->digit_lookalike_classes.resize(charset->digit_classes.size());
  for (size_t c = 1; c < charset->symbols.size(); ++c) {
    if (static_cast<int>(c) == charset->space_class || digit_of_class[c] >= 0) continue;
    const std::string& sym = charset->symbols[c];
    char ascii = sym.size() == 1 ? sym[0] : FullwidthToAscii(sym);
    if (ascii == 0 || ascii == ' ') continue;
    for (size_t k = 0; k < charset->digit_classes.size(); ++k) {
      const char d = charset->symbols[charset->digit_classes[k]][0];
      const std::string look = kDigitLookAlikes[d - '0'];
      // The fullwidth digit itself, or a look-alike (ASCII or fullwidth).
      const bool same_digit = sym.size() > 1 && ascii == d;
      bool lookalike = false;
      for (size_t i = 0; i < look.size(); i += 2) lookalike |= look[i] == ascii;
      if (same_digit || lookalike) charset->digit_lookalike_classes[k].push_back(static_cast<int>(c));
    }
  }
}

absl::Status CtcDecodeOptions::Validate() const {
  if (!(space_probability_threshold > 0.0f && space_probability_threshold <= 1.0f)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "space_probability_threshold must be in (0, 1], got ", space_probability_threshold));
  }
  if (!(digit_min_probability >= 0.0f && digit_min_probability <= 1.0f)) {
    return absl::InvalidArgumentError(
        absl::StrCat("digit_min_probability must be in [0, 1], got ", digit_min_probability));
  }
  return absl::OkStatus();
}

namespace {

// One symbol of a greedy pass: its text, the maximum probability over its
// run (negative for a space inferred from a blank step) and the steps it
// spans.
struct Emitted {
  std::string text;
  float probability = 0.0f;
  int first_step = 0;
  int last_step = 0;
  bool is_space() const { return text == " "; }
};

// Greedy CTC over steps [begin, end). Restricted to the blank and the digits
// when `digits`; otherwise spaces come from the space class and from blank
// steps with p(space) above the threshold, at most one per gap, never first.
std::vector<Emitted> GreedyPass(const cv::Mat& probabilities, const CtcCharset& charset,
                                const CtcDecodeOptions& options, bool digits, int begin, int end) {
  const int num_classes = probabilities.cols;
  const int blank = charset.blank_class;
  const int space = charset.space_class;
  constexpr int kNone = -1;  // a step that emits nothing but breaks a run
  std::vector<Emitted> out;
  const auto last_is_space = [&out] { return out.empty() || out.back().is_space(); };
  int prev = kNone;
  for (int t = begin; t < end; ++t) {
    const float* row = probabilities.ptr<float>(t);
    int best = blank;
    float best_p = row[blank];  // of `best`; a digit's with its look-alikes
    if (digits) {
      const bool fold = options.fold_digit_lookalikes &&
                        charset.digit_lookalike_classes.size() == charset.digit_classes.size();
      for (size_t k = 0; k < charset.digit_classes.size(); ++k) {
        float p = row[charset.digit_classes[k]];
        if (fold) {
          for (int c : charset.digit_lookalike_classes[k]) p += row[c];
        }
        if (p > best_p) {
          best = charset.digit_classes[k];
          best_p = p;
        }
      }
      if (best != blank && best_p < options.digit_min_probability) {
        prev = kNone;
        continue;
      }
    } else {
      best = static_cast<int>(std::max_element(row, row + num_classes) - row);
      best_p = row[best];
    }
    if (best == blank) {
      if (!digits && space >= 0 && !last_is_space() &&
          row[space] > options.space_probability_threshold) {
        out.push_back({" ", -1.0f, t, t});
      }
      prev = blank;
      continue;
    }
    if (best == prev) {  // same symbol, same run
      out.back().probability = std::max(out.back().probability, best_p);
      out.back().last_step = t;
      continue;
    }
    prev = best;
    if (best == space) {
      if (last_is_space()) {
        prev = kNone;  // an ignored space must not extend the previous run
        continue;
      }
      out.push_back({" ", row[best], t, t});
      continue;
    }
    out.push_back({charset.symbols[best], best_p, t, t});
  }
  while (!out.empty() && out.back().is_space()) out.pop_back();
  return out;
}

bool HasAsciiDigit(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](char c) { return IsAsciiDigit(c); });
}

}  // namespace

absl::StatusOr<CtcDecoded> CtcGreedyDecodeWords(const cv::Mat& probabilities,
                                                const CtcCharset& charset,
                                                const CtcDecodeOptions& options,
                                                bool digits_only) {
  RETURN_IF_ERROR(options.Validate());
  const int num_classes = static_cast<int>(charset.symbols.size());
  if (probabilities.type() != CV_32FC1 || probabilities.dims != 2 ||
      probabilities.cols != num_classes) {
    return absl::InvalidArgumentError(
        absl::StrCat("CtcGreedyDecode: expected T x ", num_classes, " CV_32FC1 probabilities"));
  }
  const std::vector<Emitted> symbols =
      GreedyPass(probabilities, charset, options, /*digits=*/false, 0, probabilities.rows);

  CtcDecoded decoded;
  std::vector<float> probs;  // every emitted symbol's, for the line confidence
  // Appends the symbols [first, last] of one pass as a word (or, digits-only,
  // to the single word), keeping their steps and probabilities.
  const auto add_word = [&](const std::vector<Emitted>& pass, size_t first, size_t last,
                            std::string text, CtcWord* into) {
    if (into == nullptr) {
      decoded.words.emplace_back();
      into = &decoded.words.back();
      into->first_step = pass[first].first_step;
    }
    into->text += text;
    into->last_step = pass[last].last_step;
    for (size_t k = first; k <= last; ++k) {
      if (pass[k].probability >= 0.0f) probs.push_back(pass[k].probability);
    }
  };
  std::vector<std::vector<float>> word_probs;  // per decoded.words entry
  size_t i = 0;
  while (i < symbols.size()) {
    if (symbols[i].is_space()) {
      // A space read from the space class counts toward the line's
      // confidence (one inferred from a blank step has probability -1).
      if (!digits_only && symbols[i].probability >= 0.0f) probs.push_back(symbols[i].probability);
      ++i;
      continue;
    }
    size_t j = i;
    std::string word;
    while (j < symbols.size() && !symbols[j].is_space()) word += symbols[j++].text;
    // Same result as fixing the whole line: the fix never looks across a
    // space.
    if (options.fix_zero_o_confusion) FixZeroOConfusion(word);
    const size_t before = probs.size();
    if (!digits_only) {
      add_word(symbols, i, j - 1, std::move(word), nullptr);
      word_probs.emplace_back(probs.begin() + before, probs.end());
    } else if (HasAsciiDigit(word)) {
      // Digits only: a word that reads as letters only ("Room", also "R0om"
      // after the 0/o fix) is dropped; a word with a digit ("512", "S12",
      // "5l2") is decoded again over its steps with the argmax restricted
      // to the digits, which turns the letter confusions into digits. The
      // digits of every such word form one word (the text has no spaces).
      const std::vector<Emitted> digits =
          GreedyPass(probabilities, charset, options, /*digits=*/true, symbols[i].first_step,
                     symbols[j - 1].last_step + 1);
      if (!digits.empty()) {
        std::string text;
        for (const Emitted& d : digits) text += d.text;
        CtcWord* into = decoded.words.empty() ? nullptr : &decoded.words.back();
        add_word(digits, 0, digits.size() - 1, std::move(text), into);
        if (word_probs.empty()) word_probs.emplace_back();
        word_probs.back().insert(word_probs.back().end(), probs.begin() + before, probs.end());
      }
    }
    i = j;
  }

  const auto mean = [](const std::vector<float>& v) {
    double sum = 0.0;
    for (float p : v) sum += p;
    return v.empty() ? 0.0f : std::clamp(static_cast<float>(sum / v.size()), 0.0f, 1.0f);
  };
  for (size_t w = 0; w < decoded.words.size(); ++w) {
    decoded.words[w].confidence = mean(word_probs[w]);
    if (!decoded.text.text.empty() && !digits_only) decoded.text.text += ' ';
    decoded.text.text += decoded.words[w].text;
  }
  if (!decoded.text.text.empty()) decoded.text.confidence = mean(probs);
  return decoded;
}

absl::StatusOr<RecognizedText> CtcGreedyDecode(const cv::Mat& probabilities,
                                               const CtcCharset& charset,
                                               const CtcDecodeOptions& options, bool digits_only) {
  ASSIGN_OR_RETURN(CtcDecoded decoded,
                   CtcGreedyDecodeWords(probabilities, charset, options, digits_only));
  return std::move(decoded.text);
}

}  // namespace signmap::ocr
