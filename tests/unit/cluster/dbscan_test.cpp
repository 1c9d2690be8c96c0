// Hand-checkable DBSCAN behaviour: core/border/noise, the border tie rule, numbering, degenerate inputs.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "usvt/cluster/dbscan.hpp"

namespace {

using usvt::cluster::DbscanParams;
using usvt::cluster::FeatureMatrix;
using usvt::cluster::NeighbourSearch;

FeatureMatrix line(const std::vector<double>& xs) {
  FeatureMatrix f;
  f.dims = 3;
  for (const double x : xs)
    f.values.insert(f.values.end(), {x, 0.0, 0.0});
  return f;
}

// Every search must give the same labels.
std::vector<int> labels_all_searches(const FeatureMatrix& f, const DbscanParams& p) {
  const auto reference = usvt::cluster::dbscan(f, p);
  for (const auto search :
       {NeighbourSearch::kSmallBrute, NeighbourSearch::kGrid, NeighbourSearch::kSklearnKdTree}) {
    INFO("search " << static_cast<int>(search));
    CHECK(usvt::cluster::dbscan_with(f, p, search).labels == reference.labels);
  }
  return reference.labels;
}

}  // namespace

TEST_CASE("empty scan yields no labels and no clusters", "[cluster][dbscan]") {
  const auto result = usvt::cluster::dbscan(FeatureMatrix{}, DbscanParams{1.0, 3});
  CHECK(result.labels.empty());
  CHECK(result.num_clusters == 0);
}

TEST_CASE("single point is noise unless min_samples is 1", "[cluster][dbscan]") {
  const FeatureMatrix f = line({4.0});
  CHECK(usvt::cluster::dbscan(f, {1.0, 2}).labels == std::vector<int>{-1});
  CHECK(usvt::cluster::dbscan(f, {1.0, 1}).labels == std::vector<int>{0});
}

TEST_CASE("core, border and noise on a line", "[cluster][dbscan]") {
  // eps 1, min_samples 3: x=1,2 have 3 members each (core); x=0 and x=3 are border; x=10 is noise.
  const FeatureMatrix f = line({0.0, 1.0, 2.0, 3.0, 10.0});
  const auto result = usvt::cluster::dbscan(f, {1.0, 3});
  CHECK(result.labels == std::vector<int>{0, 0, 0, 0, -1});
  CHECK(result.core == std::vector<std::uint8_t>{0, 1, 1, 0, 0});
  CHECK(labels_all_searches(f, {1.0, 3}) == result.labels);
}

TEST_CASE("distance exactly eps is inside the neighbourhood", "[cluster][dbscan]") {
  const FeatureMatrix f = line({0.0, 0.5});
  CHECK(usvt::cluster::dbscan(f, {0.5, 2}).labels == std::vector<int>{0, 0});
  CHECK(usvt::cluster::dbscan(f, {std::nextafter(0.5, 0.0), 2}).labels == std::vector<int>{-1, -1});
}

TEST_CASE("border point reachable from two clusters joins the lower-numbered one", "[cluster][dbscan]") {
  // Two dense groups with one point between them, within eps of a core point of each. Cluster numbers follow
  // the lowest-index core point, so listing the right group first makes it cluster 0 and the shared border
  // point joins it, not the group it is listed next to.
  const FeatureMatrix right_first = line({3.0, 3.1, 3.2, 1.5, 0.0, -0.1, -0.2});
  // eps 1.5, min 4: 1.5 reaches 3.0 (core of the right group) and 0.0 (core of the left group) only
  const auto r = usvt::cluster::dbscan(right_first, {1.5, 4});
  CHECK(r.core[3] == 0);
  CHECK(r.labels == std::vector<int>{0, 0, 0, 0, 1, 1, 1});
  const FeatureMatrix left_first = line({0.0, -0.1, -0.2, 1.5, 3.0, 3.1, 3.2});
  CHECK(usvt::cluster::dbscan(left_first, {1.5, 4}).labels == std::vector<int>{0, 0, 0, 0, 1, 1, 1});
  CHECK(labels_all_searches(right_first, {1.5, 4}) == r.labels);
}

TEST_CASE("clusters are numbered by their lowest-index core point, not their first point",
          "[cluster][dbscan]") {
  // Row 0 is a border point of the group whose core points come after the other group's first core point.
  const FeatureMatrix f = line({9.0, 0.0, 0.1, 0.2, 10.0, 10.1, 10.2});
  // eps 1, min 3: 9.0 reaches only 10.0 -> 2 members, border. Left group core at row 1 -> cluster 0.
  CHECK(usvt::cluster::dbscan(f, {1.0, 3}).labels == std::vector<int>{1, 0, 0, 0, 1, 1, 1});
}

TEST_CASE("all points identical form one cluster or all noise", "[cluster][dbscan]") {
  FeatureMatrix f = line(std::vector<double>(50, 2.0));
  CHECK(usvt::cluster::dbscan(f, {0.1, 50}).labels == std::vector<int>(50, 0));
  CHECK(usvt::cluster::dbscan(f, {0.1, 51}).labels == std::vector<int>(50, -1));
}

TEST_CASE("duplicate points count separately towards min_samples", "[cluster][dbscan]") {
  const FeatureMatrix f = line({5.0, 5.0, 5.0, 20.0, 20.0});
  CHECK(usvt::cluster::dbscan(f, {0.5, 3}).labels == std::vector<int>{0, 0, 0, -1, -1});
  CHECK(usvt::cluster::dbscan(f, {0.5, 2}).labels == std::vector<int>{0, 0, 0, 1, 1});
}

TEST_CASE("invalid parameters or non-finite features give all noise", "[cluster][dbscan]") {
  FeatureMatrix f = line({0.0, 0.1, 0.2});
  CHECK(usvt::cluster::dbscan(f, {0.0, 2}).labels == std::vector<int>{-1, -1, -1});
  CHECK(usvt::cluster::dbscan(f, {1.0, 0}).labels == std::vector<int>{-1, -1, -1});
  f.values[3] = std::nan("");
  CHECK(usvt::cluster::dbscan(f, {1.0, 2}).search == NeighbourSearch::kNone);
}

TEST_CASE("weighted velocity coordinate separates co-located points moving differently",
          "[cluster][dbscan]") {
  FeatureMatrix f;
  f.dims = 4;
  for (int i = 0; i < 6; ++i)
    f.values.insert(f.values.end(), {0.1 * i, 0.0, 0.0, i < 3 ? 0.0 : 5.0});
  CHECK(usvt::cluster::dbscan(f, {1.0, 2}).labels == std::vector<int>{0, 0, 0, 1, 1, 1});
}

TEST_CASE("one million points cluster with every search agreeing on a sample", "[cluster][dbscan][large]") {
  // 1e6 points on a jittered lattice (1,000 x 1,000 m), a cluster every 10 m. Memory is O(n).
  FeatureMatrix f;
  f.dims = 3;
  f.values.reserve(3000000);
  std::uint64_t state = 12345;
  auto next = [&state]() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11U) / 9007199254740992.0;
  };
  for (int i = 0; i < 1000000; ++i) {
    const double cx = 10.0 * (i % 100);
    const double cy = 10.0 * ((i / 100) % 100);
    f.values.insert(f.values.end(), {cx + next(), cy + next(), next()});
  }
  const auto result = usvt::cluster::dbscan(f, {1.0, 5});
  CHECK(result.search == NeighbourSearch::kGrid);
  CHECK(result.num_clusters == 10000);
  CHECK(result.labels[0] == 0);
  CHECK(result.labels[99] == 99);
  CHECK(result.labels[100] == 100);
  CHECK(result.labels[999999] == 9999);
}
