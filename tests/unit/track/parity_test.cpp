// Row-for-row parity with the reference Python trackers on committed fixtures (data/README.md).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include "test_util.hpp"

using namespace usvt::track;
using namespace usvt::track::test;

namespace {

std::vector<Row> run(TrackerKind kind, const std::string& det_path, bool use_byte = false) {
  const std::vector<Row> dets = read_rows(det_path);
  REQUIRE_FALSE(dets.empty());
  std::map<std::uint32_t, std::vector<usvt::Detection>> frames;
  std::uint32_t last = 0;
  for (const Row& r : dets) {
    frames[r.frame].push_back(det(r.x, r.y, r.w, r.h, r.score));
    last = std::max(last, r.frame);
  }
  TrackerConfig config = reference(kind);
  config.ocsort.use_byte = use_byte;
  auto tracker = make(config);
  std::vector<Row> out;
  for (std::uint32_t f = 1; f <= last; ++f) {
    for (const auto& t : tracker->update(frame(f, frames[f])))
      out.push_back({f, t.id, t.box.left, t.box.top, t.box.width, t.box.height, t.score});
  }
  return out;
}

void compare(const std::vector<Row>& ours, const std::vector<Row>& ref) {
  std::map<std::pair<std::uint32_t, std::uint64_t>, Row> by_key;
  for (const Row& r : ref)
    by_key[{r.frame, r.id}] = r;
  REQUIRE(ours.size() == ref.size());
  std::size_t mismatches = 0;
  for (const Row& r : ours) {
    auto it = by_key.find({r.frame, r.id});
    if (it == by_key.end()) {
      ++mismatches;
      continue;
    }
    const Row& e = it->second;
    const double diff =
        std::max({std::abs(r.x - e.x), std::abs(r.y - e.y), std::abs(r.w - e.w), std::abs(r.h - e.h)});
    if (diff > 1e-3) ++mismatches;
  }
  CHECK(mismatches == 0);
}

const std::string kData = std::string(USVT_SOURCE_DIR) + "/tests/unit/track/data/";

}  // namespace

TEST_CASE("ByteTrack reference preset reproduces the reference rows", "[track][parity]") {
  SECTION("sparse scene") {
    compare(run(TrackerKind::kByteTrack, kData + "sparse_det.txt"),
            read_rows(kData + "sparse_bytetrack_reference.txt"));
  }
  SECTION("dense scene") {
    compare(run(TrackerKind::kByteTrack, kData + "dense_det.txt"),
            read_rows(kData + "dense_bytetrack_reference.txt"));
  }
}

TEST_CASE("OC-SORT reference preset reproduces the reference rows", "[track][parity]") {
  SECTION("sparse scene") {
    compare(run(TrackerKind::kOcSort, kData + "sparse_det.txt"),
            read_rows(kData + "sparse_ocsort_reference.txt"));
  }
  SECTION("dense scene") {
    compare(run(TrackerKind::kOcSort, kData + "dense_det.txt"),
            read_rows(kData + "dense_ocsort_reference.txt"));
  }
}

TEST_CASE("OC-SORT reference preset with its BYTE stage reproduces the reference rows", "[track][parity]") {
  compare(run(TrackerKind::kOcSort, kData + "dense_det.txt", true),
          read_rows(kData + "dense_ocsort_byte_reference.txt"));
}
