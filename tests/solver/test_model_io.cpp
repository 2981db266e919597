// Model file round trip and the reader's checks.
#include <gtest/gtest.h>

#include <fstream>

#include "fixtures.hpp"
#include "h5file.hpp"

using namespace hfdem;

TEST(ModelIo, RoundTripKeepsEveryArrayAndParameter) {
  const Model m = test::model_from_scene("title = \"rt\"\n" + test::box_scene(
      0.3, "[[fracture]]\nfrom = [0.5, 0.5]\nto = [1.5, 1.5]\nflow = \"impervious\"\n"
           "[[boundary]]\nside = \"left\"\npore_pressure = 5.0\n[[boundary]]\nside = \"top\"\nnormal_inflow = 2e-6\n"));
  const std::string path = test::temp_dir() + "/m.h5";
  write_model(path, m);
  const Model r = read_model_file(path);
  EXPECT_EQ(r.title, "rt");
  EXPECT_EQ(r.scene_toml, m.scene_toml);
  EXPECT_EQ(r.vx, m.vx);
  EXPECT_EQ(r.vy, m.vy);
  EXPECT_EQ(r.tri_vertex, m.tri_vertex);
  EXPECT_EQ(r.tri_pore, m.tri_pore);
  EXPECT_EQ(r.joint_tri, m.joint_tri);
  EXPECT_EQ(r.joint_edge, m.joint_edge);
  EXPECT_EQ(r.joint_kind, m.joint_kind);
  EXPECT_EQ(r.joint_fracture, m.joint_fracture);
  EXPECT_EQ(r.bedge_tri, m.bedge_tri);
  EXPECT_EQ(r.bedge_side, m.bedge_side);
  EXPECT_EQ(r.pore_corner_begin, m.pore_corner_begin);
  EXPECT_EQ(r.pore_corner, m.pore_corner);
  EXPECT_EQ(r.fseg_node, m.fseg_node);
  EXPECT_EQ(r.fseg_face_pore, m.fseg_face_pore);
  EXPECT_EQ(r.fnode_seg, m.fnode_seg);
  EXPECT_EQ(r.frac_aperture, m.frac_aperture);
  EXPECT_EQ(r.params.pore_bc, m.params.pore_bc);
  EXPECT_EQ(r.params.pore_bc_value, m.params.pore_bc_value);
  EXPECT_EQ(r.params.permeability, m.params.permeability);
  EXPECT_EQ(r.params.physics.pore_flow, true);
  EXPECT_EQ(r.params.physics.mechanics, false);
  EXPECT_EQ(r.params.t_end, m.params.t_end);
}

TEST(ModelIo, WriteLeavesNoTemporaryFile) {
  const Model m = test::model_from_scene(test::box_scene(0.5, ""));
  const std::string dir = test::temp_dir();
  write_model(dir + "/m.h5", m);
  EXPECT_TRUE(std::ifstream(dir + "/m.h5").good());
  EXPECT_FALSE(std::ifstream(dir + "/m.h5.tmp").good());
}

TEST(ModelIo, OutOfRangeIndexIsReportedByName) {
  Model m = test::model_from_scene(test::box_scene(0.5, ""));
  m.tri_pore[7] = m.n_pore() + 3;
  try {
    validate_model(m, "bad.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("triangles/pore_node[7]"), std::string::npos) << e.what();
  }
}

TEST(ModelIo, WrongSchemaVersionAndMissingDatasetAreNamed) {
  const Model m = test::model_from_scene(test::box_scene(0.5, ""));
  const std::string dir = test::temp_dir();
  write_model(dir + "/m.h5", m);
  {
    h5::Handle f(H5Fopen((dir + "/m.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    h5::set_attr(f.id(), "schema_version", 99LL);
  }
  try {
    read_model_file(dir + "/m.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("schema_version 99"), std::string::npos) << e.what();
  }
  write_model(dir + "/n.h5", m);
  {
    h5::Handle f(H5Fopen((dir + "/n.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    H5Ldelete(f.id(), "pore_nodes/corner", H5P_DEFAULT);
  }
  try {
    read_model_file(dir + "/n.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("corner"), std::string::npos) << e.what();
  }
}

TEST(ModelIo, TruncatedFileIsReportedByName) {
  const Model m = test::model_from_scene(test::box_scene(0.3, ""));
  const std::string dir = test::temp_dir();
  write_model(dir + "/m.h5", m);
  std::ifstream in(dir + "/m.h5", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  {
    std::ofstream out(dir + "/cut.h5", std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  try {
    read_model_file(dir + "/cut.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/cut.h5"), std::string::npos) << e.what();
  }
}

TEST(ModelIo, RockZonesRoundTripAndAModelOfSchema5ReadsAsOneRock) {
  const Model m = test::model_from_scene(test::box_scene(
      0.3, "[[rock_zone]]\nbox = [1.0, -1.0, 3.0, 3.0]\npermeability = 1e-14\nporosity = 0.1\nyoung_modulus = 3e10\n"));
  ASSERT_EQ(m.n_zones(), 1);
  const std::string dir = test::temp_dir();
  write_model(dir + "/m.h5", m);
  const Model r = read_model_file(dir + "/m.h5");
  EXPECT_EQ(r.tri_zone, m.tri_zone);
  EXPECT_EQ(r.zone_young, (std::vector<double>{3e10}));
  EXPECT_EQ(r.zone_permeability, (std::vector<double>{1e-14}));
  EXPECT_EQ(r.zone_porosity, (std::vector<double>{0.1}));
  EXPECT_EQ(r.zone_poisson, m.zone_poisson);
  EXPECT_EQ(r.zone_density, m.zone_density);
  EXPECT_EQ(r.zone_tensile, m.zone_tensile);
  EXPECT_EQ(r.zone_energy_II, m.zone_energy_II);
  // A model written before rock zones (schema 5: no /rock_zones, no /triangles/zone) is one rock.
  {
    h5::Handle f(H5Fopen((dir + "/m.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    h5::set_attr(f.id(), "schema_version", 5LL);
    H5Ldelete(f.id(), "rock_zones", H5P_DEFAULT);
    H5Ldelete(f.id(), "triangles/zone", H5P_DEFAULT);
  }
  const Model old = read_model_file(dir + "/m.h5");
  EXPECT_EQ(old.n_zones(), 0);
  EXPECT_TRUE(old.tri_zone.empty());
  EXPECT_EQ(old.permeability_of(0), old.params.permeability);
  // A zone index past the table is named.
  Model bad = m;
  bad.tri_zone[3] = 2;
  try {
    validate_model(bad, "bad.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("triangles/zone[3]"), std::string::npos) << e.what();
  }
}
