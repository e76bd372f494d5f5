#include "dem/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "dem/bond_kernels.hpp"
#include "dem/bond_loops.hpp"
#include "dem/cell_list.hpp"
#include "dem/cpu_idle.hpp"
#include "dem/env_flag.hpp"
#include "dem/flat_joint_kernels.hpp"
#include "dem/integration.hpp"
#include "dem/scene_boundaries.hpp"
#include "uq/core/diagnostics.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace rdea::dem {

DampingType parse_damping(const std::string& name) {
  if (name == "none") return DampingType::none;
  if (name == "viscous") return DampingType::viscous;
  if (name == "local") return DampingType::local;
  throw std::invalid_argument("unknown damping type '" + name + "'; accepted: none, viscous, local");
}

namespace {

// Adds the time since `start` to `total` when profiling, and restarts the clock.
class PhaseClock {
 public:
  explicit PhaseClock(bool on) : on_(on) {
    if (on_) start_ = std::chrono::steady_clock::now();
  }
  void lap(double& total) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    total += std::chrono::duration<double>(now - start_).count();
    start_ = now;
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point start_;
};

// This thread's number in the enclosing parallel region (0 without OpenMP).
inline int thread_num() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

// Adds a pair interaction to its two particles: force f_i on i and −f_i on j, torques t_i, t_j.
template <bool Rotation>
inline void add_pair(Vec3* f, Vec3* tq, std::uint32_t i, std::uint32_t j, const Vec3& fi, const Vec3& ti,
                     const Vec3& tj) {
  f[i] += fi;
  f[j] -= fi;
  if constexpr (Rotation) {
    tq[i] += ti;
    tq[j] += tj;
  }
}

std::string at(std::size_t i, const Vec3& x) {
  std::ostringstream s;
  s << "particle " << i << " at (" << x.x() << ", " << x.y() << ", " << x.z() << ")";
  return s.str();
}

}  // namespace

Simulation::Simulation(Particles particles, BondSet bonds, const SceneOptions& options)
    : p_(std::move(particles)), bonds_(std::move(bonds)), opt_(options), threads_(std::max(1, options.threads)), isa_(bond_loops_isa()), pass_isa_(particle_pass_isa()) {
  const std::size_t n = p_.size();
  if (n == 0) throw std::invalid_argument("a DEM scene needs at least one particle");
  if (bonds_.end_start.size() != n + 1) {
    throw std::invalid_argument("the bond set was built for another particle count");
  }
  if (bonds_.packs.size() != (bonds_.size() + kBondPack - 1) / kBondPack) {
    throw std::invalid_argument("the bond set has no SIMD packs for its bonds (build it with make_bonds)");
  }
  live_ = LiveBonds(bonds_);
  if (opt_.damping.type == DampingType::viscous && !(opt_.damping.coefficient >= 0.0)) {
    throw std::invalid_argument("viscous damping coefficient must be >= 0 [1/s]");
  }
  if (opt_.damping.type == DampingType::local &&
      !(opt_.damping.coefficient >= 0.0 && opt_.damping.coefficient < 1.0)) {
    throw std::invalid_argument("local damping coefficient must be in [0, 1)");
  }
  if (opt_.check_interval < 1) opt_.check_interval = 1;
  break_candidates_.resize(static_cast<std::size_t>(threads_));
  for (auto& c : break_candidates_) c.reserve(64);
  bond_shares_.resize(static_cast<std::size_t>(threads_) + 1);  // by thread count (the tuner switches)
  contact_shares_.resize(static_cast<std::size_t>(threads_) + 1);
  if (bonds_.model == BondModel::flat_joint) {
    // A/B switch: every joint through its element loop (with RDEA_DEM_NO_FMA, main's pass of
    // before the fast path, bitwise: docs/accuracy-cost.md "Flat joint: elements and cost").
    if (env_flag("RDEA_DEM_FJ_ELEMENT_LOOP")) opt_.flat_joint_fast_path = false;
    FlatJointWork& w = fj_work_;
    w.packs = pack_flat_joints(bonds_);
    const std::size_t m = bonds_.size(), N = bonds_.fj.elements();
    w.flags.assign(m, 0);  // slot k is joint k until the first compaction
    for (std::size_t k = 0; k < m; ++k) {
      if (bonds_.broken[k] != 0U) w.mark_gone(k);
      // The fast path is the all-bonded joint's closed form: any other element state, the element loop.
      for (std::size_t e = 0; e < N; ++e) {
        if (bonds_.fj.state[k * N + e] != static_cast<std::uint8_t>(ElementState::bonded)) w.flags[k] |= kJointDamaged;
      }
    }
    if (threads_ > 1) w.outbox.resize(m);
    if (opt_.flat_joint_compaction) w.compact_if_due();
    w.logs.resize(static_cast<std::size_t>(threads_));
    w.shares.resize(static_cast<std::size_t>(threads_) + 1);
    w.outgoing.resize(static_cast<std::size_t>(threads_) + 1);
  }
  if (opt_.adapt_threads && threads_ > 1) tuner_.emplace(threads_, tuner_idle_probe());
  damping_work_.assign(n, 0.0);
  x0_ = p_.x;
  max_radius_ = *std::max_element(p_.radius.begin(), p_.radius.end());
  const double min_radius = *std::min_element(p_.radius.begin(), p_.radius.end());
  skin_ = opt_.contacts.skin * min_radius;

  boundaries_ = scene_boundaries(p_, opt_);
  if (has_neighbour_lists()) rebuild_neighbours();
  critical_dt_ = compute_critical_dt();
  // A scene without any stiffness (free particles) has no limit; its step must be set.
  dt_ = std::isfinite(critical_dt_) ? 0.5 * critical_dt_ : 0.0;
}

double Simulation::compute_critical_dt() const {
  // Block Gershgorin bound on M^{-1/2} K M^{-1/2} for the linearised bonds (docs/theory.md):
  // per bond, ‖K_tt‖ = max(k_n, k_s), ‖K_tr‖ = k_s d/2, ‖K_rr‖ = k_s d²/4 + max(k_b, k_t).
  const std::size_t n = p_.size();
  std::vector<double> row_t(n, 0.0), row_r(n, 0.0);
  const bool rot = opt_.rotation;
  // Row sums of particle a's translational and rotational rows for one pair (a, o) with block
  // norms ktt, ktr, krr (ktr, krr only with rotation).
  const auto add_rows = [&](std::uint32_t a, std::uint32_t o, double ktt, double ktr, double krr) {
    const double ma = p_.mass[a], mo = p_.mass[o], Ia = p_.inertia[a], Io = p_.inertia[o];
    row_t[a] += ktt * (1.0 / ma + 1.0 / std::sqrt(ma * mo));
    if (!rot) return;
    row_t[a] += ktr * (1.0 / std::sqrt(ma * Ia) + 1.0 / std::sqrt(ma * Io));
    row_r[a] += ktr * (1.0 / std::sqrt(Ia * ma) + 1.0 / std::sqrt(Ia * mo)) + krr * (1.0 / Ia + 1.0 / std::sqrt(Ia * Io));
  };
  for (std::size_t k = 0; k < bonds_.size(); ++k) {
    if (bonds_.broken[k] != 0U) continue;
    const BondConstants& b = bonds_.constants[k];
    const double d = (p_.x[b.j] - p_.x[b.i]).norm();
    const double ktt = std::max(b.kn, b.ks);
    const double ktr = 0.5 * b.ks * d;
    const double krr = 0.25 * b.ks * d * d + std::max(b.kb, b.kt);
    add_rows(b.i, b.j, ktt, ktr, krr);
    add_rows(b.j, b.i, ktt, ktr, krr);
  }
  // Contacts in the Verlet list (pairs within the skin), as bonds of length r₁ + r₂ whose
  // contact-point arms are the radii; without friction they have no shear, so no rotation terms.
  for (const Contact& c : contacts_) {
    const double li = p_.radius[c.i], lj = p_.radius[c.j];
    const double ktt = std::max(c.kn, c.ks);
    const double shear = opt_.contacts.friction ? c.ks : 0.0;
    const double arm = std::max(li, lj);
    add_rows(c.i, c.j, ktt, shear * arm, shear * li * arm);
    add_rows(c.j, c.i, ktt, shear * arm, shear * lj * arm);
  }
  // A particle's boundary springs act along different axes (platens z, walls x and y): their
  // block diag(k_x, k_y, k_z) has norm max(k) (for platens and walls the one spring π E R²/r).
  double lambda = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double t = row_t[i];
    if (!boundaries_.empty()) {
      double k = 0.0;
      for (const auto& b : boundaries_) k = std::max(k, b->stiffness(i));
      t += k / p_.mass[i];
      // A frictional boundary's tangential spring at the surface (arm r): K_tr = k_t r,
      // K_rr = k_t r² (its K_tt is below the normal spring's, counted above).
      double ks = 0.0;
      for (const auto& b : boundaries_) ks = std::max(ks, b->shear_stiffness(i));
      if (rot && ks > 0.0) {
        const double m = p_.mass[i], I = p_.inertia[i], r = p_.radius[i];
        t += ks * r / std::sqrt(m * I);
        row_r[i] += ks * r / std::sqrt(I * m) + ks * r * r / I;
      }
    }
    lambda = std::max({lambda, t, row_r[i]});
  }
  if (!(lambda > 0.0)) return std::numeric_limits<double>::infinity();
  return 2.0 / std::sqrt(lambda);
}

void Simulation::set_time_step(double dt) {
  finish_kick();  // the pending half kick belongs to the old step
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("time step must be finite and > 0; got " + uq::format_g(dt));
  }
  if (dt > critical_dt_) {
    std::ostringstream s;
    s.precision(4);
    s << "time step " << dt << " s exceeds the stability limit " << critical_dt_
      << " s of this scene (from its stiffest bond and lightest particle); use at most that";
    throw std::invalid_argument(s.str());
  }
  dt_ = dt;
}

std::size_t Simulation::active_contacts() const {
  std::size_t count = 0;
  for (const auto* list : {&contacts_, &fresh_}) {
    for (const Contact& c : *list) {
      const double reach = p_.radius[c.i] + p_.radius[c.j];
      if ((p_.x[c.j] - p_.x[c.i]).squaredNorm() < reach * reach) ++count;
    }
  }
  return count;
}

bool Simulation::find_movers() {
  movers_.clear();
  double travel = 0.0;
  for (const auto& b : boundaries_) travel = std::max(travel, b->travel_since_list());
  const double limit = 0.5 * skin_ - travel;
  const std::size_t n = p_.size();
  if (limit <= 0.0) {
    for (std::uint32_t i = 0; i < n; ++i) movers_.push_back(i);
    return n > 0;
  }
  const double limit2 = limit * limit;
  const std::size_t most = partial_limit();
  for (std::uint32_t i = 0; i < n; ++i) {
    if ((p_.x[i] - x_at_build_[i]).squaredNorm() > limit2) {
      movers_.push_back(i);
      if (movers_.size() > most) return true;  // a rebuild anyway: no need to find them all
    }
  }
  return !movers_.empty();
}

void Simulation::update_neighbours() {
  if (!find_movers()) return;
  // A partial update scans all particles per mover; a rebuild costs ~100 such scans (~50
  // candidate pairs per particle, the bonded checks, the sort). Past that many mover scans since
  // the last rebuild (the platen-side particles cross the criterion one by one as the platens
  // travel), rebuild: that also starts the platen travel from zero.
  constexpr std::size_t kScansPerRebuild = 64;
  if (movers_.size() > partial_limit() || mover_scans_ + movers_.size() > kScansPerRebuild) {
    rebuild_neighbours();
  } else {
    mover_scans_ += movers_.size();
    partial_update();
  }
}

void Simulation::partial_update() {
  // Each mover p gets every pair within r_p + r_q + 1.5 skin that the lists lack. Valid until p
  // moves half a skin from here or q half a skin from its own reference: q may have moved half a
  // skin since then already and may move another half toward p before it triggers, and p half
  // a skin (docs/theory.md "Neighbour search"). Brute force over the particles: a few movers × n
  // distance checks, against a cell-list rebuild that costs ~100 × more.
  ++partial_updates_;
  const std::size_t n = p_.size();
  const Vec3* const x = p_.x.data();
  const double* const r = p_.radius.data();
  const auto by_key = [](const Contact& a, const Contact& b) { return a.key() < b.key(); };
  const auto listed = [&](const std::vector<Contact>& list, const Contact& c) {
    return std::binary_search(list.begin(), list.end(), c, by_key);
  };
  std::vector<Contact>& added = contacts_added_;
  added.clear();
  for (const std::uint32_t p : movers_) {
    if (opt_.contacts.enabled) {
      for (std::uint32_t q = 0; q < n; ++q) {
        const double reach = r[p] + r[q] + 1.5 * skin_;
        if (q == p || (x[q] - x[p]).squaredNorm() >= reach * reach) continue;
        const std::uint32_t i = std::min(p, q), j = std::max(p, q);
        if (bonds_.bonded(i, j)) continue;
        Contact c{};
        c.i = i;
        c.j = j;
        const auto same = [&](const Contact& o) { return o.key() == c.key(); };
        if (listed(contacts_, c) || std::any_of(fresh_.begin(), fresh_.end(), same) ||
            std::any_of(added.begin(), added.end(), same)) {
          continue;
        }
        added.push_back(make_contact(i, j));
      }
    }
    // A mover may now be anywhere relative to the boundaries: it joins their lists (being listed
    // is always safe: their force passes check the overlap).
    for (const auto& b : boundaries_) b->list_mover(p);
    x_at_build_[p] = x[p];
  }
  if (added.empty()) return;
  std::sort(added.begin(), added.end(), by_key);
  contacts_next_.clear();
  std::merge(contacts_.begin(), contacts_.end(), added.begin(), added.end(), std::back_inserter(contacts_next_), by_key);
  contacts_.swap(contacts_next_);
  index_contacts();
}

void Simulation::rebuild_neighbours() {
  ++rebuilds_;
  mover_scans_ = 0;
  x_at_build_ = p_.x;
  for (const auto& b : boundaries_) b->list_near(p_, skin_);
  if (!opt_.contacts.enabled) return;

  Box box{Vec3::Constant(std::numeric_limits<double>::infinity()),
          Vec3::Constant(-std::numeric_limits<double>::infinity())};
  for (const Vec3& x : p_.x) {
    box.lo = box.lo.cwiseMin(x);
    box.hi = box.hi.cwiseMax(x);
  }
  const double cutoff = 2.0 * max_radius_ + skin_;
  // Fragments flying apart must not make the grid huge: at most ~64 cells per axis.
  const double cell = std::max(cutoff, (box.hi - box.lo).maxCoeff() / 64.0);
  CellList cells;
  cells.build(p_.x, box, cell);
  contacts_next_.clear();
  cells.for_each_candidate_pair([&](std::uint32_t a, std::uint32_t b) {
    const std::uint32_t i = std::min(a, b);
    const std::uint32_t j = std::max(a, b);
    const double reach = p_.radius[i] + p_.radius[j] + skin_;
    if ((p_.x[j] - p_.x[i]).squaredNorm() >= reach * reach) return;
    if (bonds_.bonded(i, j)) return;
    contacts_next_.push_back(make_contact(i, j));
  });
  std::sort(contacts_next_.begin(), contacts_next_.end(),
            [](const Contact& x, const Contact& y) { return x.key() < y.key(); });
  // Carry the shear history and the dissipation of pairs that stay in the list (the fresh
  // contacts of broken bonds join the old list for this).
  if (!fresh_.empty()) {
    std::sort(fresh_.begin(), fresh_.end(), [](const Contact& x, const Contact& y) { return x.key() < y.key(); });
    const std::size_t old_size = contacts_.size();
    contacts_.insert(contacts_.end(), fresh_.begin(), fresh_.end());
    std::inplace_merge(contacts_.begin(), contacts_.begin() + static_cast<std::ptrdiff_t>(old_size), contacts_.end(),
                       [](const Contact& x, const Contact& y) { return x.key() < y.key(); });
    fresh_.clear();
  }
  std::size_t o = 0;
  for (Contact& c : contacts_next_) {
    while (o < contacts_.size() && contacts_[o].key() < c.key()) retired_friction_ += contacts_[o++].dissipated;
    if (o < contacts_.size() && contacts_[o].key() == c.key()) {
      c.ft = contacts_[o].ft;
      c.dissipated = contacts_[o].dissipated;
      ++o;
    }
  }
  for (; o < contacts_.size(); ++o) retired_friction_ += contacts_[o].dissipated;
  contacts_.swap(contacts_next_);
  index_contacts();
}

void Simulation::index_contacts() {
  const std::size_t m = contacts_.size();
  contact_force_.resize(m);
  contact_torque_i_.resize(m);
  contact_torque_j_.resize(m);
  contact_on_.resize(m);
  ++contacts_version_;  // the threads' shares of the list are planned again
}

double Simulation::contact_stiffness(std::uint32_t i, std::uint32_t j) const {
  const double L = p_.radius[i] + p_.radius[j];
  double R = 0.5 * L;
  if (opt_.contacts.radius == BondRadius::min_radius) R = std::min(p_.radius[i], p_.radius[j]);
  R *= opt_.contacts.radius_multiplier;
  const double E = combine(opt_.contacts.stiffness_rule, p_.young[i], p_.young[j]);
  return E * std::numbers::pi * R * R / L;
}

Contact Simulation::make_contact(std::uint32_t i, std::uint32_t j) const {
  Contact c{};
  c.i = i;
  c.j = j;
  c.kn = contact_stiffness(i, j);
  c.ks = c.kn / (2.0 * (1.0 + opt_.contacts.poisson));
  c.mu = 0.5 * (p_.friction[i] + p_.friction[j]);
  c.ft.setZero();
  c.dissipated = 0.0;
  return c;
}

double Simulation::overlap_energy(std::uint32_t i, std::uint32_t j) const {
  const double overlap = p_.radius[i] + p_.radius[j] - (p_.x[j] - p_.x[i]).norm();
  return overlap > 0.0 ? 0.5 * contact_stiffness(i, j) * overlap * overlap : 0.0;
}

template <bool Rotation>
void Simulation::bond_pass() {
  if (bonds_.model == BondModel::flat_joint) {
    flat_joint_pass<Rotation>();
    return;
  }
  // Over the live slots (live_bonds.hpp): the intact bonds in ascending order.
  const std::size_t m = live_.size();
  const BondConstants* const bc = bonds_.constants.data();
  const BondPack* const bp = live_.packs();
  const std::uint8_t* const broken = live_.broken();
  const std::uint32_t* const slot_bond = live_.bonds();
  const Vec3* const x = p_.x.data();
  const Quat* const q = p_.q.data();
  const int T = threads_;
  Vec3* const f = p_.f.data();
  Vec3* const tq = p_.t.data();
  if (T == 1) {
    // Hot loop, one thread: one pass over the bond constants in order, scattering straight into
    // the particles: each particle receives its bond terms in ascending bond order.
    std::fill(p_.f.begin(), p_.f.end(), Vec3::Zero());
    std::fill(p_.t.begin(), p_.t.end(), Vec3::Zero());
    break_candidates_[0].clear();
    scatter_bond_forces<Rotation>({bc, bp, bonds_.law, broken, x, q, 0, m, &break_candidates_[0], slot_bond}, f, tq,
                                  isa_);
    process_breaks<Rotation>();
    return;
  }
  // Threads: each owns a range of particles and adds exactly their terms, in the same order as
  // one thread (pair_shares.hpp): the same bits, with no atomics and no per-bond results.
  PairShares& shares = bond_shares_[static_cast<std::size_t>(T)];
  live_.share(shares, p_.size(), T);
#pragma omp parallel num_threads(T)
  {
    const int t = thread_num();
    std::fill(f + shares.first(t), f + shares.end(t), Vec3::Zero());
    std::fill(tq + shares.first(t), tq + shares.end(t), Vec3::Zero());
    std::vector<std::uint32_t>& cand = break_candidates_[static_cast<std::size_t>(t)];
    cand.clear();
    BondLoop loop{bc, bp, bonds_.law, broken, x, q, shares.pair_begin(t), shares.pair_end(t), &cand, slot_bond};
    loop.j_end = shares.end(t);
    loop.incoming = shares.incoming(t).data();
    loop.n_incoming = shares.incoming(t).size();
    scatter_bond_forces<Rotation>(loop, f, tq, isa_);
  }
  process_breaks<Rotation>();
}

template <bool Rotation>
void Simulation::process_breaks() {
  const BondConstants* const bc = bonds_.constants.data();
  const Vec3* const x = p_.x.data();
  const Quat* const q = p_.q.data();
  // Breakage, serially in bond order: log, release the energy (the loops added no term of it).
  for (const auto& cand : break_candidates_) {
    for (const std::uint32_t slot : cand) {
      const std::uint32_t k = live_.bond(slot);
      const BondConstants& c = bc[k];
      if (smooth_only_) {
        throw NotSmooth("bond " + std::to_string(k) + " between particles " + std::to_string(c.i) + " and " +
                        std::to_string(c.j) + " reaches its strength at t = " + uq::format_g(time_) +
                        " s: reference integration covers smooth scenes only (no breakage)");
      }
      std::array<double, 4> terms{};
      Vec3 f, ti, tj;
      const double crit = bond_force<Rotation>(c, x[c.i], x[c.j], q[c.i], q[c.j], f, ti, tj, &terms);
      if (!std::isfinite(crit)) {
        throw NumericalFailure("bond " + std::to_string(k) + " between particles " + std::to_string(c.i) + " and " +
                               std::to_string(c.j) + " has a non-finite force at t = " + uq::format_g(time_) + " s");
      }
      const double e = bond_energy<Rotation>(c, x[c.i], x[c.j], q[c.i], q[c.j]);
      // A pair that breaks while overlapping goes on pushing as a contact: that part of the
      // bond's energy stays stored (in the contact), the rest is released.
      broken_energy_ += e - (opt_.contacts.enabled ? overlap_energy(c.i, c.j) : 0.0);
      if (opt_.log_breaks) breaks_.push_back({time_, k, 0.5 * (x[c.i] + x[c.j]), terms, e});
      bonds_.broken[k] = 1;
      ++bonds_.n_broken;
      live_.mark_broken(slot);
      if (opt_.contacts.enabled) fresh_.push_back(make_contact(c.i, c.j));
    }
  }
  // Between passes: the candidate lists' slots are not read again (each pass clears them).
  live_.compact_if_due();
}

template <bool Rotation>
void Simulation::flat_joint_pass() {
  // Thread t adds exactly its particles' terms in bond order (flat_joint_loops.hpp): the crossing
  // joints' element loops before the barrier, then the incoming j terms and its own joints.
  FlatJointWork& w = fj_work_;
  if (opt_.flat_joint_compaction) w.compact_if_due();
  const int T = threads_;
  Vec3* const f = p_.f.data();
  Vec3* const tq = p_.t.data();
  FlatJointLoop all{&w.packs, bonds_.constants.data(), &bonds_.fj, w.flags.data(), w.outbox.data(), p_.x.data(),
                    p_.q.data(), 0, w.packs.size()};
  all.time = time_;
  all.log_breaks = opt_.log_breaks;
  all.smooth_only = smooth_only_;
  all.fast = opt_.flat_joint_fast_path;
  if (T == 1) {
    std::fill(p_.f.begin(), p_.f.end(), Vec3::Zero());
    std::fill(p_.t.begin(), p_.t.end(), Vec3::Zero());
    w.logs[0].clear();
    all.log = &w.logs[0];
    flat_joint_share<Rotation>(all, f, tq, FlatJointPhase::own, isa_);
    book_flat_joints<Rotation>(1);
    return;
  }
  const auto tt = static_cast<std::size_t>(T);
  PairShares& shares = w.shares[tt];
  if (!shares.current(w.generation, T)) {
    // Over the slots: a plan per thread count, made again after a compaction.
    const BondPack* const g = w.packs.geometry.data();
    const auto end_i = [g](std::size_t s) { return g[s / kBondPack].i[s % kBondPack]; };
    const auto end_j = [g](std::size_t s) { return g[s / kBondPack].j[s % kBondPack]; };
    shares.plan(w.packs.size(), p_.size(), T, w.generation, end_i, end_j);
    auto& outgoing = w.outgoing[tt];
    outgoing.assign(tt, {});
    for (int t = 0; t < T; ++t) {
      for (std::size_t s = shares.pair_begin(t); s < shares.pair_end(t); ++s) {
        if (end_j(s) >= shares.end(t)) outgoing[static_cast<std::size_t>(t)].push_back(static_cast<std::uint32_t>(s));
      }
    }
  }
  const auto& outgoing = w.outgoing[tt];
#pragma omp parallel num_threads(T)
  {
    const int t = thread_num();
    const auto ut = static_cast<std::size_t>(t);
    FlatJointLoop l = all;
    l.begin = shares.pair_begin(t);
    l.end = shares.pair_end(t);
    l.j_end = shares.end(t);
    l.incoming = shares.incoming(t).data();
    l.n_incoming = shares.incoming(t).size();
    l.outgoing = outgoing[ut].data();
    l.n_outgoing = outgoing[ut].size();
    w.logs[ut].clear();
    l.log = &w.logs[ut];
    std::fill(f + shares.first(t), f + shares.end(t), Vec3::Zero());
    std::fill(tq + shares.first(t), tq + shares.end(t), Vec3::Zero());
    flat_joint_share<Rotation>(l, f, tq, FlatJointPhase::outgoing, isa_);
#pragma omp barrier
    flat_joint_share<Rotation>(l, f, tq, FlatJointPhase::own, isa_);
  }
  book_flat_joints<Rotation>(T);
}

template <bool Rotation>
void Simulation::book_flat_joints(int T) {
  FlatJointWork& w = fj_work_;
  FlatJoints& fj = bonds_.fj;
  const std::size_t N = fj.elements();
  const Vec3* const x = p_.x.data();
  const Quat* const q = p_.q.data();
  // A fault stops the pass as the one-thread loop stopped at it: the lowest bond's.
  FlatJointFault fault;
  for (int t = 0; t < T; ++t) {
    const FlatJointFault& ft = w.logs[static_cast<std::size_t>(t)].fault;
    if (ft.bond < fault.bond) fault = ft;
  }
  if (fault.bond != FlatJointFault{}.bond) {
    for (int t = 0; t < T; ++t) {
      for (const FlatJointRecord& r : w.logs[static_cast<std::size_t>(t)].records[0]) {
        w.flags[r.slot] &= static_cast<std::uint8_t>(~(kJointDone | kJointSpent));
      }
    }
    const BondConstants& c = bonds_.constants[fault.bond];
    const std::string joint = "flat joint " + std::to_string(fault.bond) + " between particles " +
                              std::to_string(c.i) + " and " + std::to_string(c.j);
    if (fault.not_smooth) {
      throw NotSmooth(joint + ": an element reaches its strength at t = " + uq::format_g(time_) +
                      " s: reference integration covers smooth scenes only (no breakage)");
    }
    throw NumericalFailure(joint + " has a non-finite force at t = " + uq::format_g(time_) + " s");
  }
  // Each thread's two phases' records merged by bond, the threads in order: bond order.
  for (int t = 0; t < T; ++t) {
    FlatJointLog& log = w.logs[static_cast<std::size_t>(t)];
    std::size_t next[2] = {0, 0}, event[2] = {0, 0};
    while (next[0] < log.records[0].size() || next[1] < log.records[1].size()) {
      const int p = next[1] == log.records[1].size() ||
                            (next[0] < log.records[0].size() && log.records[0][next[0]].bond < log.records[1][next[1]].bond)
                        ? 0
                        : 1;
      const FlatJointRecord& r = log.records[p][next[p]++];
      const std::size_t k = r.bond;
      if (p == 0) w.flags[r.slot] &= static_cast<std::uint8_t>(~(kJointDone | kJointSpent));
      const auto e0 = log.events[p].begin() + static_cast<std::ptrdiff_t>(event[p]);
      breaks_.insert(breaks_.end(), e0, e0 + r.events);
      event[p] += r.events;
      broken_energy_ += r.released;
      joint_friction_ += r.friction;
      if (!r.spent) continue;
      // Every element broken, and all open, the faces 2R apart or bent past θ*: the joint goes,
      // what its closed elements still held is released, and the pair becomes an ordinary contact.
      // A slit or gapped joint going is not a break: it was never bonded (n_broken, the damage ratio).
      const BondConstants& c = bonds_.constants[k];
      const double e = flat_joint_energy<Rotation>(c, fj.constants[k], fj.layout, x[c.i], x[c.j], q[c.i], q[c.j],
                                                   fj.state.data() + k * N, fj.slip.data() + 2 * k * N);
      broken_energy_ += e - (opt_.contacts.enabled ? overlap_energy(c.i, c.j) : 0.0);
      bonds_.broken[k] = 1;
      if (!never_bonded(fj.state.data() + k * N)) ++bonds_.n_broken;
      w.mark_gone(r.slot);
      if (opt_.contacts.enabled) fresh_.push_back(make_contact(c.i, c.j));
    }
  }
}

template <bool Rotation, bool Friction>
void Simulation::contact_pass() {
  const std::size_t m = contacts_.size();
  Contact* const cs = contacts_.data();
  const Vec3* const x = p_.x.data();
  const Vec3* const v = p_.v.data();
  const Vec3* const w = p_.w.data();
  const double* const r = p_.radius.data();
  Vec3* const cf = contact_force_.data();
  Vec3* const cti = contact_torque_i_.data();
  Vec3* const ctj = contact_torque_j_.data();
  const double dt = initial_pass_ ? 0.0 : dt_;
  const bool rotate = opt_.contacts.rotate_history;
  const int T = threads_;
  Vec3* const f = p_.f.data();
  Vec3* const tq = p_.t.data();
  if (T == 1) {
    // One thread: scatter in ascending contact order.
    for (std::size_t k = 0; k < m; ++k) {
      Contact& c = cs[k];
      const ContactKinematics kin{x[c.i], x[c.j], v[c.i], v[c.j], w[c.i], w[c.j], r[c.i], r[c.j]};
      Vec3 fi, ti, tj;
      if (!contact_force<Rotation, Friction>(c, kin, dt, rotate, fi, ti, tj)) continue;
      add_pair<Rotation>(f, tq, c.i, c.j, fi, ti, tj);
    }
  } else {
    // Threads: each owns a range of particles and adds exactly their terms in contact order
    // (pair_shares.hpp). A contact whose j end is another thread's is computed once, by its i
    // end's thread, before the barrier (the kernel updates its shear history), into the buffers.
    PairShares& shares = contact_shares_[static_cast<std::size_t>(T)];
    if (!shares.current(contacts_version_, T)) {
      shares.plan(m, p_.size(), T, contacts_version_, [cs](std::size_t k) { return cs[k].i; },
                  [cs](std::size_t k) { return cs[k].j; });
    }
    std::uint8_t* const on = contact_on_.data();
#pragma omp parallel num_threads(T)
    {
      const int t = thread_num();
      const std::size_t k0 = shares.pair_begin(t), k1 = shares.pair_end(t);
      const std::uint32_t own_end = shares.end(t);
      for (std::size_t k = k0; k < k1; ++k) {
        Contact& c = cs[k];
        if (c.j < own_end) continue;
        const ContactKinematics kin{x[c.i], x[c.j], v[c.i], v[c.j], w[c.i], w[c.j], r[c.i], r[c.j]};
        on[k] = contact_force<Rotation, Friction>(c, kin, dt, rotate, cf[k], cti[k], ctj[k]) ? 1U : 0U;
      }
#pragma omp barrier
      for (const std::uint32_t k : shares.incoming(t)) {
        if (on[k] == 0U) continue;
        f[cs[k].j] -= cf[k];
        if constexpr (Rotation) tq[cs[k].j] += ctj[k];
      }
      for (std::size_t k = k0; k < k1; ++k) {
        Contact& c = cs[k];
        if (c.j >= own_end) {
          if (on[k] == 0U) continue;
          f[c.i] += cf[k];
          if constexpr (Rotation) tq[c.i] += cti[k];
          continue;
        }
        const ContactKinematics kin{x[c.i], x[c.j], v[c.i], v[c.j], w[c.i], w[c.j], r[c.i], r[c.j]};
        Vec3 fi, ti, tj;
        if (!contact_force<Rotation, Friction>(c, kin, dt, rotate, fi, ti, tj)) continue;
        add_pair<Rotation>(f, tq, c.i, c.j, fi, ti, tj);
      }
    }
  }
  fresh_contacts<Rotation, Friction>();
}

template <bool Rotation, bool Friction>
void Simulation::fresh_contacts() {
  const Vec3* const x = p_.x.data();
  const Vec3* const v = p_.v.data();
  const Vec3* const w = p_.w.data();
  const double* const r = p_.radius.data();
  Vec3* const f = p_.f.data();
  Vec3* const tq = p_.t.data();
  const double dt = initial_pass_ ? 0.0 : dt_;
  const bool rotate = opt_.contacts.rotate_history;
  // Contacts of bonds broken since the last build: few, serially in the order they broke.
  for (Contact& c : fresh_) {
    const ContactKinematics kin{x[c.i], x[c.j], v[c.i], v[c.j], w[c.i], w[c.j], r[c.i], r[c.j]};
    Vec3 fi, ti, tj;
    if (!contact_force<Rotation, Friction>(c, kin, dt, rotate, fi, ti, tj)) continue;
    add_pair<Rotation>(f, tq, c.i, c.j, fi, ti, tj);
  }
}

void Simulation::set_external_force(std::uint32_t i, const Vec3& force) {
  if (i >= p_.size()) throw std::invalid_argument("external force on particle " + std::to_string(i) + ": no such particle");
  for (auto& [k, f] : external_) {
    if (k == i) {
      f = force;
      return;
    }
  }
  external_.emplace_back(i, force);
}

bool Simulation::has_body_forces() const {
  return opt_.gravity.squaredNorm() > 0.0 || (opt_.damping.type != DampingType::none && opt_.damping.coefficient != 0.0);
}

BodyForces Simulation::body_force_terms() const {
  return {p_.f.data(), p_.t.data(), p_.v.data(), p_.w.data(), p_.mass.data(), p_.inertia.data(), damping_work_.data(),
          opt_.gravity, opt_.damping.coefficient, dt_, opt_.damping.type, opt_.rotation, opt_.gravity.squaredNorm() > 0.0};
}

void Simulation::body_forces() {
  if (!has_body_forces()) return;
  const std::size_t n = p_.size();
  const BodyForces b = body_force_terms();
  const int T = threads_;
#pragma omp parallel for schedule(static) num_threads(T) if (T > 1)
  for (std::size_t i = 0; i < n; ++i) b.apply(i);
}

void Simulation::compute_forces() {
  finish_kick();
  interaction_forces();
  PhaseClock clock(opt_.profile);
  body_forces();
  clock.lap(times_.other);
}

void Simulation::interaction_forces() {
  PhaseClock clock(opt_.profile);
  if (opt_.rotation) {
    bond_pass<true>();
  } else {
    bond_pass<false>();
  }
  clock.lap(times_.bonds);
  if (has_neighbour_lists()) update_neighbours();
  clock.lap(times_.neighbours);
  if (opt_.contacts.enabled) {
    if (opt_.rotation) {
      if (opt_.contacts.friction) contact_pass<true, true>(); else contact_pass<true, false>();
    } else {
      if (opt_.contacts.friction) contact_pass<false, true>(); else contact_pass<false, false>();
    }
  }
  clock.lap(times_.contacts);
  for (const auto& b : boundaries_) b->apply(p_);
  for (const auto& [i, force] : external_) p_.f[i] += force;
  clock.lap(times_.other);
}

void Simulation::step() {
  if (!tuner_) {
    advance();
    return;
  }
  const int t = tuner_->threads();
  if (t != threads_) use_threads(t);
  const auto t0 = std::chrono::steady_clock::now();
  advance();
  tuner_->record(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void Simulation::use_threads(int t) {
  // Between steps every per-thread list has been consumed: clear them all, so that lists of
  // threads the next steps do not run stay empty (process_breaks reads every list).
  threads_ = std::clamp(t, 1, static_cast<int>(break_candidates_.size()));
  for (auto& c : break_candidates_) c.clear();
}

void Simulation::advance() {
  if (!(dt_ > 0.0)) throw std::logic_error("Simulation::step: no stiffness limits this scene's step; call set_time_step");
  start();
  const std::size_t n = p_.size();
  const double h = 0.5 * dt_;
  const double dt = dt_;
  const int T = threads_;
  PhaseClock clock(opt_.profile);
  // The last step's pending gravity, damping and second half kick (finish_kick), then this
  // step's kick (half step), drift and rotation, in one pass over the particles: the same
  // operations in the same order per particle as separate passes (integration.hpp).
  const bool pending = kick_pending_;
  kick_pending_ = false;
  const ParticlePass pass{p_.x.data(), p_.v.data(), p_.w.data(), p_.q.data(), p_.f.data(), p_.t.data(),
                          p_.inv_mass.data(), p_.inv_inertia.data(), body_force_terms(), h, dt_, pending,
                          pending && has_body_forces(), opt_.rotation};
  constexpr std::size_t G = 256;  // particles per call: a multiple of the SIMD width
  const std::size_t groups = (n + G - 1) / G;
#pragma omp parallel for schedule(static) num_threads(T) if (T > 1)
  for (std::size_t g = 0; g < groups; ++g) run_particle_pass(pass, g * G, std::min(n, g * G + G), pass_isa_);
  for (const auto& b : boundaries_) b->move(time_ + h, dt);
  time_ += dt;
  ++steps_;
  clock.lap(times_.integrate);
  interaction_forces();
  PhaseClock kick(opt_.profile);
  for (const auto& b : boundaries_) b->add_work();
  // Gravity, damping and the second kick wait for the next step's first pass (or a reader).
  kick_pending_ = true;
  kick.lap(times_.integrate);
  if (steps_ % static_cast<std::uint64_t>(opt_.check_interval) == 0) {
    finish_kick();
    check_finite();
  }
}

void Simulation::start() {
  if (started_) return;
  // Forces of the initial state: no time has passed, so contacts take no shear increment.
  initial_pass_ = true;
  compute_forces();
  initial_pass_ = false;
  std::fill(damping_work_.begin(), damping_work_.end(), 0.0);  // no step taken yet
  initial_energy_ = stored_and_kinetic();
  started_ = true;
}

void Simulation::compute_smooth_forces() {
  smooth_only_ = true;
  try {
    compute_forces();
  } catch (...) {
    smooth_only_ = false;
    throw;
  }
  smooth_only_ = false;
}

void Simulation::finish_kick() const {
  if (!kick_pending_) return;
  kick_pending_ = false;
  // Gravity and damping (they need only the particle itself) and the second kick in one pass
  // over the particles: the same operations in the same order as compute_forces then a kick.
  const std::size_t n = p_.size();
  const double h = 0.5 * dt_;
  const bool rot = opt_.rotation;
  const int T = threads_;
  Vec3* const v = p_.v.data();
  Vec3* const w = p_.w.data();
  const Vec3* const f = p_.f.data();
  const Vec3* const tq = p_.t.data();
  const double* const inv_mass = p_.inv_mass.data();
  const double* const inv_inertia = p_.inv_inertia.data();
  const bool body = has_body_forces();
  const BodyForces b = body_force_terms();
#pragma omp parallel for schedule(static) num_threads(T) if (T > 1)
  for (std::size_t i = 0; i < n; ++i) {
    if (body) b.apply(i);
    v[i] += (h * inv_mass[i]) * f[i];
    if (rot) w[i] += (h * inv_inertia[i]) * tq[i];
  }
}

void Simulation::check_finite() {
  const std::size_t n = p_.size();
  const bool domain = (opt_.domain_hi.array() > opt_.domain_lo.array()).all();
  for (std::size_t i = 0; i < n; ++i) {
    if (!p_.x[i].allFinite() || !p_.v[i].allFinite() || !p_.w[i].allFinite()) {
      throw NumericalFailure(at(i, p_.x[i]) + " has a non-finite position or velocity at t = " +
                             uq::format_g(time_) + " s (step " + std::to_string(steps_) +
                             "); the time step is probably too large for this scene");
    }
    if (domain && ((p_.x[i].array() < opt_.domain_lo.array()).any() || (p_.x[i].array() > opt_.domain_hi.array()).any())) {
      // A fragment a break shot away (one bond's energy moves a small particle at ~10 m/s) is
      // slower than the elastic wave speed sqrt(E/rho); an instability is not. The fragment is
      // stopped out there, where nothing touches it (a bonded partner follows and is stopped too).
      const double volume = 4.0 / 3.0 * std::numbers::pi * std::pow(p_.radius[i], 3);
      const double wave = std::sqrt(p_.young[i] * volume / p_.mass[i]);
      if (p_.v[i].norm() < wave) {
        ejected_energy_ += 0.5 * p_.mass[i] * p_.v[i].squaredNorm() +
                           (opt_.rotation ? 0.5 * p_.inertia[i] * p_.w[i].squaredNorm() : 0.0);
        ejected_ += p_.v[i].squaredNorm() > 0.0 ? 1 : 0;
        p_.v[i].setZero();
        p_.w[i].setZero();
        continue;
      }
      std::ostringstream m;
      m << at(i, p_.x[i]) << " left the domain [(" << opt_.domain_lo.x() << ", " << opt_.domain_lo.y() << ", "
        << opt_.domain_lo.z() << "), (" << opt_.domain_hi.x() << ", " << opt_.domain_hi.y() << ", " << opt_.domain_hi.z()
        << ")] at t = " << time_ << " s (step " << steps_ << ", speed " << p_.v[i].norm()
        << " m/s): the scene is unstable (time step, loading rate or a degenerate packing)";
      throw NumericalFailure(m.str());
    }
  }
}

namespace {
template <class... V>
std::size_t heap_bytes(const V&... v) {
  return ((v.capacity() * sizeof(typename V::value_type)) + ... + 0);
}
}  // namespace

std::size_t Simulation::memory_bytes() const {
  std::size_t b = heap_bytes(p_.x, p_.v, p_.q, p_.w, p_.f, p_.t, p_.radius, p_.mass, p_.inv_mass, p_.inertia,
                             p_.inv_inertia, p_.young, p_.bond_strength, p_.friction, p_.alpha);
  b += heap_bytes(bonds_.constants, bonds_.packs, bonds_.broken, bonds_.end_start, bonds_.end_bond, bonds_.end_partner);
  for (const PairShares& s : bond_shares_) b += s.memory_bytes();
  for (const PairShares& s : contact_shares_) b += s.memory_bytes();
  b += heap_bytes(breaks_, fresh_, contacts_, contacts_next_, contact_force_, contact_torque_i_, contact_torque_j_,
                  contact_on_, x_at_build_, movers_, contacts_added_, damping_work_, x0_, external_);
  b += live_.memory_bytes() + bonds_.fj.memory_bytes() + fj_work_.memory_bytes();
  for (const auto& boundary : boundaries_) b += boundary->memory_bytes();
  for (const auto& c : break_candidates_) b += heap_bytes(c);
  return b;
}

double Simulation::stored_and_kinetic() const {
  const EnergyReport e = energy();
  return e.kinetic + e.bonds + e.contacts + e.gravity;
}

EnergyReport Simulation::energy() const {
  finish_kick();
  EnergyReport e;
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i) {
    e.kinetic += 0.5 * p_.mass[i] * p_.v[i].squaredNorm();
    if (opt_.rotation) e.kinetic += 0.5 * p_.inertia[i] * p_.w[i].squaredNorm();
    e.damping += damping_work_[i];
    e.gravity -= p_.mass[i] * opt_.gravity.dot(p_.x[i] - x0_[i]);
  }
  for (const auto& [i, force] : external_) e.gravity -= force.dot(p_.x[i] - x0_[i]);
  const bool flat = bonds_.model == BondModel::flat_joint;
  for (std::size_t k = 0; k < bonds_.size(); ++k) {
    if (bonds_.broken[k] != 0U) continue;
    const BondConstants& c = bonds_.constants[k];
    if (flat) {
      const FlatJoints& fj = bonds_.fj;
      const std::size_t N = fj.elements();
      const std::uint8_t* const st = fj.state.data() + k * N;
      const double* const sl = fj.slip.data() + 2 * k * N;
      e.bonds += opt_.rotation ? flat_joint_energy<true>(c, fj.constants[k], fj.layout, p_.x[c.i], p_.x[c.j], p_.q[c.i],
                                                         p_.q[c.j], st, sl)
                               : flat_joint_energy<false>(c, fj.constants[k], fj.layout, p_.x[c.i], p_.x[c.j],
                                                          p_.q[c.i], p_.q[c.j], st, sl);
      continue;
    }
    e.bonds += opt_.rotation ? bond_energy<true>(c, p_.x[c.i], p_.x[c.j], p_.q[c.i], p_.q[c.j])
                             : bond_energy<false>(c, p_.x[c.i], p_.x[c.j], p_.q[c.i], p_.q[c.j]);
  }
  e.friction = retired_friction_;
  if (flat) e.friction += joint_friction_;
  for (const auto* list : {&contacts_, &fresh_}) {
    for (const Contact& c : *list) {
      e.contacts += contact_energy(c, p_.x[c.i], p_.x[c.j], p_.radius[c.i], p_.radius[c.j]);
      e.friction += c.dissipated;
    }
  }
  // The boundaries' contact energy is summed first, then added (the order of every report so far).
  double boundary_energy = 0.0;
  for (const auto& b : boundaries_) {
    boundary_energy += b->energy();
    b->report_work(e);
    e.boundary_work_magnitude += std::abs(b->work());
  }
  e.contacts += boundary_energy;
  e.broken = broken_energy_;
  e.ejected = ejected_energy_;
  const double now = e.kinetic + e.bonds + e.contacts + e.gravity;
  e.residual = now + e.damping + e.friction + e.broken + e.ejected - initial_energy_;
  for (const auto& b : boundaries_) e.residual -= b->work();
  const double scale = std::max({e.boundary_work_magnitude, std::abs(initial_energy_), std::abs(now),
                                 std::numeric_limits<double>::min()});
  e.relative_residual = std::abs(e.residual) / scale;
  return e;
}

}  // namespace rdea::dem
