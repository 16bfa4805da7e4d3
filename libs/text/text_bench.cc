// Micro-benchmarks of signmap::text.
//
//  * BM_PlaceIndexRank / BM_RankPlacesOneShot: a free-text query against
//    10,000 synthetic doorplate landmarks (goal: p99 <= 5 ms per query);
//    p50/p99 per query are reported as counters.
//  * BM_MergeObservations: full re-merge of a corridor's worth of reads.
//  * BM_EndGapReadings: not a timing but a measurement of paper 001's two
//    end-gap readings (free vs footnote 5's −2) on synthetic reads: share of
//    split reads merged back (and exactly reconstructed), of duplicate reads
//    with one OCR error merged, and of different signs merged by mistake
//    (all pairs, and pairs sharing no word — "Room 512"/"Room 734" share
//    "Room"), all at the paper's threshold of 4.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "libs/text/alignment.h"
#include "libs/text/observation_merge.h"
#include "libs/text/search.h"
#include "libs/text/unicode.h"

namespace signmap::text {
namespace {

const std::vector<std::string>& FirstNames() {
  static const auto* names = new std::vector<std::string>{
      "Anna", "John",  "Maria", "Peter", "Jürgen", "Li",    "Fatima", "Olga",  "Carlos", "Emma",
      "Noah", "Sofia", "Ahmed", "Yuki",  "Lars",   "Chloé", "Ivan",   "Grace", "Omar",   "Nina"};
  return *names;
}
const std::vector<std::string>& LastNames() {
  static const auto* names = new std::vector<std::string>{
      "Weber",  "Smith",   "Müller",  "Garcia", "Schmidt", "Wang",   "Kowalski", "Rossi",
      "Novak",  "Johnson", "Fischer", "Tanaka", "Dubois",  "Silva",  "Petrov",   "Brown",
      "Nguyen", "Jensen",  "Keller",  "Okafor", "Hansen",  "Moreau", "Becker",   "Lopez",
      "Wagner", "Kim",     "Ivanova", "Schulz", "Costa",   "Larsen"};
  return *names;
}

// Doorplate-like texts: room numbers, names with titles and numbers, labels.
std::vector<std::string> SyntheticLandmarks(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> kind(0, 9), room(100, 999);
  std::uniform_int_distribution<size_t> first(0, FirstNames().size() - 1),
      last(0, LastNames().size() - 1);
  const std::vector<std::string> titles = {"", "Dr. ", "Prof. ", "Prof. Dr. "};
  const std::vector<std::string> labels = {"Kitchen", "Meeting Room", "Laboratory", "Fire Exit",
                                           "Storage", "Server Room",  "Library",    "Restroom"};
  std::vector<std::string> texts;
  texts.reserve(count);
  for (int i = 0; i < count; ++i) {
    const int k = kind(rng);
    if (k < 4) {
      texts.push_back("Room " + std::to_string(room(rng)));
    } else if (k < 9) {
      texts.push_back(titles[rng() % titles.size()] + FirstNames()[first(rng)] + " " +
                      LastNames()[last(rng)] + " " + std::to_string(room(rng)));
    } else {
      texts.push_back(labels[rng() % labels.size()] + " " + std::to_string(room(rng)));
    }
  }
  return texts;
}

const std::vector<std::string>& Queries() {
  static const auto* queries = new std::vector<std::string>{
      "smith",  "room 5l2",    "anna weber", "dr. john smith 512", "kitchen",
      "müller", "prof garcia", "room 1O8",   "meeting room 3",     "fatima okafor 77"};
  return *queries;
}

// Per-query latency, wall clock and this thread's CPU time [ms]. On a shared
// build host the wall-clock tail mostly measures other processes; the CPU
// time is what the query itself costs.
struct QueryTimer {
  std::vector<double> wall_ms, cpu_ms;
  std::chrono::steady_clock::time_point wall_start;
  double cpu_start = 0.0;

  static double ThreadCpuMs() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
  }
  void Start() {
    wall_start = std::chrono::steady_clock::now();
    cpu_start = ThreadCpuMs();
  }
  void Stop() {
    cpu_ms.push_back(ThreadCpuMs() - cpu_start);
    wall_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_start)
            .count());
  }
  void Report(benchmark::State& state) {
    const auto report = [&](std::vector<double>* v, const std::string& prefix) {
      if (v->empty()) return;
      std::sort(v->begin(), v->end());
      const auto at = [&](double q) {
        return (*v)[std::min(v->size() - 1, size_t(q * v->size()))];
      };
      state.counters[prefix + "p50_ms"] = at(0.50);
      state.counters[prefix + "p99_ms"] = at(0.99);
      state.counters[prefix + "max_ms"] = v->back();
    };
    report(&wall_ms, "wall_");
    report(&cpu_ms, "cpu_");
  }
};

void BM_PlaceIndexRank(benchmark::State& state) {
  const std::vector<std::string> texts = SyntheticLandmarks(static_cast<int>(state.range(0)), 1);
  const PlaceIndex index(texts);
  QueryTimer timer;
  size_t q = 0;
  for (auto _ : state) {
    timer.Start();
    auto ranked = index.Rank(Queries()[q++ % Queries().size()], /*max_results=*/10);
    benchmark::DoNotOptimize(ranked);
    timer.Stop();
  }
  timer.Report(state);
  state.counters["landmarks"] = static_cast<double>(texts.size());
}
BENCHMARK(BM_PlaceIndexRank)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_RankPlacesOneShot(benchmark::State& state) {
  const std::vector<std::string> texts = SyntheticLandmarks(static_cast<int>(state.range(0)), 1);
  QueryTimer timer;
  size_t q = 0;
  for (auto _ : state) {
    timer.Start();
    auto ranked = RankPlaces(Queries()[q++ % Queries().size()], texts);
    benchmark::DoNotOptimize(ranked);
    timer.Stop();
  }
  timer.Report(state);
}
BENCHMARK(BM_RankPlacesOneShot)->Arg(10000)->Unit(benchmark::kMillisecond);

// N signs along a corridor, 2 m apart, each read 5 times (whole or split).
void BM_MergeObservations(benchmark::State& state) {
  const int signs = static_cast<int>(state.range(0));
  const std::vector<std::string> texts = SyntheticLandmarks(signs, 2);
  std::mt19937 rng(3);
  std::normal_distribution<double> jitter(0.0, 0.05);
  std::vector<TextObservation> obs;
  for (int s = 0; s < signs; ++s) {
    const std::u32string t = DecodeUtf8(texts[s]);
    for (int read = 0; read < 5; ++read) {
      TextObservation o;
      o.position_map_m = Eigen::Vector3d(2.0 * s + jitter(rng), jitter(rng), 1.5);
      o.confidence = 0.8;
      const size_t cut = t.size() / 2;
      o.text = read == 3   ? EncodeUtf8(t.substr(0, cut + 3))
               : read == 4 ? EncodeUtf8(t.substr(cut))
                           : texts[s];
      obs.push_back(std::move(o));
    }
  }
  size_t landmarks = 0;
  for (auto _ : state) {
    auto merged = MergeObservations(obs);
    landmarks = merged.ok() ? merged->size() : 0;
    benchmark::DoNotOptimize(merged);
  }
  state.counters["observations"] = static_cast<double>(obs.size());
  state.counters["landmarks"] = static_cast<double>(landmarks);
}
BENCHMARK(BM_MergeObservations)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_EndGapReadings(benchmark::State& state) {
  const AlignmentOptions options =
      state.range(0) == 0 ? AlignmentOptions::PaperText() : AlignmentOptions::PaperFootnote5();
  state.SetLabel(state.range(0) == 0 ? "end gaps free (text)" : "end gaps -2 (footnote 5)");
  const std::vector<std::string> texts = SyntheticLandmarks(2000, 4);
  std::mt19937 rng(5);
  constexpr int kMinScore = 4;
  int split_merged = 0, split_exact = 0, split_total = 0;
  int noisy_merged = 0, noisy_total = 0, unrelated_merged = 0, unrelated_total = 0;
  int disjoint_merged = 0, disjoint_total = 0;
  const auto words = [](const std::string& text) {
    std::set<std::string> set;
    size_t start = 0;
    while (start <= text.size()) {
      const size_t end = std::min(text.find(' ', start), text.size());
      if (end > start) set.insert(text.substr(start, end - start));
      start = end + 1;
    }
    return set;
  };
  for (auto _ : state) {
    for (size_t i = 0; i < texts.size(); ++i) {
      const std::u32string t = DecodeUtf8(texts[i]);
      // Split read: cut somewhere in the middle third, 1–4 characters seen twice.
      std::uniform_int_distribution<size_t> cut_at(t.size() / 3, 2 * t.size() / 3);
      std::uniform_int_distribution<size_t> overlap(1, 4);
      const size_t cut = cut_at(rng), o = overlap(rng);
      const std::string left = EncodeUtf8(t.substr(0, std::min(t.size(), cut + o)));
      const std::string right = EncodeUtf8(t.substr(cut));
      const MergedString merged = MergeStrings(left, right, options);
      ++split_total;
      if (merged.score >= kMinScore) {
        ++split_merged;
        if (merged.text == texts[i]) ++split_exact;
      }
      // Duplicate with one substituted character.
      std::u32string noisy = t;
      noisy[rng() % noisy.size()] = U'#';
      ++noisy_total;
      if (SemiGlobalScore(t, noisy, options) >= kMinScore) ++noisy_merged;
      // An unrelated sign (the next door's plate).
      const std::string& other = texts[(i + 1) % texts.size()];
      if (other != texts[i]) {
        ++unrelated_total;
        const bool merges = SemiGlobalScore(texts[i], other, options) >= kMinScore;
        if (merges) ++unrelated_merged;
        const std::set<std::string> a = words(texts[i]), b = words(other);
        if (std::none_of(a.begin(), a.end(), [&](const std::string& w) { return b.count(w); })) {
          ++disjoint_total;
          if (merges) ++disjoint_merged;
        }
      }
    }
  }
  state.counters["split_merged_pct"] = 100.0 * split_merged / std::max(1, split_total);
  state.counters["split_exact_pct"] = 100.0 * split_exact / std::max(1, split_total);
  state.counters["noisy_dup_merged_pct"] = 100.0 * noisy_merged / std::max(1, noisy_total);
  state.counters["unrelated_merged_pct"] = 100.0 * unrelated_merged / std::max(1, unrelated_total);
  state.counters["no_shared_word_merged_pct"] =
      100.0 * disjoint_merged / std::max(1, disjoint_total);
}
BENCHMARK(BM_EndGapReadings)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace signmap::text

BENCHMARK_MAIN();
