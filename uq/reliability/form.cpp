#include "uq/reliability/form.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_randist.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "uq/core/diagnostics.hpp"

namespace rdea::uq {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  return std::inner_product(a.begin(), a.end(), b.begin(), 0.0);
}

std::string point_text(const std::vector<double>& u) {
  std::string s = "u = (";
  for (std::size_t i = 0; i < u.size(); ++i) s += (i ? ", " : "") + format_g(u[i]);
  return s + ")";
}

/// Runs one batch; throws where the run stopped (caught by form()) or an evaluation failed.
struct Stopped {};

std::vector<double> run_batch(const PointBatchEvaluator& evaluate, const std::vector<std::vector<double>>& points,
                              const std::string& label, std::size_t& evaluations) {
  std::optional<std::vector<double>> g = evaluate(points, label);
  if (!g) throw Stopped{};
  evaluations += points.size();
  for (std::size_t i = 0; i < g->size(); ++i) {
    if (!std::isfinite((*g)[i])) {
      throw std::runtime_error("FORM: the model failed at " + point_text(points[i]) + " (" + label +
                               "); FORM needs g at every point it visits");
    }
  }
  return *g;
}

/// g and its forward-difference gradient at u (one batch of dim + 1 points).
std::pair<double, std::vector<double>> value_and_gradient(const PointBatchEvaluator& evaluate, const std::vector<double>& u,
                                                          double h, const std::string& label, std::size_t& evaluations) {
  std::vector<std::vector<double>> points(u.size() + 1, u);
  for (std::size_t i = 0; i < u.size(); ++i) points[i + 1][i] += h;
  const std::vector<double> g = run_batch(evaluate, points, label, evaluations);
  std::vector<double> grad(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) grad[i] = (g[i + 1] - g[0]) / h;
  return {g[0], grad};
}

/// The principal curvatures at u*: the Hessian by central differences, rotated so that the last
/// axis is α, its tangential block divided by |∇g| (Breitung 1984).
std::vector<double> curvatures_at(const PointBatchEvaluator& evaluate, const std::vector<double>& u,
                                  const std::vector<double>& grad, double h, std::size_t& evaluations) {
  const std::size_t d = u.size();
  std::vector<std::vector<double>> points{u};
  for (std::size_t i = 0; i < d; ++i) {
    for (double s : {h, -h}) {
      points.push_back(u);
      points.back()[i] += s;
    }
  }
  for (std::size_t i = 0; i < d; ++i) {
    for (std::size_t j = i + 1; j < d; ++j) {
      for (double si : {h, -h}) {
        for (double sj : {h, -h}) {
          points.push_back(u);
          points.back()[i] += si;
          points.back()[j] += sj;
        }
      }
    }
  }
  const std::vector<double> g = run_batch(evaluate, points, "sorm", evaluations);
  Eigen::MatrixXd hess(d, d);
  for (std::size_t i = 0; i < d; ++i) hess(i, i) = (g[1 + 2 * i] - 2.0 * g[0] + g[2 + 2 * i]) / (h * h);
  std::size_t k = 1 + 2 * d;
  for (std::size_t i = 0; i < d; ++i) {
    for (std::size_t j = i + 1; j < d; ++j, k += 4) {
      hess(i, j) = hess(j, i) = (g[k] - g[k + 1] - g[k + 2] + g[k + 3]) / (4.0 * h * h);
    }
  }
  const double norm = std::sqrt(dot(grad, grad));
  Eigen::VectorXd alpha(d);
  for (std::size_t i = 0; i < d; ++i) alpha(i) = -grad[i] / norm;
  // An orthonormal basis whose last vector is α: Householder reflection of e_d onto α.
  Eigen::VectorXd v = alpha;
  v(d - 1) -= 1.0;
  Eigen::MatrixXd rot = Eigen::MatrixXd::Identity(d, d);
  if (v.norm() > 1e-12) rot -= 2.0 * v * v.transpose() / v.squaredNorm();
  const Eigen::MatrixXd a = rot.transpose() * hess * rot / norm;
  if (d == 1) return {};
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(a.topLeftCorner(d - 1, d - 1));
  std::vector<double> kappa(eig.eigenvalues().data(), eig.eigenvalues().data() + (d - 1));
  return kappa;
}

}  // namespace

std::pair<double, double> sorm_probabilities(double beta, const std::vector<double>& curvatures) {
  const double pf = gsl_cdf_ugaussian_Q(beta);
  const double ratio = gsl_ran_ugaussian_pdf(beta) / pf;  // φ(β)/Φ(−β)
  double breitung = pf, hr = pf;
  for (double k : curvatures) {
    if (1.0 + beta * k <= 0.0 || 1.0 + ratio * k <= 0.0) return {kNaN, kNaN};
    breitung /= std::sqrt(1.0 + beta * k);
    hr /= std::sqrt(1.0 + ratio * k);
  }
  return {breitung, hr};
}

FormResult form(std::size_t dim, const FormOptions& o, const PointBatchEvaluator& evaluate) {
  FormResult r;
  std::vector<double> u = o.start.empty() ? std::vector<double>(dim, 0.0) : o.start;
  try {
    auto [g, grad] = value_and_gradient(evaluate, u, o.gradient_step, "form/iteration_0", r.evaluations);
    const double g_scale = std::max(std::abs(g), 1e-300);
    for (std::size_t it = 0; it < o.max_iterations; ++it) {
      const double gg = dot(grad, grad);
      if (!(gg > 0.0)) throw std::runtime_error("FORM: the gradient of g vanishes at " + point_text(u));
      // HL-RF: the closest point of the tangent plane g + ∇g·(v − u) = 0 to the origin.
      const double scale = (dot(grad, u) - g) / gg;
      std::vector<double> step(dim);
      for (std::size_t i = 0; i < dim; ++i) step[i] = scale * grad[i] - u[i];
      const double step_norm = std::sqrt(dot(step, step));
      if (step_norm <= o.tolerance * std::max(1.0, std::sqrt(dot(u, u))) && std::abs(g) <= o.tolerance * g_scale) {
        r.converged = true;
        break;
      }
      // Armijo on m(u) = ½|u|² + c|g| with c > |u|/|∇g| (Zhang & Der Kiureghian 1995).
      const double c = 2.0 * std::sqrt(dot(u, u) / gg) + 10.0;
      const double merit = 0.5 * dot(u, u) + c * std::abs(g);
      double lambda = 1.0;
      std::vector<double> trial(dim);
      double g_trial = g;
      for (int halving = 0; halving < 30; ++halving, lambda *= 0.5) {
        for (std::size_t i = 0; i < dim; ++i) trial[i] = u[i] + lambda * step[i];
        g_trial = run_batch(evaluate, {trial}, "form/line_" + std::to_string(it) + "_" + std::to_string(halving),
                            r.evaluations)[0];
        if (0.5 * dot(trial, trial) + c * std::abs(g_trial) < merit) break;
      }
      u = trial;
      ++r.iterations;
      std::tie(g, grad) = value_and_gradient(evaluate, u, o.gradient_step,
                                             "form/iteration_" + std::to_string(it + 1), r.evaluations);
    }
    const double norm = std::sqrt(dot(grad, grad));
    r.design_point = u;
    r.alpha.resize(dim);
    for (std::size_t i = 0; i < dim; ++i) r.alpha[i] = -grad[i] / norm;
    r.beta = dot(r.alpha, u);
    r.probability = gsl_cdf_ugaussian_Q(r.beta);
    if (o.sorm && r.converged) {
      r.curvatures = curvatures_at(evaluate, u, grad, o.hessian_step, r.evaluations);
      std::tie(r.breitung, r.hohenbichler) = sorm_probabilities(r.beta, r.curvatures);
      if (std::isnan(r.breitung)) r.sorm_note = "some 1 + beta kappa_i <= 0: the limit state bends towards the origin "
                                                "too sharply for the asymptotic formulas";
    }
  } catch (const Stopped&) {
    r.interrupted = true;
  }
  return r;
}

ImportanceResult importance_estimate(const std::vector<double>& center, const std::vector<std::vector<double>>& xi,
                                     const std::vector<double>& g, double level) {
  ImportanceResult r;
  const double cc = dot(center, center);
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (!std::isfinite(g[i])) {
      ++r.failed;
      continue;
    }
    ++r.samples;
    if (g[i] > 0.0) continue;
    ++r.hits;
    const double w = std::exp(-dot(center, xi[i]) - 0.5 * cc);
    sum += w;
    sum2 += w * w;
  }
  if (r.samples == 0) return r;
  const double n = static_cast<double>(r.samples);
  r.probability = sum / n;
  const double var = std::max(0.0, sum2 / n - r.probability * r.probability) / n;
  r.cov = r.probability > 0.0 ? std::sqrt(var) / r.probability : std::numeric_limits<double>::infinity();
  const double z = gsl_cdf_ugaussian_Pinv(0.5 + 0.5 * level);
  r.lower = std::max(0.0, r.probability - z * std::sqrt(var));
  r.upper = r.probability + z * std::sqrt(var);
  return r;
}

}  // namespace rdea::uq
