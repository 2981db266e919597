// Scene reader (SPEC §3): every bad key gives one message naming the file and the key; defaults apply.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "error.hpp"
#include "scene.hpp"

using hfdem::Error;
using hfdem::mesher::parse_scene;
using hfdem::mesher::read_scene;
using hfdem::mesher::Scene;
using ::testing::HasSubstr;
using ::testing::StartsWith;

namespace {

const char* kFile = "scene_test.toml";

/// A minimal valid scene: 2 x 2 m box with pore flow; `extra` is appended.
std::string box(const std::string& extra = "", const std::string& mesh = "[mesh]\nsize = 0.25\n") {
  return "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n" + mesh + "[physics]\npore_flow = true\n" + extra;
}

/// The message of the hfdem::Error that parsing `text` throws ("" and a test failure if none).
std::string error_of(const std::string& text) {
  try {
    parse_scene(text, kFile);
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-hfdem exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "parse_scene accepted:\n" << text;
  return "";
}

/// Same, and checks the "FILE: key: " prefix.
std::string keyed_error(const std::string& text, const std::string& key) {
  const std::string msg = error_of(text);
  EXPECT_THAT(msg, StartsWith(std::string(kFile) + ": " + key + ": ")) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "message is not one line: " << msg;
  return msg;
}

}  // namespace

TEST(SceneErrors, UnknownKeySuggestsNearestKnownKey) {
  const std::string msg = keyed_error(box("[rock]\npermeabilty = 1e-12\n"), "rock.permeabilty");
  EXPECT_THAT(msg, HasSubstr("unknown key"));
  EXPECT_THAT(msg, HasSubstr("did you mean 'permeability'?"));
}

TEST(SceneErrors, UnknownTopLevelKeyIsNamed) {
  const std::string msg = keyed_error(box("[rocks]\nporosity = 0.2\n"), "rocks");
  EXPECT_THAT(msg, HasSubstr("unknown key"));
}

TEST(SceneErrors, StringWhereNumberExpected) {
  const std::string msg = keyed_error(box("[rock]\nporosity = \"high\"\n"), "rock.porosity");
  EXPECT_THAT(msg, HasSubstr("expected a number"));
}

TEST(SceneErrors, IntegersBeyondDoublePrecisionAreNumbersNotACrash) {
  // 2^53 + 1 has no exact double: it is taken as the nearest (a fuzzer found value<double>() empty here).
  EXPECT_NO_THROW(parse_scene(box("[rock]\npermeability = 9007199254740993\n"), kFile));
  const std::string msg = keyed_error(box("", "[mesh]\nsize = -9007199254740993\n"), "mesh.size");
  EXPECT_THAT(msg, HasSubstr("must be > 0"));
  EXPECT_NO_THROW(parse_scene(box("[[fracture]]\nfrom = [0, 1]\nto = [9007199254740993, 1]\nflow = \"impervious\"\n"), kFile));
}

TEST(SceneErrors, NegativePermeability) {
  const std::string msg = keyed_error(box("[rock]\npermeability = -1e-12\n"), "rock.permeability");
  EXPECT_THAT(msg, HasSubstr(">= 0"));
  EXPECT_THAT(msg, HasSubstr("-1e-12"));
}

TEST(SceneErrors, ZeroMeshSize) {
  const std::string msg = keyed_error(box("", "[mesh]\nsize = 0.0\n"), "mesh.size");
  EXPECT_THAT(msg, HasSubstr("must be > 0 (got 0)"));
}

TEST(SceneErrors, PoissonRatioHalfIsRejected) {
  const std::string msg = keyed_error(box("[rock]\npoisson_ratio = 0.5\n"), "rock.poisson_ratio");
  EXPECT_THAT(msg, HasSubstr("(-1, 0.5)"));
  EXPECT_THAT(msg, HasSubstr("got 0.5"));
}

TEST(SceneErrors, PoissonRatioMinusOneIsRejected) {
  const std::string msg = keyed_error(box("[rock]\npoisson_ratio = -1.0\n"), "rock.poisson_ratio");
  EXPECT_THAT(msg, HasSubstr("got -1"));
}

TEST(SceneErrors, PoissonRatioJustInsideIsAccepted) {
  const Scene s = parse_scene(box("[rock]\npoisson_ratio = 0.49\n"), kFile);
  EXPECT_DOUBLE_EQ(s.params.poisson_ratio, 0.49);
}

TEST(SceneErrors, ZeroPorosity) {
  const std::string msg = keyed_error(box("[rock]\nporosity = 0.0\n"), "rock.porosity");
  EXPECT_THAT(msg, HasSubstr("(0, 1]"));
}

TEST(SceneErrors, InvertedRectangle) {
  const std::string text =
      "[domain]\nrectangle = [2.0, 0.0, 0.0, 2.0]\n[mesh]\nsize = 0.25\n[physics]\npore_flow = true\n";
  const std::string msg = keyed_error(text, "domain.rectangle");
  EXPECT_THAT(msg, HasSubstr("x1 > x0"));
}

TEST(SceneErrors, SelfIntersectingPolygon) {
  const std::string text =
      "[domain]\npolygon = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]\n[mesh]\nsize = 0.25\n"
      "[physics]\npore_flow = true\n";
  const std::string msg = keyed_error(text, "domain.polygon");
  EXPECT_THAT(msg, HasSubstr("intersects itself"));
}

TEST(SceneErrors, UnknownBoundarySide) {
  const std::string msg =
      keyed_error(box("[[boundary]]\nside = \"front\"\npore_pressure = 1.0\n"), "boundary[0].side");
  EXPECT_THAT(msg, HasSubstr("\"front\""));
}

TEST(SceneErrors, ZeroLengthFracture) {
  const std::string msg =
      keyed_error(box("[[fracture]]\nfrom = [1.0, 1.0]\nto = [1.0, 1.0]\n"), "fracture[0].to");
  EXPECT_THAT(msg, HasSubstr("zero-length"));
}

TEST(SceneErrors, SecondFractureIsNamedByIndex) {
  const std::string msg = keyed_error(
      box("[[fracture]]\nfrom = [0.5, 1.0]\nto = [1.5, 1.0]\n"
          "[[fracture]]\nfrom = [1.0, 0.5]\nto = [1.0, 1.5]\naperture = -1.0\n"),
      "fracture[1].aperture");
  EXPECT_THAT(msg, HasSubstr("must be > 0 (got -1)"));
}

TEST(SceneErrors, DuplicatePoreConditionOnOneSide) {
  const std::string msg = keyed_error(box("[[boundary]]\nside = \"left\"\npore_pressure = 1000.0\n"
                                          "[[boundary]]\nside = \"left\"\nnormal_inflow = 1.0\n"),
                                      "boundary[1].side");
  EXPECT_THAT(msg, HasSubstr("\"left\" already has a pore boundary condition"));
}

TEST(SceneErrors, MissingMeshTable) {
  const std::string msg = keyed_error(box("", ""), "mesh.size");
  EXPECT_THAT(msg, HasSubstr("is required"));
}

TEST(SceneErrors, MissingMeshSize) {
  const std::string msg = keyed_error(box("", "[mesh]\nfracture_size = 0.1\n"), "mesh.size");
  EXPECT_THAT(msg, HasSubstr("is required"));
}

TEST(SceneErrors, TomlSyntaxErrorHasFileAndLine) {
  // Line 5 has an unterminated array.
  const std::string text =
      "[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.25\nbad = [1.0, 2.0\n"
      "[physics]\npore_flow = true\n";
  const std::string msg = error_of(text);
  EXPECT_THAT(msg, StartsWith(std::string(kFile) + ":")) << msg;
  // FILE:LINE:COL: where LINE is the line of the error (5) or the next one (where the parser notices).
  const std::string rest = msg.substr(std::string(kFile).size() + 1);
  const int line = std::atoi(rest.c_str());
  EXPECT_TRUE(line == 5 || line == 6) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(SceneErrors, MissingFileIsNamed) {
  const std::string path = "/nonexistent-hfdem-dir/no_such_scene.toml";
  try {
    read_scene(path);
    FAIL() << "read_scene accepted a missing file";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), StartsWith(path + ": ")) << e.what();
    EXPECT_THAT(std::string(e.what()), HasSubstr("cannot open"));
  }
}

TEST(SceneErrors, NoPhysicsSwitchedOn) {
  const std::string msg = error_of("[domain]\nrectangle = [0.0, 0.0, 2.0, 2.0]\n[mesh]\nsize = 0.25\n");
  EXPECT_THAT(msg, StartsWith(std::string(kFile) + ": physics: ")) << msg;
}

TEST(SceneParse, ValidSceneValuesAndDefaults) {
  const std::string text = R"(title = "box"
[domain]
rectangle = [0.0, 0.0, 2.0, 1.0]
[mesh]
size = 0.2
[physics]
pore_flow = true
fracture_flow = true
[rock]
permeability = 3.0e-13
porosity = 0.3
[[fracture]]
from = [0.5, 0.5]
to = [1.5, 0.5]
flow = "impervious"
[[fracture]]
from = [1.0, 0.1]
to = [1.0, 0.9]
aperture = 2.0e-4
[[boundary]]
side = "left"
pore_pressure = 1000.0
[[boundary]]
side = "top"
normal_inflow = 0.5
[time]
end = 4.0
)";
  const Scene s = parse_scene(text, kFile);
  EXPECT_EQ(s.file, kFile);
  EXPECT_EQ(s.title, "box");
  EXPECT_EQ(s.text, text);
  ASSERT_EQ(s.domain.size(), 4u);
  EXPECT_TRUE(s.is_rectangle);
  EXPECT_DOUBLE_EQ(s.domain[2].x, 2.0);
  EXPECT_DOUBLE_EQ(s.domain[2].y, 1.0);
  EXPECT_DOUBLE_EQ(s.extent(), std::hypot(2.0, 1.0));
  EXPECT_DOUBLE_EQ(s.mesh_size, 0.2);
  EXPECT_DOUBLE_EQ(s.fracture_size, 0.2);  // default: mesh.size
  const hfdem::Params& p = s.params;
  EXPECT_TRUE(p.physics.pore_flow);
  EXPECT_TRUE(p.physics.fracture_flow);
  EXPECT_FALSE(p.physics.mechanics);
  EXPECT_FALSE(p.physics.fracturing);
  EXPECT_DOUBLE_EQ(p.permeability, 3.0e-13);
  EXPECT_DOUBLE_EQ(p.porosity, 0.3);
  // Defaults (SPEC §3 example values).
  EXPECT_DOUBLE_EQ(p.viscosity, 1e-3);
  EXPECT_DOUBLE_EQ(p.fluid_density, 1000.0);
  EXPECT_DOUBLE_EQ(p.fluid_bulk_modulus, 2.2e9);
  EXPECT_DOUBLE_EQ(p.biot_coefficient, 1.0);
  EXPECT_DOUBLE_EQ(p.poisson_ratio, 0.2);
  EXPECT_DOUBLE_EQ(p.t_end, 4.0);
  EXPECT_DOUBLE_EQ(p.output_interval, 0.4);  // default: end / 10
  EXPECT_FALSE(p.steady);

  ASSERT_EQ(s.fractures.size(), 2u);
  EXPECT_EQ(s.fractures[0].flow, hfdem::FractureFlow::Impervious);
  EXPECT_DOUBLE_EQ(s.fractures[0].from.x, 0.5);
  EXPECT_DOUBLE_EQ(s.fractures[0].to.x, 1.5);
  EXPECT_DOUBLE_EQ(s.fractures[0].aperture, 1e-4);  // default
  EXPECT_EQ(s.fractures[1].flow, hfdem::FractureFlow::Conductive);  // default
  EXPECT_DOUBLE_EQ(s.fractures[1].aperture, 2e-4);
  EXPECT_LT(s.fractures[1].permeability, 0);  // unset

  ASSERT_EQ(s.boundaries.size(), 2u);
  EXPECT_EQ(p.pore_bc[0], hfdem::PoreBc::Pressure);  // left
  EXPECT_DOUBLE_EQ(p.pore_bc_value[0], 1000.0);
  EXPECT_EQ(p.pore_bc[1], hfdem::PoreBc::None);      // right: no flow
  EXPECT_EQ(p.pore_bc[2], hfdem::PoreBc::None);      // bottom
  EXPECT_EQ(p.pore_bc[3], hfdem::PoreBc::Inflow);    // top
  EXPECT_DOUBLE_EQ(p.pore_bc_value[3], 0.5);
  EXPECT_TRUE(s.paths.empty());
  EXPECT_TRUE(s.injections.empty());
}

TEST(SceneParse, ClockwisePolygonIsReorientedCounterClockwise) {
  const std::string text =
      "[domain]\npolygon = [[0.0, 0.0], [0.0, 1.0], [2.0, 1.0], [2.0, 0.0]]\n[mesh]\nsize = 0.25\n"
      "[physics]\npore_flow = true\n";
  const Scene s = parse_scene(text, kFile);
  ASSERT_EQ(s.domain.size(), 4u);
  EXPECT_FALSE(s.is_rectangle);
  double area2 = 0;
  for (std::size_t i = 0; i < s.domain.size(); ++i) {
    const auto& u = s.domain[i];
    const auto& v = s.domain[(i + 1) % s.domain.size()];
    area2 += u.x * v.y - v.x * u.y;
  }
  EXPECT_DOUBLE_EQ(0.5 * area2, 2.0);  // positive: counter-clockwise, and the same area
  // Same vertex set as given.
  for (const auto& q : {hfdem::mesher::Point{0, 0}, {0, 1}, {2, 1}, {2, 0}}) {
    int hits = 0;
    for (const auto& p : s.domain) hits += (p.x == q.x && p.y == q.y);
    EXPECT_EQ(hits, 1) << q.x << "," << q.y;
  }
}

TEST(SceneParse, CounterClockwisePolygonKeepsItsOrder) {
  const std::string text =
      "[domain]\npolygon = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]\n[mesh]\nsize = 0.25\n"
      "[physics]\npore_flow = true\n";
  const Scene s = parse_scene(text, kFile);
  ASSERT_EQ(s.domain.size(), 4u);
  EXPECT_DOUBLE_EQ(s.domain[1].x, 2.0);
  EXPECT_DOUBLE_EQ(s.domain[1].y, 0.0);
}

namespace {
std::string mech(const std::string& extra = "") {
  return "[domain]\nrectangle = [0.0, 0.0, 2.0, 1.0]\n[mesh]\nsize = 0.25\n[physics]\nmechanics = true\n" + extra;
}
}  // namespace

TEST(SceneMechanics, KeysAndDefaults) {
  const Scene s = parse_scene(
      mech("[mechanics]\ndamping = 5.0\nmass_damping = 20.0\njoint_penalty = 50.0\n"
           "[in_situ_stress]\nx = 8e6\ny = 3e6\nxy = 1e5\n[[fracture]]\nfrom = [0.5, 0.2]\nto = [1.5, 0.8]\n"
           "flow = \"impervious\"\nfriction_angle = 25.0\n[[fracture_path]]\nfrom = [0.0, 0.5]\nto = [2.0, 0.5]\n"
           "tensile_strength = 5e5\n[[boundary]]\nbox = [0.9, 0.9, 1.1, 1.1]\nvelocity = [0.0, -0.01]\n"
           "[[boundary]]\nside = \"bottom\"\nfix_x = true\nfix_y = true\n"),
      kFile);
  EXPECT_EQ(s.params.damping, 5.0);
  EXPECT_EQ(s.params.mass_damping, 20.0);
  EXPECT_EQ(s.params.joint_penalty, 50.0);
  EXPECT_EQ(s.params.in_situ_x, 8e6);
  EXPECT_EQ(s.params.in_situ_xy, 1e5);
  EXPECT_EQ(s.fractures[0].friction_angle, 25.0);
  EXPECT_EQ(s.paths[0].friction_angle, -1.0);  // rock's
  EXPECT_EQ(s.boundaries[0].side, -1);
  EXPECT_TRUE(s.boundaries[0].has_velocity);
  EXPECT_EQ(s.boundaries[0].velocity.y, -0.01);
  const Scene d = parse_scene(mech(), kFile);
  EXPECT_EQ(d.params.damping, -1.0);
  EXPECT_EQ(d.params.joint_penalty, 10.0);
}

TEST(SceneMechanics, MechanicalKeysWithoutMechanicsAreErrors) {
  EXPECT_THAT(error_of(box("[[boundary]]\nside = \"left\"\nfix_x = true\n")),
              HasSubstr("boundary[0].fix_x: mechanical boundary conditions need physics.mechanics = true"));
  EXPECT_THAT(error_of(box("[in_situ_stress]\nx = 1e6\n")), HasSubstr("in_situ_stress: needs physics.mechanics"));
  EXPECT_THAT(error_of(box("[mechanics]\ndamping = 1.0\n")), HasSubstr("mechanics: needs physics.mechanics"));
}

TEST(SceneMechanics, BoundarySelectionErrors) {
  EXPECT_THAT(error_of(mech("[[boundary]]\nside = \"top\"\nbox = [0.0, 0.0, 1.0, 1.0]\nfix_x = true\n")),
              HasSubstr("boundary[0].box: give side or box, not both"));
  EXPECT_THAT(error_of(mech("[[boundary]]\nbox = [1.0, 0.0, 0.0, 1.0]\nfix_x = true\n")),
              HasSubstr("boundary[0].box: needs x1 > x0 and y1 > y0"));
  EXPECT_THAT(error_of(mech("[[boundary]]\nbox = [0.0, 0.0, 1.0, 1.0]\npore_pressure = 1.0\n")),
              HasSubstr("pore boundary conditions take a side, not a box"));
  EXPECT_THAT(error_of(mech("[[boundary]]\nside = \"top\"\nfix_x = true\nvelocity = [0.0, 1.0]\n")),
              HasSubstr("boundary[0].velocity: prescribes both components"));
  EXPECT_THAT(error_of(mech("[[boundary]]\nside = \"top\"\nfix_x = true\nramp = 1.0\n")),
              HasSubstr("boundary[0].ramp: ramps the traction: give traction too"));
  EXPECT_THAT(error_of(mech("[[boundary]]\nside = \"top\"\ntraction = [0.0, -1.0]\nramp = -1.0\n")),
              HasSubstr("boundary[0].ramp"));
  EXPECT_THAT(error_of(mech("[mechanics]\nintact_joints = \"rigid\"\n")),
              HasSubstr("mechanics.intact_joints: expected \"implicit\" or \"explicit\""));
  EXPECT_THAT(error_of(mech("[mechanics]\nintact_joints = \"explicit\"\nintact_penalty = 100.0\n")),
              HasSubstr("mechanics.intact_penalty: is for intact_joints = \"implicit\""));
  EXPECT_THAT(error_of(mech("[[fracture]]\nfrom = [0.5, 0.2]\nto = [1.5, 0.8]\nflow = \"impervious\"\n"
                            "friction_angle = 90.0\n")),
              HasSubstr("fracture[0].friction_angle: must be in [0, 90)"));
}

TEST(SceneMechanics, ImplicitFractureFlowIsForCoupledFractureFlowOnly) {
  EXPECT_THAT(error_of(mech("[time]\nfracture_flow = \"implicit\"\n")),
              HasSubstr("time.fracture_flow: \"implicit\" is for fracture_flow coupled to mechanics"));
  EXPECT_THAT(error_of(box("fracture_flow = true\n[[fracture]]\nfrom = [0.5, 0.5]\nto = [1.5, 0.5]\n"
                           "[time]\nfracture_flow = \"implicit\"\n")),
              HasSubstr("time.fracture_flow: \"implicit\" is for fracture_flow coupled to mechanics"));
  EXPECT_THAT(error_of(mech("[time]\nfracture_flow = \"backward\"\n")),
              HasSubstr("time.fracture_flow: expected \"explicit\" or \"implicit\" (got \"backward\")"));
  const Scene s = parse_scene(
      mech("fracture_flow = true\n[[fracture]]\nfrom = [0.5, 0.5]\nto = [1.5, 0.5]\n[time]\nfracture_flow = \"implicit\"\n"),
      kFile);
  EXPECT_TRUE(s.params.fracture_implicit);
  EXPECT_FALSE(parse_scene(mech(), kFile).params.fracture_implicit);
}

TEST(SceneMechanics, StressDependentPermeabilityNeedsPoreFlowMechanicsAndItsModulus) {
  EXPECT_THAT(error_of(box("[rock]\npermeability_beta = 1.0\npermeability_modulus = 1e7\n")),
              HasSubstr("rock.permeability_beta: stress-dependent permeability (eq 27) needs physics.pore_flow and "
                        "physics.mechanics"));
  EXPECT_THAT(error_of(mech("pore_flow = true\n[rock]\npermeability_beta = 1.0\n")),
              HasSubstr("rock.permeability_modulus: required with permeability_beta (H of eq 27)"));
  const Scene s = parse_scene(mech("pore_flow = true\n[rock]\npermeability_beta = 2.0\npermeability_modulus = 1e8\n"),
                              kFile);
  EXPECT_EQ(s.params.permeability_beta, 2.0);
  EXPECT_EQ(s.params.permeability_modulus, 1e8);
  EXPECT_EQ(parse_scene(mech(), kFile).params.permeability_beta, 0.0);
}

TEST(SceneMechanics, FluidWallIsCheckedAndNeedsFractureFlowAndTheImplicitIntactJoints) {
  EXPECT_THAT(error_of(mech("[mechanics]\nfluid_wall = \"stiff\"\n")), HasSubstr("mechanics.fluid_wall: expected"));
  EXPECT_THAT(error_of(mech("[mechanics]\nfluid_wall = \"implicit\"\n")),
              HasSubstr("mechanics.fluid_wall: \"implicit\" is for fracture_flow"));
  EXPECT_FALSE(parse_scene(mech(), kFile).params.fluid_wall_implicit);
  // "auto", the default: implicit walls wherever they apply, the explicit ones elsewhere
  const std::string fluid = "fracture_flow = true\n[fluid]\nviscosity = 1e-3\n";
  EXPECT_TRUE(parse_scene(mech(fluid), kFile).params.fluid_wall_implicit);
  EXPECT_FALSE(parse_scene(mech(fluid + "[mechanics]\nintact_joints = \"explicit\"\n"), kFile).params.fluid_wall_implicit);
  EXPECT_FALSE(parse_scene(mech(fluid + "[mechanics]\nfluid_wall = \"explicit\"\n"), kFile).params.fluid_wall_implicit);
  EXPECT_TRUE(parse_scene(mech(fluid + "[mechanics]\nfluid_wall = \"auto\"\n"), kFile).params.fluid_wall_implicit);
}

TEST(SceneMechanics, GrowthAnywhereNeedsFluidDrivenGrowthAndRefineBoxesAreChecked) {
  EXPECT_THAT(error_of(mech("[mechanics]\ngrowth = \"anywhere\"\n")),
              HasSubstr("mechanics.growth: \"anywhere\" is fluid-driven growth"));
  EXPECT_THAT(error_of(mech("[mechanics]\ngrowth = \"everywhere\"\n")), HasSubstr("mechanics.growth: expected"));
  EXPECT_THAT(error_of(mech("[mechanics]\ngrowth_aperture = 1e-5\n")),
              HasSubstr("mechanics.growth_aperture: is for growth = \"anywhere\""));
  EXPECT_THAT(error_of(box("", "[mesh]\nsize = 0.25\n[[mesh.refine]]\nbox = [1.0, 0.0, 0.5, 1.0]\nsize = 0.1\n")),
              HasSubstr("mesh.refine[0].box: must be"));
  EXPECT_THAT(error_of(box("", "[mesh]\nsize = 0.25\n[[mesh.refine]]\nbox = [0.0, 0.0, 0.5, 1.0]\n")),
              HasSubstr("mesh.refine[0].size: is required"));
  const Scene s = parse_scene(box("", "[mesh]\nsize = 0.25\n[[mesh.refine]]\nbox = [0.0, 0.0, 0.5, 1.0]\nsize = 0.1\n"),
                              kFile);
  ASSERT_EQ(s.refine.size(), 1u);
  EXPECT_EQ(s.refine[0].size, 0.1);
  EXPECT_EQ(s.refine[0].x1, 0.5);
}
