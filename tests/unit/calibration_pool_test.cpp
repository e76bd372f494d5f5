// Noise-aware calibration (uq/calibration/calibration_pool.*): pooling the members' summaries gives the
// statistics of their samples taken together, the noise of a mean is the standard error of the
// member means, and the stop rule is the equivalence test (two one-sided t-tests) it says it is.
#include <doctest/doctest.h>

#include <cmath>

#include "uq/calibration/calibration_pool.hpp"

using nlohmann::json;

TEST_CASE("calibration pool: two members' summaries pool to the statistics of their samples together") {
  // Member A: samples 1, 2, 3 (mean 2, std 1); B: 5, 7 (mean 6, std sqrt 2). Together 1, 2, 3, 5, 7:
  // mean 3.6, sample variance (6.76 + 2.56 + 0.36 + 1.96 + 11.56) / 4 = 5.8. The noise of the mean
  // from the member means 2 and 6: their std 2 sqrt 2 over sqrt 2 members = 2, with 1 degree of freedom.
  const json a = {{"ucs", {{"mean", 2.0}, {"std", 1.0}, {"n", 3}, {"min", 1.0}, {"max", 3.0}}}};
  const json b = {{"ucs", {{"mean", 6.0}, {"std", std::sqrt(2.0)}, {"n", 2}, {"min", 5.0}, {"max", 7.0}}}};
  const json p = rdea::uq::pool_outputs({a, b})["ucs"];
  CHECK(p["mean"].get<double>() == doctest::Approx(3.6).epsilon(1e-14));
  CHECK(p["std"].get<double>() == doctest::Approx(std::sqrt(5.8)).epsilon(1e-14));
  CHECK(p["cov"].get<double>() == doctest::Approx(std::sqrt(5.8) / 3.6).epsilon(1e-14));
  CHECK(p["n"].get<double>() == 5.0);
  CHECK(p["min"].get<double>() == 1.0);
  CHECK(p["max"].get<double>() == 7.0);
  CHECK(p["noise_se"].get<double>() == doctest::Approx(2.0).epsilon(1e-14));
  CHECK(p["noise_dof"].get<double>() == 1.0);
  // One-sample members (the uniform sample of each packing): no std of their own, all between.
  const json one = rdea::uq::pool_outputs({{{"e", {{"mean", 10.0}, {"std", nullptr}, {"n", 1}}}},
                                           {{"e", {{"mean", 12.0}, {"std", nullptr}, {"n", 1}}}},
                                           {{"e", {{"mean", 14.0}, {"std", nullptr}, {"n", 1}}}}})["e"];
  CHECK(one["mean"].get<double>() == doctest::Approx(12.0).epsilon(1e-14));
  CHECK(one["std"].get<double>() == doctest::Approx(2.0).epsilon(1e-14));
  CHECK(one["noise_se"].get<double>() == doctest::Approx(2.0 / std::sqrt(3.0)).epsilon(1e-14));
  CHECK(one["noise_dof"].get<double>() == 2.0);
  // A member without the output (all its samples failed) adds nothing; alone, no noise estimate.
  const json lone = rdea::uq::pool_outputs({{{"e", {{"mean", 10.0}, {"std", nullptr}, {"n", 1}}}},
                                            {{"e", {{"mean", nullptr}, {"n", 0}}}}})["e"];
  CHECK(lone["n"].get<double>() == 1.0);
  CHECK(lone["noise_se"].is_null());
  CHECK(lone["noise_dof"].get<double>() == 0.0);
}

TEST_CASE("calibration pool: one run's noise is its samples' standard error") {
  const json out = rdea::uq::with_sample_noise({{"y", {{"mean", 3.0}, {"std", 2.0}, {"n", 4}}},
                                                {"z", {{"mean", 3.0}, {"std", nullptr}, {"n", 1}}}});
  CHECK(out["y"]["noise_se"].get<double>() == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(out["y"]["noise_dof"].get<double>() == 3.0);
  CHECK(out["z"]["noise_se"].is_null());
  CHECK(out["z"]["noise_dof"].get<double>() == 0.0);
}

TEST_CASE("calibration pool: an envelope over members is fitted to their average peaks, its noise from their own fits") {
  // Exact Mohr-Coulomb lines sigma_1 = sigma_c + N sigma_3 with sin phi = (N - 1) / (N + 1):
  // member 1 N = 3 (phi 30 deg), member 2 N = 5 (asin(2/3) = 41.81 deg); their average peaks lie on
  // N = 4 (asin 0.6 = 36.87 deg). The noise of phi: |41.81 - 30| / sqrt 2 / sqrt 2.
  const std::vector<double> s3 = {0.0, 1e6, 2e6};
  const std::vector<std::vector<double>> peaks = {{10e6, 13e6, 16e6}, {12e6, 17e6, 22e6}};
  std::string why;
  const json e = rdea::uq::pool_envelope(s3, peaks, why);
  const double deg = 180.0 / M_PI;
  CHECK(why.empty());
  CHECK(e["friction_angle"]["mean"].get<double>() == doctest::Approx(std::asin(0.6) * deg).epsilon(1e-10));
  CHECK(e["sigma_c"]["mean"].get<double>() == doctest::Approx(11e6).epsilon(1e-10));
  const double spread = (std::asin(2.0 / 3.0) - std::asin(0.5)) * deg;
  CHECK(e["friction_angle"]["noise_se"].get<double>() == doctest::Approx(spread / 2.0).epsilon(1e-10));
  CHECK(e["friction_angle"]["noise_dof"].get<double>() == 1.0);
  CHECK(e["sigma_c"]["noise_se"].get<double>() == doctest::Approx(1e6).epsilon(1e-10));  // |12 - 10| MPa / 2
}

TEST_CASE("calibration pool: the equivalence test is two one-sided t-tests at 5 %") {
  // t_0.95 with 4 degrees of freedom is 2.131847 (tables): a miss of 0.01 with a standard error of
  // 0.01 is confirmed within 0.05 (0.0313), one of 0.02 is not (0.0526); without a noise estimate
  // the point rule holds.
  CHECK(rdea::uq::equivalence_margin(1.0, 4.0) == doctest::Approx(2.131847).epsilon(1e-6));
  CHECK(rdea::uq::equivalent(0.01, 0.05, 0.01, 4.0));
  CHECK_FALSE(rdea::uq::equivalent(0.01, 0.05, 0.02, 4.0));
  CHECK(rdea::uq::equivalent(0.049, 0.05, std::nan(""), 0.0));
  CHECK_FALSE(rdea::uq::equivalent(0.051, 0.05, std::nan(""), 0.0));
  CHECK(std::isnan(rdea::uq::equivalence_margin(1.0, 0.0)));
}
