// Fracture sets: DFN CSV files (PorePy's layout included) and seeded random DFNs whose sampled
// statistics match the requested ones; errors name the file and line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "dfn.hpp"
#include "error.hpp"
#include "model.hpp"
#include "scene.hpp"

namespace fs = std::filesystem;
using hfdem::Error;
using hfdem::mesher::generate_dfn;
using hfdem::mesher::parse_scene;
using hfdem::mesher::Point;
using hfdem::mesher::RandomDfn;
using hfdem::mesher::read_dfn_csv;
using hfdem::mesher::Scene;
using ::testing::HasSubstr;

namespace {

class Dfn : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/hfdem-dfn-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  /// A 1 x 1 m box with fracture flow; `extra` appended; parsed as DIR/scene.toml.
  Scene scene(const std::string& extra) {
    return parse_scene("[domain]\nrectangle = [0.0, 0.0, 1.0, 1.0]\n[mesh]\nsize = 0.1\n"
                       "[physics]\npore_flow = true\nfracture_flow = true\n" + extra,
                       (dir_ / "scene.toml").string());
  }
  std::string error_of(const std::string& extra) {
    try {
      scene(extra);
    } catch (const Error& e) {
      return e.what();
    }
    ADD_FAILURE() << "accepted:\n" << extra;
    return "";
  }
  fs::path dir_;
};

TEST_F(Dfn, PorePyLayoutWithHeaderAndIdsLoadsAsItIs) {
  write("net.csv", "FID,START_X,START_Y,END_X,END_Y\n0,0.05,0.416,0.22,0.0624\n1, 0.05,0.275, 0.25,0.135\n");
  const Scene s = scene("[[fracture]]\nfrom = [0.1, 0.9]\nto = [0.9, 0.9]\n"
                        "[[fracture_set]]\nfile = \"net.csv\"\naperture = 1e-3\n");
  ASSERT_EQ(s.fractures.size(), 3u);  // [[fracture]] first, then the set's rows in order
  EXPECT_DOUBLE_EQ(s.fractures[1].from.x, 0.05);
  EXPECT_DOUBLE_EQ(s.fractures[1].to.y, 0.0624);
  EXPECT_DOUBLE_EQ(s.fractures[2].from.y, 0.275);
  EXPECT_DOUBLE_EQ(s.fractures[2].aperture, 1e-3);
  EXPECT_DOUBLE_EQ(s.fractures[0].aperture, 1e-4);  // the set's defaults stay in the set
  ASSERT_EQ(s.fracture_sets.size(), 1u);
  EXPECT_EQ(s.fracture_sets[0].first, 1u);
  EXPECT_EQ(s.fracture_sets[0].count, 2u);
  EXPECT_THAT(s.text, HasSubstr("2 fractures from"));  // the model keeps the network
}

TEST_F(Dfn, HeaderlessFourOrFiveColumnsCommentsAndWhitespace) {
  write("a.csv", "# four columns\n0.1,0.1,0.9,0.1\n\n0.1 0.5 0.9 0.5\n");
  write("b.csv", "7,0.1,0.2,0.3,0.4\n");
  const Scene s = scene("[[fracture_set]]\nfile = \"a.csv\"\n[[fracture_set]]\nfile = \"b.csv\"\n");
  ASSERT_EQ(s.fractures.size(), 3u);
  EXPECT_DOUBLE_EQ(s.fractures[1].from.y, 0.5);
  EXPECT_DOUBLE_EQ(s.fractures[2].from.x, 0.1);  // 5 columns: the first is the id
  EXPECT_DOUBLE_EQ(s.fractures[2].to.y, 0.4);
}

TEST_F(Dfn, PropertyColumnsOverrideTheSetsDefaultsAndEmptyCellsKeepThem) {
  write("p.csv", "x0,y0,x1,y1,flow,permeability,intersection\n0.1,0.5,0.9,0.5,,1e-8,\n"
                 "0.5,0.1,0.5,0.9,impervious,,open\n");
  const Scene s = scene("[[fracture_set]]\nfile = \"p.csv\"\npermeability = 2e-9\n");
  ASSERT_EQ(s.fractures.size(), 2u);
  EXPECT_EQ(s.fractures[0].flow, hfdem::FractureFlow::Conductive);
  EXPECT_DOUBLE_EQ(s.fractures[0].permeability, 1e-8);
  EXPECT_FALSE(s.fractures[0].open_crossing);
  EXPECT_EQ(s.fractures[1].flow, hfdem::FractureFlow::Impervious);
  EXPECT_DOUBLE_EQ(s.fractures[1].permeability, 2e-9);
  EXPECT_TRUE(s.fractures[1].open_crossing);
}

TEST_F(Dfn, EveryBadRowIsNamedByFileAndLine) {
  write("bad.csv", "x0,y0,x1,y1,aperture\n0.1,0.1,0.9,0.1,1e-4\n# note\n0.1,0.2,0.9,0.2,-1\n");
  EXPECT_THAT(error_of("[[fracture_set]]\nfile = \"bad.csv\"\n"), HasSubstr("bad.csv:4: aperture: must be > 0"));
  write("num.csv", "0.1,0.1,zero,0.1\n");
  EXPECT_THAT(error_of("[[fracture_set]]\nfile = \"num.csv\"\n"),
              HasSubstr("num.csv:1: column x1: expected a finite number (got \"zero\")"));
  write("cols.csv", "0.1,0.1,0.9,0.1\n0.1,0.2,0.9\n");
  EXPECT_THAT(error_of("[[fracture_set]]\nfile = \"cols.csv\"\n"), HasSubstr("cols.csv:2: expected 4 columns, got 3"));
  write("head.csv", "x0,y0,x1,y1,colour\n");
  EXPECT_THAT(error_of("[[fracture_set]]\nfile = \"head.csv\"\n"), HasSubstr("head.csv:1: unknown column 'colour'"));
  write("zero.csv", "0.5,0.5,0.5,0.5\n");
  EXPECT_THAT(error_of("[[fracture_set]]\nfile = \"zero.csv\"\n"), HasSubstr("zero.csv:1: zero-length fracture"));
  write("flow.csv", "x0,y0,x1,y1,flow\n0.1,0.1,0.9,0.1,leaky\n");
  EXPECT_THAT(error_of("[[fracture_set]]\nfile = \"flow.csv\"\n"), HasSubstr("flow.csv:2: flow: must be"));
  EXPECT_THAT(error_of("[[fracture_set]]\nfile = \"none.csv\"\n"), HasSubstr("none.csv: cannot open DFN file"));
  EXPECT_THAT(error_of("[[fracture_set]]\naperture = 1e-3\n"), HasSubstr("fracture_set[0].file: give exactly one"));
  EXPECT_THAT(error_of("[[fracture_set]]\nfile = \"bad.csv\"\napreture = 1\n"),
              HasSubstr("fracture_set[0].apreture: unknown key (did you mean 'aperture'?)"));
  write("empty.csv", "# nothing\n");
  EXPECT_THAT(error_of("[[fracture_set]]\nfile = \"empty.csv\"\n"), HasSubstr("holds no fracture"));
}

TEST_F(Dfn, RandomSetKeysAreChecked) {
  EXPECT_THAT(error_of("[[fracture_set]]\nrandom = { seed = 1, length = 0.1 }\n"),
              HasSubstr("fracture_set[0].random.count: give exactly one of count"));
  EXPECT_THAT(error_of("[[fracture_set]]\nrandom = { count = 3 }\n"),
              HasSubstr("fracture_set[0].random.length: is required"));
  EXPECT_THAT(error_of("[[fracture_set]]\nrandom = { count = 3, length_distribution = \"power-law\", "
                       "length_min = 0.2, length_max = 0.1 }\n"),
              HasSubstr("random.length_max: must be > length_min"));
  EXPECT_THAT(error_of("[[fracture_set]]\nrandom = { count = 2.5, length = 0.1 }\n"), HasSubstr("whole number"));
  EXPECT_THAT(error_of("[[fracture_set]]\nrandom = { p21 = 1e9, length = 0.1 }\n"), HasSubstr("random.p21: makes about"));
  EXPECT_THAT(error_of("[[fracture_set]]\nrandom = { count = 3, length = 0.1, lenght_min = 1 }\n"),
              HasSubstr("random.lenght_min: unknown key"));
}

RandomDfn base(long count) {
  RandomDfn r;
  r.seed = 42;
  r.count = count;
  r.length_value = 0.1;
  r.region = {0, 0, 2, 1};
  return r;
}

std::vector<double> lengths(const std::vector<std::pair<Point, Point>>& s) {
  std::vector<double> l;
  for (const auto& [a, b] : s) l.push_back(std::hypot(b.x - a.x, b.y - a.y));
  return l;
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }

double stdev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

TEST(RandomDfnStats, CountCentresAndFixedLength) {
  const auto s = generate_dfn(base(4000), "t");
  ASSERT_EQ(s.size(), 4000u);
  std::vector<double> cx, cy;
  for (const auto& [a, b] : s) {
    EXPECT_NEAR(std::hypot(b.x - a.x, b.y - a.y), 0.1, 1e-12);
    cx.push_back(0.5 * (a.x + b.x));
    cy.push_back(0.5 * (a.y + b.y));
  }
  // Uniform in [0, 2] x [0, 1]: mean 1 and 0.5, std 2/sqrt(12) and 1/sqrt(12); 5 standard errors.
  EXPECT_NEAR(mean(cx), 1.0, 5 * (2 / std::sqrt(12.0)) / std::sqrt(4000.0));
  EXPECT_NEAR(mean(cy), 0.5, 5 * (1 / std::sqrt(12.0)) / std::sqrt(4000.0));
  EXPECT_NEAR(stdev(cx), 2 / std::sqrt(12.0), 0.03);
}

TEST(RandomDfnStats, PowerLawLengthsHaveTheirMean) {
  RandomDfn r = base(20000);
  r.length = RandomDfn::Length::PowerLaw;
  r.length_min = 0.05, r.length_max = 0.5, r.length_exponent = 2.5;
  const auto l = lengths(generate_dfn(r, "t"));
  const double a = r.length_exponent, lo = r.length_min, hi = r.length_max;
  // n(l) = C l^-a on [lo, hi]: E[l] = (1-a)/(2-a) (hi^(2-a) - lo^(2-a)) / (hi^(1-a) - lo^(1-a)).
  const double m = (1 - a) / (2 - a) * (std::pow(hi, 2 - a) - std::pow(lo, 2 - a)) /
                   (std::pow(hi, 1 - a) - std::pow(lo, 1 - a));
  EXPECT_NEAR(mean(l), m, 5 * stdev(l) / std::sqrt(20000.0));
  EXPECT_GE(*std::min_element(l.begin(), l.end()), lo * (1 - 1e-12));
  EXPECT_LE(*std::max_element(l.begin(), l.end()), hi * (1 + 1e-12));
  // Half the lengths lie below the median lo (1 - u (1 - (lo/hi)^(a-1)))^(-1/(a-1)), u = 1/2.
  const double med = lo * std::pow(1 - 0.5 * (1 - std::pow(lo / hi, a - 1)), -1 / (a - 1));
  const double below = std::count_if(l.begin(), l.end(), [&](double x) { return x < med; }) / 20000.0;
  EXPECT_NEAR(below, 0.5, 5 * 0.5 / std::sqrt(20000.0));
}

TEST(RandomDfnStats, LogNormalLengthsHaveTheirMeanAndStdAndBounds) {
  RandomDfn r = base(20000);
  r.length = RandomDfn::Length::LogNormal;
  r.length_mean = 0.2, r.length_std = 0.05;
  auto l = lengths(generate_dfn(r, "t"));
  EXPECT_NEAR(mean(l), 0.2, 5 * 0.05 / std::sqrt(20000.0));
  EXPECT_NEAR(stdev(l), 0.05, 0.002);
  r.length_min = 0.15, r.length_max = 0.25;
  l = lengths(generate_dfn(r, "t"));
  EXPECT_GE(*std::min_element(l.begin(), l.end()), 0.15);
  EXPECT_LE(*std::max_element(l.begin(), l.end()), 0.25);
  r.length_min = 5, r.length_max = 6;  // far out in the tail: an error, not a hang
  EXPECT_THROW(generate_dfn(r, "t"), Error);
}

TEST(RandomDfnStats, AxialVonMisesOrientationHasItsMeanAndConcentration) {
  for (const double kappa : {0.0, 2.0, 20.0}) {
    RandomDfn r = base(20000);
    r.orientation = 30, r.kappa = kappa;
    double c = 0, s = 0;
    for (const auto& [a, b] : generate_dfn(r, "t")) {
      const double phi = 2 * std::atan2(b.y - a.y, b.x - a.x);  // doubled: a line's direction is axial
      c += std::cos(phi), s += std::sin(phi);
    }
    c /= 20000, s /= 20000;
    // Mean resultant length of the doubled angle: I1(k)/I0(k); its direction twice the mean.
    const double R = kappa > 0 ? std::cyl_bessel_i(1.0, kappa) / std::cyl_bessel_i(0.0, kappa) : 0.0;
    EXPECT_NEAR(std::hypot(c, s), R, 0.02) << "kappa " << kappa;
    if (kappa > 0) EXPECT_NEAR(std::atan2(s, c) / 2 * 180 / M_PI, 30.0, 1.0) << "kappa " << kappa;
  }
}

TEST(RandomDfnStats, P21IsTheTotalLengthPerArea) {
  RandomDfn r = base(-1);
  r.p21 = 12.0;  // 1/m over the 2 m² region: 24 m of fractures
  r.length = RandomDfn::Length::PowerLaw;
  r.length_min = 0.05, r.length_max = 0.5;
  const auto l = lengths(generate_dfn(r, "t"));
  const double total = std::accumulate(l.begin(), l.end(), 0.0);
  EXPECT_GE(total, 24.0);
  EXPECT_LT(total, 24.0 + r.length_max);
}

TEST(RandomDfnStats, TheSameSeedGivesTheSameNetworkAndAnotherSeedAnother) {
  RandomDfn r = base(50);
  r.length = RandomDfn::Length::LogNormal;
  r.length_mean = 0.2, r.length_std = 0.1, r.kappa = 3;
  const auto a = generate_dfn(r, "t"), b = generate_dfn(r, "t");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].first.x, b[i].first.x);
    EXPECT_EQ(a[i].second.y, b[i].second.y);
  }
  r.seed = 43;
  EXPECT_NE(generate_dfn(r, "t")[0].first.x, a[0].first.x);
}

TEST_F(Dfn, RandomSetFromTheSceneIsReproducibleAndItsRealisationLoadsBack) {
  const std::string set =
      "[[fracture_set]]\naperture = 2e-4\n[fracture_set.random]\nseed = 9\ncount = 12\n"
      "length_distribution = \"power-law\"\nlength_min = 0.1\nlength_max = 0.4\norientation = 45\n"
      "orientation_kappa = 4\nregion = [0.2, 0.2, 0.8, 0.8]\n";
  const Scene s = scene(set);
  ASSERT_EQ(s.fractures.size(), 12u);
  EXPECT_DOUBLE_EQ(s.fractures[5].aperture, 2e-4);
  for (const auto& f : s.fractures) {
    const double cx = 0.5 * (f.from.x + f.to.x), cy = 0.5 * (f.from.y + f.to.y);
    EXPECT_TRUE(cx >= 0.2 && cx <= 0.8 && cy >= 0.2 && cy <= 0.8);
  }
  // hfdem-mesh writes the realisation beside the model; loaded as a file set it is the same network.
  write("scene.toml", "[domain]\nrectangle = [0.0, 0.0, 1.0, 1.0]\n[mesh]\nsize = 0.1\n"
                      "[physics]\npore_flow = true\nfracture_flow = true\n" + set);
  const std::string cmd = std::string(HFDEM_BIN_DIR) + "/hfdem-mesh --quiet " + (dir_ / "scene.toml").string() +
                          " -o " + (dir_ / "m.h5").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_TRUE(fs::exists(dir_ / "m.fracture_set-0.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "m.fracture_set-0.csv.tmp"));
  const auto rows = read_dfn_csv((dir_ / "m.fracture_set-0.csv").string());
  ASSERT_EQ(rows.size(), 12u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].from.x, s.fractures[i].from.x);  // round-trip precision
    EXPECT_EQ(rows[i].to.y, s.fractures[i].to.y);
  }
  // The same scene meshes to the same model.
  const std::string cmd2 = std::string(HFDEM_BIN_DIR) + "/hfdem-mesh --quiet " + (dir_ / "scene.toml").string() +
                           " -o " + (dir_ / "m2.h5").string();
  ASSERT_EQ(std::system(cmd2.c_str()), 0);
  const hfdem::Model m1 = hfdem::read_model_file((dir_ / "m.h5").string());
  const hfdem::Model m2 = hfdem::read_model_file((dir_ / "m2.h5").string());
  EXPECT_EQ(m1.vx, m2.vx);
  EXPECT_EQ(m1.tri_vertex, m2.tri_vertex);
  EXPECT_EQ(m1.n_fsegs(), m2.n_fsegs());
  EXPECT_GT(m1.n_fsegs(), 12);
  // A model that cannot be written leaves no realisation behind.
  fs::create_directory(dir_ / "taken.h5");
  const std::string cmd3 = std::string(HFDEM_BIN_DIR) + "/hfdem-mesh --quiet " + (dir_ / "scene.toml").string() +
                           " -o " + (dir_ / "taken.h5").string() + " 2> /dev/null";
  EXPECT_NE(std::system(cmd3.c_str()), 0);
  EXPECT_FALSE(fs::exists(dir_ / "taken.fracture_set-0.csv"));
}

}  // namespace
