// Reliability analysis (uq/reliability/): subset simulation, FORM/SORM and importance sampling on
// limit states with known failure probabilities, and the study kind that runs them.
// - Subset simulation: a linear limit state of 50 standard normals at β = 3.72 and 4.26
//   (P = Φ(−β) = 1.0e-4, 1.0e-5) and the hypersphere g = r² − |u|² in 10 dimensions (P the χ²₁₀
//   tail, Au & Beck's and Papaioannou et al.'s nonlinear benchmark): over 200 seeded runs the
//   exact P lies in the estimate's own 95 % interval in at least 90 % of them (the issue's
//   criterion), and the estimates are unbiased within 4 standard errors.
// - FORM: β of a linear limit state exactly; on the paraboloid g = β − u_d + κ/2 Σ u_i² the
//   design point is (0, …, β) and SORM's Breitung formula Φ(−β)(1 + βκ)^{−(d−1)/2} holds to the
//   finite differences' error; against the exact P (a 1-D integral) Hohenbichler–Rackwitz is
//   closer than FORM.
// - Importance sampling around FORM's design point: coverage over 100 seeds.
// - The study kind: analytic.linear with normal inputs (P exact), level 0 bitwise the plain
//   study, a resumed run bitwise the same, the checks of /reliability.

#include <doctest/doctest.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_randist.h>

#include <cmath>
#include <numeric>

#include "tests/study_support.hpp"
#include "tests/support.hpp"
#include "uq/reliability/form.hpp"
#include "uq/reliability/reliability.hpp"
#include "uq/reliability/subset_simulation.hpp"
#include "uq/run/runner.hpp"
#include "uq/core/stream.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

/// Germs of `dim` iid standard normals per base, drawn once per base from the study streams.
class GermSpace {
 public:
  GermSpace(std::uint64_t seed, std::size_t dim) : seed_(seed), dim_(dim) {}
  std::vector<double> at(const uq::Germ& germ) {
    std::vector<double> u(dim_, 0.0);
    for (std::size_t j = 0; j < germ.shift.size(); ++j) u[j] = germ.shift[j];
    for (const auto& t : germ.terms) {
      const auto& xi = base(t.base);
      for (std::size_t j = 0; j < dim_; ++j) u[j] += t.weight * xi[j];
    }
    return u;
  }
  const std::vector<double>& base(std::uint64_t b) {
    while (bases_.size() <= b) {
      uq::Stream s(seed_, bases_.size(), uq::StreamPurpose::sampler);
      std::vector<double> xi(dim_);
      for (double& x : xi) x = s.normal();
      bases_.push_back(std::move(xi));
    }
    return bases_[b];
  }

 private:
  std::uint64_t seed_;
  std::size_t dim_;
  std::vector<std::vector<double>> bases_;
};

template <class G>
uq::SubsetResult run_subset(std::uint64_t seed, std::size_t dim, const uq::SubsetOptions& o, G g) {
  GermSpace space(seed, dim);
  return uq::subset_simulation(o, [&](const std::vector<uq::Germ>& germs, std::size_t, std::size_t) {
    std::vector<double> out;
    out.reserve(germs.size());
    for (const auto& germ : germs) out.push_back(g(space.at(germ)));
    return std::optional<std::vector<double>>(out);
  });
}

struct Coverage {
  std::size_t covered = 0, runs = 0;
  double sum = 0, sum2 = 0, cov_sum = 0, evaluations = 0;
};

template <class G>
Coverage subset_coverage(double exact, std::size_t dim, std::size_t runs, const uq::SubsetOptions& o, G g) {
  Coverage c;
  for (std::size_t s = 0; s < runs; ++s) {
    const uq::SubsetResult r = run_subset(1000 + s, dim, o, g);
    REQUIRE(r.reached);
    c.covered += (r.lower <= exact && exact <= r.upper) ? 1 : 0;
    c.sum += r.probability / exact;
    c.sum2 += (r.probability / exact) * (r.probability / exact);
    c.cov_sum += r.cov;
    c.evaluations += static_cast<double>(r.evaluations);
    ++c.runs;
  }
  return c;
}

void check_coverage(const Coverage& c, const char* what) {
  const double n = static_cast<double>(c.runs), mean = c.sum / n;
  const double se = std::sqrt((c.sum2 / n - mean * mean) / n);
  MESSAGE(std::string(what) << ": " << c.covered << " of " << c.runs << " intervals cover P; mean P/P_exact " << mean << " +- " << se
                << ", mean cov " << c.cov_sum / n << ", " << c.evaluations / n << " evaluations per run");
  CHECK(c.covered >= static_cast<std::size_t>(std::ceil(0.9 * n)));
  CHECK(std::abs(mean - 1.0) <= 4.0 * se);
}

double linear_g(const std::vector<double>& u, double beta) {
  return beta - std::accumulate(u.begin(), u.end(), 0.0) / std::sqrt(static_cast<double>(u.size()));
}

}  // namespace

TEST_CASE("subset simulation: a linear limit state of 50 normals at 1e-4 and 1e-5, 200 runs each") {
  uq::SubsetOptions o;
  o.samples_per_level = 1000;
  for (double beta : {3.72, 4.26}) {
    CAPTURE(beta);
    const double exact = gsl_cdf_ugaussian_Q(beta);
    const Coverage c = subset_coverage(exact, 50, 200, o, [beta](const std::vector<double>& u) { return linear_g(u, beta); });
    check_coverage(c, beta < 4 ? "linear, beta 3.72" : "linear, beta 4.26");
  }
}

TEST_CASE("subset simulation: outside the hypersphere r^2 = chi2_10 tail at 1e-4, 200 runs") {
  const std::size_t d = 10;
  const double r2 = gsl_cdf_chisq_Qinv(1e-4, static_cast<double>(d));
  uq::SubsetOptions o;
  o.samples_per_level = 1000;
  const Coverage c = subset_coverage(1e-4, d, 200, o, [r2](const std::vector<double>& u) {
    return r2 - std::inner_product(u.begin(), u.end(), u.begin(), 0.0);
  });
  check_coverage(c, "hypersphere, d 10");
}

TEST_CASE("subset simulation: level 0 is plain Monte Carlo, a germ step keeps unit variance, failures and stops") {
  uq::SubsetOptions o;
  o.samples_per_level = 100;
  std::vector<uq::Germ> first;
  std::size_t calls = 0;
  double weight_sq_max_error = 0.0;
  GermSpace space(5, 3);
  const auto r = uq::subset_simulation(o, [&](const std::vector<uq::Germ>& germs, std::size_t level, std::size_t) {
    if (calls++ == 0) first = germs;
    std::vector<double> g;
    for (const auto& germ : germs) {
      double w2 = 0;
      for (const auto& t : germ.terms) w2 += t.weight * t.weight;
      weight_sq_max_error = std::max(weight_sq_max_error, std::abs(w2 - 1.0));
      const auto u = space.at(germ);
      // Every 7th proposal fails: rejected, counted, never a sample.
      g.push_back(level > 0 && (germ.terms.back().base % 7 == 0) ? NAN : 3.0 - u[0]);
    }
    return std::optional<std::vector<double>>(g);
  });
  REQUIRE(first.size() == 100);
  for (std::size_t i = 0; i < first.size(); ++i) CHECK(first[i].is_plain());
  CHECK(first[99].terms[0].base == 99);
  CHECK(weight_sq_max_error < 1e-12);  // Σ w² = 1: every germ is standard normal
  CHECK(r.reached);
  CHECK(r.failed_evaluations > 0);
  for (const auto& l : r.levels) CHECK(l.samples == 100);
  // A stopped evaluator stops the run, with nothing final.
  std::size_t batches = 0;
  const auto stopped = uq::subset_simulation(o, [&](const std::vector<uq::Germ>& germs, std::size_t, std::size_t) {
    if (++batches == 3) return std::optional<std::vector<double>>();
    std::vector<double> g;
    for (const auto& germ : germs) g.push_back(3.0 - space.at(germ)[0]);
    return std::optional<std::vector<double>>(g);
  });
  CHECK(stopped.interrupted);
  CHECK(batches == 3);
}

TEST_CASE("FORM: a linear limit state's beta and alpha are exact") {
  const std::vector<double> a{0.6, -0.8, 0.0};  // unit normal: g = 3 − a·u, β = 3, α = a
  const auto eval = [&](const std::vector<std::vector<double>>& pts, const std::string&) {
    std::vector<double> g;
    for (const auto& u : pts) g.push_back(3.0 - std::inner_product(a.begin(), a.end(), u.begin(), 0.0));
    return std::optional<std::vector<double>>(g);
  };
  uq::FormOptions tight;
  tight.tolerance = 1e-9;
  const uq::FormResult f = uq::form(3, tight, eval);
  REQUIRE(f.converged);
  CHECK(f.beta == doctest::Approx(3.0).epsilon(1e-9));
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(f.alpha[i] == doctest::Approx(a[i]).epsilon(1e-6));
    CHECK(f.design_point[i] == doctest::Approx(3.0 * a[i]).epsilon(1e-6));
  }
  CHECK(f.probability == doctest::Approx(gsl_cdf_ugaussian_Q(3.0)).epsilon(1e-8));
  CHECK(f.iterations <= 3);
  // The origin in the failure domain: β negative.
  const auto neg = uq::form(3, tight, [&](const std::vector<std::vector<double>>& pts, const std::string&) {
    std::vector<double> g;
    for (const auto& u : pts) g.push_back(-1.0 - std::inner_product(a.begin(), a.end(), u.begin(), 0.0));
    return std::optional<std::vector<double>>(g);
  });
  CHECK(neg.beta == doctest::Approx(-1.0).epsilon(1e-9));
}

namespace {

struct Parabola {
  double beta, kappa;
};

double parabola_integrand(double x, void* p) {
  const auto* q = static_cast<const Parabola*>(p);
  return gsl_ran_ugaussian_pdf(x) * gsl_cdf_ugaussian_Q(q->beta + 0.5 * q->kappa * x * x);
}

}  // namespace

TEST_CASE("SORM: the paraboloid's curvatures and Breitung's formula, Hohenbichler-Rackwitz nearer the exact P") {
  const double beta = 3.0, kappa = 0.2;
  for (std::size_t d : {2u, 4u}) {
    CAPTURE(d);
    const auto eval = [&](const std::vector<std::vector<double>>& pts, const std::string&) {
      std::vector<double> g;
      for (const auto& u : pts) {
        double t = 0;
        for (std::size_t i = 0; i + 1 < u.size(); ++i) t += u[i] * u[i];
        g.push_back(beta - u.back() + 0.5 * kappa * t);
      }
      return std::optional<std::vector<double>>(g);
    };
    uq::FormOptions o;
    o.start = std::vector<double>(d, 0.3);  // off the axis: the search must find (0, …, β)
    o.sorm = true;
    o.tolerance = 1e-9;
    const uq::FormResult f = uq::form(d, o, eval);
    REQUIRE(f.converged);
    CHECK(f.beta == doctest::Approx(beta).epsilon(1e-6));
    REQUIRE(f.curvatures.size() == d - 1);
    for (double k : f.curvatures) CHECK(k == doctest::Approx(kappa).epsilon(1e-4));
    const double breitung = gsl_cdf_ugaussian_Q(beta) * std::pow(1.0 + beta * kappa, -0.5 * static_cast<double>(d - 1));
    CHECK(f.breitung == doctest::Approx(breitung).epsilon(1e-4));
    if (d == 2) {
      // Exact: P = ∫ φ(x) Φ(−β − κx²/2) dx.
      Parabola p{beta, kappa};
      gsl_function fn{&parabola_integrand, &p};
      gsl_integration_workspace* w = gsl_integration_workspace_alloc(200);
      double exact = 0, err = 0;
      gsl_integration_qagi(&fn, 0, 1e-12, 200, w, &exact, &err);
      gsl_integration_workspace_free(w);
      MESSAGE("paraboloid beta 3, kappa 0.2: exact " << exact << ", FORM " << f.probability << ", Breitung " << f.breitung
                                                     << ", HR " << f.hohenbichler);
      CHECK(std::abs(f.hohenbichler - exact) < std::abs(f.probability - exact));
      CHECK(std::abs(f.hohenbichler / exact - 1.0) < 0.05);
    }
  }
}

TEST_CASE("importance sampling around FORM's design point: a linear limit state at 1e-5, 100 seeds") {
  const std::size_t d = 5;
  const double beta = 4.26, exact = gsl_cdf_ugaussian_Q(beta);
  std::vector<double> center(d, beta / std::sqrt(static_cast<double>(d)));
  std::size_t covered = 0;
  double sum = 0;
  for (std::uint64_t s = 0; s < 100; ++s) {
    GermSpace space(500 + s, d);
    std::vector<std::vector<double>> xi;
    std::vector<double> g;
    for (std::uint64_t b = 0; b < 1000; ++b) {
      xi.push_back(space.base(b));
      std::vector<double> u = xi.back();
      for (std::size_t j = 0; j < d; ++j) u[j] += center[j];
      g.push_back(linear_g(u, beta));
    }
    const uq::ImportanceResult r = uq::importance_estimate(center, xi, g, 0.95);
    covered += (r.lower <= exact && exact <= r.upper) ? 1 : 0;
    sum += r.probability / exact;
  }
  MESSAGE("importance sampling: " << covered << " of 100 intervals cover; mean P/P_exact " << sum / 100);
  CHECK(covered >= 90);
  CHECK(sum / 100 == doctest::Approx(1.0).epsilon(0.02));
}

namespace {

/// analytic.linear with normal inputs: y = 1 + 2 x1 − 0.5 x2 + 3 x3 is normal, μ = 5,
/// σ² = 2²·0.3² + 0.5²·1 + 3²·0.5² = 2.86.
json reliability_study(const std::filesystem::path& out, const json& reliability) {
  return {{"name", "linear_reliability"},
          {"seed", 7},
          {"parameters",
           {{"x1", {{"type", "normal"}, {"mean", 0.5}, {"std", 0.3}}},
            {"x2", {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}}},
            {"x3", {{"type", "normal"}, {"mean", 1.0}, {"std", 0.5}}}}},
          {"sampler", {{"type", "mc"}, {"samples", 10}}},
          {"model",
           {{"type", "analytic.linear"}, {"intercept", 1.0}, {"coefficients", {{"x1", 2.0}, {"x2", -0.5}, {"x3", 3.0}}}}},
          {"output", {{"dir", out.string()}, {"figures", false}}},
          {"reliability", reliability}};
}

const double kSigma = std::sqrt(2.86);

uq::ReliabilityResult run_reliability_study(const json& doc, bool resume = false) {
  uq::Study s = uq::build_study(doc, test::app_registry());
  return uq::run_reliability(s, uq::RunOptions::quiet(resume));
}

}  // namespace

TEST_CASE("reliability study: subset simulation of analytic.linear, level 0 the plain study, resume bitwise") {
  const auto dir = test::fresh_dir("reliability_subset");
  const double beta = 3.72, threshold = 5.0 - beta * kSigma;
  const json doc = reliability_study(dir / "ss", {{"output", "y"}, {"threshold", threshold}, {"samples_per_level", 300}});
  const auto r = run_reliability_study(doc);
  const auto& s = r.summary;
  const double exact = gsl_cdf_ugaussian_Q(beta);
  MESSAGE("analytic.linear subset: P " << s["probability"] << " cov " << s["cov"] << " interval " << s["interval"]
                                       << " exact " << exact);
  CHECK(s["reached"].get<bool>());
  CHECK(s["interval"][0].get<double>() <= exact);
  CHECK(exact <= s["interval"][1].get<double>());
  CHECK(std::filesystem::exists(dir / "ss" / "reliability.json"));
  CHECK(std::filesystem::exists(dir / "ss" / "samples.csv"));
  CHECK(std::filesystem::exists(dir / "ss" / "level_1" / "step_01" / "germs.json"));

  // Level 0 is sample 0..N−1 of the plain study, bitwise.
  json plain = doc;
  plain.erase("reliability");
  plain["sampler"]["samples"] = 300;
  plain["output"]["dir"] = (dir / "plain").string();
  uq::Study ps = uq::build_study(plain, test::app_registry());
  (void)uq::run_study(ps, uq::RunOptions::quiet());
  const auto level0 = uq::Journal::read(dir / "ss" / "level_0" / "journal.jsonl").records;
  const auto plain_records = uq::Journal::read(dir / "plain" / "journal.jsonl").records;
  REQUIRE(level0.size() == plain_records.size());
  for (std::size_t i = 0; i < level0.size(); ++i) CHECK(level0[i].scalars[0] == plain_records[i].scalars[0]);

  // Resuming a finished run replays it from the batches' journals: the same numbers.
  const auto again = run_reliability_study(doc, true);
  CHECK(again.summary["probability"] == s["probability"]);
  CHECK(again.summary["cov"] == s["cov"]);
  // Another p0 makes other germs: refused, not mixed in.
  json changed = doc;
  changed["reliability"]["p0"] = 0.2;
  CHECK_THROWS_AS(run_reliability_study(changed, true), uq::OutputDirError);
  // A lower threshold shifts every g alike, so the levels' thresholds, seeds and accepted moves are
  // the same: resuming reuses every batch and adds levels, exactly as a fresh run.
  json lower = doc;
  lower["reliability"]["threshold"] = threshold - 1.0;
  const auto extended = run_reliability_study(lower, true);
  lower["output"]["dir"] = (dir / "fresh").string();
  const auto fresh = run_reliability_study(lower);
  CHECK(extended.summary["levels"].size() > s["levels"].size());
  CHECK(extended.summary["probability"] == fresh.summary["probability"]);
  CHECK(extended.summary["evaluations"] == fresh.summary["evaluations"]);
}

TEST_CASE("reliability study: FORM, SORM and importance sampling of analytic.linear") {
  const auto dir = test::fresh_dir("reliability_form");
  const double beta = 4.26, threshold = 5.0 - beta * kSigma, exact = gsl_cdf_ugaussian_Q(beta);
  const auto f = run_reliability_study(reliability_study(dir / "form", {{"output", "y"}, {"threshold", threshold},
                                                                        {"method", "sorm"}}));
  CHECK(f.summary["beta"].get<double>() == doctest::Approx(beta).epsilon(1e-6));
  CHECK(f.summary["converged"].get<bool>());
  // α² of x3: its share of the variance, 2.25 / 2.86.
  CHECK(f.summary["importance_factors"]["x3"].get<double>() == doctest::Approx(2.25 / 2.86).epsilon(1e-5));
  for (double k : f.summary["sorm"]["curvatures"].get<std::vector<double>>()) CHECK(std::abs(k) < 1e-3);
  const auto is = run_reliability_study(reliability_study(dir / "is", {{"output", "y"}, {"threshold", threshold},
                                                                       {"method", "importance"}, {"samples", 2000}}));
  const auto& s = is.summary;
  MESSAGE("analytic.linear importance: P " << s["probability"] << " cov " << s["cov"] << " exact " << exact);
  CHECK(s["interval"][0].get<double>() <= exact);
  CHECK(exact <= s["interval"][1].get<double>());
  CHECK(s["cov"].get<double>() < 0.1);
}

TEST_CASE("reliability study: what /reliability refuses") {
  const auto dir = test::fresh_dir("reliability_refused");
  json doc = reliability_study(dir / "x", {{"output", "nope"}, {"threshold", 0.0}});
  CHECK(test::study_refused_at(doc, "/reliability/output"));
  doc["reliability"] = {{"output", "y"}, {"threshold", 0.0}, {"method", "importance"}, {"design_point", {1.0}}};
  CHECK(test::study_refused_at(doc, "/reliability/design_point"));
  doc["reliability"] = {{"output", "y"}, {"threshold", 0.0}};
  doc["sampler"] = {{"type", "lhs"}, {"samples", 10}};
  CHECK(test::study_refused_at(doc, "/sampler/type"));
  doc["sampler"] = {{"type", "mc"}, {"samples", 10}};
  doc["sweep"] = {{"parameters", {{"/model/intercept", {1.0, 2.0}}}}};
  CHECK(test::study_refused_at(doc, "/sweep"));
}

namespace {

/// fields.probe with a cross-correlated cholesky pair, an mlem field and a white one: every path
/// from a sample's normals to its Gaussian fields.
json germ_probe_study(const std::filesystem::path& out) {
  const json se = {{"type", "squared_exponential"}, {"theta", 0.01}};
  return {{"name", "germ_probe"},
          {"seed", 2029},
          {"sampler", {{"type", "mc"}, {"samples", 4}}},
          {"fields",
           {{"E", {{"kernel", se}, {"generator", {{"type", "cholesky"}}}}},
            {"c", {{"kernel", se}, {"generator", {{"type", "cholesky"}}}}},
            {"m", {{"kernel", se}, {"generator", {{"type", "mlem"}}}}},
            {"w", {{"kernel", {{"type", "exponential"}, {"theta", 0.0}}}}}}},
          {"field_correlations", {{{"fields", {"E", "c"}}, {"matrix", {{1, 0.6}, {0.6, 1}}}}}},
          {"model", {{"type", "fields.probe"}, {"lower", {0, 0, 0}}, {"upper", {0.03, 0.03, 0.06}}, {"n", {3, 3, 4}}}},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}

}  // namespace

TEST_CASE("germ space: a combination of germs gives the combination of Gaussian fields, replayed normals give the sample") {
  const auto dir = test::fresh_dir("germ_space");
  uq::Study s = uq::build_study(germ_probe_study(dir / "x"), test::app_registry());
  uq::prepare_study(s);
  const auto sizes = s.fields.germ_sizes();
  REQUIRE(sizes.size() == 4);
  CHECK(sizes[0] == 36);  // cholesky: one normal per point
  CHECK(sizes[1] == 36);
  CHECK(sizes[2] > 0);    // mlem: its coarse set and one per remaining point
  CHECK(sizes[3] == 36);  // white: one per point
  uq::FieldReport report;
  // Linearity: Gaussian part of 0.6 ξ(1) + 0.8 ξ(2) = 0.6 G(1) + 0.8 G(2) (marginals are standard normal here).
  uq::FieldValues a, b, mix;
  s.fields.realize(s.seed, 1, a, report);
  s.fields.realize(s.seed, 2, b, report);
  s.fields.realize_germ(s.seed, uq::Germ{{{1, 0.6}, {2, 0.8}}, {}, {}}, mix, report);
  for (std::size_t k = 0; k < 4; ++k) {
    for (std::size_t p = 0; p < a.values[k].size(); ++p) {
      CHECK(mix.values[k][p] == doctest::Approx(0.6 * a.values[k][p] + 0.8 * b.values[k][p]).epsilon(1e-12));
    }
  }
  // A plain germ is the sample bitwise; its normals replayed as a shift are the same fields.
  uq::FieldValues plain, replayed;
  s.fields.realize_germ(s.seed, uq::Germ::plain(3), plain, report);
  uq::FieldValues direct;
  s.fields.realize(s.seed, 3, direct, report);
  CHECK(plain.values == direct.values);
  const auto normals = s.fields.germ_normals(s.seed, 3, sizes);
  s.fields.realize_germ(s.seed, uq::Germ{{}, {}, normals}, replayed, report);
  for (std::size_t k = 0; k < 4; ++k) {
    for (std::size_t p = 0; p < direct.values[k].size(); ++p) {
      CHECK(replayed.values[k][p] == doctest::Approx(direct.values[k][p]).epsilon(1e-12));
    }
  }
  // A stream replaying fewer normals than a generator draws is an error, not a silent reuse.
  uq::Stream short_stream(1, 0, uq::StreamPurpose::fields);
  const std::vector<double> two{0.5, -0.5};
  short_stream.replay(two);
  CHECK(short_stream.normal() == 0.5);
  CHECK(short_stream.normal() == -0.5);
  CHECK_THROWS_AS((void)short_stream.normal(), std::logic_error);
}

TEST_CASE("reliability study: a run stopped part-way (batches missing, a journal torn) resumes to the same numbers") {
  const auto dir = test::fresh_dir("reliability_resume");
  const double threshold = 5.0 - 3.72 * kSigma;
  const json doc = reliability_study(dir / "ss", {{"output", "y"}, {"threshold", threshold}, {"samples_per_level", 200}});
  const auto whole = run_reliability_study(doc);
  // What a kill leaves: the last level's later steps never ran, one step's journal cut mid-line,
  // no reliability.json.
  const std::size_t last = whole.summary["levels"].size() - 1;
  REQUIRE(last >= 1);
  const auto level_dir = dir / "ss" / ("level_" + std::to_string(last));
  for (int step = 5; step <= 9; ++step) {
    std::filesystem::remove_all(level_dir / (step < 10 ? "step_0" + std::to_string(step) : "step_" + std::to_string(step)));
  }
  const auto journal = level_dir / "step_04" / "journal.jsonl";
  const std::string text = test::read_text(journal);
  test::write_text(journal, text.substr(0, text.size() / 2));
  std::filesystem::remove(dir / "ss" / "reliability.json");
  CHECK_THROWS_AS(run_reliability_study(doc), uq::OutputDirError);  // not without --resume
  const auto resumed = run_reliability_study(doc, true);
  CHECK(resumed.summary["probability"] == whole.summary["probability"]);
  CHECK(resumed.summary["cov"] == whole.summary["cov"]);
  CHECK(resumed.summary["levels"] == whole.summary["levels"]);
}

TEST_CASE("reliability study: FORM over a field's germ (bar.dynamic, 6 segments, a modulus field)") {
  const auto dir = test::fresh_dir("reliability_field_form");
  // A series bar's effective modulus is the harmonic mean of its segments' moduli, a smooth limit
  // state in the field's 6 normals: every coordinate of the design point is negative (the most
  // probable weak bar is weak everywhere), and SORM lies in subset simulation's interval on the
  // same study.
  json doc = {{"name", "bar_form"},
              {"seed", 3},
              {"sampler", {{"type", "mc"}, {"samples", 10}}},
              {"fields",
               {{"E", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.3}}},
                       {"generator", {{"type", "cholesky"}}},
                       {"marginal", {{"type", "lognormal"}, {"mean", 1.0}, {"cov", 0.2}}}}}}},
              {"model",
               {{"type", "bar.dynamic"}, {"segments", 6}, {"modulus_field", "E"}, {"strain_rate", 0.01}, {"ramp_time", 0.01},
                {"viscosity", 300000.0}, {"rtol", 1e-8}, {"max_strain", 0.001}, {"failure", false}, {"output_points", 20}}},
              {"output", {{"dir", (dir / "form").string()}, {"figures", false}}},
              {"reliability", {{"output", "effective_modulus"}, {"threshold", 2.3e9}, {"method", "sorm"}}}};
  const auto f = run_reliability_study(doc);
  CHECK(f.summary["converged"].get<bool>());
  CHECK(f.summary["design_point"].size() == 6);
  for (double u : f.summary["design_point"].get<std::vector<double>>()) CHECK(u < 0.0);
  doc["reliability"] = {{"output", "effective_modulus"}, {"threshold", 2.3e9}, {"samples_per_level", 500}};
  doc["output"]["dir"] = (dir / "subset").string();
  const auto ss = run_reliability_study(doc);
  const double p_sorm = f.summary["sorm"]["hohenbichler_rackwitz"].get<double>();
  MESSAGE("bar, 6 segments: FORM " << f.summary["probability"] << ", SORM (HR) " << p_sorm << ", subset "
                                   << ss.summary["probability"] << " " << ss.summary["interval"]);
  CHECK(ss.summary["interval"][0].get<double>() <= p_sorm);
  CHECK(p_sorm <= ss.summary["interval"][1].get<double>());
}
