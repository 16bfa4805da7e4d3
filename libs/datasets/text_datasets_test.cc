#include "libs/datasets/text_datasets.h"

#include <numeric>

#include "libs/datasets/test_util.h"

namespace signmap::datasets {
namespace {

using ::signmap::datasets::testing::IsOkAndHolds;
using ::signmap::datasets::testing::StatusIs;
using ::signmap::datasets::testing::TempDir;
using ::testing::SizeIs;

TEST(WordLabelsTest, ReadsIiit5kAndMmocrLayouts) {
  TempDir tmp;
  const auto iiit = ReadIiit5kTags(
      tmp.Write("iiit/test.tags", "test/1002_1.png PRIVATE\r\ntest/1002_2.png PARKING\n\n"));
  ASSERT_TRUE(iiit.ok()) << iiit.status();
  ASSERT_THAT(*iiit, SizeIs(2));
  EXPECT_EQ((*iiit)[0].image_path, tmp.Path("iiit/test/1002_1.png"));
  EXPECT_EQ((*iiit)[0].text, "PRIVATE");
  EXPECT_EQ((*iiit)[1].text, "PARKING");

  const auto mmocr = ReadMmocrWordLabels(tmp.Write("crops/old_label.txt",
                                                   "1223731.jpg GRAND\n1036169.jpg 03/09/2009\n"
                                                   "9.jpg two  words \n"));
  ASSERT_TRUE(mmocr.ok()) << mmocr.status();
  ASSERT_THAT(*mmocr, SizeIs(3));
  EXPECT_EQ((*mmocr)[0].image_path, tmp.Path("crops/imgs/1223731.jpg"));
  EXPECT_EQ((*mmocr)[1].text, "03/09/2009");
  EXPECT_EQ((*mmocr)[2].text, "two  words");  // inner spaces kept, ends trimmed
}

TEST(WordLabelsTest, MissingLabelOrFile) {
  TempDir tmp;
  EXPECT_THAT(ReadIiit5kTags(tmp.Write("t.tags", "a.png A\ntest/b.png\n")),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "t.tags:2: label: missing after image path 'test/b.png'"));
  EXPECT_THAT(ReadIiit5kTags(tmp.Path("none.tags")),
              StatusIs(absl::StatusCode::kNotFound, "none.tags"));
}

TEST(Icdar2015Test, ReadsBomCommasAndDontCare) {
  TempDir tmp;
  const std::string path = tmp.Write("gt_img_1.txt",
                                     "\xEF\xBB\xBF"
                                     "377,117,463,117,465,130,378,130,Genaxis Theatre\r\n"
                                     "374,155,409,155,409,170,374,170,###\r\n"
                                     "1,2,3,4,5,6,7,8,a,b\r\n"
                                     "1.5, 2 ,3,4,5,6,7,8,\xC3\xA9t\xC3\xA9\r\n");
  const auto words = ReadIcdar2015GroundTruth(path);
  ASSERT_TRUE(words.ok()) << words.status();
  ASSERT_THAT(*words, SizeIs(4));
  EXPECT_EQ((*words)[0].transcription, "Genaxis Theatre");
  EXPECT_EQ((*words)[0].corners_px[0], Eigen::Vector2d(377, 117));  // BOM stripped
  EXPECT_EQ((*words)[0].corners_px[3], Eigen::Vector2d(378, 130));
  EXPECT_FALSE((*words)[0].dont_care);
  EXPECT_TRUE((*words)[1].dont_care);
  EXPECT_EQ((*words)[2].transcription, "a,b");
  EXPECT_EQ((*words)[3].corners_px[0], Eigen::Vector2d(1.5, 2));
  EXPECT_EQ((*words)[3].transcription, "\xC3\xA9t\xC3\xA9");  // UTF-8 untouched
}

TEST(Icdar2015Test, MalformedLinesNameFileLineAndField) {
  TempDir tmp;
  EXPECT_THAT(ReadIcdar2015GroundTruth(tmp.Write("a.txt", "1,2,3,4,5,6,7\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "a.txt:1: y4: missing"));
  EXPECT_THAT(ReadIcdar2015GroundTruth(tmp.Write("b.txt", "1,2,3,4,5,6,7,8\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "b.txt:1: transcription: missing"));
  EXPECT_THAT(
      ReadIcdar2015GroundTruth(tmp.Write("c.txt", "1,2,3,4,5,6,7,8,ok\n1,2,x,4,5,6,7,8,A\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "c.txt:2: x2: expected a number, got 'x'"));
  EXPECT_THAT(ReadIcdar2015GroundTruth(tmp.Write("d.txt", "1,2,3,4,5,nan,7,8,A\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "d.txt:1: y3: expected a finite"));
  // Detection results have no transcription.
  EXPECT_THAT(ReadIcdar2015GroundTruth(tmp.Path("b.txt"), /*require_transcription=*/false),
              IsOkAndHolds(SizeIs(1)));
}

TEST(Icdar2015Test, WriteThenReadAndFolder) {
  TempDir tmp;
  IcdarWord word;
  word.corners_px = {Eigen::Vector2d(1, 2), Eigen::Vector2d(10.4, 2), Eigen::Vector2d(10, 8.6),
                     Eigen::Vector2d(1, 8)};
  word.transcription = "EXIT";
  std::filesystem::create_directories(tmp.Path("gt"));
  ASSERT_TRUE(WriteIcdar2015(tmp.Path("gt/gt_img_10.txt"), {word}).ok());
  ASSERT_TRUE(WriteIcdar2015(tmp.Path("gt/gt_img_2.txt"), {word, word}).ok());
  tmp.Write("gt/readme.txt", "not ground truth");
  const auto folder = ReadIcdar2015Folder(tmp.Path("gt"), "/imgs");
  ASSERT_TRUE(folder.ok()) << folder.status();
  ASSERT_THAT(*folder, SizeIs(2));
  EXPECT_EQ((*folder)[0].image_path, "/imgs/img_2.jpg");  // numeric order, not lexical
  EXPECT_THAT((*folder)[0].words, SizeIs(2));
  EXPECT_EQ((*folder)[1].words[0].corners_px[1], Eigen::Vector2d(10, 2));  // rounded
  EXPECT_EQ((*folder)[1].words[0].transcription, "EXIT");

  word.transcription = "two\nlines";
  EXPECT_THAT(WriteIcdar2015(tmp.Path("bad.txt"), {word}),
              StatusIs(absl::StatusCode::kInvalidArgument, "line break"));
  EXPECT_THAT(ReadIcdar2015Folder(tmp.Path("nowhere"), "/imgs"),
              StatusIs(absl::StatusCode::kNotFound, "no such folder"));
}

TEST(SharedTextDataTest, Iiit5kTestTags) {
  SIGNMAP_REQUIRE_SHARED_DATA(dir, "iiit5k");
  const auto tags = ReadIiit5kTags(dir + "/test.tags");
  ASSERT_TRUE(tags.ok()) << tags.status();
  ASSERT_THAT(*tags, SizeIs(3000));
  EXPECT_EQ(tags->front().image_path,
            std::filesystem::path(dir + "/test/1002_1.png").lexically_normal().string());
  EXPECT_EQ(tags->front().text, "PRIVATE");
  EXPECT_EQ((*tags)[4].text, "GABBANA");
  for (const WordLabel& w : *tags) {
    ASSERT_TRUE(std::filesystem::exists(w.image_path)) << w.image_path;
  }
}

TEST(SharedTextDataTest, MmocrWordCrops) {
  SIGNMAP_REQUIRE_SHARED_DATA(dir, "word_crops_mmocr");
  const auto labels = ReadMmocrWordLabels(dir + "/old_label.txt");
  ASSERT_TRUE(labels.ok()) << labels.status();
  ASSERT_THAT(*labels, SizeIs(10));
  EXPECT_EQ(labels->front().text, "GRAND");
  EXPECT_EQ((*labels)[4].text, "03/09/2009");
  for (const WordLabel& w : *labels) {
    ASSERT_TRUE(std::filesystem::exists(w.image_path)) << w.image_path;
  }
}

TEST(SharedTextDataTest, Icdar2015Toy) {
  SIGNMAP_REQUIRE_SHARED_DATA(dir, "icdar2015_toy_mmocr");
  const auto images = ReadIcdar2015Folder(dir + "/annotations/test", dir + "/imgs/test");
  ASSERT_TRUE(images.ok()) << images.status();
  ASSERT_THAT(*images, SizeIs(10));
  size_t words = 0, dont_care = 0;
  for (const IcdarImage& image : *images) {
    ASSERT_TRUE(std::filesystem::exists(image.image_path)) << image.image_path;
    words += image.words.size();
    for (const IcdarWord& w : image.words) dont_care += w.dont_care;
  }
  EXPECT_EQ(words, 82u);  // 21 legible + 61 "###"
  EXPECT_EQ(dont_care, 61u);
  const IcdarWord& first = images->front().words.front();  // img_1, BOM stripped
  EXPECT_EQ(first.transcription, "Genaxis Theatre");
  EXPECT_EQ(first.corners_px[0], Eigen::Vector2d(377, 117));
}

}  // namespace
}  // namespace signmap::datasets
