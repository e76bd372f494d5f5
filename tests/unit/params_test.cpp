#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "uq/core/params.hpp"

using nlohmann::json;
using rdea::uq::Diagnostics;
using rdea::uq::ParamDecl;
using rdea::uq::ParamType;
using rdea::uq::ResolveContext;

namespace {

ParamDecl example_decl() {
  ParamDecl d;
  d.add("cov", ParamType::number).above(0).below(1).with_doc("coefficient of variation");
  d.add("samples", ParamType::integer).at_least(1).with_default(10).with_doc("count");
  d.add("method", ParamType::string).one_of({"exact", "mlem"}).with_default("exact").with_doc("method");
  d.add("levels", ParamType::number_list).at_least(0).at_most(100).with_default(json::array({50})).with_doc("levels");
  d.add("limit", ParamType::number).optional().with_doc("optional limit");
  return d;
}

json resolve(const json& input, Diagnostics& d) { return example_decl().resolve(input, "/x", ResolveContext{}, d); }

}  // namespace

TEST_CASE("declared parameters: defaults are filled in and valid values pass") {
  Diagnostics d;
  const json r = resolve({{"cov", 0.3}}, d);
  CHECK(d.empty());
  CHECK(r["cov"] == 0.3);
  CHECK(r["samples"] == 10);
  CHECK(r["method"] == "exact");
  CHECK(r["levels"] == json::array({50}));
  CHECK(r["limit"].is_null());
}

TEST_CASE("declared parameters: an integer written as 20.0 is accepted and stored as 20") {
  Diagnostics d;
  const json r = resolve({{"cov", 0.3}, {"samples", 20.0}}, d);
  CHECK(d.empty());
  CHECK(r["samples"].is_number_integer());
  CHECK(r["samples"] == 20);
}

TEST_CASE("declared parameters: each kind of bad value is reported with its path") {
  struct Case {
    json input;
    std::string path;
    std::string gist;
  };
  const Case cases[] = {
      {{{"cov", 1.5}}, "/x/cov", "must be in (0, 1); got 1.5"},
      {{{"cov", 0}}, "/x/cov", "must be in (0, 1); got 0"},
      {{{"cov", "0.3"}}, "/x/cov", "must be a number; got a string"},
      {{{"cov", 0.3}, {"samples", 2.5}}, "/x/samples", "must be an integer; got 2.5"},
      {{{"cov", 0.3}, {"samples", 0}}, "/x/samples", "must be >= 1; got 0"},
      {{{"cov", 0.3}, {"method", "mlme"}}, "/x/method", "did you mean 'mlem'?"},
      {{{"cov", 0.3}, {"levels", {10, 101}}}, "/x/levels/1", "must be each in [0, 100]; got 101"},
      {{{"cov", 0.3}, {"levels", 5}}, "/x/levels", "must be array of numbers"},
      {{{"cov", 0.3}, {"kov", 1}}, "/x/kov", "unknown key 'kov' (did you mean 'cov'?); accepted: cov, samples"},
      {json::object(), "/x/cov", "missing required key 'cov'"},
      {{{"cov", std::numeric_limits<double>::infinity()}}, "/x/cov", "must be a finite number"},
      {{{"cov", std::nan("")}}, "/x/cov", "must be a finite number"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.input.dump());
    Diagnostics d;
    resolve(c.input, d);
    REQUIRE(d.size() == 1);
    CHECK(d.issues()[0].path == c.path);
    CHECK(d.issues()[0].message.find(c.gist) != std::string::npos);
  }
}

TEST_CASE("declared parameters: every problem of an object is reported, not just the first") {
  Diagnostics d;
  resolve({{"cov", 2}, {"samples", -1}, {"colour", "red"}}, d);
  CHECK(d.size() == 3);
}

TEST_CASE("declared parameters: cross-field checks run once the keys themselves are valid") {
  ParamDecl d;
  d.add("lower", ParamType::number).with_doc("lower");
  d.add("upper", ParamType::number).with_doc("upper");
  int runs = 0;
  d.check([&runs](const json& p, const std::string& path, const ResolveContext&, Diagnostics& diag) {
    ++runs;
    if (!(p["upper"].get<double>() > p["lower"].get<double>())) diag.error(path + "/upper", "must exceed lower");
  });
  Diagnostics bad;
  d.resolve({{"lower", 2}, {"upper", 1}}, "/u", ResolveContext{}, bad);
  REQUIRE(bad.size() == 1);
  CHECK(bad.issues()[0].path == "/u/upper");
  Diagnostics wrong_type;
  d.resolve({{"lower", "a"}, {"upper", 1}}, "/u", ResolveContext{}, wrong_type);
  CHECK(wrong_type.size() == 1);  // the type error only; the cross check did not run on bad data
  CHECK(runs == 1);
}
