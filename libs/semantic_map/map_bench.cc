// map_bench — ingest and search throughput of the semantic map on one core
// (issue 4 targets: SearchPlaces p99 <= 5 ms over 10,000 landmarks;
// >= 2,000 observations/s ingested with merging into SQLite).
//
//   map_bench [--signs 10000] [--reads_per_sign 2] [--queries 2000] [--dir /tmp]
//
// A synthetic floor: `signs` doorplates 1 m apart (room numbers and names),
// each read `reads_per_sign` times with OCR-like damage (cut at the image
// border, one substituted character). Observations go through
// SemanticMap::AddTextObservations (validation, incremental merge, one
// SQLite transaction per batch with WAL + synchronous=FULL, i.e. an fsync
// per batch) for several batch sizes; then queries with misreads and
// substrings run through SemanticMap::SearchPlaces. Single-threaded.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "libs/semantic_map/semantic_map.h"
#include "libs/semantic_map/sqlite_map_store.h"
#include "libs/semantic_map/test_util.h"

namespace sm = signmap::semantic_map;

namespace {

const char* const kFirst[] = {"Anna",  "John", "Maria", "Peter", "Laura", "David", "Sofia", "Jonas",
                              "Elena", "Paul", "Clara", "Lukas", "Mia",   "Felix", "Nora",  "Ben"};
const char* const kLast[] = {"Smith", "Weber",    "Garcia", "Schmidt", "Novak", "Rossi",  "Fischer",
                             "Meyer", "Kowalski", "Dubois", "Jensen",  "Silva", "Müller", "Bauer"};

struct Sign {
  std::string text;
  Eigen::Vector3d position_m;
};

std::vector<Sign> MakeSigns(int count, std::mt19937* rng) {
  std::vector<Sign> signs;
  for (int k = 0; k < count; ++k) {
    Sign s;
    if (k % 2 == 0) {
      s.text = absl::StrCat(100 + k / 2);
    } else {
      s.text = absl::StrCat((*rng)() % 3 == 0 ? "Dr. " : "", kFirst[(*rng)() % 16], " ",
                            kLast[(*rng)() % 14], " ", 100 + k / 2);
    }
    // 100 corridors of 100 doors, doors 1 m apart, corridors 10 m apart.
    s.position_m = {1.0 * (k % 100), 10.0 * (k / 100), 1.5};
    signs.push_back(s);
  }
  return signs;
}

// One OCR read of a sign: sometimes cut at a border, sometimes one misread
// character, a few centimetres of placement noise.
sm::TextObservation ReadSign(const Sign& sign, std::mt19937* rng) {
  std::uniform_real_distribution<double> noise(-0.05, 0.05);
  std::string text = sign.text;
  const int damage = (*rng)() % 4;
  if (damage == 1 && text.size() > 6) text = text.substr(0, text.size() - 2);  // cut right
  if (damage == 2 && text.size() > 6) text = text.substr(2);                   // cut left
  if (damage == 3) {
    const size_t at = (*rng)() % text.size();
    if (text[at] == '1') text[at] = 'l';
    if (text[at] == '0') text[at] = 'O';
  }
  sm::TextObservation o;
  o.text = text;
  o.confidence = 0.6 + 0.4 * ((*rng)() % 100) / 100.0;
  o.position_m = sign.position_m + Eigen::Vector3d(noise(*rng), noise(*rng), noise(*rng));
  o.normal = {0, -1, 0};
  return o;
}

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * v.size()))];
}

struct IngestResult {
  int batch_size = 0;
  int observations = 0;
  double wall_s = 0, cpu_s = 0;
  int64_t landmarks = 0;
};

IngestResult Ingest(const std::string& dir, const std::vector<Sign>& signs, int reads_per_sign,
                    int batch_size, int max_observations,
                    std::unique_ptr<sm::SqliteMapStore>* keep_store,
                    std::unique_ptr<sm::SemanticMap>* keep_map) {
  const std::string path = absl::StrCat(dir, "/bench_", batch_size, ".db");
  auto store = sm::SqliteMapStore::Open({path});
  if (!store.ok()) {
    std::fprintf(stderr, "open: %s\n", store.status().ToString().c_str());
    std::exit(1);
  }
  auto map = sm::SemanticMap::Create(store->get(), {});
  sm::MapInfo info;
  info.map_id = "bench";
  if (!(*map)->CreateMap(info).ok()) std::exit(1);
  std::mt19937 rng(42);
  // Reads in the order a robot drives past: sign by sign, each read
  // reads_per_sign times in a row.
  std::vector<sm::TextObservation> reads;
  for (const Sign& s : signs) {
    for (int r = 0; r < reads_per_sign; ++r) reads.push_back(ReadSign(s, &rng));
  }
  if (static_cast<int>(reads.size()) > max_observations) reads.resize(max_observations);
  IngestResult result;
  result.batch_size = batch_size;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  for (size_t i = 0; i < reads.size(); i += batch_size) {
    std::vector<sm::TextObservation> batch(reads.begin() + i,
                                           reads.begin() + std::min(reads.size(), i + batch_size));
    auto written = (*map)->AddTextObservations("bench", absl::StrCat("b", i), std::move(batch));
    if (!written.ok()) {
      std::fprintf(stderr, "ingest: %s\n", written.status().ToString().c_str());
      std::exit(1);
    }
  }
  result.cpu_s = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.observations = static_cast<int>(reads.size());
  result.landmarks = (*map)->GetMap("bench")->text_landmark_count;
  if (keep_store != nullptr) {
    *keep_map = std::move(*map);
    *keep_store = std::move(*store);
  }
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  int signs_count = 10000, reads_per_sign = 2, queries = 2000;
  std::string dir;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--signs") absl::SimpleAtoi(argv[i + 1], &signs_count);
    if (flag == "--reads_per_sign") absl::SimpleAtoi(argv[i + 1], &reads_per_sign);
    if (flag == "--queries") absl::SimpleAtoi(argv[i + 1], &queries);
    if (flag == "--dir") dir = argv[i + 1];
  }
  const bool own_dir = dir.empty();
  if (own_dir) dir = sm::testing::MakeTempDir();
  std::mt19937 rng(7);
  const std::vector<Sign> signs = MakeSigns(signs_count, &rng);

  std::printf("Ingest with incremental merging into SQLite (WAL, synchronous=FULL), one thread\n");
  std::printf(
      "| batch size | observations | landmarks | wall [s] | obs/s (wall) | CPU [s] | obs/s (CPU) "
      "|\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|\n");
  std::unique_ptr<sm::SqliteMapStore> store;
  std::unique_ptr<sm::SemanticMap> map;
  for (const int batch_size : {1, 10, 100, 1000}) {
    const bool full = batch_size == 100;  // the map searched below
    const IngestResult r = Ingest(dir, signs, reads_per_sign, batch_size,
                                  batch_size == 1 ? 2000 : signs_count * reads_per_sign,
                                  full ? &store : nullptr, full ? &map : nullptr);
    std::printf("| %d | %d | %lld | %.2f | %.0f | %.2f | %.0f |\n", r.batch_size, r.observations,
                static_cast<long long>(r.landmarks), r.wall_s, r.observations / r.wall_s, r.cpu_s,
                r.observations / std::max(1e-9, r.cpu_s));
  }

  // Queries: room numbers (some with a misread digit), name substrings.
  std::vector<std::string> query_texts;
  for (int q = 0; q < queries; ++q) {
    const Sign& s = signs[rng() % signs.size()];
    std::string query;
    if (q % 3 == 0) {
      query = absl::StrCat("room ", s.text.substr(s.text.rfind(' ') + 1));
      if (q % 2 == 0) std::replace(query.begin(), query.end(), '1', 'l');
    } else if (q % 3 == 1) {
      query = kLast[rng() % 14];
    } else {
      query = absl::StrCat(kFirst[rng() % 16], " ", kLast[rng() % 14]);
    }
    query_texts.push_back(query);
  }
  const auto build_start = std::chrono::steady_clock::now();
  auto first = map->SearchPlaces("bench", "warm up", 10);
  const double build_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - build_start)
          .count();
  if (!first.ok()) return 1;
  std::vector<double> latencies_ms;
  int correct_rooms = 0, room_queries = 0;
  for (size_t q = 0; q < query_texts.size(); ++q) {
    const auto start = std::chrono::steady_clock::now();
    auto results = map->SearchPlaces("bench", query_texts[q], 10);
    latencies_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    if (!results.ok()) return 1;
    if (q % 3 == 0 && !results->empty()) {
      ++room_queries;
      std::string wanted = query_texts[q].substr(5);
      std::replace(wanted.begin(), wanted.end(), 'l', '1');
      const std::string& got = (*results)[0].landmark.text;
      correct_rooms += got.size() >= wanted.size() &&
                       got.compare(got.size() - wanted.size(), wanted.size(), wanted) == 0;
    }
  }
  std::printf("\nSearchPlaces over %lld landmarks (%d queries, top 10, in-process)\n",
              static_cast<long long>(map->GetMap("bench")->text_landmark_count), queries);
  std::printf(
      "| index build [ms] | p50 [ms] | p90 [ms] | p99 [ms] | max [ms] | room queries ranked first "
      "|\n");
  std::printf("|---:|---:|---:|---:|---:|---:|\n");
  std::printf(
      "| %.1f | %.2f | %.2f | %.2f | %.2f | %d/%d |\n", build_ms, Percentile(latencies_ms, 0.5),
      Percentile(latencies_ms, 0.9), Percentile(latencies_ms, 0.99),
      *std::max_element(latencies_ms.begin(), latencies_ms.end()), correct_rooms, room_queries);
  map.reset();
  store.reset();
  for (const int batch_size : {1, 10, 100, 1000}) {
    for (const char* suffix : {"", "-wal", "-shm"}) {
      std::remove(absl::StrCat(dir, "/bench_", batch_size, ".db", suffix).c_str());
    }
  }
  if (own_dir) sm::testing::RemoveTree(dir);
  return 0;
}
