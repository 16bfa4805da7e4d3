#include "libs/text/metrics.h"

#include <random>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace signmap::text {
namespace {

using ::testing::ElementsAre;

// Paper 003 §4.3, figure 8: the reference data of the doorplate and the
// OCRopus output for it.
constexpr char kPaper003Reference[] =
    "P 0.20 Labor Robotik u. Bildverarbeitung Bereich Allgemeine Mikroinformatik "
    "Fachbereich Informatik";
constexpr char kPaper003Ocropus[] =
    "Labor Robotik u. Bildverarbeitun Bereich Allgemeine Nlikroinformatik Fachbereich "
    "Informatik";

TEST(EditDistanceTest, KnownValues) {
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(EditDistance("", ""), 0);
  EXPECT_EQ(EditDistance("", "abc"), 3);
  EXPECT_EQ(EditDistance("abc", ""), 3);
  EXPECT_EQ(EditDistance("Room 512", "Room 512"), 0);
  EXPECT_EQ(EditDistance("Room 512", "Room 5l2"), 1);
  EXPECT_EQ(EditDistance("Room 512", "room 512"), 1);  // exact: normalise first if needed
  EXPECT_EQ(EditDistance("flaw", "lawn"), 2);
}

TEST(EditDistanceTest, CountsCodePointsNotBytes) {
  EXPECT_EQ(EditDistance("Müller", "Muller"), 1);  // 2 bytes differ, 1 character
  EXPECT_EQ(EditDistance("Müller", ""), 6);
  EXPECT_EQ(EditDistance("Straße", "Strasse"), 2);
  EXPECT_EQ(EditDistance("Иванов", "Иванова"), 1);
  EXPECT_EQ(EditDistance("🚪 512", "512"), 2);  // a 4-byte emoji is one character
}

TEST(EditDistanceTest, RandomizedMetricProperties) {
  std::mt19937 rng(13);
  const std::u32string alphabet = U"abcäöü12 ";
  std::uniform_int_distribution<size_t> pick(0, alphabet.size() - 1);
  std::uniform_int_distribution<int> length(0, 12);
  auto random_text = [&] {
    std::u32string s;
    for (int i = length(rng); i > 0; --i) s.push_back(alphabet[pick(rng)]);
    return s;
  };
  for (int trial = 0; trial < 500; ++trial) {
    const std::u32string a = random_text(), b = random_text(), c = random_text();
    const int ab = EditDistance(a, b), ba = EditDistance(b, a);
    ASSERT_EQ(ab, ba);                                       // symmetric
    ASSERT_EQ(EditDistance(a, a), 0);                        // identity
    ASSERT_EQ(ab == 0, a == b);                              // 0 only for equal strings
    ASSERT_LE(EditDistance(a, c), ab + EditDistance(b, c));  // triangle inequality
    ASSERT_GE(ab, std::abs(static_cast<int>(a.size()) - static_cast<int>(b.size())));
    ASSERT_LE(ab, static_cast<int>(std::max(a.size(), b.size())));
    ASSERT_EQ(EditDistance(EncodeUtf8(a), EncodeUtf8(b)), ab);  // UTF-8 overload agrees
  }
}

TEST(EditDistanceTest, VeryLongStrings) {
  const std::string a(3000, 'a');
  std::string b = a;
  b[1500] = 'b';
  b.erase(10, 5);
  EXPECT_EQ(EditDistance(a, b), 6);
  EXPECT_EQ(EditDistance(a, a), 0);
}

TEST(ExactMatchTest, NormalisationOptions) {
  EXPECT_TRUE(ExactMatch("Room 512", "room  512"));
  EXPECT_TRUE(ExactMatch(" Room\n512 ", "ROOM 512"));
  EXPECT_TRUE(ExactMatch("MÜLLER", "müller"));
  EXPECT_FALSE(ExactMatch("Room 512", "Room 5l2"));
  EXPECT_FALSE(ExactMatch("0.20", "020"));  // punctuation counts by default
  NormalizeOptions no_punctuation;
  no_punctuation.remove_punctuation = true;
  EXPECT_TRUE(ExactMatch("0.20", "020", no_punctuation));
  EXPECT_FALSE(ExactMatch("Room 512", "room 512", NormalizeOptions::Verbatim()));
  EXPECT_TRUE(ExactMatch("", ""));
  EXPECT_TRUE(ExactMatch("", "   "));
}

TEST(EditDistanceAccuracyTest, CumulativeWithinDistance) {
  const std::vector<RecognitionSample> samples = {
      {"Room 512", "Room 512"},      // 0
      {"Room 512", "room 512"},      // 0 after case folding
      {"Anna Weber", "Anna Wcber"},  // 1
      {"Müller", "Mueller"},         // 2
      {"Kitchen", ""},               // 7: nothing read
  };
  const auto accuracy = ComputeEditDistanceAccuracy(samples);
  ASSERT_TRUE(accuracy.ok());
  EXPECT_EQ(accuracy->sample_count, 5);
  EXPECT_THAT(accuracy->within_count, ElementsAre(2, 3, 4));
  EXPECT_DOUBLE_EQ(accuracy->Accuracy(0), 0.4);
  EXPECT_DOUBLE_EQ(accuracy->Accuracy(1), 0.6);
  EXPECT_DOUBLE_EQ(accuracy->Accuracy(2), 0.8);
  EXPECT_EQ(accuracy->Accuracy(3), 0.0);  // beyond max_distance
  EXPECT_DOUBLE_EQ(accuracy->MeanDistance(), 10.0 / 5);

  const auto strict = ComputeEditDistanceAccuracy(samples, 0, NormalizeOptions::Verbatim());
  ASSERT_TRUE(strict.ok());
  EXPECT_THAT(strict->within_count, ElementsAre(1));
}

TEST(EditDistanceAccuracyTest, EmptyAndInvalid) {
  const auto empty = ComputeEditDistanceAccuracy({});
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->sample_count, 0);
  EXPECT_EQ(empty->Accuracy(0), 0.0);
  EXPECT_EQ(empty->MeanDistance(), 0.0);
  EXPECT_EQ(ComputeEditDistanceAccuracy({}, -1).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// Paper 003 Table 2: "As a result 59/99 = 59,6% of the characters are correct."
TEST(TokenCharacterAccuracyTest, Paper003Table2WorkedExample) {
  const TokenCharacterAccuracy result =
      ComputeTokenCharacterAccuracy(kPaper003Reference, kPaper003Ocropus);
  EXPECT_EQ(result.correct_characters, 59);
  EXPECT_EQ(result.total_characters, 99);
  EXPECT_NEAR(100.0 * result.Accuracy(), 59.6, 0.05);

  // Row by row as printed in Table 2.
  struct Row {
    const char* token;
    bool found;
    int count;
  };
  const std::vector<Row> table2 = {
      {"P", false, 2},           {"0.20", false, 5},       {"Labor", true, 6},
      {"Robotik", true, 8},      {"u.", true, 3},          {"Bildverarbeitung", false, 17},
      {"Bereich", true, 8},      {"Allgemeine", true, 11}, {"Mikroinformatik", false, 16},
      {"Fachbereich", true, 12}, {"Informatik", true, 11},
  };
  ASSERT_EQ(result.tokens.size(), table2.size());
  for (size_t i = 0; i < table2.size(); ++i) {
    EXPECT_EQ(result.tokens[i].token, table2[i].token);
    EXPECT_EQ(result.tokens[i].found, table2[i].found) << table2[i].token;
    EXPECT_EQ(result.tokens[i].character_count, table2[i].count) << table2[i].token;
  }
  // 99 is not the length of the reference (98): every token, the last one
  // included, is worth one blank.
  EXPECT_EQ(CodePointCount(kPaper003Reference), 98u);
  // The one-to-one variant changes nothing here (no repeated tokens).
  TokenCharacterAccuracyOptions one_to_one;
  one_to_one.consume_matched_tokens = true;
  EXPECT_EQ(ComputeTokenCharacterAccuracy(kPaper003Reference, kPaper003Ocropus, one_to_one)
                .correct_characters,
            59);
}

TEST(TokenCharacterAccuracyTest, LineBreaksSeparateTokensLikeBlanks) {
  const TokenCharacterAccuracy result = ComputeTokenCharacterAccuracy(
      "P 0.20\nLabor Robotik u.\r\nBildverarbeitung\n\nBereich Allgemeine Mikroinformatik\t"
      "Fachbereich Informatik\n",
      "Labor Robotik\nu. Bildverarbeitun Bereich\n Allgemeine Nlikroinformatik  Fachbereich "
      "Informatik");
  EXPECT_EQ(result.correct_characters, 59);
  EXPECT_EQ(result.total_characters, 99);
}

TEST(TokenCharacterAccuracyTest, TokenMatchIsExact) {
  EXPECT_EQ(ComputeTokenCharacterAccuracy("Room 512", "room 512").correct_characters, 4);
  EXPECT_EQ(ComputeTokenCharacterAccuracy("Room 512", "Room, 512").correct_characters, 4);
  // Order does not matter and extra output tokens cost nothing.
  const TokenCharacterAccuracy shuffled =
      ComputeTokenCharacterAccuracy("Anna Weber", "Weber EXIT Anna");
  EXPECT_EQ(shuffled.correct_characters, 11);
  EXPECT_EQ(shuffled.total_characters, 11);
  EXPECT_DOUBLE_EQ(shuffled.Accuracy(), 1.0);
}

TEST(TokenCharacterAccuracyTest, RepeatedReferenceTokens) {
  // The paper compares each reference token with all output tokens, so one
  // read "Informatik" credits both; the one-to-one option credits one.
  EXPECT_EQ(ComputeTokenCharacterAccuracy("Informatik Informatik", "Informatik").correct_characters,
            22);
  TokenCharacterAccuracyOptions one_to_one;
  one_to_one.consume_matched_tokens = true;
  EXPECT_EQ(ComputeTokenCharacterAccuracy("Informatik Informatik", "Informatik", one_to_one)
                .correct_characters,
            11);
  EXPECT_EQ(
      ComputeTokenCharacterAccuracy("Informatik Informatik", "Informatik Informatik", one_to_one)
          .correct_characters,
      22);
}

TEST(TokenCharacterAccuracyTest, EmptyInputsUtf8AndAccumulation) {
  const TokenCharacterAccuracy empty = ComputeTokenCharacterAccuracy("", "anything");
  EXPECT_EQ(empty.total_characters, 0);
  EXPECT_EQ(empty.Accuracy(), 0.0);
  EXPECT_TRUE(empty.tokens.empty());
  const TokenCharacterAccuracy nothing_read = ComputeTokenCharacterAccuracy("Room 512", "");
  EXPECT_EQ(nothing_read.correct_characters, 0);
  EXPECT_EQ(nothing_read.total_characters, 9);
  const TokenCharacterAccuracy umlaut = ComputeTokenCharacterAccuracy("Prof. Müller", "Müller");
  EXPECT_EQ(umlaut.tokens[1].character_count, 7);  // 6 code points + blank
  EXPECT_EQ(umlaut.correct_characters, 7);
  EXPECT_EQ(umlaut.total_characters, 13);

  TokenCharacterAccuracy total;
  total += ComputeTokenCharacterAccuracy(kPaper003Reference, kPaper003Ocropus);
  total += nothing_read;
  EXPECT_EQ(total.correct_characters, 59);
  EXPECT_EQ(total.total_characters, 108);
  EXPECT_EQ(total.tokens.size(), 13u);
}

TEST(SplitTokensTest, SplitsOnUnicodeWhitespace) {
  EXPECT_THAT(SplitTokens("  Room\t512\nEast\xC2\xA0Wing  "),
              ElementsAre("Room", "512", "East", "Wing"));
  EXPECT_TRUE(SplitTokens("").empty());
  EXPECT_TRUE(SplitTokens(" \n\t ").empty());
}

}  // namespace
}  // namespace signmap::text
