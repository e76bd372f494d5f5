#pragma once
/// A DEM scene and its time integration: bonded particles, optional frictional contacts,
/// optional rigid platens, damping and gravity. Only what the options enable is computed.
/// docs/theory.md ("DEM engine") has the equations, the step order and the units.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <typeinfo>
#include <utility>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/bond_loops.hpp"
#include "dem/bonds.hpp"
#include "dem/boundary.hpp"
#include "dem/contact_kernels.hpp"
#include "dem/live_bonds.hpp"
#include "dem/body_forces.hpp"
#include "dem/energy_report.hpp"
#include "dem/flat_joint_loops.hpp"
#include "dem/particles.hpp"
#include "dem/scene_options.hpp"
#include "dem/thread_tuner.hpp"
#include "dem/types.hpp"

namespace rdea::dem {

/// "none", "viscous" or "local"; std::invalid_argument otherwise.
DampingType parse_damping(const std::string& name);

/// Wall time spent in each phase of the step so far (SceneOptions::profile) [s].
struct PhaseTimes {
  double bonds = 0.0;       ///< bond forces, breakage and their gather
  double neighbours = 0.0;  ///< rebuild checks and Verlet list rebuilds
  double contacts = 0.0;    ///< contact forces and their gather
  double other = 0.0;       ///< platens, gravity, damping
  double integrate = 0.0;   ///< the two kicks and the drift
};

/// Thrown when a scene goes numerically wrong (non-finite state, a particle out of its domain);
/// the message says where.
class NumericalFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A bond reached its strength during reference integration (reference_integrator.hpp), where
/// forces must be smooth functions of the state.
class NotSmooth : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};



class Simulation {
 public:
  Simulation(Particles particles, BondSet bonds, const SceneOptions& options);

  /// A rigorous lower bound of the leapfrog stability limit 2/ω_max of the linearised scene
  /// (bonds, and platen contact for every particle), from Gershgorin's theorem on the
  /// mass-scaled stiffness [s].
  [[nodiscard]] double critical_time_step() const { return critical_dt_; }
  /// Sets the step; refuses one above the stability limit (the message names the limit).
  void set_time_step(double dt);
  [[nodiscard]] double time_step() const { return dt_; }

  /// One velocity-Verlet step (on the threads the tuner picks, with SceneOptions::adapt_threads).
  void step();
  /// The thread tuner of an adaptive scene, else null.
  [[nodiscard]] const ThreadTuner* thread_tuner() const { return tuner_ ? &*tuner_ : nullptr; }
  void run(std::size_t steps) {
    for (std::size_t k = 0; k < steps; ++k) step();
  }
  /// Recomputes all forces at the current state (the step does this itself).
  void compute_forces();

  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] std::uint64_t steps() const { return steps_; }
  /// The particles at the end of the last step (completes its second half kick if pending).
  [[nodiscard]] const Particles& particles() const {
    finish_kick();
    return p_;
  }
  /// Direct access for setting up a scene (velocities, displacements); call compute_forces after.
  Particles& particles() {
    finish_kick();
    return p_;
  }
  [[nodiscard]] const BondSet& bonds() const { return bonds_; }
  /// The flat-joint pass's slots: the joints not yet compacted out (flat_joint_packs.hpp).
  [[nodiscard]] std::size_t flat_joint_slots() const { return fj_work_.packs.size(); }
  /// The Verlet list of contact candidates (excluding pairs whose bond broke since the last build).
  [[nodiscard]] const std::vector<Contact>& contacts() const { return contacts_; }
  [[nodiscard]] std::size_t active_contacts() const;
  [[nodiscard]] const std::vector<BreakEvent>& breaks() const { return breaks_; }
  [[nodiscard]] const SceneOptions& options() const { return opt_; }
  /// Times a moving fragment particle was stopped outside the domain so far (SceneOptions::domain_lo).
  [[nodiscard]] std::size_t ejected_particles() const { return ejected_; }
  /// The scene's boundary of type B (Platens, SideWalls, a test's own): a protocol sets its
  /// motion, a recorder reads its state. Throws std::logic_error when the scene has none.
  template <class B>
  [[nodiscard]] B& boundary() {
    return const_cast<B&>(std::as_const(*this).boundary<B>());
  }
  template <class B>
  [[nodiscard]] const B& boundary() const {
    if (const B* b = find_boundary<B>()) return *b;
    throw std::logic_error(std::string("this DEM scene has no boundary of type ") + typeid(B).name());
  }
  /// The scene's first boundary of type B, or null.
  template <class B>
  [[nodiscard]] const B* find_boundary() const {
    for (const auto& b : boundaries_) {
      if (const auto* typed = dynamic_cast<const B*>(b.get())) return typed;
    }
    return nullptr;
  }
  [[nodiscard]] EnergyReport energy() const;
  [[nodiscard]] std::uint64_t neighbour_rebuilds() const { return rebuilds_; }
  /// Verlet-list updates for a few fast particles instead of a rebuild (partial_movers).
  [[nodiscard]] std::uint64_t neighbour_partial_updates() const { return partial_updates_; }
  /// Heap memory this scene holds (particles, bonds, contacts, breaks, bookkeeping) [bytes].
  [[nodiscard]] std::size_t memory_bytes() const;
  [[nodiscard]] const PhaseTimes& phase_times() const { return times_; }
  /// A constant external force on particle i (a load; its work enters the energy balance).
  void set_external_force(std::uint32_t i, const Vec3& force);

  // What the reference integrator (reference_integrator.hpp) needs beyond the above: it writes
  // the state through particles() and the boundaries, and moves the clock.
  /// The initial state's forces and energy, if no step has been taken yet (the first step does
  /// this itself): no time has passed, so contacts take no shear increment.
  void start();
  /// Puts the scene's clock at t [s] (its state is the reference solution's at t).
  void set_time(double t) { time_ = t; }
  /// compute_forces for a state that must be smooth: a bond reaching its strength throws NotSmooth.
  void compute_smooth_forces();
  /// The boundaries in the order the step walks them.
  [[nodiscard]] std::size_t boundary_count() const { return boundaries_.size(); }
  [[nodiscard]] Boundary& boundary_at(std::size_t k) { return *boundaries_[k]; }
  [[nodiscard]] const Boundary& boundary_at(std::size_t k) const { return *boundaries_[k]; }

 private:

  template <bool Rotation>
  void bond_pass();
  template <bool Rotation>
  void process_breaks();
  /// The flat joints' forces (bonds_.model flat_joint; flat_joint_loops.hpp: the intact joints'
  /// fast path, the element loop of the others), element breaks and the deletion of fully broken
  /// joints whose faces moved apart; on the scene's threads, bitwise the same for any count.
  template <bool Rotation>
  void flat_joint_pass();
  /// Books the pass's element loops serially in bond order (energies, break log, deletions).
  template <bool Rotation>
  void book_flat_joints(int T);
  template <bool Rotation, bool Friction>
  void contact_pass();
  template <bool Rotation, bool Friction>
  void fresh_contacts();
  [[nodiscard]] Contact make_contact(std::uint32_t i, std::uint32_t j) const;
  /// Bonds, contacts, platens and external forces: everything but gravity and damping.
  void interaction_forces();
  /// Gravity and damping of every particle (compute_forces; the step fuses them into its kick).
  void body_forces();
  [[nodiscard]] bool has_body_forces() const;
  [[nodiscard]] BodyForces body_force_terms() const;
  void rebuild_neighbours();
  /// Contacts or boundaries need the Verlet lists (and their updates).
  [[nodiscard]] bool has_neighbour_lists() const { return opt_.contacts.enabled || !boundaries_.empty(); }
  /// The Verlet criterion: particles that moved more than half the skin (less the boundaries' travel)
  /// since their last update, into movers_; true when there are any.
  [[nodiscard]] bool find_movers();
  /// Updates the lists for a few movers only (partial_update), else rebuilds them.
  void update_neighbours();
  [[nodiscard]] std::size_t partial_limit() const {
    return static_cast<std::size_t>(std::max(0, opt_.contacts.partial_movers));
  }
  void partial_update();
  /// The per-contact buffers for the current contacts_ (and a new version of the list).
  void index_contacts();
  void check_finite();
  void advance();  // the step itself
  /// Gravity, damping and the second half kick of the last step, if still pending (the next
  /// step fuses them into its first kick; readers of velocities call this first).
  void finish_kick() const;
  void use_threads(int t);
  /// Normal stiffness of a contact between i and j: E π R²/(r_i + r_j) by the contact rules [N/m].
  [[nodiscard]] double contact_stiffness(std::uint32_t i, std::uint32_t j) const;
  /// Elastic energy a contact between i and j would hold at their current overlap [J].
  [[nodiscard]] double overlap_energy(std::uint32_t i, std::uint32_t j) const;
  [[nodiscard]] double stored_and_kinetic() const;
  double compute_critical_dt() const;

  // Mutable: const readers complete a pending half kick (finish_kick), the state at the step's end.
  mutable Particles p_;
  mutable bool kick_pending_ = false;
  BondSet bonds_;
  LiveBonds live_;  // the force loops' packs: bonds_'s, broken bonds compacted out (its packs move here)
  SceneOptions opt_;
  int threads_ = 1;  // threads of the next step (≤ break_candidates_.size(), the scene's capacity)
  std::optional<ThreadTuner> tuner_;
  BondIsa isa_ = BondIsa::base;  // which build of the bond loops runs (bond_loops.hpp)
  PassIsa pass_isa_ = PassIsa::scalar;  // the particle pass's build (integration.hpp)
  double dt_ = 0.0;
  double critical_dt_ = 0.0;
  double time_ = 0.0;
  std::uint64_t steps_ = 0;

  // Breakage
  std::vector<std::vector<std::uint32_t>> break_candidates_;  // per thread, ascending slots of live_
  std::vector<PairShares> bond_shares_;  // by thread count: how the threads share the bond loop
  std::vector<BreakEvent> breaks_;
  double broken_energy_ = 0.0;
  double joint_friction_ = 0.0;  // slip work of broken flat-joint elements [J]
  FlatJointWork fj_work_;         // the flat-joint pass's packs, flags and per-thread logs (empty otherwise)
  double ejected_energy_ = 0.0;  // kinetic energy of the particles stopped outside the domain [J]
  std::size_t ejected_ = 0;
  // Pairs whose bond broke since the last neighbour build: contacts at once, handled serially
  // until the next rebuild merges them into the sorted list (no rebuild per breakage).
  std::vector<Contact> fresh_;

  // Contacts: Verlet list of unbonded pairs within r₁ + r₂ + skin, sorted by key.
  std::vector<Contact> contacts_, contacts_next_;
  std::vector<Vec3> contact_force_, contact_torque_i_, contact_torque_j_;
  // The threads' buffers of the contacts computed for another thread (contact_pass), and its shares.
  std::vector<std::uint8_t> contact_on_;  // 1: touching, its terms are in the buffers
  std::uint64_t contacts_version_ = 0;
  std::vector<PairShares> contact_shares_;  // by thread count
  std::vector<Vec3> x_at_build_;
  double skin_ = 0.0;
  double retired_friction_ = 0.0;
  std::uint64_t rebuilds_ = 0, partial_updates_ = 0;
  std::vector<std::uint32_t> movers_;
  std::vector<Contact> contacts_added_;  // partial_update's new pairs (a member: no allocation per update)
  std::size_t mover_scans_ = 0;  // movers updated partially since the last rebuild
  double max_radius_ = 0.0;

  // Platens, side walls, a test's own: walked in this order by every pass (no per-kind branch).
  std::vector<std::unique_ptr<Boundary>> boundaries_;

  // Energy bookkeeping
  mutable std::vector<double> damping_work_;  // per particle [J]
  std::vector<Vec3> x0_;              // positions at construction (gravity potential)
  std::vector<std::pair<std::uint32_t, Vec3>> external_;  // constant loads
  double initial_energy_ = 0.0;
  bool started_ = false;       // initial energy taken and forces of the initial state computed
  bool initial_pass_ = false;  // computing the initial state's forces: no shear increments
  bool smooth_only_ = false;   // reference integration: a bond reaching its strength is an error
  PhaseTimes times_;
};

}  // namespace rdea::dem
