// Strict scene reading (DESIGN.md "Scenes"): each bad input names source, key, value, range.
#include "voidwave/common/scene.hpp"

#include <gtest/gtest.h>

#include "voidwave/common/error.hpp"

namespace voidwave {
namespace {

std::string error_of(std::string_view text, const std::vector<std::string>& overrides = {}) {
  try {
    Scene::from_string(text, "case.toml", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, SeedResolvesWithDefaults) {
  const Scene s = Scene::builtin_seed();
  EXPECT_DOUBLE_EQ(s.number("fluid.superficial_velocity"), 0.030);
  EXPECT_DOUBLE_EQ(s.number("base.amplitude"), 1.5e-3);
  EXPECT_DOUBLE_EQ(s.number("closures.packing_fraction"), 0.64);  // default filled in
  EXPECT_EQ(s.string("closures.particle_pressure.model"), "contact");
  EXPECT_FALSE(s.has("closures.richardson_zaki_exponent"));  // derived, drag is difelice
  EXPECT_EQ(s.hash().size(), 16u);
  EXPECT_EQ(s.hash(), Scene::builtin_seed().hash());
  EXPECT_NE(s.hash(), Scene::builtin_seed({"fluid.superficial_velocity=0.018"}).hash());
}

TEST(Scene, OptionalSectionsStayAbsent) {
  const Scene s = Scene::from_string("[particles]\ndiameter = 2e-3\n", "dry.toml");
  EXPECT_FALSE(s.has_section("fluid"));
  EXPECT_FALSE(s.has_section("base"));
  EXPECT_FALSE(s.has("base.frequency"));
  EXPECT_DOUBLE_EQ(s.number("particles.diameter"), 2e-3);
  EXPECT_DOUBLE_EQ(s.number("particles.density"), 2500.0);
}

TEST(Scene, IntegerAcceptedForNumber) {
  const Scene s = Scene::from_string("[particles]\ndensity = 2600\n", "a.toml");
  EXPECT_DOUBLE_EQ(s.number("particles.density"), 2600.0);
}

TEST(Scene, UnknownKeyNamesLineAndSuggestion) {
  const std::string e = error_of("[fluid]\ndensity = 1000.0\nviscosty = 1e-3\n");
  EXPECT_NE(e.find("case.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'fluid.viscosty'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'fluid.viscosity'"), std::string::npos) << e;
}

TEST(Scene, UnknownSection) {
  const std::string e = error_of("[fluids]\ndensity = 1000.0\n");
  EXPECT_NE(e.find("unknown section [fluids]"), std::string::npos) << e;
}

TEST(Scene, WrongType) {
  const std::string e = error_of("[fluid]\nviscosity = \"water\"\n");
  EXPECT_NE(e.find("case.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("must be a number"), std::string::npos) << e;
}

TEST(Scene, OutOfRangeNamesValueAndRange) {
  const std::string e = error_of("[fluid]\nviscosity = -1e-3\n");
  EXPECT_NE(e.find("fluid.viscosity = -0.001 is out of range: allowed (0, 10] Pa s"),
            std::string::npos)
      << e;
}

TEST(Scene, NanIsOutOfRange) {
  EXPECT_NE(error_of("[fluid]\nsuperficial_velocity = nan\n").find("out of range"),
            std::string::npos);
}

TEST(Scene, MalformedTomlLocated) {
  const std::string e = error_of("[fluid]\ndensity = = 3\n");
  EXPECT_NE(e.find("case.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed TOML"), std::string::npos) << e;
}

TEST(Scene, StringChoice) {
  const std::string e = error_of("[closures]\ndrag = \"ergun\"\n");
  EXPECT_NE(e.find("choose one of \"difelice\", \"richardson-zaki\""), std::string::npos) << e;
}

TEST(Scene, KeyForAnotherModelIsAConflict) {
  const std::string e = error_of(
      "[closures.particle_pressure]\nmodel = \"kinetic\"\nslope = 3.0\nscale = 1.0\nexponent = "
      "2.0\n");
  EXPECT_NE(e.find("closures.particle_pressure.slope applies only when "
                   "closures.particle_pressure.model = \"linear\" (here \"kinetic\")"),
            std::string::npos)
      << e;
}

TEST(Scene, MissingRequiredKey) {
  const std::string e =
      error_of("[closures.particle_pressure]\nmodel = \"kinetic\"\nexponent = 2.0\n");
  EXPECT_NE(e.find("missing key 'closures.particle_pressure.scale'"), std::string::npos) << e;
}

TEST(Scene, OverridesAreTomlValuesOrBareStrings) {
  const Scene s = Scene::builtin_seed(
      {"fluid.superficial_velocity=0.018", "closures.fluid_inertia=false",
       "closures.drag=richardson-zaki", "closures.particle_viscosity.model=\"divergent\""});
  EXPECT_DOUBLE_EQ(s.number("fluid.superficial_velocity"), 0.018);
  EXPECT_FALSE(s.boolean("closures.fluid_inertia"));
  EXPECT_EQ(s.string("closures.drag"), "richardson-zaki");
  EXPECT_DOUBLE_EQ(s.number("closures.particle_viscosity.exponent"), 2.0);  // default of the model
}

TEST(Scene, OverrideOfAModelDropsTheOldModelsKeys) {
  // The seed scene gives contact_scale for the contact model; --set model=linear replaces it.
  const Scene s = Scene::builtin_seed({"closures.particle_pressure.model=linear"});
  EXPECT_FALSE(s.has("closures.particle_pressure.contact_scale"));
  EXPECT_DOUBLE_EQ(s.number("closures.particle_pressure.slope"), 3.0);
  // ... but a key of the old model given by --set itself is still a conflict.
  EXPECT_NE(error_of("", {"closures.particle_pressure.model=linear",
                          "closures.particle_pressure.contact_scale=1"})
                .find("applies only when"),
            std::string::npos);
  // In a file, a key of another model stays an error (see KeyForAnotherModelIsAConflict).
}

TEST(Scene, OverrideErrorsNameTheArgument) {
  std::string e = error_of("", {"fluid.viscosity=-2"});
  EXPECT_NE(e.find("--set fluid.viscosity=-2: fluid.viscosity = -2 is out of range"),
            std::string::npos)
      << e;
  e = error_of("", {"fluid.speed=1"});
  EXPECT_NE(e.find("--set fluid.speed=1: unknown key 'fluid.speed'"), std::string::npos) << e;
  e = error_of("", {"novalue"});
  EXPECT_NE(e.find("expected key=value"), std::string::npos) << e;
}

TEST(Scene, KeyGivenAsTable) {
  const std::string e = error_of("[fluid.viscosity]\nx = 1\n");
  EXPECT_NE(e.find("'fluid.viscosity' is a key, not a table"), std::string::npos) << e;
}

TEST(Scene, CheckNumberForSweeps) {
  EXPECT_NO_THROW(check_number("base.frequency", 2.0, "--y"));
  EXPECT_THROW(check_number("base.frequency", 0.0, "--y"), InputError);
  EXPECT_THROW(check_number("closures.drag", 1.0, "--y"), InputError);
}

}  // namespace
}  // namespace voidwave
