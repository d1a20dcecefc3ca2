#include <gtest/gtest.h>

#include "geometry/errors.h"
#include "planning/object_model.h"
#include "test_meshes.h"

namespace cellplan::planning {
namespace {

TEST(ObjectModel, BoxMassPropertiesAreTheTextbookOnes) {
  const double density = 1000.0;
  ObjectOptions options;
  options.density = density;
  const ObjectModel box = makeObject("box", test::boxMesh({0.05, 0.05, 0.10}), options);
  const double volume = 0.05 * 0.05 * 0.10, mass = density * volume;
  EXPECT_NEAR(box.mass.volume, volume, 1e-12);
  EXPECT_NEAR(box.mass.mass, mass, 1e-9);
  EXPECT_LT(box.mass.center_of_mass.norm(), 1e-12);
  // I_xx = m (b^2 + c^2) / 12 for a box of sides a, b, c.
  EXPECT_NEAR(box.mass.inertia(0, 0), mass * (0.05 * 0.05 + 0.10 * 0.10) / 12, 1e-12);
  EXPECT_NEAR(box.mass.inertia(2, 2), mass * (0.05 * 0.05 + 0.05 * 0.05) / 12, 1e-12);
  EXPECT_NEAR(box.mass.inertia(0, 1), 0.0, 1e-15);
  EXPECT_TRUE(box.warnings.empty());
}

TEST(ObjectModel, CylinderVolumeAndCentreOfMassConvergeToTheSolid) {
  const ObjectModel c = makeObject("cylinder", test::cylinderMesh(0.03, 0.12, 256));
  EXPECT_NEAR(c.mass.volume, std::numbers::pi * 0.03 * 0.03 * 0.12, 1e-7);  // 256-gon: 1e-4 relative
  EXPECT_NEAR(c.mass.center_of_mass.z(), 0.06, 1e-12);
}

TEST(ObjectModel, GivenMassScalesInertia) {
  ObjectOptions options;
  options.mass = 0.3;
  const ObjectModel box = makeObject("box", test::boxMesh({0.05, 0.05, 0.10}), options);
  EXPECT_DOUBLE_EQ(box.mass.mass, 0.3);
  EXPECT_NEAR(box.mass.inertia(0, 0), 0.3 * (0.05 * 0.05 + 0.10 * 0.10) / 12, 1e-12);
}

TEST(ObjectModel, MillimetreMeshReadAsMetresIsRefusedWithTheFix) {
  try {
    makeObject("box_mm", test::boxMesh({50, 50, 100}));
    FAIL() << "accepted a 100 m object";
  } catch (const geometry::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("millimetres, give a scale of 0.001"), std::string::npos) << e.what();
  }
  ObjectOptions mm;
  mm.scale = 0.001;
  EXPECT_NEAR(makeObject("box_mm", test::boxMesh({50, 50, 100}), mm).mass.volume, 0.05 * 0.05 * 0.1, 1e-12);
}

TEST(ObjectModel, EmptyAndFlatMeshesAreRefused) {
  EXPECT_THROW(makeObject("empty", geometry::TriangleMesh{}), geometry::InputError);
  geometry::TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0.1, 0.1, 0}};
  flat.triangles = {{0, 1, 2}, {1, 3, 2}};
  try {
    makeObject("flat", flat);
    FAIL() << "accepted a flat mesh";
  } catch (const geometry::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos) << e.what();
  }
}

TEST(ObjectModel, OpenMeshFallsBackToItsHullWithAWarning) {
  geometry::TriangleMesh open = test::boxMesh({0.05, 0.05, 0.10});
  open.triangles.pop_back();
  open.triangles.pop_back();  // one side missing
  const ObjectModel o = makeObject("open", open);
  EXPECT_TRUE(o.mass_from_hull);
  ASSERT_EQ(o.warnings.size(), 1u);
  EXPECT_NE(o.warnings[0].find("not closed"), std::string::npos);
  EXPECT_NEAR(o.mass.volume, 0.05 * 0.05 * 0.10, 1e-12);  // the hull is the full box
}

TEST(ObjectModel, InwardWoundMeshIsTurnedRound) {
  geometry::TriangleMesh inward = test::boxMesh({0.05, 0.05, 0.10});
  for (auto& t : inward.triangles) std::swap(t[1], t[2]);
  const ObjectModel o = makeObject("inward", inward);
  EXPECT_FALSE(o.mass_from_hull);
  EXPECT_NEAR(o.mass.volume, 0.05 * 0.05 * 0.10, 1e-12);
  EXPECT_EQ(o.warnings.size(), 1u);
}

}  // namespace
}  // namespace cellplan::planning
