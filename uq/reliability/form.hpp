#pragma once
/// FORM and SORM (Hasofer & Lind 1974; Rackwitz & Fiessler 1978; Breitung 1984; Hohenbichler &
/// Rackwitz 1988) in standard-normal coordinates (a study's parameters and its fields' normals), and
/// importance sampling around a design point. For smooth models (analytic ones, bar.dynamic): the
/// gradient and the curvatures come from finite differences of g, so a noisy g (a DEM realization
/// with a random field) has no meaningful design point — use subset simulation there. No numerics
/// of a study live here: g comes from a batch callback.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace rdea::uq {

/// g at every point of a batch, in order (NaN where an evaluation failed); std::nullopt when the run
/// was stopped. `label` names the batch ("form/iteration_3", "sorm").
using PointBatchEvaluator = std::function<std::optional<std::vector<double>>(
    const std::vector<std::vector<double>>& points, const std::string& label)>;

struct FormOptions {
  std::vector<double> start;        ///< first point (empty: the origin)
  double gradient_step = 1e-3;      ///< forward-difference step in u
  std::size_t max_iterations = 100;
  double tolerance = 1e-3;          ///< on the HL-RF step (relative to |u|) and on |g|/|g(start)|
  bool sorm = false;                ///< also the curvatures at the design point
  double hessian_step = 1e-3;       ///< central-difference step of the curvatures
};

struct FormResult {
  double beta = 0.0;                ///< α·u*: negative when the origin is in the failure domain
  std::vector<double> design_point;  ///< u*
  std::vector<double> alpha;         ///< −∇g/|∇g| at u*; α_i² are the importance factors
  double probability = 0.0;          ///< Φ(−β)
  std::size_t iterations = 0, evaluations = 0;
  bool converged = false, interrupted = false;
  /// SORM, with FormOptions::sorm: the principal curvatures κ_i at u* (positive where the limit
  /// state bends away from the origin), Breitung's and Hohenbichler–Rackwitz's probabilities
  /// (NaN with `sorm_note` saying why when 1 + βκ_i ≤ 0).
  std::vector<double> curvatures;
  double breitung = 0.0, hohenbichler = 0.0;
  std::string sorm_note;
};

/// FORM by the improved HL-RF iteration (Zhang & Der Kiureghian 1995): the HL-RF direction with an
/// Armijo line search on the merit ½|u|² + c|g|. Throws std::runtime_error when g fails or its
/// gradient vanishes, saying where.
FormResult form(std::size_t dim, const FormOptions& options, const PointBatchEvaluator& evaluate);

/// Breitung's and Hohenbichler–Rackwitz's SORM probabilities for β and the curvatures κ_i
/// ({NaN, NaN} where some 1 + βκ_i ≤ 0).
std::pair<double, double> sorm_probabilities(double beta, const std::vector<double>& curvatures);

struct ImportanceResult {
  double probability = 0.0, cov = 0.0, lower = 0.0, upper = 0.0;
  std::size_t samples = 0, failed = 0, hits = 0;
};

/// The importance-sampling estimate of P(g ≤ 0) from samples u = c + ξ, ξ standard normal
/// (the density centred on the design point c): each hit weighs φ(u)/φ(u − c) = e^{−c·ξ − |c|²/2}.
/// Failed samples (NaN) are dropped. Normal interval at `level`, its lower end clipped at 0.
ImportanceResult importance_estimate(const std::vector<double>& center, const std::vector<std::vector<double>>& xi,
                                     const std::vector<double>& g, double level);

}  // namespace rdea::uq
