#include "libs/text/unicode.h"

#include <random>
#include <string>

#include "gtest/gtest.h"

namespace signmap::text {
namespace {

TEST(Utf8Test, DecodesMultiByteSequences) {
  EXPECT_EQ(DecodeUtf8("Müller"), U"Müller");
  EXPECT_EQ(DecodeUtf8("Müller").size(), 6u);
  EXPECT_EQ(std::string("Müller").size(), 7u);
  EXPECT_EQ(DecodeUtf8("€"), U"\u20AC");
  EXPECT_EQ(DecodeUtf8("🚪"), U"\U0001F6AA");
  EXPECT_EQ(DecodeUtf8(""), U"");
  EXPECT_EQ(CodePointCount("Дом 512"), 7u);
}

TEST(Utf8Test, RoundTripsEveryScalarValueClass) {
  const std::u32string s = U"a\u007F\u0080\u07FF\u0800\uD7FF\uE000\uFFFD\U00010000\U0010FFFF";
  EXPECT_EQ(DecodeUtf8(EncodeUtf8(s)), s);
}

TEST(Utf8Test, MalformedInputBecomesReplacementCharacters) {
  const char32_t r = kReplacementCharacter;
  EXPECT_EQ(DecodeUtf8("a\xFF"
                       "b"),
            (std::u32string{'a', r, 'b'}));
  EXPECT_EQ(DecodeUtf8("\xC3"), (std::u32string{r}));                       // truncated
  EXPECT_EQ(DecodeUtf8("\xC3(x"), (std::u32string{r, '(', 'x'}));           // bad continuation
  EXPECT_EQ(DecodeUtf8("\xC0\xAF"), (std::u32string{r, r}));                // overlong '/'
  EXPECT_EQ(DecodeUtf8("\xED\xA0\x80"), (std::u32string{r, r, r}));         // surrogate U+D800
  EXPECT_EQ(DecodeUtf8("\xF4\x90\x80\x80"), (std::u32string{r, r, r, r}));  // > U+10FFFF
  EXPECT_EQ(DecodeUtf8("\xE2\x82"), (std::u32string{r}));                   // truncated 3-byte
  EXPECT_EQ(DecodeUtf8("\xE2\x82"
                       "x"),
            (std::u32string{r, 'x'}));
  // Encoding never produces invalid UTF-8 either.
  EXPECT_EQ(EncodeUtf8(std::u32string{0xD800, 0x110000}), "\xEF\xBF\xBD\xEF\xBF\xBD");
}

TEST(Utf8Test, RandomBytesNeverCrashAndReencodeToValidUtf8) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int trial = 0; trial < 1000; ++trial) {
    std::string bytes;
    for (int i = 0; i < 16; ++i) bytes.push_back(static_cast<char>(byte(rng)));
    const std::u32string decoded = DecodeUtf8(bytes);
    ASSERT_LE(decoded.size(), bytes.size());
    ASSERT_EQ(DecodeUtf8(EncodeUtf8(decoded)), decoded);
  }
}

TEST(FoldCaseTest, CoversLatinGreekCyrillic) {
  EXPECT_EQ(FoldCase('A'), U'a');
  EXPECT_EQ(FoldCase('z'), U'z');
  EXPECT_EQ(FoldCase('5'), U'5');
  EXPECT_EQ(FoldCase(U'Ü'), U'ü');
  EXPECT_EQ(FoldCase(U'×'), U'×');
  EXPECT_EQ(FoldCase(U'ß'), U'ß');
  EXPECT_EQ(FoldCase(U'Ł'), U'ł');
  EXPECT_EQ(FoldCase(U'Č'), U'č');
  EXPECT_EQ(FoldCase(U'Ž'), U'ž');
  EXPECT_EQ(FoldCase(U'Ÿ'), U'ÿ');
  EXPECT_EQ(FoldCase(U'Σ'), U'σ');
  EXPECT_EQ(FoldCase(U'Д'), U'д');
  EXPECT_EQ(FoldCase(U'Ё'), U'ё');
  EXPECT_EQ(FoldCase(U'中'), U'中');
}

TEST(NormalizeTest, Options) {
  const NormalizeOptions defaults;
  EXPECT_EQ(NormalizeUtf8("  Dr. John\n\tSMITH  ", defaults), "dr. john smith");
  NormalizeOptions search = defaults;
  search.remove_punctuation = true;
  EXPECT_EQ(NormalizeUtf8("  Dr. John\n\tSMITH  ", search), "dr john smith");
  EXPECT_EQ(NormalizeUtf8("Room\xC2\xA0"
                          "5–12",
                          search),
            "room 512");  // NBSP, en dash
  EXPECT_EQ(NormalizeUtf8(" . ", search), "");
  EXPECT_EQ(NormalizeUtf8("A  B", NormalizeOptions::Verbatim()), "A  B");
  EXPECT_EQ(NormalizeUtf8("", defaults), "");
}

}  // namespace
}  // namespace signmap::text
