#include "uq/core/field.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uq/core/diagnostics.hpp"

namespace rdea::uq {

std::span<const double> FieldValues::at(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return values[k];
  }
  throw std::out_of_range("no field named '" + name + "'; the study defines: " + join(names));
}

std::vector<std::string> FieldSet::names() const {
  std::vector<std::string> out;
  for (const auto& f : fields_) out.push_back(f.name);
  return out;
}

namespace {

/// A generator's InputError (path empty) located at the field's generator in the study.
InputError located(const InputError& e, const std::string& field) {
  std::vector<InputIssue> issues;
  for (const auto& issue : e.issues()) {
    issues.push_back({issue.path.empty() ? "/fields/" + field + "/generator" : issue.path, issue.message});
  }
  return InputError(std::move(issues));
}

}  // namespace

void FieldSet::check(std::span<const Point3> points) const {
  for (const auto& f : fields_) {
    if (f.marginal->variance() == 0.0 || f.kernel->white()) continue;  // nothing to generate
    try {
      f.generator->check(points, *f.kernel);
    } catch (const InputError& e) {
      throw located(e, f.name);
    }
  }
}

FieldReport FieldSet::prepare_shared(std::span<const Point3> points, std::vector<std::uint32_t> own) {
  for (std::size_t p = 0; p < own.size(); ++p) {
    if (own[p] >= points.size()) throw std::invalid_argument("FieldSet::prepare_shared: a row beyond the points");
  }
  FieldReport report = prepare(points);
  own_ = std::move(own);
  return report;
}

FieldReport FieldSet::prepare(std::span<const Point3> points) {
  n_points_ = points.size();
  own_.clear();
  FieldReport all;
  for (auto& f : fields_) {
    FieldReport report;
    if (f.marginal->variance() == 0.0) {
      report.emplace_back("constant", 1.0);  // no randomness: nothing to generate
    } else if (f.kernel->white()) {
      report.emplace_back("white_noise", 1.0);
    } else {
      try {
        f.generator->prepare(points, *f.kernel, report);
      } catch (const InputError& e) {  // locate the generator's complaint in the study
        throw located(e, f.name);
      }
    }
    for (auto& [key, value] : report) all.emplace_back(f.name + "." + key, value);
  }
  return all;
}

bool FieldSet::stratified() const {
  return std::any_of(fields_.begin(), fields_.end(), [](const FieldDefinition& f) { return f.stratified; });
}

Stream FieldSet::field_stream(std::uint64_t study_seed, std::size_t index, std::size_t k) const {
  // Substream k of the sample's field stream: k in the high bits keeps streams disjoint.
  Stream stream(study_seed, index,
                static_cast<StreamPurpose>(static_cast<std::uint32_t>(StreamPurpose::fields) +
                                           (static_cast<std::uint32_t>(k) << 8)));
  if (fields_[k].stratified && n_samples_ > 1) stream.stratify(sample_seed(study_seed, 1000003 + k), index, n_samples_);
  return stream;
}

void FieldSet::realize_gaussian(std::uint64_t study_seed, std::size_t index, FieldValues& out,
                                FieldReport& report) const {
  gaussian_parts(study_seed, index, nullptr, out, report);
}

void FieldSet::gaussian_parts(std::uint64_t study_seed, std::size_t index, const std::vector<std::vector<double>>* replay,
                              FieldValues& out, FieldReport& report) const {
  out.names = names();
  out.values.resize(fields_.size());
  for (std::size_t k = 0; k < fields_.size(); ++k) {
    const auto& f = fields_[k];
    Stream stream = field_stream(study_seed, index, k);
    if (replay != nullptr) stream.replay((*replay)[k]);
    auto& values = out.values[k];
    values.resize(n_points_);
    if (f.marginal->variance() == 0.0) {
      std::fill(values.begin(), values.end(), 0.0);
      continue;
    }
    if (f.kernel->white()) {
      for (double& v : values) v = stream.normal();
      continue;
    }
    FieldReport field_report;
    f.generator->generate(stream, values, field_report);
    for (auto& [key, value] : field_report) report.emplace_back(f.name + "." + key, value);
  }
  if (!own_.empty()) {  // keep the model's rows, in its order
    std::vector<double> kept(own_.size());
    for (auto& values : out.values) {
      for (std::size_t p = 0; p < own_.size(); ++p) kept[p] = values[own_[p]];
      values.swap(kept);
      kept.resize(own_.size());
    }
  }
  const std::size_t n_out = own_.empty() ? n_points_ : own_.size();
  std::vector<double> xi;
  for (const auto& c : correlations_) {
    const std::size_t m = c.fields.size();
    xi.resize(m);
    for (std::size_t p = 0; p < n_out; ++p) {
      for (std::size_t a = 0; a < m; ++a) xi[a] = out.values[c.fields[a]][p];
      for (std::size_t a = 0; a < m; ++a) {
        double g = 0.0;
        for (std::size_t b = 0; b <= a; ++b) g += c.cholesky[a * m + b] * xi[b];
        out.values[c.fields[a]][p] = g;
      }
    }
  }
}

void FieldSet::apply_marginals(FieldValues& out) const {
  for (std::size_t k = 0; k < fields_.size(); ++k) {
    const Distribution& marginal = *fields_[k].marginal;
    for (double& v : out.values[k]) {
      if (!std::isfinite(v)) throw std::runtime_error("field '" + fields_[k].name + "' has a non-finite Gaussian value");
      v = from_standard_normal(marginal, v);
    }
  }
}

void FieldSet::realize(std::uint64_t study_seed, std::size_t index, FieldValues& out,
                       FieldReport& report) const {
  realize_gaussian(study_seed, index, out, report);
  apply_marginals(out);
}

void FieldSet::realize_germ(std::uint64_t study_seed, const Germ& germ, FieldValues& out, FieldReport& report) const {
  if (germ.is_plain()) {
    realize(study_seed, germ.terms[0].base, out, report);
    return;
  }
  if (stratified()) throw std::logic_error("FieldSet::realize_germ: a stratified germ is not a sum of samples' germs");
  if (!germ.field_shift.empty() && germ.field_shift.size() != fields_.size()) {
    throw std::logic_error("FieldSet::realize_germ: field shifts for " + std::to_string(germ.field_shift.size()) +
                           " fields, the set has " + std::to_string(fields_.size()));
  }
  out.names = names();
  out.values.assign(fields_.size(), std::vector<double>(own_.empty() ? n_points_ : own_.size(), 0.0));
  FieldValues part;
  FieldReport ignored;
  // Every map from a sample's normals to its Gaussian fields (generators, cross-correlation,
  // the kept rows) is linear, so the fields of a sum of germs are the sum of their fields.
  auto add = [&](double w) {
    for (std::size_t k = 0; k < fields_.size(); ++k) {
      auto& acc = out.values[k];
      const auto& v = part.values[k];
      for (std::size_t p = 0; p < acc.size(); ++p) acc[p] += w * v[p];
    }
  };
  for (std::size_t t = 0; t < germ.terms.size(); ++t) {
    gaussian_parts(study_seed, germ.terms[t].base, nullptr, part, t == 0 ? report : ignored);
    add(germ.terms[t].weight);
  }
  if (!germ.field_shift.empty()) {
    gaussian_parts(study_seed, 0, &germ.field_shift, part, germ.terms.empty() ? report : ignored);
    add(1.0);
  }
  apply_marginals(out);
}

std::vector<std::size_t> FieldSet::germ_sizes() const {
  std::vector<std::size_t> sizes(fields_.size(), 0);
  std::vector<double> values(n_points_);
  for (std::size_t k = 0; k < fields_.size(); ++k) {
    const auto& f = fields_[k];
    if (f.marginal->variance() == 0.0) continue;
    if (f.kernel->white()) {
      sizes[k] = n_points_;
      continue;
    }
    Stream stream(0, 0, StreamPurpose::fields);
    FieldReport report;
    f.generator->generate(stream, values, report);
    sizes[k] = static_cast<std::size_t>(stream.normals_drawn());
  }
  return sizes;
}

std::vector<std::vector<double>> FieldSet::germ_normals(std::uint64_t study_seed, std::size_t index,
                                                         const std::vector<std::size_t>& sizes) const {
  std::vector<std::vector<double>> normals(fields_.size());
  for (std::size_t k = 0; k < fields_.size(); ++k) {
    Stream stream = field_stream(study_seed, index, k);
    normals[k].resize(sizes[k]);
    for (double& v : normals[k]) v = stream.normal();
  }
  return normals;
}

}  // namespace rdea::uq
