#include "libs/text/search.h"

#include <random>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace signmap::text {
namespace {

std::vector<std::string> RoomsFrom501To530() {
  std::vector<std::string> rooms;
  for (int number = 501; number <= 530; ++number) rooms.push_back("Room " + std::to_string(number));
  return rooms;
}

SearchOptions WithoutConfusions() {
  SearchOptions options;
  options.use_ocr_confusions = false;
  return options;
}

TEST(SearchOptionsTest, DefaultsAreValidAndValidateRejectsNonsense) {
  EXPECT_TRUE(SearchOptions{}.Validate().ok());
  SearchOptions o;
  o.match_score = 0;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.mismatch_score = 3;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.gap_score = 1;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.confusion_score = 3;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
}

TEST(LocalAlignmentScoreTest, SubstringGetsFullScore) {
  EXPECT_EQ(LocalAlignmentScore("smith", "Dr. John Smith 512"), 10);
  EXPECT_EQ(LocalAlignmentScore("john smith", "Dr. John Smith 512"), 20);
  EXPECT_EQ(LocalAlignmentScore("512", "Dr. John Smith 512"), 6);
  // One misread character still scores high: 4 matches, 1 mismatch.
  EXPECT_EQ(LocalAlignmentScore("smyth", "Dr. John Smith 512", WithoutConfusions()), 7);
}

TEST(LocalAlignmentScoreTest, NormalisationIgnoresCasePunctuationAndSpacing) {
  EXPECT_EQ(LocalAlignmentScore("SMITH", "dr. john smith"), 10);
  EXPECT_EQ(LocalAlignmentScore("dr john", "Dr. John"), 14);
  EXPECT_EQ(LocalAlignmentScore("room    512", "Room\n512"), 16);
  EXPECT_EQ(LocalAlignmentScore("5-12", "Room 512"), 6);
  // Without normalisation the same pairs score lower.
  SearchOptions raw;
  raw.normalize = NormalizeOptions::Verbatim();
  EXPECT_LT(LocalAlignmentScore("SMITH", "dr. john smith", raw), 10);
  EXPECT_LT(LocalAlignmentScore("dr john", "Dr. John", raw), 14);
}

TEST(LocalAlignmentScoreTest, EdgeCases) {
  EXPECT_EQ(LocalAlignmentScore("", "Room 512"), 0);
  EXPECT_EQ(LocalAlignmentScore("room", ""), 0);
  EXPECT_EQ(LocalAlignmentScore("", ""), 0);
  EXPECT_EQ(LocalAlignmentScore("...", "Room 512"), 0);  // only punctuation
  EXPECT_EQ(LocalAlignmentScore("xyz", "Room 512"), 0);  // never negative
}

TEST(LocalAlignmentScoreTest, OperatesOnCodePoints) {
  EXPECT_EQ(LocalAlignmentScore("müller", "Prof. Dr. Müller"), 12);
  EXPECT_EQ(LocalAlignmentScore("MÜLLER", "Prof. Dr. Müller"), 12);
  EXPECT_EQ(LocalAlignmentScore("muller", "Prof. Dr. Müller"), 9);  // ü ≠ u: one mismatch
  EXPECT_EQ(LocalAlignmentScore("иванов", "Д-р Иванов"), 12);
}

TEST(LocalAlignmentScoreTest, OcrConfusionsArePartialMatches) {
  EXPECT_TRUE(AreOcrConfusable('l', '1'));
  EXPECT_TRUE(AreOcrConfusable('I', '1'));
  EXPECT_TRUE(AreOcrConfusable('I', 'l'));
  EXPECT_TRUE(AreOcrConfusable('O', '0'));
  EXPECT_TRUE(AreOcrConfusable('S', '5'));
  EXPECT_TRUE(AreOcrConfusable('b', '8'));
  EXPECT_FALSE(AreOcrConfusable('l', 'l'));
  EXPECT_FALSE(AreOcrConfusable('L', 'l'));
  EXPECT_FALSE(AreOcrConfusable('a', 'b'));
  EXPECT_FALSE(AreOcrConfusable('0', '8'));
  // "5l2" vs "512": 2 + 1 + 2 with confusions, 2 − 1 + 2 without.
  EXPECT_EQ(LocalAlignmentScore("5l2", "512"), 5);
  EXPECT_EQ(LocalAlignmentScore("5l2", "512", WithoutConfusions()), 3);
  EXPECT_EQ(LocalAlignmentScore("R00M", "room"), 6);
}

TEST(RankPlacesTest, SmithFindsTheNamePlate) {
  const std::vector<std::string> places = {"Room 512", "Anna Weber", "Dr. John Smith 512",
                                           "Kitchen", "Smithsonian Lab"};
  const std::vector<PlaceMatch> ranked = RankPlaces("john smith", places);
  ASSERT_EQ(ranked.size(), places.size());
  EXPECT_EQ(ranked[0].index, 2);
  EXPECT_EQ(ranked[0].score, 20);
  EXPECT_DOUBLE_EQ(ranked[0].normalized_score, 1.0);
  EXPECT_GT(ranked[0].score, ranked[1].score);
  // "smith" occurs exactly in two places; ties keep the candidate order.
  const std::vector<PlaceMatch> smith = RankPlaces("smith", places);
  EXPECT_EQ(smith[0].index, 2);
  EXPECT_EQ(smith[1].index, 4);
  EXPECT_EQ(smith[0].score, smith[1].score);
}

TEST(RankPlacesTest, MisreadRoomNumberRanksTheRightRoomFirstWithConfusions) {
  const std::vector<std::string> rooms = RoomsFrom501To530();
  const int room_512 = 512 - 501;
  const std::vector<PlaceMatch> ranked = RankPlaces("room 5l2", rooms);
  ASSERT_EQ(ranked.size(), rooms.size());
  EXPECT_EQ(ranked[0].index, room_512);
  EXPECT_GT(ranked[0].score, ranked[1].score);  // strictly first
  EXPECT_EQ(ranked[0].score, 15);

  // Without confusion scoring, 'l' is an ordinary mismatch (or a gap): 502,
  // 512 and 520–529 all score 13 and the order falls back to the candidate
  // index, so 502 comes first and 512 is merely one of twelve ties.
  const std::vector<PlaceMatch> plain = RankPlaces("room 5l2", rooms, WithoutConfusions());
  EXPECT_EQ(plain[0].index, 502 - 501);
  EXPECT_EQ(plain[1].index, room_512);
  EXPECT_EQ(plain[0].score, 13);
  EXPECT_EQ(plain[11].score, 13);
  EXPECT_LT(plain[12].score, 13);
  // The exact query is first either way.
  EXPECT_EQ(RankPlaces("room 512", rooms, WithoutConfusions())[0].index, room_512);
  EXPECT_EQ(RankPlaces("room 512", rooms)[0].index, room_512);
}

TEST(RankPlacesTest, MisreadLandmarkStillFoundByCorrectQuery) {
  // The map holds OCR output; the user types the truth.
  const std::vector<std::string> map = {"Room 5O2", "Room 5l2", "Room 522", "R00m 530"};
  EXPECT_EQ(RankPlaces("room 512", map)[0].index, 1);
  EXPECT_EQ(RankPlaces("room 502", map)[0].index, 0);
  EXPECT_EQ(RankPlaces("room 530", map)[0].index, 3);
}

TEST(RankPlacesTest, EmptyInputsAndMaxResults) {
  EXPECT_TRUE(RankPlaces("smith", {}).empty());
  const std::vector<std::string> rooms = RoomsFrom501To530();
  const std::vector<PlaceMatch> empty_query = RankPlaces("", rooms);
  ASSERT_EQ(empty_query.size(), rooms.size());
  for (size_t i = 0; i < empty_query.size(); ++i) {
    EXPECT_EQ(empty_query[i].index, static_cast<int>(i));
    EXPECT_EQ(empty_query[i].score, 0);
    EXPECT_EQ(empty_query[i].normalized_score, 0.0);
  }
  const std::vector<PlaceMatch> top3 = RankPlaces("room 512", rooms, {}, 3);
  ASSERT_EQ(top3.size(), 3u);
  const std::vector<PlaceMatch> all = RankPlaces("room 512", rooms);
  EXPECT_EQ(std::vector<PlaceMatch>(all.begin(), all.begin() + 3), top3);
  EXPECT_EQ(RankPlaces("room 512", rooms, {}, 100).size(), rooms.size());
}

TEST(PlaceIndexTest, AgreesWithRankPlaces) {
  std::mt19937 rng(17);
  std::vector<std::string> texts;
  std::uniform_int_distribution<int> number(100, 999);
  const std::vector<std::string> names = {
      "Anna Weber", "Dr. John Smith", "Prof. Müller", "Kitchen", "Lab", "Bildverarbeitung"};
  for (int i = 0; i < 300; ++i) {
    texts.push_back(names[i % names.size()] + " " + std::to_string(number(rng)));
  }
  const PlaceIndex index(texts);
  EXPECT_EQ(index.size(), texts.size());
  for (const char* query : {"smith", "room 5l2", "müller 4", "", "lab 1O3", "x"}) {
    EXPECT_EQ(index.Rank(query), RankPlaces(query, texts)) << query;
    EXPECT_EQ(index.Rank(query, 5), RankPlaces(query, texts, {}, 5)) << query;
  }
}

TEST(LocalAlignmentScoreTest, RandomizedProperties) {
  std::mt19937 rng(23);
  const std::string alphabet = "abcdefgh 0123456789";
  std::uniform_int_distribution<size_t> pick(0, alphabet.size() - 1);
  std::uniform_int_distribution<int> length(1, 30);
  const SearchOptions raw = [] {
    SearchOptions o;
    o.normalize = NormalizeOptions::Verbatim();
    return o;
  }();
  for (int trial = 0; trial < 300; ++trial) {
    std::string text;
    for (int i = length(rng); i > 0; --i) text.push_back(alphabet[pick(rng)]);
    std::uniform_int_distribution<size_t> start(0, text.size() - 1);
    const size_t begin = start(rng);
    const std::string query = text.substr(begin, 1 + (trial % (text.size() - begin)));
    const int exact = 2 * static_cast<int>(query.size());
    // An exact substring has the maximal possible score.
    ASSERT_EQ(LocalAlignmentScore(query, text, raw), exact) << query << " in " << text;
    std::string other;
    for (int i = length(rng); i > 0; --i) other.push_back(alphabet[pick(rng)]);
    const int score = LocalAlignmentScore(query, other, raw);
    ASSERT_GE(score, 0);
    ASSERT_LE(score, exact);
    ASSERT_LE(score, 2 * static_cast<int>(other.size()));
  }
}

TEST(LocalAlignmentScoreTest, VeryLongText) {
  std::string text(5000, 'x');
  text.replace(4000, 10, "Anna Weber");
  EXPECT_EQ(LocalAlignmentScore("anna weber", text), 20);
  EXPECT_EQ(LocalAlignmentScore(text, text), 2 * 5000);
}

}  // namespace
}  // namespace signmap::text
