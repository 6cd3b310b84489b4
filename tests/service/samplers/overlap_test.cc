#include "service/samplers/overlap.h"

#include <catch2/catch.hpp>

namespace sgad {

TEST_CASE("the overlap runs from the first executed index to H-1-h", "[samplers]") {
  const ChunkOverlap o = ChunkOverlap::Of(16, 2, 8);
  CHECK(o.first == 1);
  CHECK(o.last == 7);
  CHECK(o.shift == 8);
  CHECK(o.size() == 7);
  CHECK(ChunkOverlap::Of(16, 2, 1).size() == 14);
  CHECK(ChunkOverlap::Of(16, 2, 14).size() == 1);
  // h = H - To + 1: nothing overlaps.
  CHECK(ChunkOverlap::Of(16, 2, 15).empty());
  CHECK(ChunkOverlap::Of(16, 2, 16).size() == 0);
  CHECK_THROWS_AS(ChunkOverlap::Of(16, 0, 1), std::invalid_argument);
  CHECK_THROWS_AS(ChunkOverlap::Of(16, 2, -1), std::invalid_argument);
}

TEST_CASE("guidance weights decay from the first executed index, coherence weights sum to 1",
          "[samplers]") {
  const ChunkOverlap o = ChunkOverlap::Of(8, 2, 4);  // indices 1..3
  const Eigen::VectorXd w = GuidanceWeights(o, 0.5);
  REQUIRE(w.size() == 3);
  CHECK(w[0] == 1.0);
  CHECK(w[1] == 0.5);
  CHECK(w[2] == 0.25);
  const Eigen::VectorXd c = CoherenceWeights(o, 0.5);
  CHECK(c.sum() == Approx(1.0));
  CHECK(c[0] == Approx(1.0 / 1.75));
}

TEST_CASE("a shifted prior lines new index k up with prior index k+h", "[samplers]") {
  Eigen::MatrixXd prior(1, 5);
  prior << 0, 1, 2, 3, 4;
  const Eigen::MatrixXd s = ShiftPrior(prior, 2);
  Eigen::MatrixXd expected(1, 5);
  expected << 2, 3, 4, 4, 4;
  CHECK(s == expected);
  CHECK(ShiftPrior(prior, 0) == prior);
}

}  // namespace sgad
