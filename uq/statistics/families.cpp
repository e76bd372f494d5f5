#include "uq/statistics/families.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_multimin.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_sf_gamma.h>
#include <gsl/gsl_sf_psi.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <sstream>

#include "uq/core/gsl_errors.hpp"
#include "uq/core/diagnostics.hpp"

namespace rdea::uq {

namespace {

double mean_of(std::span<const double> x) { return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size()); }

/// Root of f on [lo, hi] by GSL's Brent solver; nullopt if f does not change sign there.
std::optional<double> brent(const std::function<double(double)>& f, double lo, double hi) {
  gsl_errors_return_codes();
  const double flo = f(lo), fhi = f(hi);
  if (!std::isfinite(flo) || !std::isfinite(fhi) || flo * fhi > 0) return std::nullopt;
  gsl_function fn;
  fn.function = [](double v, void* p) { return (*static_cast<const std::function<double(double)>*>(p))(v); };
  fn.params = const_cast<std::function<double(double)>*>(&f);
  gsl_root_fsolver* s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  gsl_root_fsolver_set(s, &fn, lo, hi);
  double root = NAN;
  for (int it = 0; it < 200; ++it) {
    if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS) break;
    root = gsl_root_fsolver_root(s);
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 0, 1e-12) == GSL_SUCCESS) break;
  }
  gsl_root_fsolver_free(s);
  if (!std::isfinite(root)) return std::nullopt;
  return root;
}

class Normal final : public FittedFamily {
 public:
  Normal(double mu, double sigma) : mu_(mu), sigma_(sigma) {}
  std::string family() const override { return "normal"; }
  nlohmann::json parameters() const override { return {{"mean", mu_}, {"std", sigma_}}; }
  std::size_t parameter_count() const override { return 2; }
  double cdf(double x) const override { return gsl_cdf_gaussian_P(x - mu_, sigma_); }
  double quantile(double u) const override { return mu_ + sigma_ * gsl_cdf_ugaussian_Pinv(u); }
  double log_pdf(double x) const override {
    const double z = (x - mu_) / sigma_;
    return -0.5 * z * z - std::log(sigma_) - 0.5 * std::log(2 * M_PI);
  }

 private:
  double mu_, sigma_;
};

class Lognormal final : public FittedFamily {
 public:
  Lognormal(double mu, double sigma) : mu_(mu), sigma_(sigma) {}
  std::string family() const override { return "lognormal"; }
  nlohmann::json parameters() const override { return {{"mu_log", mu_}, {"sigma_log", sigma_}}; }
  std::size_t parameter_count() const override { return 2; }
  double cdf(double x) const override { return x <= 0 ? 0.0 : gsl_cdf_lognormal_P(x, mu_, sigma_); }
  double quantile(double u) const override { return std::exp(mu_ + sigma_ * gsl_cdf_ugaussian_Pinv(u)); }
  double log_pdf(double x) const override {
    if (x <= 0) return -INFINITY;
    const double z = (std::log(x) - mu_) / sigma_;
    return -0.5 * z * z - std::log(sigma_ * x) - 0.5 * std::log(2 * M_PI);
  }

 private:
  double mu_, sigma_;
};

class Weibull final : public FittedFamily {
 public:
  Weibull(double shape, double scale) : k_(shape), lambda_(scale) {}
  std::string family() const override { return "weibull"; }
  nlohmann::json parameters() const override { return {{"shape", k_}, {"scale", lambda_}}; }
  std::size_t parameter_count() const override { return 2; }
  double cdf(double x) const override { return x <= 0 ? 0.0 : -std::expm1(-std::pow(x / lambda_, k_)); }
  double quantile(double u) const override { return lambda_ * std::pow(-std::log1p(-u), 1.0 / k_); }
  double log_pdf(double x) const override {
    if (x <= 0) return -INFINITY;
    return std::log(k_ / lambda_) + (k_ - 1) * std::log(x / lambda_) - std::pow(x / lambda_, k_);
  }

 private:
  double k_, lambda_;
};

class Gamma final : public FittedFamily {
 public:
  Gamma(double shape, double scale) : k_(shape), theta_(scale) {}
  std::string family() const override { return "gamma"; }
  nlohmann::json parameters() const override { return {{"shape", k_}, {"scale", theta_}}; }
  std::size_t parameter_count() const override { return 2; }
  double cdf(double x) const override { return x <= 0 ? 0.0 : gsl_cdf_gamma_P(x, k_, theta_); }
  double quantile(double u) const override { return gsl_cdf_gamma_Pinv(u, k_, theta_); }
  double log_pdf(double x) const override {
    if (x <= 0) return -INFINITY;
    return (k_ - 1) * std::log(x) - x / theta_ - gsl_sf_lngamma(k_) - k_ * std::log(theta_);
  }

 private:
  double k_, theta_;
};

/// Gumbel for maxima: F(x) = exp(−exp(−(x − μ)/β)).
class Gumbel final : public FittedFamily {
 public:
  Gumbel(double mu, double beta) : mu_(mu), beta_(beta) {}
  std::string family() const override { return "gumbel"; }
  nlohmann::json parameters() const override { return {{"location", mu_}, {"scale", beta_}}; }
  std::size_t parameter_count() const override { return 2; }
  double cdf(double x) const override { return std::exp(-std::exp(-(x - mu_) / beta_)); }
  double quantile(double u) const override { return mu_ - beta_ * std::log(-std::log(u)); }
  double log_pdf(double x) const override {
    const double z = (x - mu_) / beta_;
    return -std::log(beta_) - z - std::exp(-z);
  }

 private:
  double mu_, beta_;
};

class Beta4 final : public FittedFamily {
 public:
  Beta4(double a, double b, double lower, double upper, bool bounds_fitted)
      : a_(a), b_(b), lower_(lower), upper_(upper), fitted_bounds_(bounds_fitted) {}
  std::string family() const override { return "beta"; }
  nlohmann::json parameters() const override {
    return {{"a", a_}, {"b", b_}, {"lower", lower_}, {"upper", upper_}, {"bounds", fitted_bounds_ ? "fitted" : "given"}};
  }
  std::size_t parameter_count() const override { return fitted_bounds_ ? 4 : 2; }
  double cdf(double x) const override {
    const double t = (x - lower_) / (upper_ - lower_);
    return t <= 0 ? 0.0 : t >= 1 ? 1.0 : gsl_cdf_beta_P(t, a_, b_);
  }
  double quantile(double u) const override { return lower_ + (upper_ - lower_) * gsl_cdf_beta_Pinv(u, a_, b_); }
  double log_pdf(double x) const override { return beta_log_pdf(x, a_, b_, lower_, upper_); }
  static double beta_log_pdf(double x, double a, double b, double lo, double hi) {
    const double w = hi - lo, t = (x - lo) / w;
    if (!(t > 0 && t < 1)) return -INFINITY;
    return (a - 1) * std::log(t) + (b - 1) * std::log1p(-t) - gsl_sf_lnbeta(a, b) - std::log(w);
  }

 private:
  double a_, b_, lower_, upper_;
  bool fitted_bounds_;
};

/// A 2-parameter family of x − γ, γ below the data: the 3-parameter (shifted) Weibull, lognormal
/// and gamma (scipy's loc, OpenTURNS' gamma).
class Shifted final : public FittedFamily {
 public:
  Shifted(std::unique_ptr<FittedFamily> base, double location, std::string name)
      : base_(std::move(base)), location_(location), name_(std::move(name)) {}
  std::string family() const override { return name_; }
  nlohmann::json parameters() const override {
    nlohmann::json p = base_->parameters();
    p["location"] = location_;
    return p;
  }
  std::size_t parameter_count() const override { return base_->parameter_count() + 1; }
  double cdf(double x) const override { return base_->cdf(x - location_); }
  double quantile(double u) const override { return location_ + base_->quantile(u); }
  double log_pdf(double x) const override { return base_->log_pdf(x - location_); }

 private:
  std::unique_ptr<FittedFamily> base_;
  double location_;
  std::string name_;
};

/// Maximises `loglik` over R^d from `start` with GSL's Nelder–Mead simplex; nullopt if it fails.
std::optional<std::vector<double>> nelder_mead(const std::function<double(const std::vector<double>&)>& loglik,
                                               std::vector<double> start, double step, double tolerance = 1e-10) {
  gsl_errors_return_codes();
  const std::size_t d = start.size();
  struct Context {
    const std::function<double(const std::vector<double>&)>* f;
    std::vector<double> v;
  } ctx{&loglik, std::vector<double>(d)};
  gsl_multimin_function fn;
  fn.n = d;
  fn.params = &ctx;
  fn.f = [](const gsl_vector* x, void* p) {
    auto* c = static_cast<Context*>(p);
    for (std::size_t i = 0; i < c->v.size(); ++i) c->v[i] = gsl_vector_get(x, i);
    const double l = (*c->f)(c->v);
    return std::isfinite(l) ? -l : 1e300;
  };
  gsl_vector* x = gsl_vector_alloc(d);
  gsl_vector* steps = gsl_vector_alloc(d);
  for (std::size_t i = 0; i < d; ++i) {
    gsl_vector_set(x, i, start[i]);
    gsl_vector_set(steps, i, step);
  }
  gsl_multimin_fminimizer* s = gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, d);
  gsl_multimin_fminimizer_set(s, &fn, x, steps);
  bool converged = false;
  for (int it = 0; it < 5000; ++it) {
    if (gsl_multimin_fminimizer_iterate(s) != GSL_SUCCESS) break;
    if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(s), tolerance) == GSL_SUCCESS) {
      converged = true;
      break;
    }
  }
  std::vector<double> best(d);
  for (std::size_t i = 0; i < d; ++i) best[i] = gsl_vector_get(s->x, i);
  const bool finite = s->fval < 1e299;
  gsl_multimin_fminimizer_free(s);
  gsl_vector_free(x);
  gsl_vector_free(steps);
  if (!converged || !finite) return std::nullopt;
  return best;
}

/// Shapes (a, b) maximising (a−1)·l1 + (b−1)·l2 − ln B(a, b), with l1, l2 the means of ln t and
/// ln(1−t): damped Newton from (a0, b0); {0, 0} if it does not converge in 200 steps.
std::pair<double, double> beta_shapes_mle(double l1, double l2, double a, double b) {
  gsl_errors_return_codes();
  const auto loglik = [&](double aa, double bb) { return (aa - 1) * l1 + (bb - 1) * l2 - gsl_sf_lnbeta(aa, bb); };
  double current = loglik(a, b);
  for (int it = 0; it < 200; ++it) {
    const double pc = gsl_sf_psi(a + b), tc = gsl_sf_psi_1(a + b);
    const double g1 = l1 - gsl_sf_psi(a) + pc, g2 = l2 - gsl_sf_psi(b) + pc;
    // −Hessian: [[ψ'(a) − ψ'(a+b), −ψ'(a+b)], [−ψ'(a+b), ψ'(b) − ψ'(a+b)]], positive definite.
    const double m11 = gsl_sf_psi_1(a) - tc, m22 = gsl_sf_psi_1(b) - tc, m12 = -tc;
    const double det = m11 * m22 - m12 * m12;
    if (!(det > 0)) return {0.0, 0.0};
    double da = (m22 * g1 - m12 * g2) / det, db = (m11 * g2 - m12 * g1) / det;
    double step = 1.0;
    double na = a + da, nb = b + db;
    while (!(na > 0 && nb > 0 && loglik(na, nb) >= current - 1e-15 * std::abs(current)) && step > 1e-12) {
      step *= 0.5;
      na = a + step * da;
      nb = b + step * db;
    }
    if (step <= 1e-12) return {0.0, 0.0};
    const bool done = std::abs(na - a) <= 1e-10 * a && std::abs(nb - b) <= 1e-10 * b;
    a = na;
    b = nb;
    current = loglik(a, b);
    if (done) return {a, b};
  }
  return {0.0, 0.0};
}

}  // namespace

double FittedFamily::log_likelihood(std::span<const double> x) const {
  double l = 0.0;
  for (double v : x) l += log_pdf(v);
  return l;
}

const std::vector<std::string>& fit_families() {
  static const std::vector<std::string> f = {"normal", "lognormal", "weibull", "gamma",     "gumbel",
                                             "beta",   "weibull3",  "lognormal3", "gamma3"};
  return f;
}

namespace {

// Maximum-likelihood fits of one family each: null with the reason in `why` where there is none.

std::unique_ptr<FittedFamily> fit_lognormal(std::span<const double> x) {
  const std::size_t n = x.size();
  double m = 0.0, s2 = 0.0;
  for (double v : x) m += std::log(v);
  m /= static_cast<double>(n);
  for (double v : x) s2 += (std::log(v) - m) * (std::log(v) - m);
  return std::make_unique<Lognormal>(m, std::sqrt(s2 / static_cast<double>(n)));
}

std::unique_ptr<FittedFamily> fit_weibull(std::span<const double> x, double mean, std::string& why) {
  const std::size_t n = x.size();
  // Profile equation in the shape k (data scaled by its mean for conditioning):
  // Σ y^k ln y / Σ y^k − 1/k − mean(ln y) = 0, increasing in k.
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = x[i] / mean;
  double mlog = 0.0, max_log = -INFINITY;
  for (double v : y) {
    mlog += std::log(v);
    max_log = std::max(max_log, std::log(v));
  }
  mlog /= static_cast<double>(n);
  // y^k = exp(k ln y), scaled by exp(−k max ln y) so that it never overflows (the ratio is unchanged).
  const auto k = brent([&](double kk) {
    double a = 0.0, b = 0.0;
    for (double v : y) {
      const double p = std::exp(kk * (std::log(v) - max_log));
      a += p * std::log(v);
      b += p;
    }
    return a / b - 1.0 / kk - mlog;
  }, 1e-3, 1e3);
  if (!k) {
    why = "no maximum of the Weibull likelihood for shape in [1e-3, 1e3]";
    return nullptr;
  }
  double s = 0.0;
  for (double v : y) s += std::exp(*k * (std::log(v) - max_log));
  // λ = mean · (Σ y^k / n)^(1/k) = mean · exp(max ln y) · (Σ scaled / n)^(1/k).
  return std::make_unique<Weibull>(*k, mean * std::exp(max_log) * std::pow(s / static_cast<double>(n), 1.0 / *k));
}

std::unique_ptr<FittedFamily> fit_gamma(std::span<const double> x, double mean, std::string& why) {
  // ln k − ψ(k) = ln(mean) − mean(ln x) = s > 0 (Jensen), decreasing in k.
  double mlog = 0.0;
  for (double v : x) mlog += std::log(v);
  const double s = std::log(mean) - mlog / static_cast<double>(x.size());
  const auto k = brent([&](double kk) { return std::log(kk) - gsl_sf_psi(kk) - s; }, 1e-6, 1e8);
  if (!k) {
    why = "no maximum of the gamma likelihood";
    return nullptr;
  }
  return std::make_unique<Gamma>(*k, mean / *k);
}

std::unique_ptr<FittedFamily> fit_gumbel(std::span<const double> x, double mean, double var, double lo,
                                         std::string& why) {
  // β solves β = mean − Σ x e^(−x/β) / Σ e^(−x/β); the weights are scaled by e^(min/β) so the
  // largest is 1 and none overflows.
  const double sd = std::sqrt(var);
  const auto weighted = [&](double beta) {
    double a = 0.0, b = 0.0;
    for (double v : x) {
      const double w = std::exp(-(v - lo) / beta);
      a += v * w;
      b += w;
    }
    return std::make_pair(a, b);
  };
  const auto beta = brent([&](double bb) {
    const auto [a, b] = weighted(bb);
    return bb - mean + a / b;
  }, 1e-4 * sd, 10 * sd);
  if (!beta) {
    why = "no maximum of the Gumbel likelihood";
    return nullptr;
  }
  const auto [a, b] = weighted(*beta);
  (void)a;
  // μ = −β ln(Σ e^(−x/β) / n) = min − β ln(Σ scaled / n).
  return std::make_unique<Gumbel>(lo - *beta * std::log(b / static_cast<double>(x.size())), *beta);
}

/// A Beta on the given bounds [blo, bhi]: its two shapes.
std::unique_ptr<FittedFamily> fit_beta_on(std::span<const double> x, double mean, double var, double blo, double bhi,
                                          std::string& why) {
  const std::size_t n = x.size();
  // Method-of-moments start, then Newton's method on the likelihood equations
  // ψ(a) − ψ(a+b) = mean ln t, ψ(b) − ψ(a+b) = mean ln(1−t): the Beta family is exponential
  // in (a, b), so the log-likelihood is strictly concave and damped Newton converges from any
  // start (a simplex search stalled on flat likelihoods of some damage zones).
  const double m = (mean - blo) / (bhi - blo), v = var / ((bhi - blo) * (bhi - blo));
  const double common = std::max(m * (1 - m) / v - 1, 0.1);
  double l1 = 0.0, l2 = 0.0;
  for (double val : x) {
    const double t = (val - blo) / (bhi - blo);
    l1 += std::log(t);
    l2 += std::log1p(-t);
  }
  l1 /= static_cast<double>(n);
  l2 /= static_cast<double>(n);
  const auto [a, b] = beta_shapes_mle(l1, l2, m * common, (1 - m) * common);
  if (!(a > 0 && b > 0)) {
    why = "the Beta likelihood maximisation did not converge";
    return nullptr;
  }
  return std::make_unique<Beta4>(a, b, blo, bhi, false);
}

/// The shapes of a Beta on bounds [blo, bhi] around the data (the concave 2-parameter problem):
/// {0, 0} where Newton's method fails or a shape is at most 1 (the 4-parameter likelihood is then
/// unbounded as a bound approaches the data, so that region is not the family's).
struct BetaProfile {
  double a = 0.0, b = 0.0, loglik = -INFINITY;
};
BetaProfile beta_profile(std::span<const double> x, double mean, double var, double blo, double bhi) {
  const double w = bhi - blo, n = static_cast<double>(x.size());
  double l1 = 0.0, l2 = 0.0;
  for (const double v : x) {
    const double t = (v - blo) / w;
    l1 += std::log(t);
    l2 += std::log1p(-t);
  }
  l1 /= n;
  l2 /= n;
  const double m = (mean - blo) / w, v = var / (w * w);
  const double common = std::max(m * (1 - m) / v - 1, 0.1);
  const auto [a, b] = beta_shapes_mle(l1, l2, m * common, (1 - m) * common);
  if (!(a > 1.0 && b > 1.0)) return {};
  return {a, b, n * ((a - 1) * l1 + (b - 1) * l2 - gsl_sf_lnbeta(a, b) - std::log(w))};
}

/// A Beta with its bounds fitted too, on data within [lo, hi]: the profile likelihood over the
/// two bounds (lower = min − e^s·range, upper = max + e^t·range), the shapes solved for each by
/// the concave 2-parameter fit. A 4-parameter simplex search over shapes and bounds together
/// stopped unconverged on Beta(5, 6.28) data (the bar.dynamic E_eff) where scipy and
/// OpenTURNS find the interior maximum.
std::unique_ptr<FittedFamily> fit_beta4(std::span<const double> x, double mean, double var, double lo, double hi,
                                        std::string& why) {
  const double range = hi - lo;
  // Bounds farther than this many ranges from the data: the normal or gamma limit.
  constexpr double kFar = 1e4;
  const auto profile_at = [&](double s, double t) {
    return beta_profile(x, mean, var, lo - std::exp(std::min(s, std::log(kFar))) * range,
                        hi + std::exp(std::min(t, std::log(kFar))) * range);
  };
  // The best of a grid of starts (the profile can be flat far out), then a simplex from it, to a
  // size of 1e-5 in ln(distance / range): the inner fit's own tolerance makes the profile rough
  // below ~3e-7 there, and the bounds' sampling error is far larger than either.
  double s0 = 0.0, t0 = 0.0, best = -INFINITY;
  for (const double s : {-4.0, -2.0, -1.0, 0.0, 1.5}) {
    for (const double t : {-4.0, -2.0, -1.0, 0.0, 1.5}) {
      const double l = profile_at(s, t).loglik;
      if (l > best) {
        best = l;
        s0 = s;
        t0 = t;
      }
    }
  }
  if (!std::isfinite(best)) {
    why = "no 4-parameter Beta with both shapes above 1 fits these data (a U- or J-shaped sample)";
    return nullptr;
  }
  const auto found = nelder_mead([&](const std::vector<double>& p) { return profile_at(p[0], p[1]).loglik; },
                                 {s0, t0}, 0.5, 1e-5);
  const std::vector<double> p = found ? *found : std::vector<double>{s0, t0};
  const BetaProfile fit = profile_at(p[0], p[1]);
  if (std::max(fit.a, fit.b) > kBetaShapeLimit || std::max(p[0], p[1]) >= std::log(kFar)) {
    // On normal-like data the likelihood rises without bound towards the Beta's normal limit
    // (a, b and the bounds to infinity): that "Beta" is only a normal with two more parameters.
    std::ostringstream m;
    m.precision(3);
    m << "the 4-parameter Beta likelihood has no maximum here: it runs to the family's normal or gamma limit "
         "(a = " << fit.a << ", b = " << fit.b << "); fit normal or gamma instead";
    why = m.str();
    return nullptr;
  }
  if (!found) {
    why = "the 4-parameter Beta likelihood maximisation did not converge";
    return nullptr;
  }
  if (std::min(fit.a, fit.b) < 1.0 + 1e-6) {
    // The maximum lies on a shape of 1: past it (J-shaped) the likelihood grows without bound as
    // a bound approaches the data, so there is no maximum-likelihood Beta.
    why = "the 4-parameter Beta likelihood has no interior maximum: it rises towards a shape below 1 (a J-shaped "
          "density, unbounded as a bound approaches the data)";
    return nullptr;
  }
  return std::make_unique<Beta4>(fit.a, fit.b, lo - std::exp(p[0]) * range, hi + std::exp(p[1]) * range, true);
}

/// The 2-parameter fit of `base` ("weibull", "lognormal", "gamma") to positive data.
std::unique_ptr<FittedFamily> fit_positive(const std::string& base, std::span<const double> y, std::string& why) {
  if (base == "lognormal") return fit_lognormal(y);
  if (base == "weibull") return fit_weibull(y, mean_of(y), why);
  return fit_gamma(y, mean_of(y), why);
}

/// The 3-parameter fit: the profile likelihood over the location γ = min − e^u·range, the other
/// two parameters the 2-parameter fit of x − γ at each. Its maximum must be interior: as γ → min
/// a Weibull or gamma shape below 1 makes the likelihood unbounded (no MLE), and as γ → −∞ the
/// family tends to a 2-parameter limit (the normal for lognormal and gamma) that fits as well.
std::unique_ptr<FittedFamily> fit_shifted(const std::string& name, std::span<const double> x, double lo, double hi,
                                          std::string& why) {
  const std::string base = name.substr(0, name.size() - 1);
  const double range = hi - lo;
  std::vector<double> y(x.size());
  const auto profile = [&](double u) {
    const double location = lo - std::exp(u) * range;
    for (std::size_t i = 0; i < x.size(); ++i) y[i] = x[i] - location;
    std::string ignored;
    const auto f = fit_positive(base, y, ignored);
    return f ? f->log_likelihood(y) : -INFINITY;
  };
  // A grid in u, then Brent's method around its best interior local maximum.
  const std::vector<double> grid = {-10, -8, -6, -5, -4, -3, -2.5, -2, -1.5, -1, -0.5, 0, 0.5, 1, 2, 3, 4, 6, 9.2};
  std::vector<double> l(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) l[i] = profile(grid[i]);
  std::size_t best = 0;
  for (std::size_t i = 1; i + 1 < grid.size(); ++i) {
    if (std::isfinite(l[i]) && l[i] >= l[i - 1] && l[i] >= l[i + 1] && (best == 0 || l[i] > l[best])) best = i;
  }
  if (best == 0) {
    const bool rising_to_min = l.front() >= *std::max_element(l.begin() + 1, l.end());
    why = rising_to_min ? "no interior maximum of the " + name + " likelihood: it rises as the location approaches the "
                          "minimum (a shape below 1); fit " + base + " instead"
                        : "no interior maximum of the " + name + " likelihood: it rises as the location goes to "
                          "-infinity, the family's 2-parameter limit; fit normal or " + base + " instead";
    return nullptr;
  }
  // GSL's Brent minimiser of −profile on the bracket (not strictly bracketed on a flat top: the
  // grid point stands).
  double m = grid[best];
  gsl_errors_return_codes();
  gsl_function fn;
  fn.function = [](double u, void* p) { return -(*static_cast<decltype(profile)*>(p))(u); };
  fn.params = const_cast<void*>(static_cast<const void*>(&profile));
  gsl_min_fminimizer* solver = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
  if (gsl_min_fminimizer_set(solver, &fn, m, grid[best - 1], grid[best + 1]) == GSL_SUCCESS) {
    for (int it = 0; it < 200; ++it) {
      if (gsl_min_fminimizer_iterate(solver) != GSL_SUCCESS) break;
      m = gsl_min_fminimizer_x_minimum(solver);
      if (gsl_min_test_interval(gsl_min_fminimizer_x_lower(solver), gsl_min_fminimizer_x_upper(solver), 1e-9, 0) ==
          GSL_SUCCESS) {
        break;
      }
    }
  }
  gsl_min_fminimizer_free(solver);
  const double location = lo - std::exp(m) * range;
  for (std::size_t i = 0; i < x.size(); ++i) y[i] = x[i] - location;
  auto fitted = fit_positive(base, y, why);
  if (!fitted) return nullptr;
  return std::make_unique<Shifted>(std::move(fitted), location, name);
}

}  // namespace

std::unique_ptr<FittedFamily> fit_family(const std::string& family, std::span<const double> x,
                                         const std::optional<std::pair<double, double>>& beta_bounds, std::string& why) {
  const std::size_t n = x.size();
  if (n < 3) {
    why = "fewer than 3 values";
    return nullptr;
  }
  const double mean = mean_of(x);
  const auto [min_it, max_it] = std::minmax_element(x.begin(), x.end());
  const double lo = *min_it, hi = *max_it;
  if (!(hi > lo)) {
    why = "all values are equal";
    return nullptr;
  }
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  const double var = ss / static_cast<double>(n);
  const bool positive = lo > 0;
  if (family == "normal") return std::make_unique<Normal>(mean, std::sqrt(var));
  const bool shifted = family.back() == '3';  // its location is fitted: any sign
  if (family != "beta" && family != "gumbel" && !shifted && !positive) {
    why = "the family needs positive values; the minimum is " + uq::format_g(lo);
    return nullptr;
  }
  if (family == "lognormal") return fit_lognormal(x);
  if (family == "weibull") return fit_weibull(x, mean, why);
  if (family == "gamma") return fit_gamma(x, mean, why);
  if (family == "gumbel") return fit_gumbel(x, mean, var, lo, why);
  if (family == "weibull3" || family == "lognormal3" || family == "gamma3") return fit_shifted(family, x, lo, hi, why);
  if (family == "beta") {
    if (!beta_bounds) return fit_beta4(x, mean, var, lo, hi, why);
    const auto [blo, bhi] = *beta_bounds;
    if (!(lo > blo && hi < bhi)) {
      why = "values outside the given Beta bounds";
      return nullptr;
    }
    return fit_beta_on(x, mean, var, blo, bhi, why);
  }
  why = "unknown family";
  return nullptr;
}

double ks_statistic(std::span<const double> sorted, const FittedFamily& f) {
  const double n = static_cast<double>(sorted.size());
  double d = 0.0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double F = f.cdf(sorted[i]);
    d = std::max({d, F - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - F});
  }
  return d;
}

double ad_statistic(std::span<const double> sorted, const FittedFamily& f) {
  const std::size_t n = sorted.size();
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    // Clamped away from 0 and 1 so one value in a far tail gives a large, finite statistic.
    const double lo = std::clamp(f.cdf(sorted[i]), 1e-300, 1.0 - 1e-16);
    const double hi = std::clamp(f.cdf(sorted[n - 1 - i]), 1e-300, 1.0 - 1e-16);
    s += static_cast<double>(2 * i + 1) * (std::log(lo) + std::log1p(-hi));
  }
  return -static_cast<double>(n) - s / static_cast<double>(n);
}

}  // namespace rdea::uq
