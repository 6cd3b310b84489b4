#include "common/stats/stats.h"

#include <stdexcept>

#include <catch2/catch.hpp>

namespace sgad {

TEST_CASE("Student t quantiles match the tables") {
  CHECK(StudentT975(1) == Approx(12.706).epsilon(1e-4));
  CHECK(StudentT975(6) == Approx(2.447).margin(1e-3));
  CHECK(StudentT975(9) == Approx(2.262).margin(1e-3));
  CHECK(StudentT975(11) == Approx(2.201).margin(1e-3));
  CHECK(StudentT975(20) == Approx(2.086).margin(1e-3));
  CHECK(StudentT975(29) == Approx(2.045).margin(1e-3));
  CHECK(StudentT975(49) == Approx(2.010).margin(1e-3));
  CHECK(StudentT975(1000) == Approx(1.962).margin(1e-3));
  CHECK_THROWS_AS(StudentT975(0), std::invalid_argument);
}

TEST_CASE("mean intervals by hand") {
  const MeanInterval m = MeanCi95({1.0, 2.0, 3.0, 4.0});
  CHECK(m.mean == Approx(2.5));
  CHECK(m.stddev == Approx(1.2909944));
  CHECK(m.ci95 == Approx(3.1824 * 1.2909944 / 2.0).epsilon(1e-4));
  CHECK(MeanCi95({0.7}).ci95 == 0.0);
  CHECK(MeanCi95({}).mean == 0.0);
  CHECK(MeanCi95({0.5, 0.5, 0.5}).ci95 == 0.0);
}

TEST_CASE("Wilson intervals by hand") {
  // 8 of 10: the textbook interval [0.4902, 0.9433].
  const RateInterval r = WilsonCi95(8, 10);
  CHECK(r.rate == Approx(0.8));
  CHECK(r.low == Approx(0.4902).margin(1e-4));
  CHECK(r.high == Approx(0.9433).margin(1e-4));
  const RateInterval all = WilsonCi95(50, 50);
  CHECK(all.high == 1.0);
  CHECK(all.low == Approx(0.9287).margin(1e-4));
  CHECK(WilsonCi95(0, 0).high == 0.0);
  CHECK_THROWS_AS(WilsonCi95(3, 2), std::invalid_argument);
}

}  // namespace sgad

namespace sgad {
namespace {

TEST_CASE("Quantile takes the nearest rank, round(q * (n - 1))", "[stats]") {
  const std::vector<double> v = {5.0, 1.0, 4.0, 2.0, 3.0};  // sorted: 1 2 3 4 5
  CHECK(Quantile(v, 0.0) == 1.0);
  CHECK(Quantile(v, 0.5) == 3.0);
  CHECK(Quantile(v, 1.0) == 5.0);
  CHECK(Quantile(v, 0.3) == 2.0);    // 0.3 * 4 = 1.2 -> rank 1
  CHECK(Quantile(v, 0.375) == 3.0);  // 1.5 rounds up -> rank 2
  // An even count's median is the upper of the middle pair.
  CHECK(Quantile(std::vector<double>{4.0, 1.0, 3.0, 2.0}, 0.5) == 3.0);
  // p99 of 1..1000: round(0.99 * 999) = 989 -> the value 990.
  std::vector<int64_t> latencies;
  for (int64_t i = 1000; i >= 1; --i) latencies.push_back(i);
  CHECK(Quantile(latencies, 0.99) == 990);
  CHECK(Quantile(latencies, 0.5) == 501);
  CHECK(Quantile(std::vector<int64_t>{}, 0.5) == 0);
  CHECK(Quantile(std::vector<double>{}, 0.99) == 0.0);
  CHECK(Quantile(std::vector<double>{7.5}, 0.99) == 7.5);
  CHECK_THROWS_WITH(Quantile(v, 1.5), Catch::Contains("q must lie in [0, 1]"));
  CHECK_THROWS_WITH(Quantile(v, -0.1), Catch::Contains("q must lie in [0, 1]"));
}

}  // namespace
}  // namespace sgad
