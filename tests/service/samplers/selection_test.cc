#include "service/samplers/selection.h"

#include <catch2/catch.hpp>

namespace sgad {
namespace {

/// A 1-D chunk of horizon `h` whose every action equals `value`.
Eigen::MatrixXd Flat(double value, int h = 6) { return Eigen::MatrixXd::Constant(1, h, value); }

}  // namespace

TEST_CASE("prior distances weight the aligned overlap and sum to the offset", "[samplers]") {
  Eigen::MatrixXd prior(1, 6);
  prior << 0, 0, 10, 10, 10, 10;  // after h = 2, new indices 1..3 meet prior 3..5 (all 10)
  const ChunkOverlap o = ChunkOverlap::Of(6, 2, 2);
  const std::vector<double> d = PriorDistances({Flat(10), Flat(13), Flat(9)}, prior, o, 0.5);
  REQUIRE(d.size() == 3);
  CHECK(d[0] == Approx(0.0));
  CHECK(d[1] == Approx(3.0));  // weights sum to 1
  CHECK(d[2] == Approx(1.0));
  CHECK(ArgMin(d) == 0);

  // Only the overlap counts: a candidate differing outside it is as coherent as a match.
  Eigen::MatrixXd outside = Flat(10);
  outside(0, 0) = -50;
  outside(0, 5) = 99;
  CHECK(PriorDistances({outside}, prior, o, 0.5)[0] == Approx(0.0));
  // Early overlap indices weigh more: an error at index 1 costs more than at index 3.
  Eigen::MatrixXd early = Flat(10), late = Flat(10);
  early(0, 1) = 11;
  late(0, 3) = 11;
  const std::vector<double> e = PriorDistances({early, late}, prior, o, 0.5);
  CHECK(e[0] == Approx(1.0 / 1.75));
  CHECK(e[1] == Approx(0.25 / 1.75));
}

TEST_CASE("contrast scores: near other strong samples, far from weak ones", "[samplers]") {
  // strong {0, 0.1, 5}, weak {5.1}; one positive and one negative neighbour each:
  //   s0: 0.1 - 5.1 = -5.0   s1: 0.1 - 5.0 = -4.9   s2: 4.9 - 0.1 = 4.8
  const std::vector<double> s =
      ContrastScores({Flat(0), Flat(0.1), Flat(5)}, {Flat(5.1)}, 1, 1);
  REQUIRE(s.size() == 3);
  CHECK(s[0] == Approx(-5.0));
  CHECK(s[1] == Approx(-4.9));
  CHECK(s[2] == Approx(4.8));
  CHECK(ArgMin(s) == 0);
}

TEST_CASE("the negative term belongs to each strong candidate, not to weak index i",
          "[samplers]") {
  // Strong {0, 10}, weak {10, 100}. Per strong sample (intended): s0 = 0 - 10, s1 = 0 - 0,
  // so strong 0 (far from the weak policy's mode at 10) wins. The reference code's
  // per-weak term would give s0 = 0 - 0 (weak 0 is at 10, nearest strong 10) and
  // s1 = 0 - 90, choosing strong 1, the sample on the weak mode.
  const std::vector<double> s = ContrastScores({Flat(0), Flat(10)}, {Flat(10), Flat(100)}, 0, 1);
  CHECK(s[0] == Approx(-10.0));
  CHECK(s[1] == Approx(0.0));
  CHECK(ArgMin(s) == 0);
}

TEST_CASE("BID keeps the most coherent third, then contrasts them", "[samplers]") {
  Eigen::MatrixXd prior = Flat(0);
  const ChunkOverlap o = ChunkOverlap::Of(6, 2, 1);
  // Six strong candidates; the two most coherent (0.5 and 1) are kept. Six weak ones; the
  // two most coherent (0.9 and 2) are kept. K = 2: one positive, one negative neighbour.
  const std::vector<Eigen::MatrixXd> strong = {Flat(3), Flat(1), Flat(4), Flat(0.5), Flat(6), Flat(5)};
  const std::vector<Eigen::MatrixXd> weak = {Flat(7), Flat(0.9), Flat(8), Flat(2), Flat(9), Flat(10)};
  const BidChoice c = SelectBid(strong, weak, &prior, o, 0.5, 3);
  // strong 1 (value 1):   d_prior 1   + |1-0.5| - |1-0.9|   = 1.4
  // strong 3 (value 0.5): d_prior 0.5 + |0.5-1| - |0.5-0.9| = 0.6
  CHECK(c.scores[1] == Approx(1.4));
  CHECK(c.scores[3] == Approx(0.6));
  CHECK(std::isinf(c.scores[0]));
  CHECK(c.index == 3);

  // Without a prior nothing is filtered and d_prior is 0.
  const BidChoice free = SelectBid({Flat(0), Flat(0.2), Flat(3)}, {Flat(3.1)}, nullptr, o, 0.5, 3);
  CHECK_FALSE(std::isinf(free.scores[2]));
  CHECK(free.index == 0);
}

TEST_CASE("the reference code's BID contrasts every candidate, then keeps factor by coherence",
          "[samplers]") {
  Eigen::MatrixXd prior = Flat(0);
  const ChunkOverlap o = ChunkOverlap::Of(6, 2, 1);
  const std::vector<Eigen::MatrixXd> strong = {Flat(3), Flat(1), Flat(4), Flat(0.5), Flat(6), Flat(5)};
  const std::vector<Eigen::MatrixXd> weak = {Flat(7), Flat(0.9), Flat(8), Flat(2), Flat(9), Flat(10)};
  // N = 6, factor 3: contrast over N/3 - 1 = 1 other strong and N/3 = 2 weak, all of them;
  // the 3 strong candidates nearest the prior (0.5, 1, 3) compete.
  const BidChoice c = SelectBidFork(strong, weak, &prior, o, 0.5, 3);
  CHECK(c.scores[3] == Approx(0.5 + 0.5 - (0.4 + 1.5) / 2));  // 0.05
  CHECK(c.scores[1] == Approx(1.0 + 0.5 - (0.1 + 1.0) / 2));  // 0.95
  CHECK(c.scores[0] == Approx(3.0 + 1.0 - (1.0 + 2.1) / 2));  // 2.45: weak 2 unfiltered counts
  CHECK(std::isinf(c.scores[2]));
  CHECK(std::isinf(c.scores[4]));
  CHECK(c.index == 3);
  // Without a prior: the contrast alone, over all, with at least one neighbour of each.
  const BidChoice free = SelectBidFork({Flat(0), Flat(0.2), Flat(3)}, {Flat(3.1)}, nullptr, o, 0.5, 3);
  CHECK(free.scores[0] == Approx(0.2 - 3.1));
  CHECK(free.scores[2] == Approx(2.8 - 0.1));
  CHECK(free.index == 0);
  CHECK_THROWS_WITH(SelectBidFork(strong, weak, &prior, o, 0.5, 0), Catch::Contains("factor"));
}

}  // namespace sgad
