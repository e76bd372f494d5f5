#include "uq/core/registry.hpp"

#include <stdexcept>

#include "uq/core/driver.hpp"

namespace rdea::uq {

using nlohmann::json;

std::string kind_name(Kind kind) {
  switch (kind) {
    case Kind::model: return "model";
    case Kind::sampler: return "sampler";
    case Kind::statistic: return "statistic";
    case Kind::distribution: return "distribution";
    case Kind::field_generator: return "field generator";
    case Kind::kernel: return "kernel";
  }
  return "?";
}

void Registry::check_new(Kind kind, const ComponentInfo& info) const {
  if (info.kind != kind) {
    throw std::logic_error("component '" + info.name + "' registered as " + kind_name(kind) +
                           " but its info says " + kind_name(info.kind));
  }
  if (find(kind, info.name) != nullptr) {
    throw std::logic_error("component '" + info.name + "' registered twice as " + kind_name(kind));
  }
}

void Registry::add_model(ComponentInfo info, Factory<Model> make) {
  check_new(Kind::model, info);
  const std::string name = info.name;
  models_.emplace(name, Entry<Model>{std::move(info), std::move(make)});
}
void Registry::add_sampler(ComponentInfo info, Factory<Sampler> make) {
  check_new(Kind::sampler, info);
  const std::string name = info.name;
  samplers_.emplace(name, Entry<Sampler>{std::move(info), std::move(make)});
}
void Registry::add_statistic(ComponentInfo info, Factory<Statistic> make) {
  check_new(Kind::statistic, info);
  const std::string name = info.name;
  statistics_.emplace(name, Entry<Statistic>{std::move(info), std::move(make)});
}
void Registry::add_distribution(ComponentInfo info, Factory<Distribution> make) {
  check_new(Kind::distribution, info);
  const std::string name = info.name;
  distributions_.emplace(name, Entry<Distribution>{std::move(info), std::move(make)});
}
void Registry::add_field_generator(ComponentInfo info, Factory<FieldGenerator> make) {
  check_new(Kind::field_generator, info);
  const std::string name = info.name;
  field_generators_.emplace(name, Entry<FieldGenerator>{std::move(info), std::move(make)});
}

void Registry::add_kernel(ComponentInfo info, Factory<CorrelationKernel> make) {
  check_new(Kind::kernel, info);
  const std::string name = info.name;
  kernels_.emplace(name, Entry<CorrelationKernel>{std::move(info), std::move(make)});
}

void Registry::add_driver(std::shared_ptr<const StudyDriver> driver) {
  for (const auto& d : drivers_) {
    if (d->kind() == driver->kind()) {
      throw std::logic_error("study kind '" + std::string(driver->kind()) + "' registered twice");
    }
  }
  drivers_.push_back(std::move(driver));
}

const StudyDriver& Registry::driver_for(const nlohmann::json& resolved) const {
  for (auto it = drivers_.rbegin(); it != drivers_.rend(); ++it) {
    if ((*it)->claims(resolved)) return **it;
  }
  throw std::logic_error("no study driver claims this study (is the plain driver registered?)");
}

namespace {
template <class Table>
const ComponentInfo* find_in(const Table& table, const std::string& name) {
  const auto it = table.find(name);
  return it == table.end() ? nullptr : &it->second.info;
}
template <class Table>
void collect(const Table& table, std::vector<const ComponentInfo*>& out) {
  for (const auto& [name, entry] : table) out.push_back(&entry.info);
}
}  // namespace

const ComponentInfo* Registry::find(Kind kind, const std::string& name) const {
  switch (kind) {
    case Kind::model: return find_in(models_, name);
    case Kind::sampler: return find_in(samplers_, name);
    case Kind::statistic: return find_in(statistics_, name);
    case Kind::distribution: return find_in(distributions_, name);
    case Kind::field_generator: return find_in(field_generators_, name);
    case Kind::kernel: return find_in(kernels_, name);
  }
  return nullptr;
}

std::vector<const ComponentInfo*> Registry::all() const {
  std::vector<const ComponentInfo*> out;
  collect(models_, out);
  collect(samplers_, out);
  collect(statistics_, out);
  collect(distributions_, out);
  collect(field_generators_, out);
  collect(kernels_, out);
  return out;
}

std::vector<std::string> Registry::names(Kind kind) const {
  std::vector<std::string> out;
  for (const auto* info : all()) {
    if (info->kind == kind) out.push_back(info->name);
  }
  return out;
}

json Registry::resolve(Kind kind, const json& input, const std::string& path,
                       const ResolveContext& context, Diagnostics& diagnostics) const {
  if (!input.is_object()) {
    diagnostics.error(path, "must be an object {\"type\": ..., ...} naming a " + kind_name(kind) +
                                "; got " + describe_value(input) +
                                "; registered: " + join(names(kind)));
    return json::object();
  }
  const std::string type_path = pointer_append(path, "type");
  if (!input.contains("type")) {
    diagnostics.error(type_path, "missing required key 'type' naming the " + kind_name(kind) +
                                     "; registered: " + join(names(kind)));
    return json::object();
  }
  const json& type = input.at("type");
  if (!type.is_string()) {
    diagnostics.error(type_path, "must be a string naming the " + kind_name(kind) + "; got " +
                                     describe_value(type) + "; registered: " + join(names(kind)));
    return json::object();
  }
  const ComponentInfo* info = find(kind, type.get<std::string>());
  if (info == nullptr) {
    diagnostics.error(type_path, "unknown " + kind_name(kind) + " '" + type.get<std::string>() +
                                     "'" + did_you_mean(type.get<std::string>(), names(kind)) +
                                     "; registered: " + join(names(kind)));
    return json::object();
  }
  return info->params.resolve(input, path, context, diagnostics);
}

template <class Base>
std::unique_ptr<Base> Registry::make(const Table<Base>& table, const json& resolved,
                                     const std::string& path, const ResolveContext& context) const {
  const auto it = table.find(resolved.at("type").get<std::string>());
  if (it == table.end()) throw std::logic_error("make() called on an unresolved component at " + path);
  return it->second.make(BuildContext{resolved, path, context, *this});
}

std::unique_ptr<Model> Registry::make_model(const json& r, const std::string& p,
                                            const ResolveContext& c) const {
  return make(models_, r, p, c);
}
std::unique_ptr<Sampler> Registry::make_sampler(const json& r, const std::string& p,
                                                const ResolveContext& c) const {
  return make(samplers_, r, p, c);
}
std::unique_ptr<Statistic> Registry::make_statistic(const json& r, const std::string& p,
                                                    const ResolveContext& c) const {
  return make(statistics_, r, p, c);
}
std::unique_ptr<Distribution> Registry::make_distribution(const json& r, const std::string& p,
                                                          const ResolveContext& c) const {
  return make(distributions_, r, p, c);
}
std::unique_ptr<FieldGenerator> Registry::make_field_generator(const json& r, const std::string& p,
                                                               const ResolveContext& c) const {
  return make(field_generators_, r, p, c);
}

std::unique_ptr<CorrelationKernel> Registry::make_kernel(const json& r, const std::string& p,
                                                       const ResolveContext& c) const {
  return make(kernels_, r, p, c);
}

}  // namespace rdea::uq
