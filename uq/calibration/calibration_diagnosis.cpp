#include "uq/calibration/calibration_diagnosis.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include <Eigen/Dense>
#include <nlopt.hpp>

#include "uq/core/diagnostics.hpp"

namespace rdea::uq {

namespace {

using nlohmann::json;

/// A box in the scaled parameters: per parameter [lo, hi].
struct Box {
  std::vector<double> lo, hi;
  static Box uniform(std::size_t n, double lo, double hi) { return {std::vector<double>(n, lo), std::vector<double>(n, hi)}; }
};

/// miss_i(z) ≈ a_i + g_i · (z − z_b), least squares over the evaluations nearest the best.
struct LinearModel {
  Eigen::VectorXd a, zb;
  Eigen::MatrixXd g;  ///< targets × parameters
  std::size_t used = 0;
  Box covered;  ///< the box the fitted points span, widened by a quarter each side: where it is trusted
  bool ok = false;
};

LinearModel fit_linear_model(const DiagnosisInput& in) {
  LinearModel lm;
  const std::size_t n = in.parameters.size(), m = in.targets.size(), N = in.z.size();
  if (N < n + 1 || in.best >= N) return lm;
  lm.zb = Eigen::Map<const Eigen::VectorXd>(in.z[in.best].data(), static_cast<Eigen::Index>(n));
  std::vector<std::size_t> order(N);
  std::iota(order.begin(), order.end(), 0);
  const auto distance = [&](std::size_t k) {
    return (Eigen::Map<const Eigen::VectorXd>(in.z[k].data(), static_cast<Eigen::Index>(n)) - lm.zb).squaredNorm();
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) { return distance(p) < distance(q); });
  // Distinct points (an optimiser that has converged repeats itself), nearest first: enough for a
  // determined fit with some to spare, few enough to stay local; more while they do not span.
  const std::size_t want = std::max(2 * n + 3, 3 * n + 1);
  std::vector<std::size_t> chosen;
  const auto point = [&](std::size_t e) {
    return Eigen::Map<const Eigen::VectorXd>(in.z[e].data(), static_cast<Eigen::Index>(n));
  };
  Eigen::MatrixXd X, Y;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr;
  for (const std::size_t e : order) {
    const bool repeat = std::any_of(chosen.begin(), chosen.end(),
                                    [&](std::size_t c) { return (point(c) - point(e)).norm() < 1e-7; });
    if (repeat) continue;
    chosen.push_back(e);
    if (chosen.size() < std::max(want, n + 1)) continue;
    // A converged search crowds its last points within the noise: spread them over ≥ 5 % of each
    // parameter's range, or the fit's slopes are the noise's.
    bool spread = true;
    for (std::size_t j = 0; j < n && spread; ++j) {
      double lo = HUGE_VAL, hi = -HUGE_VAL;
      for (const std::size_t c : chosen) lo = std::min(lo, in.z[c][j]), hi = std::max(hi, in.z[c][j]);
      spread = hi - lo >= 0.05;
    }
    if (!spread && chosen.size() < N) continue;
    const auto k = static_cast<Eigen::Index>(chosen.size());
    X.resize(k, static_cast<Eigen::Index>(n + 1));
    Y.resize(k, static_cast<Eigen::Index>(m));
    for (Eigen::Index r = 0; r < k; ++r) {
      const std::size_t c = chosen[static_cast<std::size_t>(r)];
      X(r, 0) = 1.0;
      X.row(r).tail(static_cast<Eigen::Index>(n)) = (point(c) - lm.zb).transpose();
      for (std::size_t i = 0; i < m; ++i) Y(r, static_cast<Eigen::Index>(i)) = in.miss[c][i];
    }
    qr.setThreshold(1e-9);
    qr.compute(X);
    if (qr.rank() == static_cast<Eigen::Index>(n + 1)) break;
  }
  lm.used = chosen.size();
  lm.covered = Box::uniform(n, HUGE_VAL, -HUGE_VAL);
  for (std::size_t j = 0; j < n; ++j) {
    for (const std::size_t c : chosen) {
      lm.covered.lo[j] = std::min(lm.covered.lo[j], in.z[c][j]);
      lm.covered.hi[j] = std::max(lm.covered.hi[j], in.z[c][j]);
    }
    const double widen = std::max(0.02, 0.25 * (lm.covered.hi[j] - lm.covered.lo[j]));
    lm.covered.lo[j] = std::max(0.0, lm.covered.lo[j] - widen);
    lm.covered.hi[j] = std::min(1.0, lm.covered.hi[j] + widen);
  }
  if (X.rows() == 0 || qr.rank() < static_cast<Eigen::Index>(n + 1)) return lm;  // the points do not span the parameters
  const Eigen::MatrixXd coef = qr.solve(Y);
  lm.a = coef.row(0).transpose();
  lm.g = coef.bottomRows(static_cast<Eigen::Index>(n)).transpose();
  lm.ok = lm.a.allFinite() && lm.g.allFinite();
  return lm;
}

/// The point within [lo, hi]ⁿ that minimises the largest |miss_i| over the targets in `use`
/// (minimise t subject to −t ≤ miss_i(z) ≤ t: a small LP, by NLopt's COBYLA, whose linear
/// approximations are exact here). Returns t and z.
struct Minimax {
  double worst = HUGE_VAL;
  Eigen::VectorXd z;
};

Minimax minimax(const LinearModel& lm, const std::vector<bool>& use, const Box& box) {
  const auto n = static_cast<unsigned>(lm.zb.size());
  struct Row {
    const LinearModel* lm;
    Eigen::Index i;
    double sign;
  };
  std::vector<Row> rows;
  for (Eigen::Index i = 0; i < lm.a.size(); ++i) {
    if (!use[static_cast<std::size_t>(i)]) continue;
    rows.push_back({&lm, i, 1.0});
    rows.push_back({&lm, i, -1.0});
  }
  nlopt::opt opt(nlopt::LN_COBYLA, n + 1);
  std::vector<double> lower = box.lo, upper = box.hi;
  lower.push_back(0.0);
  upper.push_back(HUGE_VAL);
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_min_objective(
      [](const std::vector<double>& v, std::vector<double>& grad, void*) {
        if (!grad.empty()) {
          std::fill(grad.begin(), grad.end(), 0.0);
          grad.back() = 1.0;
        }
        return v.back();
      },
      nullptr);
  for (Row& row : rows) {
    // sign · (a_i + g_i·(z − z_b)) − t ≤ 0
    opt.add_inequality_constraint(
        [](const std::vector<double>& v, std::vector<double>& grad, void* data) {
          const Row& r = *static_cast<const Row*>(data);
          const auto nn = static_cast<Eigen::Index>(v.size() - 1);
          double miss = r.lm->a(r.i);
          for (Eigen::Index j = 0; j < nn; ++j) {
            miss += r.lm->g(r.i, j) * (v[static_cast<std::size_t>(j)] - r.lm->zb(j));
            if (!grad.empty()) grad[static_cast<std::size_t>(j)] = r.sign * r.lm->g(r.i, j);
          }
          if (!grad.empty()) grad.back() = -1.0;
          return r.sign * miss - v.back();
        },
        &row, 1e-10);
  }
  opt.set_xtol_abs(1e-12);
  opt.set_maxeval(20000);
  std::vector<double> v(n + 1);
  double start_worst = 0.0;
  for (unsigned j = 0; j < n; ++j) v[j] = std::clamp(lm.zb(j), box.lo[j], box.hi[j]);
  for (Eigen::Index i = 0; i < lm.a.size(); ++i) {
    if (!use[static_cast<std::size_t>(i)]) continue;
    double miss = lm.a(i);
    for (unsigned j = 0; j < n; ++j) miss += lm.g(i, j) * (v[j] - lm.zb(j));
    start_worst = std::max(start_worst, std::abs(miss));
  }
  v[n] = start_worst;
  std::vector<double> step(n + 1);
  for (unsigned j = 0; j < n; ++j) step[j] = std::max(1e-6, 0.05 * (box.hi[j] - box.lo[j]));
  step[n] = std::max(1.0, 0.1 * start_worst);
  opt.set_initial_step(step);
  Minimax out;
  double t = start_worst;
  try {
    opt.optimize(v, t);
  } catch (const std::exception&) {
    // COBYLA's own stop (roundoff): keep what it reached, checked below.
  }
  out.z = Eigen::Map<const Eigen::VectorXd>(v.data(), n);
  out.worst = 0.0;  // recomputed: the constraints hold only to their tolerance
  for (Eigen::Index i = 0; i < lm.a.size(); ++i) {
    if (!use[static_cast<std::size_t>(i)]) continue;
    out.worst = std::max(out.worst, std::abs(lm.a(i) + lm.g.row(i).dot(out.z - lm.zb)));
  }
  return out;
}

/// x(z) of a parameter, continued beyond [0, 1] (FreeParameter::value stays inside its bounds).
double extrapolated(const FreeParameter& p, double z) {
  return p.log ? p.lower * std::pow(p.upper / p.lower, z) : p.lower + z * (p.upper - p.lower);
}

std::string percent(double relative) {
  std::ostringstream s;
  s.precision(3);
  s << 100.0 * relative << " %";
  return s.str();
}

/// "P1 = v1, P2 = v2" at the scaled point z, and the same as JSON.
std::string point_text(const DiagnosisInput& in, const Eigen::VectorXd& z, json& at) {
  std::string text;
  for (std::size_t j = 0; j < in.parameters.size(); ++j) {
    const double x = extrapolated(in.parameters[j], z(static_cast<Eigen::Index>(j)));
    at[in.parameters[j].pointer] = x;
    if (!text.empty()) text += ", ";
    text += in.parameters[j].pointer + " = " + format_g(x);
  }
  return text;
}

json predicted_misses(const DiagnosisInput& in, const LinearModel& lm, const Eigen::VectorXd& z) {
  json p = json::object();
  for (std::size_t i = 0; i < in.targets.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    p[in.targets[i]] = (lm.a(r) + lm.g.row(r).dot(z - lm.zb)) * in.tolerances[i];
  }
  return p;
}

/// Where the targets are met together, if anywhere: among the points evaluated ("reachable"),
/// within the bounds beyond them ("untested") or only outside the bounds ("bounds"). Fills `d`
/// and returns true for those three; false when they conflict within reach.
bool diagnose_reachable(const DiagnosisInput& in, const LinearModel& lm, const std::string& model, json& d) {
  constexpr double met = 1.0 + 1e-6;
  const std::size_t n = in.parameters.size();
  const std::vector<bool> all(in.targets.size(), true);
  json at = json::object();
  // Only where the fitted points are is the fit evidence; beyond them it is a hint.
  const Minimax near = minimax(lm, all, lm.covered);
  if (near.worst <= met) {
    d["kind"] = "reachable";
    d["message"] = model + " meets every target together at " + point_text(in, near.z, at) +
                   ", among the points evaluated: the search stopped before it got there; raise max_evaluations or "
                   "start from that point";
    d["at"] = at;
    d["predicted"] = predicted_misses(in, lm, near.z);
    return true;
  }
  const Minimax inside = minimax(lm, all, Box::uniform(n, 0.0, 1.0));
  if (inside.worst <= met) {
    d["kind"] = "untested";
    d["message"] = "the evaluations do not settle it: " + model + " would meet every target together at " +
                   point_text(in, inside.z, at) + ", beyond the region those evaluations cover, where a linear fit "
                   "is a guess; start a calibration there to test it";
    d["at"] = at;
    d["predicted"] = predicted_misses(in, lm, inside.z);
    return true;
  }
  // Beyond the bounds by up to half their range each side: farther, a linear fit is no evidence.
  const Minimax outside = minimax(lm, all, Box::uniform(n, -0.5, 1.5));
  if (outside.worst > met) return false;
  std::string widen;
  for (std::size_t j = 0; j < n; ++j) {
    const double zj = outside.z(static_cast<Eigen::Index>(j));
    if (zj >= 0.0 && zj <= 1.0) continue;
    const FreeParameter& p = in.parameters[j];
    if (!widen.empty()) widen += "; ";
    widen += p.pointer + " " + (zj < 0.0 ? "below its lower bound " + format_g(p.lower)
                                         : "above its upper bound " + format_g(p.upper)) +
             " (about " + format_g(extrapolated(p, zj)) + ")";
  }
  d["kind"] = "bounds";
  d["message"] = "the targets could be met together only outside the parameters' bounds, by " + model + ": " + widen +
                 ". Widen that range";
  d["at"] = json::object();
  point_text(in, outside.z, d["at"]);
  d["predicted"] = predicted_misses(in, lm, outside.z);
  return true;
}

/// The targets conflict within the bounds: which one blocks the others, if one does.
void diagnose_conflict(const DiagnosisInput& in, const LinearModel& lm, const std::string& model, json& d) {
  constexpr double met = 1.0 + 1e-6;
  const std::size_t m = in.targets.size();
  const Box bounds = Box::uniform(in.parameters.size(), 0.0, 1.0);
  json at = json::object();
  d["kind"] = "conflict";
  // A target that cannot be met even alone within the bounds blocks every combination.
  std::vector<std::size_t> alone, blocking;
  std::vector<Minimax> without(m);
  std::vector<double> alone_worst(m);
  for (std::size_t k = 0; k < m; ++k) {
    std::vector<bool> only(m, false), rest(m, true);
    only[k] = true;
    rest[k] = false;
    alone_worst[k] = minimax(lm, only, bounds).worst;
    if (alone_worst[k] > met) alone.push_back(k);
    without[k] = minimax(lm, rest, bounds);
    if (without[k].worst <= met) blocking.push_back(k);
  }
  std::string message = "the targets cannot be met together by these free parameters within their bounds (" + model + ")";
  if (!alone.empty()) {
    for (const std::size_t k : alone) {
      d["blocking"].push_back(in.targets[k]);
      message += "; " + in.targets[k] + " cannot be met even alone: it misses by " + percent(alone_worst[k] * in.tolerances[k]) +
                 " at best. Free a parameter that moves it, or widen the bounds";
    }
  } else if (blocking.size() == m && m > 2) {
    for (const std::size_t k : blocking) d["blocking"].push_back(in.targets[k]);
    message += "; leaving out any one of them the others could be met: they conflict as a whole, no single target "
               "is to blame, and the best evaluation is the compromise (a response that levels off, as a bond law's "
               "strength ratio does, looks linear near the best: the fit cannot see that limit)";
  } else if (!blocking.empty()) {
    std::string names;
    for (const std::size_t k : blocking) {
      d["blocking"].push_back(in.targets[k]);
      if (!names.empty()) names += " or ";
      names += in.targets[k];
    }
    const std::size_t k = blocking.front();
    message += "; without " + names + " the others could be met (at " + point_text(in, without[k].z, at) + "), " +
               in.targets[k] + " then missing by " +
               percent(std::abs(lm.a(static_cast<Eigen::Index>(k)) +
                                lm.g.row(static_cast<Eigen::Index>(k)).dot(without[k].z - lm.zb)) *
                       in.tolerances[k]) +
               ". Free a parameter that moves it apart from the others, or relax its tolerance";
    d["at"] = at;
    d["predicted"] = predicted_misses(in, lm, without[k].z);
  } else {
    message += ", and leaving out any single target does not make the others reachable: the best evaluation is the "
               "compromise";
  }
  d["message"] = message;
}


}  // namespace

json diagnose_unmet_targets(const DiagnosisInput& in) {
  const LinearModel lm = fit_linear_model(in);
  json d = {{"blocking", json::array()}, {"at", json::object()}, {"predicted", json::object()},
            {"evaluations_used", lm.used}};
  if (!lm.ok) {
    d["kind"] = "unknown";
    d["message"] = "too few distinct search evaluations (" + std::to_string(in.z.size()) + " for " +
                   std::to_string(in.parameters.size()) +
                   " parameters) to tell whether the targets can be met together: raise max_evaluations";
    return d;
  }
  const std::string model = "a linear model of the " + std::to_string(lm.used) + " evaluations nearest the best";
  if (!diagnose_reachable(in, lm, model, d)) diagnose_conflict(in, lm, model, d);
  return d;
}

}  // namespace rdea::uq
