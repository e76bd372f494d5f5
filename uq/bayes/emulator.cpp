#include "uq/bayes/emulator.hpp"

#include <algorithm>
#include <vector>

#include "uq/metamodels/sparse_chaos.hpp"

namespace rdea::uq::bayes {

namespace {

class KrigingEmulator final : public Emulator {
 public:
  explicit KrigingEmulator(GaussianProcess gp) : gp_(std::move(gp)) {}
  [[nodiscard]] GaussianProcess::Prediction predict(const Eigen::VectorXd& x) const override { return gp_.predict(x); }
  [[nodiscard]] double loo_q2() const override { return gp_.loo_q2(); }
  [[nodiscard]] nlohmann::json to_json() const override {
    nlohmann::json j = gp_.to_json();
    j["type"] = "kriging";
    return j;
  }

 private:
  GaussianProcess gp_;
};

/// Legendre chaos of ξ = 2x − 1 (the parameters are uniform on their scaled box), sparse by
/// hybrid LAR, with one error variance for its predictions.
class PceEmulator final : public Emulator {
 public:
  PceEmulator(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::VectorXd& noise_var, int max_degree)
      : families_(static_cast<std::size_t>(x.cols()), PolyFamily::legendre),
        fit_(fit_pce_lars((2.0 * x.array() - 1.0).matrix(), y, families_, max_degree, 1.0)) {
    const double sst = (y.array() - y.mean()).square().sum();
    const double loo_mse = (1.0 - fit_.loo_q2) * sst / static_cast<double>(y.size());
    error_variance_ = std::max(0.0, loo_mse - noise_var.mean());
  }
  [[nodiscard]] GaussianProcess::Prediction predict(const Eigen::VectorXd& x) const override {
    std::vector<double> xi(static_cast<std::size_t>(x.size()));
    for (Eigen::Index j = 0; j < x.size(); ++j) xi[static_cast<std::size_t>(j)] = 2.0 * x(j) - 1.0;
    return {evaluate_pce(fit_, families_, xi), error_variance_};
  }
  [[nodiscard]] double loo_q2() const override { return fit_.loo_q2; }
  [[nodiscard]] nlohmann::json to_json() const override {
    return {{"type", "pce"},          {"degree", fit_.degree},         {"terms", fit_.indices.size()},
            {"candidates", fit_.candidates}, {"loo_q2", fit_.loo_q2}, {"error_variance", error_variance_},
            {"mean", fit_.mean},      {"variance", fit_.variance}};
  }

 private:
  std::vector<PolyFamily> families_;
  PceFit fit_;
  double error_variance_ = 0.0;
};

}  // namespace

std::unique_ptr<Emulator> fit_emulator(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                       const Eigen::VectorXd& noise_var, const EmulatorOptions& options) {
  if (options.kind == EmulatorKind::pce) return std::make_unique<PceEmulator>(x, y, noise_var, options.pce_max_degree);
  return std::make_unique<KrigingEmulator>(GaussianProcess::fit(x, y, noise_var, options.gp));
}

}  // namespace rdea::uq::bayes
