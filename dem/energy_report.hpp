#pragma once
/// The terms of a DEM scene's energy balance (Simulation::energy, docs/theory.md "Energy balance").


namespace rdea::dem {

/// Terms of the energy balance; work of the platens = change of (kinetic + stored) + dissipated.
struct EnergyReport {
  double kinetic = 0.0;       ///< ½mv² + ½Iω² [J]
  double bonds = 0.0;         ///< elastic energy of intact bonds [J]
  double contacts = 0.0;      ///< elastic energy of contacts and platen contacts [J]
  double gravity = 0.0;       ///< potential of gravity and external loads −Σ (m g + F)·(x − x₀) [J]
  double damping = 0.0;       ///< dissipated by damping so far [J]
  double friction = 0.0;      ///< dissipated by contact slip (and shear released at separation) [J]
  double broken = 0.0;        ///< elastic energy released by bond breakage [J]
  double ejected = 0.0;       ///< kinetic energy of fragments stopped outside the domain [J]
  double platen_work = 0.0;   ///< work done by the platens on the particles [J]
  double wall_work = 0.0;     ///< work done by the side walls on the particles [J]
  /// Σ |work| of every boundary (platens, walls, a test's own) [J]: the energy check's scale.
  double boundary_work_magnitude = 0.0;
  double residual = 0.0;      ///< (stored + kinetic + dissipated) − initial − the boundaries' work [J]
  double relative_residual = 0.0;  ///< |residual| / max(boundary work, initial energy, stored + kinetic)
};

}  // namespace rdea::dem
