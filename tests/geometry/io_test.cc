#include "colonsim/geometry/io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "colonsim/common/error.h"
#include "../common/error_of.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/stats.h"

namespace colonsim::geometry {
namespace {
namespace fs = std::filesystem;
using colonsim::test::ErrorOf;

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("colonsim_io_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void Write(const std::string& name, const std::string& text) const { std::ofstream(Path(name)) << text; }
  fs::path dir_;
};

TEST_F(IoTest, SaveThenLoadRoundTrips) {
  const ColonModel m = GenerateColon(NamedColonParams(1), "C1");
  SaveColon(m, dir_.string());
  const ColonModel back = LoadColon(Path("C1.ply"));
  EXPECT_EQ(back.mesh.triangles.size(), m.mesh.triangles.size());
  EXPECT_NEAR(back.centerline.length_mm(), m.centerline.length_mm(), 0.5);
  EXPECT_EQ(back.landmarks.size(), 8u);
  EXPECT_TRUE(IsClosed(back.mesh));
}

std::string RealColon(const std::string& file) { return std::string(COLONSIM_ROOT) + "/../shared/data/" + file; }

TEST_F(IoTest, LoadsTheRealCtColon) {
  const std::string ct = RealColon("ct00090.ply");
  if (!fs::exists(ct)) GTEST_SKIP() << "no " << ct;
  LoadReport report;
  const ColonModel m = LoadColon(ct, "", {}, &report);
  const ColonStats s = ComputeStats(m);
  EXPECT_EQ(s.triangles, 20000);
  EXPECT_TRUE(s.closed);
  EXPECT_EQ(report.intake.welded_vertices + report.intake.holes_filled + report.intake.reoriented, 0);
  // the data's README: 1229 mm, 4 acute bends
  EXPECT_NEAR(s.centerline_mm, 1229, 1);
  EXPECT_EQ(s.acute_bends, 4);
  EXPECT_EQ(m.landmarks.size(), 8u);
}

TEST_F(IoTest, RepairsTheStlSoupIntoOneClosedWall) {
  const std::string ct = RealColon("ct00060.stl");
  if (!fs::exists(ct)) GTEST_SKIP() << "no " << ct;
  LoadReport report;
  const ColonModel m = LoadColon(ct, "", {}, &report);
  const IntakeReport& r = report.intake;
  EXPECT_EQ(r.input_triangles, 191194);
  EXPECT_EQ(r.input_vertices, 3 * 191194);
  EXPECT_GT(r.welded_vertices, 470000);  // a soup: ~6 copies of every vertex
  EXPECT_GE(r.holes_filled, 10);         // the seams between the segments
  EXPECT_LT(r.largest_hole_mm, 30);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(IsClosed(m.mesh));
  // simplified to the density of C0-C3
  EXPECT_LE(r.triangles, IntakeConfig().max_triangles_per_mm * m.centerline.length_mm() * 1.01);
  EXPECT_GT(r.triangles, 15000);
}

TEST_F(IoTest, RefusesACutPlyHeaderAtOnce) {
  // the first 100 bytes of a valid ASCII PLY: the header ends inside `element vertex`
  const ColonModel m = GenerateColon(NamedColonParams(0), "C0");
  SaveColon(m, dir_.string());
  std::string text;
  {
    std::ifstream in(Path("C0.ply"));
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  for (size_t cut : {100, 180, 400}) {
    Write("cut.ply", text.substr(0, cut));
    fs::copy_file(Path("C0_centerline.csv"), Path("cut_centerline.csv"), fs::copy_options::overwrite_existing);
    const std::string what = ErrorOf([&] { LoadColon(Path("cut.ply")); });
    EXPECT_NE(what.find("cut.ply"), std::string::npos) << cut << ": " << what;
  }
}

TEST_F(IoTest, BadInputNamesFileAndProblem) {
  EXPECT_NE(ErrorOf([&] { LoadColon(Path("missing.ply")); }).find("no such file"), std::string::npos);

  Write("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_NE(ErrorOf([&] { LoadColon(Path("flat.obj")); }).find("flat.obj"), std::string::npos);

  // a colon in metres: tiny
  const ColonModel m = GenerateColon(NamedColonParams(0), "C0");
  std::ofstream obj(Path("metres.obj"));
  for (const auto& v : m.mesh.vertices_mm) obj << "v " << v.x() / 1000 << ' ' << v.y() / 1000 << ' ' << v.z() / 1000 << '\n';
  for (const auto& t : m.mesh.triangles) obj << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  obj.close();
  EXPECT_NE(ErrorOf([&] { LoadColon(Path("metres.obj")); }).find("millimetres"), std::string::npos);

  // a centreline that is not this colon's: shifted far outside the wall
  SaveColon(m, dir_.string());
  std::ofstream cl(Path("shifted.csv"));
  cl << "x_mm,y_mm,z_mm\n";
  for (const auto& p : m.centerline.points_mm()) cl << p.x() + 300 << ',' << p.y() << ',' << p.z() << '\n';
  cl.close();
  EXPECT_NE(ErrorOf([&] { LoadColon(Path("C0.ply"), Path("shifted.csv")); }).find("leaves the mesh"),
            std::string::npos);

  Write("nan.csv", "x_mm,y_mm,z_mm\n0,0,0\nnan,1,2\n");
  EXPECT_NE(ErrorOf([&] { LoadCenterlineCsv(Path("nan.csv")); }).find("NaN"), std::string::npos);
  Write("nocl.ply", "");
  EXPECT_NE(ErrorOf([&] { LoadColon(Path("C0.ply"), Path("none.csv")); }).find("none.csv"), std::string::npos);
  EXPECT_THROW(ResolveColonPath("C7"), colonsim::Error);
}

}  // namespace
}  // namespace colonsim::geometry

namespace colonsim::geometry {
namespace {

TEST(LoadOptionsTest, ShippedEnvYamlColonSectionIsTheDefaults) {
  const Config root = Config::LoadFile(std::string(COLONSIM_ROOT) + "/configs/env.yaml");
  EXPECT_TRUE(FromConfig(root.Section("colon")) == LoadOptions{});
}

TEST(LoadOptionsTest, ReadsKeysAndRefusesBadValues) {
  const Config c = Config::LoadString("intake:\n  max_triangles_per_mm: 30\ninsufflation:\n  enabled: false\n", "test");
  const LoadOptions o = FromConfig(c);
  EXPECT_EQ(o.intake.max_triangles_per_mm, 30);
  EXPECT_FALSE(o.insufflation.enabled);
  EXPECT_THROW(FromConfig(Config::LoadString("insufflation:\n  target_radius_mm: -3\n", "test")), colonsim::Error);
}

}  // namespace
}  // namespace colonsim::geometry
