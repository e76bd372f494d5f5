#pragma once
/// One pass over the particles per step (integration.hpp): the pointers and constants it reads,
/// shared by its per-particle build and the SIMD builds (integration_simd.hpp).

#include <cstddef>

#include "dem/body_forces.hpp"
#include "dem/types.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#define RDEA_DEM_AVX512_PASS 1  // the AVX-512 build (integration_avx512.cpp)
#endif

namespace rdea::dem {

struct ParticlePass {
  Vec3* x;
  Vec3* v;
  Vec3* w;
  Quat* q;
  Vec3* f;
  Vec3* t;
  const double* inv_mass;
  const double* inv_inertia;
  BodyForces body;  ///< applied first, when `body_on`
  double h;         ///< half step [s]
  double dt;        ///< step [s]
  bool pending;     ///< the last step's second half kick is still to be applied
  bool body_on;     ///< the pending half has gravity or damping
  bool rotation;
};

}  // namespace rdea::dem

namespace rdea::dem::detail {
/// The per-particle build (integration.cpp): the tail of a range and the groups that fall back.
void pass_scalar(const ParticlePass& p, std::size_t begin, std::size_t end);
void rotate_scalar(const ParticlePass& p, std::size_t i);
}  // namespace rdea::dem::detail
