// DEM step cost on a bonded box under platen loading, split by phase, intact and after failure
// starts, with 1 and 2 threads. Prints a markdown table (docs/accuracy-cost.md).
// Run: build/release/bench/rdea_dem_bench [--particles 5000,31400] [--threads 1,2] [--steps 200] [--reps 5]
//        [--damping viscous|local|none] [--damping-coefficient 0.01 (viscous, 1/s) | 0.05 (local)]
//        [--geo FILE.geo [--geo-scale 1e-3]] [--esys] [--phases intact,failing] [--bond-model parallel|flat_joint]
// --geo times a GenGeo/ESyS packing (coordinates × geo-scale: 1e-3 for ESyS' mm) instead of the
// generated ones; --esys takes ESyS-Particle's conventions for the side-by-side comparison
// (../shared/peers/esys: rest length r1 + r2, tan phi 1, local damping 0.01). --phases intact
// skips the failing sample (its loading to 5 % broken bonds takes longer than the timing).
// --bond-model flat_joint times the flat joint (docs/theory.md "Flat joint") on the same packing,
// --fj-elements RxA its elements (default 2x4: 2 rings, 4 sectors); "failing" then means 5 % of its
// elements broken. --fj-general 1 runs every joint's element loop (no intact-joint fast path).
// --versus-parallel 1 (with --bond-model flat_joint) times a parallel-bond scene of the same packing
// in alternation with it, --steps each, --reps pairs, and prints the median of the pairs' ratios of
// ns per bonded contact: both sides see the same load of a shared machine.
// docs/accuracy-cost.md "Flat joint: elements and cost" has the commands and the table.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dem/bonds.hpp"
#include "dem/locality.hpp"
#include "dem/packing.hpp"
#include "dem/simulation.hpp"

namespace {

using rdea::dem::Simulation;

std::vector<long> parse_list(const char* s) {
  std::vector<long> out;
  std::string item;
  for (const char* c = s;; ++c) {
    if (*c == ',' || *c == '\0') {
      if (!item.empty()) out.push_back(std::stol(item));
      item.clear();
      if (*c == '\0') break;
    } else {
      item += *c;
    }
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

rdea::dem::BondModel g_model = rdea::dem::BondModel::parallel;
int g_fj_radial = 2, g_fj_angular = 4;
bool g_fj_general = false;

Simulation make_scene(const rdea::dem::Packing& packing, double strength, double strain_rate, int threads,
                      const rdea::dem::DampingOptions& damping, bool esys, rdea::dem::BondModel model) {
  auto particles = rdea::dem::Particles::spheres(packing.centre, packing.radius, 2650.0, 3.1e9, strength, 0.577);
  rdea::dem::BondOptions bond;
  bond.tan_phi = 0.5;  // the dem.ucs default
  if (esys) {
    bond.tan_phi = 1.0;
    bond.rest_length = rdea::dem::RestLength::sum_radii;
  }
  bond.model = model;
  bond.flat_joint.radial = g_fj_radial;
  bond.flat_joint.angular = g_fj_angular;
  auto bonds = rdea::dem::make_bonds(particles, packing.bonds, bond);
  rdea::dem::SceneOptions o;
  o.damping = damping;
  o.platens.enabled = true;
  o.platens.strain_rate = strain_rate;
  o.threads = threads;
  o.profile = true;
  o.log_breaks = false;
  o.flat_joint_fast_path = !g_fj_general;
  Simulation sim(std::move(particles), std::move(bonds), o);
  sim.set_time_step(0.5 * sim.critical_time_step());
  return sim;
}

struct Timing {
  double step, bonds, neighbours, contacts, other, integrate;  // medians, seconds per step
  std::size_t intact_bonds, active_contacts;
};

Timing time_steps(Simulation& sim, int steps, int reps) {
  std::vector<double> total, b, nb, c, o, in;
  for (int r = 0; r < reps; ++r) {
    const rdea::dem::PhaseTimes before = sim.phase_times();
    const auto t0 = std::chrono::steady_clock::now();
    sim.run(static_cast<std::size_t>(steps));
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const rdea::dem::PhaseTimes& after = sim.phase_times();
    total.push_back(wall / steps);
    b.push_back((after.bonds - before.bonds) / steps);
    nb.push_back((after.neighbours - before.neighbours) / steps);
    c.push_back((after.contacts - before.contacts) / steps);
    o.push_back((after.other - before.other) / steps);
    in.push_back((after.integrate - before.integrate) / steps);
  }
  return {median(total), median(b), median(nb), median(c), median(o), median(in), sim.bonds().intact(),
          sim.active_contacts()};
}

void row(const char* phase, std::size_t n, int threads, const Timing& t) {
  std::printf("| %zu | %s | %d | %zu | %zu | %.3f | %.1f | %.2f | %.3f | %.3f | %.3f | %.3f |\n", n, phase, threads,
              t.intact_bonds, t.active_contacts, 1e3 * t.step, 1e9 * t.bonds / static_cast<double>(t.intact_bonds),
              static_cast<double>(n) / t.step / 1e6, 1e3 * t.bonds, 1e3 * t.neighbours, 1e3 * t.contacts,
              1e3 * (t.other + t.integrate));
}

bool g_versus = false;

// One phase's rows: the chosen bond model's scene, and with --versus-parallel a parallel-bond scene
// of the same packing timed in alternation with it (steps × 1 each, reps pairs), so that both see
// the same load of this shared machine; then the median and range of the pairs' ratios of ns per
// bonded contact.
template <class SimOf>
void time_phase(const char* phase, std::size_t n, int threads, int steps, int reps, const SimOf& sim_of) {
  Simulation sim = sim_of(g_model);
  if (!g_versus || g_model == rdea::dem::BondModel::parallel) {
    row(phase, n, threads, time_steps(sim, steps, reps));
    return;
  }
  Simulation par = sim_of(rdea::dem::BondModel::parallel);
  std::vector<Timing> a, b;
  std::vector<double> ratio;
  for (int r = 0; r < reps; ++r) {
    a.push_back(time_steps(sim, steps, 1));
    b.push_back(time_steps(par, steps, 1));
    ratio.push_back((a.back().bonds / static_cast<double>(a.back().intact_bonds)) /
                    (b.back().bonds / static_cast<double>(b.back().intact_bonds)));
  }
  const auto med = [](const std::vector<Timing>& v, double Timing::*m) {
    std::vector<double> x;
    for (const Timing& t : v) x.push_back(t.*m);
    return median(x);
  };
  for (const auto* v : {&a, &b}) {
    Timing t = v->back();  // the counts at the end; the times' medians
    t.step = med(*v, &Timing::step);
    t.bonds = med(*v, &Timing::bonds);
    t.neighbours = med(*v, &Timing::neighbours);
    t.contacts = med(*v, &Timing::contacts);
    t.other = med(*v, &Timing::other);
    t.integrate = med(*v, &Timing::integrate);
    row(v == &a ? phase : (std::string(phase) + " (parallel)").c_str(), n, threads, t);
  }
  std::printf("| %zu | %s: ratio, median of %d pairs | %d | | | | %.2f (%.2f-%.2f) | | | | | |\n", n, phase, reps, threads,
              median(ratio), *std::min_element(ratio.begin(), ratio.end()),
              *std::max_element(ratio.begin(), ratio.end()));
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes = {5000, 31400};
  std::vector<long> thread_counts = {1, 2};
  int steps = 200;
  int reps = 5;
  std::string cache = "cache/packings";
  rdea::dem::DampingOptions damping{rdea::dem::DampingType::viscous, 0.01};
  double coefficient = -1.0;
  std::string geo;
  double geo_scale = 1e-3;
  bool esys = false;
  bool intact = true, failing = true;
  for (int a = 1; a < argc; a += 2) {
    const std::string key = argv[a];
    if (key == "--esys") {
      esys = true;
      --a;
      continue;
    }
    if (a + 1 >= argc) {
      std::fprintf(stderr, "option %s needs a value\n", key.c_str());
      return 2;
    }
    if (key == "--particles") sizes = parse_list(argv[a + 1]);
    else if (key == "--threads") thread_counts = parse_list(argv[a + 1]);
    else if (key == "--steps") steps = std::atoi(argv[a + 1]);
    else if (key == "--reps") reps = std::atoi(argv[a + 1]);
    else if (key == "--cache") cache = argv[a + 1];
    else if (key == "--damping") damping.type = rdea::dem::parse_damping(argv[a + 1]);
    else if (key == "--damping-coefficient") coefficient = std::atof(argv[a + 1]);
    else if (key == "--geo") geo = argv[a + 1];
    else if (key == "--bond-model") g_model = rdea::dem::parse_bond_model(argv[a + 1]);
    else if (key == "--geo-scale") geo_scale = std::atof(argv[a + 1]);
    else if (key == "--fj-elements") {
      if (std::sscanf(argv[a + 1], "%dx%d", &g_fj_radial, &g_fj_angular) != 2) {
        std::fprintf(stderr, "--fj-elements takes RxA, e.g. 1x4 (got '%s')\n", argv[a + 1]);
        return 2;
      }
    }
    else if (key == "--fj-general") g_fj_general = std::atoi(argv[a + 1]) != 0;
    else if (key == "--versus-parallel") g_versus = std::atoi(argv[a + 1]) != 0;
    else if (key == "--phases") {
      const std::string p = argv[a + 1];
      intact = p == "intact" || p == "intact,failing" || p == "failing,intact";
      failing = p == "failing" || p == "intact,failing" || p == "failing,intact";
      if (!intact && !failing) {
        std::fprintf(stderr, "--phases takes intact, failing or intact,failing (got '%s')\n", p.c_str());
        return 2;
      }
    }
    else {
      std::fprintf(stderr, "unknown option %s\n", key.c_str());
      return 2;
    }
  }
  if (esys && coefficient < 0.0) {
    damping.type = rdea::dem::DampingType::local;
    coefficient = 0.01;
  }
  if (!geo.empty()) sizes = {0};  // one pass of the loop below, on the file's packing
  if (coefficient >= 0.0) {
    damping.coefficient = coefficient;
  } else {
    damping.coefficient = damping.type == rdea::dem::DampingType::local ? 0.05 : 0.01;
  }
  std::printf("| particles | phase | threads | intact bonds | contacts | ms/step | ns/bond update (bond phase) | "
              "10^6 particle-steps/s | bonds ms | neighbours ms | contacts ms | integrate+other ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (long n : sizes) {
    rdea::dem::Packing packing;
    if (geo.empty()) {
      rdea::dem::PackingSpec spec;
      spec.particles = static_cast<std::size_t>(n);
      spec.porosity = 0.42;  // the dem.ucs default
      packing = rdea::dem::load_or_generate(spec, cache);
    } else {
      packing = rdea::dem::read_geo(geo);
      for (auto& c : packing.centre) c *= geo_scale;
      for (auto& r : packing.radius) r *= geo_scale;
      packing.box.lo *= geo_scale;
      packing.box.hi *= geo_scale;
    }
    rdea::dem::reorder_for_locality(packing);
    for (long threads : thread_counts) {
      const int T = static_cast<int>(threads);
      if (intact) {
        const auto sim_of = [&](rdea::dem::BondModel m) {
          Simulation sim = make_scene(packing, 13e6, 1.0, T, damping, esys, m);
          sim.run(50);  // warm-up: first forces, first neighbour list
          return sim;
        };
        time_phase("intact", packing.centre.size(), T, steps, reps, sim_of);
      }
      if (failing) {
        // Failing: loaded (faster, to get there sooner) until 5 % of the bonds have broken, as
        // near the peak of a UCS test; contacts are active and bonds keep breaking.
        const auto sim_of = [&](rdea::dem::BondModel m) {
          Simulation sim = make_scene(packing, 13e6, 20.0, T, damping, esys, m);
          const auto damaged = [&] {
            if (m == rdea::dem::BondModel::parallel) return sim.bonds().n_broken >= sim.bonds().size() / 20;
            std::size_t broken = 0;
            for (auto e : sim.bonds().fj.broken_elements) broken += e;
            return broken >= sim.bonds().size() * sim.bonds().fj.elements() / 20;
          };
          while (!damaged() && sim.boundary<rdea::dem::Platens>().state().strain() < 0.05) sim.run(50);
          return sim;
        };
        time_phase("failing", packing.centre.size(), T, steps, reps, sim_of);
      }
    }
  }
  return 0;
}
