#pragma once
// The optional 2D→3D voidage map of PHYSICS.md §4 (b), fluid.voidage = "mapped" (Hoomans,
// Kuipers, Briels & van Swaaij, Chem. Eng. Sci. 51 (1996)). Bead centres that move in a
// plane form a monolayer whose solid fraction in a slab of depth W, φ_slab, is not the
// solid fraction of the 3D bed that Di Felice's drag and the 1D closures describe. With
// α = (3/2) φ_slab W/d the beads' disc area fraction in the plane (W = d: α = 3φ_slab/2),
//   φ_3D = (2/√(π√3)) α^{3/2},
// which takes random-close discs (α ≈ 0.82) to 0.64 and hexagonal discs (π/(2√3)) to 0.74.
// Each bead then stands for the spheres of a 3D bed at φ_3D, whose number density is
// w = φ_3D/φ_slab times the slab's (the weight of its reaction on the fluid).
#include <cmath>
#include <numbers>

namespace voidwave {

// φ_3D of a slab solid fraction φ_slab in a slab of depth W of beads of diameter d [-].
inline double bulk_solid_fraction(double phi_slab, double depth_over_diameter) {
  const double alpha = 1.5 * phi_slab * depth_over_diameter;
  if (!(alpha > 0.0)) return 0.0;
  return 2.0 / std::sqrt(std::numbers::pi * std::sqrt(3.0)) * alpha * std::sqrt(alpha);
}

// w = φ_3D/φ_slab: the 3D number density a bead represents per slab bead [-]; 0 at φ → 0.
inline double bulk_number_weight(double phi_slab, double depth_over_diameter) {
  return phi_slab > 0.0 ? bulk_solid_fraction(phi_slab, depth_over_diameter) / phi_slab : 0.0;
}

}  // namespace voidwave
