#include "libs/text/observation_merge.h"

#include <algorithm>
#include <random>
#include <set>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace signmap::text {
namespace {

using ::testing::ElementsAre;
using ::testing::UnorderedElementsAre;

TextObservation Obs(std::string text, double x_m, double y_m = 0.0, double confidence = 1.0) {
  TextObservation o;
  o.text = std::move(text);
  o.position_map_m = Eigen::Vector3d(x_m, y_m, 1.5);
  o.confidence = confidence;
  return o;
}

std::vector<std::string> Texts(const std::vector<TextLandmark>& landmarks) {
  std::vector<std::string> texts;
  for (const TextLandmark& l : landmarks) texts.push_back(l.text);
  return texts;
}

TEST(MergeObservationsTest, SplitReadsWithinRadiusMerge) {
  const auto landmarks = MergeObservations({Obs("John Sn", 0.0), Obs("in Smith", 0.2)});
  ASSERT_TRUE(landmarks.ok()) << landmarks.status();
  ASSERT_EQ(landmarks->size(), 1u);
  const TextLandmark& l = landmarks->front();
  EXPECT_EQ(l.text, "John Smith");
  EXPECT_EQ(l.observation_count, 2);
  EXPECT_THAT(l.observation_ids, ElementsAre(0, 1));
  EXPECT_NEAR(l.position_map_m.x(), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(l.confidence_sum, 2.0);
  EXPECT_DOUBLE_EQ(l.MeanConfidence(), 1.0);
}

TEST(MergeObservationsTest, ReadsFartherThanRadiusStaySeparate) {
  const auto landmarks = MergeObservations({Obs("John Sn", 0.0), Obs("in Smith", 0.51)});
  ASSERT_TRUE(landmarks.ok());
  EXPECT_THAT(Texts(*landmarks), ElementsAre("John Sn", "in Smith"));
  // The radius is an option.
  ObservationMergeOptions wide;
  wide.radius_m = 1.0;
  EXPECT_THAT(Texts(*MergeObservations({Obs("John Sn", 0.0), Obs("in Smith", 0.51)}, wide)),
              ElementsAre("John Smith"));
}

TEST(MergeObservationsTest, DuplicatesAndNeighbouringSigns) {
  // A door with a name plate and a number plate 30 cm apart, each read
  // several times, plus the next door 3 m down the corridor.
  const auto landmarks = MergeObservations({
      Obs("Anna Weber", 0.0),
      Obs("Room 512", 0.3),
      Obs("Anna Weber", 0.05),
      Obs("Room 512", 0.28),
      Obs("Anna Web", 0.1),
      Obs("Room 514", 3.0),
      Obs("nna Weber", 0.02),
  });
  ASSERT_TRUE(landmarks.ok());
  ASSERT_EQ(landmarks->size(), 3u);
  EXPECT_EQ((*landmarks)[0].text, "Anna Weber");
  EXPECT_THAT((*landmarks)[0].observation_ids, ElementsAre(0, 2, 4, 6));
  EXPECT_EQ((*landmarks)[1].text, "Room 512");
  EXPECT_THAT((*landmarks)[1].observation_ids, ElementsAre(1, 3));
  EXPECT_EQ((*landmarks)[2].text, "Room 514");
  EXPECT_EQ((*landmarks)[2].observation_count, 1);
}

TEST(MergeObservationsTest, RepeatsUntilNoMergeApplies) {
  // Three overlapping pieces: the best pair ("John", 8) merges first, then
  // the result merges with the third piece.
  const auto landmarks =
      MergeObservations({Obs("Dr. John", 0.0), Obs("John Smi", 0.1), Obs("Smith 512", 0.2)});
  ASSERT_TRUE(landmarks.ok());
  EXPECT_THAT(Texts(*landmarks), ElementsAre("Dr. John Smith 512"));
  EXPECT_THAT(landmarks->front().observation_ids, ElementsAre(0, 1, 2));
}

TEST(MergeObservationsTest, PositionIsConfidenceWeighted) {
  const auto landmarks =
      MergeObservations({Obs("Room 512", 0.0, 0.0, 0.75), Obs("Room 512", 0.4, 0.2, 0.25)});
  ASSERT_TRUE(landmarks.ok());
  ASSERT_EQ(landmarks->size(), 1u);
  EXPECT_NEAR(landmarks->front().position_map_m.x(), 0.1, 1e-12);
  EXPECT_NEAR(landmarks->front().position_map_m.y(), 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(landmarks->front().MeanConfidence(), 0.5);

  // Zero confidence everywhere: plain mean.
  const auto zero =
      MergeObservations({Obs("Room 512", 0.0, 0.0, 0.0), Obs("Room 512", 0.4, 0.0, 0.0)});
  ASSERT_TRUE(zero.ok());
  EXPECT_NEAR(zero->front().position_map_m.x(), 0.2, 1e-12);
}

TEST(MergeObservationsTest, HigherConfidenceReadWinsTies) {
  // "Room 5l2" vs "Room 512": the mismatch is equally far from both ends.
  EXPECT_EQ(
      MergeObservations({Obs("Room 5l2", 0, 0, 0.4), Obs("Room 512", 0, 0, 0.9)})->front().text,
      "Room 512");
  EXPECT_EQ(
      MergeObservations({Obs("Room 512", 0, 0, 0.4), Obs("Room 5l2", 0, 0, 0.9)})->front().text,
      "Room 5l2");
}

TEST(MergeObservationsTest, Footnote5ReadingMergesOnlyDuplicates) {
  ObservationMergeOptions footnote;
  footnote.alignment = AlignmentOptions::PaperFootnote5();
  const auto landmarks = MergeObservations(
      {Obs("John Sn", 0.0), Obs("in Smith", 0.1), Obs("Room 512", 0.2), Obs("Room 512", 0.2)},
      footnote);
  ASSERT_TRUE(landmarks.ok());
  EXPECT_THAT(Texts(*landmarks), ElementsAre("John Sn", "in Smith", "Room 512"));
}

TEST(MergeObservationsTest, EmptyInputAndEmptyTexts) {
  EXPECT_TRUE(MergeObservations({})->empty());
  const auto landmarks = MergeObservations({Obs("", 0.0), Obs("Room 512", 0.0), Obs("", 0.1)});
  ASSERT_TRUE(landmarks.ok());
  ASSERT_EQ(landmarks->size(), 1u);
  EXPECT_THAT(landmarks->front().observation_ids, ElementsAre(1));
}

TEST(MergeObservationsTest, InvalidInputIsRejected) {
  EXPECT_EQ(MergeObservations({Obs("a", 0, 0, 1.5)}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MergeObservations({Obs("a", std::nan(""))}).status().code(),
            absl::StatusCode::kInvalidArgument);
  ObservationMergeOptions bad;
  bad.radius_m = -1;
  EXPECT_EQ(MergeObservations({}, bad).status().code(), absl::StatusCode::kInvalidArgument);
  bad = {};
  bad.alignment.match_score = 0;
  EXPECT_EQ(MergeObservations({}, bad).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(MergeObservationsTest, ResultDoesNotDependOnInputOrder) {
  std::vector<TextObservation> obs = {
      Obs("Anna Weber", 0.0), Obs("Room 512", 0.3), Obs("Anna We", 0.05), Obs("na Weber", 0.1),
      Obs("Room 51", 0.25),   Obs("m 512", 0.3),    Obs("Kitchen", 5.0),  Obs("Kitchen", 5.1)};
  const auto reference = MergeObservations(obs);
  ASSERT_TRUE(reference.ok());
  const std::vector<std::string> expected = Texts(*reference);
  EXPECT_THAT(expected, UnorderedElementsAre("Anna Weber", "Room 512", "Kitchen"));
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    std::shuffle(obs.begin(), obs.end(), rng);
    const auto landmarks = MergeObservations(obs);
    ASSERT_TRUE(landmarks.ok());
    std::vector<std::string> texts = Texts(*landmarks);
    EXPECT_EQ(std::multiset<std::string>(texts.begin(), texts.end()),
              std::multiset<std::string>(expected.begin(), expected.end()));
  }
}

TEST(MergeObservationsTest, ManyRandomDuplicatesCollapsePerSign) {
  // 40 signs 2 m apart, each read 5 times with 5 cm jitter.
  std::mt19937 rng(9);
  std::normal_distribution<double> jitter(0.0, 0.05);
  std::vector<TextObservation> obs;
  for (int read = 0; read < 5; ++read) {
    for (int sign = 0; sign < 40; ++sign) {
      obs.push_back(
          Obs("Room " + std::to_string(500 + sign), 2.0 * sign + jitter(rng), jitter(rng)));
    }
  }
  const auto landmarks = MergeObservations(obs);
  ASSERT_TRUE(landmarks.ok());
  ASSERT_EQ(landmarks->size(), 40u);
  for (int sign = 0; sign < 40; ++sign) {
    EXPECT_EQ((*landmarks)[sign].text, "Room " + std::to_string(500 + sign));
    EXPECT_EQ((*landmarks)[sign].observation_count, 5);
  }
}

TEST(TextLandmarkMergerTest, IncrementalMatchesBatchOnSimpleSequence) {
  auto merger = TextLandmarkMerger::Create({});
  ASSERT_TRUE(merger.ok());
  EXPECT_EQ(*merger->Add(Obs("John Sn", 0.0), 10), 0);
  EXPECT_EQ(*merger->Add(Obs("Room 512", 0.3), 11), 1);
  EXPECT_EQ(*merger->Add(Obs("in Smith", 0.1), 12), 0);
  EXPECT_EQ(*merger->Add(Obs("Room 512", 0.3), 13), 1);
  ASSERT_EQ(merger->landmarks().size(), 2u);
  EXPECT_EQ(merger->landmarks()[0].text, "John Smith");
  EXPECT_THAT(merger->landmarks()[0].observation_ids, ElementsAre(10, 12));
  EXPECT_EQ(merger->landmarks()[1].text, "Room 512");
  EXPECT_THAT(merger->landmarks()[1].observation_ids, ElementsAre(11, 13));
}

TEST(TextLandmarkMergerTest, CascadeJoinsTwoExistingLandmarks) {
  auto merger = TextLandmarkMerger::Create({});
  ASSERT_TRUE(merger.ok());
  ASSERT_EQ(*merger->Add(Obs("John Sn", 0.0), 0), 0);
  ASSERT_EQ(*merger->Add(Obs("mith 512", 0.3), 1), 1);
  ASSERT_EQ(merger->landmarks().size(), 2u);
  // The bridging read overlaps both: it joins "mith 512" (score 8), and the
  // result then joins "John Sn" (score 5), leaving one landmark.
  const auto index = merger->Add(Obs("n Smith", 0.15), 2);
  ASSERT_TRUE(index.ok());
  EXPECT_EQ(*index, 0);
  ASSERT_EQ(merger->landmarks().size(), 1u);
  EXPECT_EQ(merger->landmarks()[0].text, "John Smith 512");
  EXPECT_THAT(merger->landmarks()[0].observation_ids, ElementsAre(0, 1, 2));
  EXPECT_EQ(merger->landmarks()[0].observation_count, 3);
}

TEST(TextLandmarkMergerTest, RejectsInvalidObservationsWithoutChangingState) {
  auto merger = TextLandmarkMerger::Create({});
  ASSERT_TRUE(merger.ok());
  EXPECT_EQ(merger->Add(Obs("", 0.0), 0).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(merger->Add(Obs("x", 0.0, 0.0, -0.1), 1).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(merger->landmarks().empty());
  ObservationMergeOptions bad;
  bad.radius_m = std::nan("");
  EXPECT_EQ(TextLandmarkMerger::Create(bad).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(TextLandmarkMergerTest, StartsFromStoredLandmarks) {
  TextLandmark stored;
  stored.text = "Anna Weber";
  stored.position_map_m = Eigen::Vector3d(1.0, 0.0, 1.5);
  stored.confidence_sum = 3.0;
  stored.observation_count = 3;
  stored.observation_ids = {1, 2, 3};
  auto merger = TextLandmarkMerger::Create({}, {stored});
  ASSERT_TRUE(merger.ok());
  ASSERT_EQ(*merger->Add(Obs("Anna Wcber", 1.1, 0.0, 1.0), 7), 0);
  // The stored landmark has more support: its 'e' beats the misread 'c'.
  EXPECT_EQ(merger->landmarks()[0].text, "Anna Weber");
  EXPECT_NEAR(merger->landmarks()[0].position_map_m.x(), 1.025, 1e-12);
  EXPECT_THAT(merger->landmarks()[0].observation_ids, ElementsAre(1, 2, 3, 7));
}

}  // namespace
}  // namespace signmap::text
