// The scene's [particles], [fluid] and [base] read once into the shared structs
// (common/properties.hpp, common/piston.hpp).
#include "voidwave/common/properties.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "voidwave/common/error.hpp"
#include "voidwave/common/piston.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave {
namespace {

TEST(Properties, SuspensionFromTheSeedScene) {
  const Scene scene = Scene::builtin_seed();
  const Suspension s = suspension_from_scene(scene);
  EXPECT_EQ(s.particle_diameter, scene.number("particles.diameter"));
  EXPECT_EQ(s.particle_density, scene.number("particles.density"));
  EXPECT_EQ(s.fluid_density, scene.number("fluid.density"));
  EXPECT_EQ(s.fluid_viscosity, scene.number("fluid.viscosity"));
}

std::string suspension_error(const std::string& text) {
  try {
    suspension_from_scene(Scene::from_string(text, "bed.toml"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Properties, SuspensionRefusesWhatCannotBeFluidized) {
  EXPECT_NE(suspension_error("[particles]\ndiameter = 1e-3\n")
                .find("bed.toml: this command needs a [fluid] section"),
            std::string::npos);
  const std::string floating =
      suspension_error("[particles]\ndensity = 900\n[fluid]\ndensity = 1000\n");
  EXPECT_NE(floating.find("bed.toml: particles.density = 900 kg/m^3 must exceed fluid.density = "
                          "1000 kg/m^3"),
            std::string::npos)
      << floating;
}

TEST(Piston, FromTheSceneOrFixed) {
  const Scene seed = Scene::builtin_seed();
  const PistonMotion p = piston_from_scene(seed);
  EXPECT_EQ(p.amplitude, seed.number("base.amplitude"));
  EXPECT_EQ(p.frequency, seed.number("base.frequency"));
  EXPECT_TRUE(p.moving());
  const PistonMotion fixed =
      piston_from_scene(Scene::from_string("[particles]\ndiameter = 1e-3\n", "dry.toml"));
  EXPECT_FALSE(fixed.moving());
  EXPECT_EQ(fixed.position(0.3), 0.0);
  EXPECT_EQ(fixed.velocity(0.3), 0.0);
}

// z_b = A sin(2 pi f t): its velocity is the derivative of the position and its
// acceleration -omega^2 z_b. The central difference with h = 1e-6 s errs by A omega^3 h^2 / 6
// (~2e-13 m/s here) plus rounding ~A eps / h (~3e-13 m/s): 1e-10 m/s bounds both.
TEST(Piston, KinematicsAreConsistent) {
  const PistonMotion p{1.5e-3, 2.0};
  EXPECT_DOUBLE_EQ(p.omega(), 4.0 * std::numbers::pi);
  const double h = 1e-6;
  for (double t : {0.0, 0.1, 0.37, 1.25}) {
    EXPECT_NEAR(p.velocity(t), (p.position(t + h) - p.position(t - h)) / (2.0 * h), 1e-10);
    EXPECT_NEAR(p.acceleration(t), -p.omega() * p.omega() * p.position(t), 1e-15);
  }
  EXPECT_DOUBLE_EQ(p.velocity(0.0), p.amplitude * p.omega());
}

}  // namespace
}  // namespace voidwave
