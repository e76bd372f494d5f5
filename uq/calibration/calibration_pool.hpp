#pragma once
/// Noise-aware calibration targets (docs/calibration.md "Noise"): an evaluation runs its study once
/// per member of /calibration/pool (another packing, another seed), the members' summary outputs
/// are pooled into one, and every mean carries its noise — the standard error of the pooled mean
/// and its degrees of freedom — so that a target is met only when the mean is shown, by a test, to
/// lie within its tolerance, not when one draw happens to.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rdea::uq {

/// The members' summary outputs ({name: {"mean", "std", "min", "max", "n", ...}}) as one summary:
/// per output the mean over all members' samples, the std over them (within and between members),
/// cov, min, max, n, and the noise of the mean from the member means: noise_se = their standard
/// deviation / √K with noise_dof = K − 1 (K ≥ 2 members with the output). The member means carry
/// the packing-to-packing scatter that the samples of one packing cannot show. With K ≥ 2 also
/// member_prediction_95: the 95 % t prediction interval of one more member's mean, and
/// member_means, the K means themselves (the calibration's pooled parameter intervals use them).
nlohmann::json pool_outputs(const std::vector<nlohmann::json>& members);

/// One run's outputs with the noise of each mean over its own samples: noise_se = std / √n,
/// noise_dof = n − 1 (n ≥ 2; the scatter of one packing's realizations only).
nlohmann::json with_sample_noise(nlohmann::json outputs);

/// An envelope over pool members: `peaks[k][s]` is member k's mean peak at sigma3[s]. The
/// quantities (envelope_outputs) of the envelope through the members' average peaks, each with
/// noise_se / noise_dof from the K members' own envelopes (K ≥ 2 whose fits succeeded).
nlohmann::json pool_envelope(const std::vector<double>& sigma3, const std::vector<std::vector<double>>& peaks,
                             std::string& why);

/// The equivalence test (two one-sided t-tests at 5 %, TOST): whether the true mean lies within
/// `room` of the target, given the miss |ȳ − target|, the noise `se` and its `dof`:
/// miss + t₀.₉₅(dof) se ≤ room. Without a noise estimate (dof < 1 or se not finite) the point
/// rule miss ≤ room.
bool equivalent(double miss, double room, double se, double dof);

/// t₀.₉₅(dof) · se: the half-width of the 90 % interval the test uses (NaN without an estimate).
double equivalence_margin(double se, double dof);

}  // namespace rdea::uq
