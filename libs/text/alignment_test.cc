#include "libs/text/alignment.h"

#include <algorithm>
#include <random>
#include <string>

#include "gtest/gtest.h"
#include "libs/text/unicode.h"

namespace signmap::text {
namespace {

// Scores a column list independently of the DP: a gap column is an end gap
// when the gapped string has no character before it or none after it.
int ScoreOfColumns(const std::u32string& a, const std::u32string& b,
                   const std::vector<AlignedPair>& pairs, const AlignmentOptions& o) {
  int score = 0;
  int a_seen = 0, b_seen = 0;
  for (const AlignedPair& p : pairs) {
    if (p.a != kGap && p.b != kGap) {
      const bool equal = o.case_sensitive ? a[p.a] == b[p.b] : FoldCase(a[p.a]) == FoldCase(b[p.b]);
      score += equal ? o.match_score : o.mismatch_score;
      ++a_seen;
      ++b_seen;
    } else if (p.b == kGap) {  // a's character against a gap in b
      const bool end = b_seen == 0 || b_seen == static_cast<int>(b.size());
      score += end ? o.end_gap_score : o.gap_score;
      ++a_seen;
    } else {
      const bool end = a_seen == 0 || a_seen == static_cast<int>(a.size());
      score += end ? o.end_gap_score : o.gap_score;
      ++b_seen;
    }
  }
  return score;
}

// Exhaustive optimum over all alignments, for tiny strings only.
int BruteForceScore(const std::u32string& a, const std::u32string& b, size_t i, size_t j,
                    const AlignmentOptions& o) {
  if (i == a.size() && j == b.size()) return 0;
  int best = -1000000;
  if (i < a.size() && j < b.size()) {
    const bool equal = FoldCase(a[i]) == FoldCase(b[j]);
    best = std::max(
        best, (equal ? o.match_score : o.mismatch_score) + BruteForceScore(a, b, i + 1, j + 1, o));
  }
  if (i < a.size()) {
    const int gap = (j == 0 || j == b.size()) ? o.end_gap_score : o.gap_score;
    best = std::max(best, gap + BruteForceScore(a, b, i + 1, j, o));
  }
  if (j < b.size()) {
    const int gap = (i == 0 || i == a.size()) ? o.end_gap_score : o.gap_score;
    best = std::max(best, gap + BruteForceScore(a, b, i, j + 1, o));
  }
  return best;
}

void ExpectWellFormed(const std::u32string& a, const std::u32string& b, const Alignment& al,
                      const AlignmentOptions& o) {
  int next_a = 0, next_b = 0;
  for (const AlignedPair& p : al.pairs) {
    ASSERT_FALSE(p.a == kGap && p.b == kGap);
    if (p.a != kGap) {
      ASSERT_EQ(p.a, next_a++);
    }
    if (p.b != kGap) {
      ASSERT_EQ(p.b, next_b++);
    }
  }
  EXPECT_EQ(next_a, static_cast<int>(a.size()));
  EXPECT_EQ(next_b, static_cast<int>(b.size()));
  EXPECT_EQ(ScoreOfColumns(a, b, al.pairs, o), al.score);
}

std::u32string RandomText(std::mt19937* rng, int length, std::u32string_view alphabet) {
  std::uniform_int_distribution<size_t> pick(0, alphabet.size() - 1);
  std::u32string s;
  for (int i = 0; i < length; ++i) s.push_back(alphabet[pick(*rng)]);
  return s;
}

TEST(AlignmentOptionsTest, DefaultsArePaperScoresWithFreeEndGaps) {
  const AlignmentOptions o;
  EXPECT_EQ(o.match_score, 2);
  EXPECT_EQ(o.mismatch_score, -1);
  EXPECT_EQ(o.gap_score, -1);
  EXPECT_EQ(o.end_gap_score, 0);
  EXPECT_EQ(AlignmentOptions::PaperText().end_gap_score, 0);
  EXPECT_EQ(AlignmentOptions::PaperFootnote5().end_gap_score, -2);
  EXPECT_TRUE(o.Validate().ok());
  EXPECT_TRUE(AlignmentOptions::PaperFootnote5().Validate().ok());
}

TEST(AlignmentOptionsTest, ValidateRejectsNonsense) {
  AlignmentOptions o;
  o.match_score = 0;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.mismatch_score = 2;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.gap_score = 1;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.end_gap_score = 1;
  EXPECT_EQ(o.Validate().code(), absl::StatusCode::kInvalidArgument);
}

// Paper 001 §IV-C: a name split at the border of two images.
TEST(MergeStringsTest, PaperSplitReadMergesToFullName) {
  const MergedString merged = MergeStrings("John Sn", "in Smith");
  EXPECT_EQ(merged.text, "John Smith");
  EXPECT_EQ(merged.score, 4);  // exactly the paper's threshold
  // 'h' (index 2 of 7) beats 'i' (index 0 of 8); 'm' (index 4 of 8) beats 'n'
  // (last of 7), whichever string comes first.
  EXPECT_EQ(MergeStrings("in Smith", "John Sn").text, "John Smith");
  const Alignment al = AlignSemiGlobal("John Sn", "in Smith");
  EXPECT_EQ(al.gapped_a, "John Sn---");
  EXPECT_EQ(al.gapped_b, "--in Smith");
}

TEST(MergeStringsTest, Footnote5EndGapsPreventMergingSplitReads) {
  const AlignmentOptions footnote = AlignmentOptions::PaperFootnote5();
  const int score = SemiGlobalScore("John Sn", "in Smith", footnote);
  EXPECT_LT(score, 4) << "footnote 5 reading: partial reads no longer overlap";
  EXPECT_EQ(score, AlignSemiGlobal("John Sn", "in Smith", footnote).score);
  // Full duplicates are unaffected: no end gaps are needed.
  EXPECT_EQ(SemiGlobalScore("Anna Weber", "Anna Weber", footnote), 20);
}

TEST(MergeStringsTest, DuplicatesMergeToThemselves) {
  for (const char* s : {"Room 512", "Dr. John Smith", "a", "Müller", "aaaa", "abab"}) {
    const MergedString merged = MergeStrings(s, s);
    EXPECT_EQ(merged.text, s);
    EXPECT_EQ(merged.score, 2 * static_cast<int>(CodePointCount(s)));
  }
}

TEST(MergeStringsTest, UnrelatedStringsScoreBelowThreshold) {
  EXPECT_LT(SemiGlobalScore("Room 512", "Anna Weber"), 4);
  EXPECT_LT(SemiGlobalScore("Kitchen", "Room 512"), 4);
  EXPECT_LT(SemiGlobalScore("Dr. John Smith", "Fire Exit"), 4);
  EXPECT_LT(SemiGlobalScore("Laboratory", "Ms. Q. Wu"), 4);
}

TEST(MergeStringsTest, CaseInsensitiveCompareKeepsOriginalCase) {
  EXPECT_EQ(SemiGlobalScore("JOHN SMITH", "john smith"), 20);
  // Equal distances from the ends: the first string's character is kept.
  EXPECT_EQ(MergeStrings("John Smith", "JOHN SMITH").text, "John Smith");
  EXPECT_EQ(MergeStrings("JOHN SMITH", "John Smith").text, "JOHN SMITH");
  // Partial read in upper case: the overlap keeps the more central letters.
  EXPECT_EQ(MergeStrings("ANNA WE", "na Weber").text, "ANNA Weber");

  AlignmentOptions sensitive;
  sensitive.case_sensitive = true;
  EXPECT_LT(SemiGlobalScore("JOHN SMITH", "john smith", sensitive), 4);
}

TEST(MergeStringsTest, MismatchKeepsCharacterFartherFromItsEnd) {
  // 'l' is index 6 of 8 in a (distance 1 from its end), '1' index 3 of 10
  // in b (distance 3): the more central '1' wins.
  EXPECT_EQ(MergeStrings("Room 5l2", "m 512 East").text, "Room 512 East");
}

TEST(MergeStringsTest, InteriorGapsTakeTheCharacterThatExists) {
  EXPECT_EQ(MergeStrings("Smth", "Smith").text, "Smith");
  EXPECT_EQ(MergeStrings("Smith", "Smth").text, "Smith");
  EXPECT_EQ(SemiGlobalScore("Smth", "Smith"), 4 * 2 - 1);
}

TEST(AlignSemiGlobalTest, EmptyStrings) {
  const Alignment empty = AlignSemiGlobal("", "");
  EXPECT_EQ(empty.score, 0);
  EXPECT_TRUE(empty.pairs.empty());
  EXPECT_EQ(AlignSemiGlobal("", "abc").score, 0);
  EXPECT_EQ(AlignSemiGlobal("abc", "").score, 0);
  EXPECT_EQ(AlignSemiGlobal("", "abc", AlignmentOptions::PaperFootnote5()).score, -6);
  EXPECT_EQ(SemiGlobalScore("abc", "", AlignmentOptions::PaperFootnote5()), -6);
  EXPECT_EQ(MergeStrings("", "abc").text, "abc");
  EXPECT_EQ(MergeStrings("abc", "").text, "abc");
  EXPECT_EQ(MergeStrings("", "").text, "");
}

TEST(AlignSemiGlobalTest, OperatesOnCodePoints) {
  const Alignment al = AlignSemiGlobal("Müller", "Muller");
  EXPECT_EQ(al.pairs.size(), 6u);
  EXPECT_EQ(al.score, 5 * 2 - 1);
  EXPECT_EQ(al.gapped_a, "Müller");
  EXPECT_EQ(MergeStrings("Müller", "Muller").text, "Müller");  // tie → first string
  EXPECT_EQ(SemiGlobalScore("MÜLLER", "müller"), 12);          // folds beyond ASCII
  EXPECT_EQ(MergeStrings("Jürgen Mü", "n Müller").text, "Jürgen Müller");
  EXPECT_EQ(MergeStrings("Дом 5", "ом 512").text, "Дом 512");
}

TEST(AlignSemiGlobalTest, MatchesBruteForceOnSmallRandomStrings) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> length(0, 5);
  for (const AlignmentOptions& o :
       {AlignmentOptions::PaperText(), AlignmentOptions::PaperFootnote5()}) {
    for (int trial = 0; trial < 400; ++trial) {
      const std::u32string a = RandomText(&rng, length(rng), U"abcA");
      const std::u32string b = RandomText(&rng, length(rng), U"abcA");
      const Alignment al = AlignSemiGlobal(a, b, o);
      ASSERT_EQ(al.score, BruteForceScore(a, b, 0, 0, o))
          << EncodeUtf8(a) << " / " << EncodeUtf8(b) << " end_gap=" << o.end_gap_score;
      ExpectWellFormed(a, b, al, o);
      ASSERT_EQ(SemiGlobalScore(a, b, o), al.score);
      ASSERT_EQ(SemiGlobalScore(b, a, o), al.score);  // symmetric
    }
  }
}

TEST(MergeStringsTest, RandomizedProperties) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> length(0, 40);
  const std::u32string alphabet = U"abcdefgh ijkl0123456789.-ÄÖÜäöüßДом";
  for (int trial = 0; trial < 300; ++trial) {
    const std::string a = EncodeUtf8(RandomText(&rng, length(rng), alphabet));
    const std::string b = EncodeUtf8(RandomText(&rng, length(rng), alphabet));
    // merge(a, a) == a with the maximal score.
    const MergedString self = MergeStrings(a, a);
    ASSERT_EQ(self.text, a);
    ASSERT_EQ(self.score, 2 * static_cast<int>(CodePointCount(a)));
    // The merge keeps every column, so it is at least as long as both inputs
    // and no longer than their sum.
    const MergedString ab = MergeStrings(a, b);
    const size_t n = CodePointCount(ab.text);
    ASSERT_GE(n, std::max(CodePointCount(a), CodePointCount(b)));
    ASSERT_LE(n, CodePointCount(a) + CodePointCount(b));
    ASSERT_EQ(ab.score, SemiGlobalScore(b, a));
  }
}

TEST(MergeStringsTest, RandomOverlappingPiecesReassemble) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const std::u32string s = RandomText(&rng, 60, U"abcdefghijklmnopqrstuvwxyz0123456789");
    const size_t cut = 20 + trial % 20, overlap = 10;
    const std::u32string left = s.substr(0, cut + overlap), right = s.substr(cut);
    const MergedString merged = MergeStrings(EncodeUtf8(left), EncodeUtf8(right));
    ASSERT_GE(merged.score, 2 * static_cast<int>(overlap));
    ASSERT_EQ(merged.text, EncodeUtf8(s)) << "trial " << trial;
  }
}

TEST(MergeStringsTest, VeryLongStrings) {
  std::mt19937 rng(11);
  const std::u32string s = RandomText(&rng, 2000, U"abcdefghijklmnopqrstuvwxyzäöü ");
  const std::string whole = EncodeUtf8(s);
  EXPECT_EQ(MergeStrings(whole, whole).text, whole);
  const std::string left = EncodeUtf8(s.substr(0, 1500)), right = EncodeUtf8(s.substr(500));
  const MergedString merged = MergeStrings(left, right);
  EXPECT_EQ(merged.score, 2 * 1000);
  EXPECT_EQ(merged.text, whole);
  EXPECT_EQ(SemiGlobalScore(left, right), 2000);
}

TEST(MergeStringsTest, MalformedUtf8DoesNotBreakMerging) {
  const std::string bad = "Ro\xFFom 512";
  const MergedString merged = MergeStrings(bad, bad);
  EXPECT_EQ(merged.text, "Ro\xEF\xBF\xBDom 512");  // U+FFFD in place of the bad byte
}

}  // namespace
}  // namespace signmap::text
