#pragma once
// Coarse-graining of DEM particles into the 1D fields the continuum model and the analysis
// use (PHYSICS.md §4, §8; issue 6): horizontal slabs of the channel, the solid fraction
// from exact sphere–slab intersection volumes over the slab volume width x depth x dz
// (depth W of the 2D bed, PHYSICS.md §4), and the volume-weighted mean vertical particle
// velocity. SI units; heights above the mean piston position (z = 0).
#include <vector>

#include "voidwave/dem/system.hpp"

namespace voidwave::dem {

// Volume of the part of a sphere (radius r, centre height zc) between z1 < z2 [m^3]:
// pi [r^2 s - s^3/3] between the clipped offsets s = z - zc.
double sphere_slab_volume(double r, double zc, double z1, double z2);

struct BandAverage {
  double solid_fraction;     // [-]
  double particle_velocity;  // volume-weighted mean v_z [m/s]; NaN where the band is empty
};
BandAverage band_average(const ParticleSet& p, double diameter, double width, double depth,
                         double z1, double z2);

// The packing of a settled bed in the same φ definition (PHYSICS.md §4 "One definition of
// φ"): the solid fraction of the band between 0.2 and 0.8 of the bed's height (the top of
// its highest bead above z = 0), away from the base's and the surface's layers. The
// closures' φ_max of a DEM fit is this number of the DEM's own settled bed.
double settled_solid_fraction(const ParticleSet& p, double diameter, double width, double depth);

// Slabs [j dz, (j+1) dz) for j = 0 .. floor(top/dz) - 1.
std::vector<BandAverage> slab_profile(const ParticleSet& p, double diameter, double width,
                                      double depth, double dz, double top);

// Kinetic part of the particle stress in the same slabs (PHYSICS.md §8):
// σ^k_zz = −Σ_i w_ij m (v_z,i − v̄_j)² / V_j, w_ij the share of sphere i's volume in slab j,
// v̄_j the slab's volume-weighted mean of profile (slab_profile); V_j = width depth dz [Pa].
// Negative: −σ_zz is the (positive) particle pressure.
std::vector<double> slab_kinetic_stress_zz(const ParticleSet& p, double diameter, double density,
                                           double width, double depth, double dz,
                                           const std::vector<BandAverage>& profile);

// Contact part of σ_zz in the same slabs from per-atom virials (PHYSICS.md §8), e.g. LAMMPS
// `compute stress/atom ... virial` read by dem/lammps_dump.hpp: σ^c_zz,j = Σ_i w_ij s_i / V_j,
// s_i the atom's share of −Σ_c f_z l_z (half of each of its contacts) [Pa m^3], negative in
// compression, w_ij the share of sphere i's volume in slab j, V_j = width depth dz [Pa].
// Deposited with the weights of the kinetic part, not along the branch vectors as
// DemSystem::contact_stress_zz: the two agree where the stress varies linearly over a bead.
std::vector<double> slab_atom_stress_zz(const ParticleSet& p, double diameter, double width,
                                        double depth, double dz, std::size_t slabs,
                                        const std::vector<double>& atom_stress_volume);

}  // namespace voidwave::dem
