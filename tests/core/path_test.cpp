// Paths: the paper's generators against hand-computed poses (PAPER.md "Paths"), the CSV reader on
// good and bad files, validate().

#include "slithers/core/path/path.hpp"

#include "slithers/core/io/path_csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "slithers_test.hpp"

namespace slithers::path {
namespace {

using ::testing::HasSubstr;
using lie::Mat3;
using lie::SE3;
using lie::Vec3;
using slithers::testing::se3_near;

constexpr double kPi = 3.14159265358979323846;

Mat3 rows(double a, double b, double c, double d, double e, double f, double g, double h, double i) {
  Mat3 m;
  m << a, b, c, d, e, f, g, h, i;
  return m;
}

Path must_generate(std::string_view name, GeneratorParams p = {}) {
  auto r = generate(name, p);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? r.value() : Path{};
}

std::string error_of(const Result<Path>& r) { return r.ok() ? "<ok>" : r.error().message; }

Result<Path> parse(const std::string& text, std::string_view source = "test.csv") {
  std::istringstream in(text);
  return io::read_path(in, source);
}

// ---- generators ----------------------------------------------------------------------------

TEST(PathGenerators, NamesAreThePapersThree) {
  EXPECT_EQ(generator_names(), (std::vector<std::string>{"vertical_helix", "sine", "horizontal_helix"}));
}

TEST(PathGenerators, SampleCountAndTimes) {
  // round(duration / dt) samples at t = k dt.
  const Path p = must_generate("vertical_helix", {20.0, 0.1});
  ASSERT_EQ(p.size(), 200u);
  EXPECT_EQ(p.front().t, 0.0);
  EXPECT_DOUBLE_EQ(p[10].t, 1.0);
  EXPECT_DOUBLE_EQ(p.back().t, 19.9);
  EXPECT_EQ(must_generate("sine", {20.0, 0.2}).size(), 100u);
  EXPECT_EQ(must_generate("sine", {0.3, 0.1}).size(), 3u);    // 0.3 / 0.1 = 2.9999999999999996: round, not floor
  EXPECT_EQ(must_generate("sine", {0.26, 0.1}).size(), 3u);   // round(2.6)
  EXPECT_EQ(must_generate("sine", {0.24, 0.1}).size(), 2u);   // round(2.4)
  EXPECT_EQ(must_generate("sine", {0.1, 0.1}).size(), 1u);
}

TEST(PathGenerators, VerticalHelixAtZero) {
  // p = (a, 0, 0.5), R = Rz(0) R0 = R0.
  const Path p = must_generate("vertical_helix");
  const SE3 expected(rows(0, 0, 1, 1, 0, 0, 0, 1, 0), Vec3(2.5, 0.0, 0.5));
  EXPECT_TRUE(se3_near(p[0].pose, expected, 1e-15));
}

TEST(PathGenerators, VerticalHelixAtOneSecond) {
  // t = 1: p = (2.5 cos 1, 2.5 sin 1, 0.0125 + 0.5); Rz(1) R0 = [[-s,0,c],[c,0,s],[0,1,0]].
  const Path p = must_generate("vertical_helix");
  const double c = 0.54030230586813971740, s = 0.84147098480789650665;
  const SE3 expected(rows(-s, 0, c, c, 0, s, 0, 1, 0), Vec3(1.3507557646703493, 2.1036774620197413, 0.5125));
  EXPECT_TRUE(se3_near(p[10].pose, expected, 1e-14));
}

TEST(PathGenerators, VerticalHelixAtQuarterTurn) {
  // dt = pi/2: t = pi/2 gives p = (0, 2.5, 0.0125 pi/2 + 0.5), R = Rz(pi/2) R0 = [[-1,0,0],[0,0,1],[0,1,0]].
  const Path p = must_generate("vertical_helix", {2.0 * kPi, kPi / 2.0});
  ASSERT_EQ(p.size(), 4u);
  const SE3 expected(rows(-1, 0, 0, 0, 0, 1, 0, 1, 0), Vec3(0.0, 2.5, 0.0125 * kPi / 2.0 + 0.5));
  EXPECT_TRUE(se3_near(p[1].pose, expected, 1e-14));
}

TEST(PathGenerators, SineWave) {
  // p = (t + 2, 0.947, 0.25 sin(pi t / 2) + 0.5), R = R1 = [[-1,0,0],[0,0,1],[0,1,0]].
  const Path p = must_generate("sine");
  const Mat3 R1 = rows(-1, 0, 0, 0, 0, 1, 0, 1, 0);
  EXPECT_TRUE(se3_near(p[0].pose, SE3(R1, Vec3(2.0, 0.947, 0.5)), 1e-15));
  EXPECT_TRUE(se3_near(p[10].pose, SE3(R1, Vec3(3.0, 0.947, 0.75)), 1e-14));  // sin(pi/2) = 1
  EXPECT_TRUE(se3_near(p[20].pose, SE3(R1, Vec3(4.0, 0.947, 0.5)), 1e-14));   // sin(pi) = 0
  EXPECT_TRUE(se3_near(p[30].pose, SE3(R1, Vec3(5.0, 0.947, 0.25)), 1e-14));  // sin(3 pi/2) = -1
}

TEST(PathGenerators, HorizontalHelix) {
  // p = (t + 1, 0.5 sin t + 0.5, 0.25 cos t + 0.75), R = R0.
  const Mat3 R0 = rows(0, 0, 1, 1, 0, 0, 0, 1, 0);
  const Path p = must_generate("horizontal_helix", {2.0 * kPi, kPi / 2.0});
  EXPECT_TRUE(se3_near(p[0].pose, SE3(R0, Vec3(1.0, 0.5, 1.0)), 1e-15));
  EXPECT_TRUE(se3_near(p[1].pose, SE3(R0, Vec3(kPi / 2.0 + 1.0, 1.0, 0.75)), 1e-14));
  EXPECT_TRUE(se3_near(p[2].pose, SE3(R0, Vec3(kPi + 1.0, 0.5, 0.5)), 1e-14));
}

TEST(PathGenerators, CustomShapeParameters) {
  GeneratorParams params;
  params.a = 1.0;
  params.b = 0.0;
  const Path p = must_generate("vertical_helix", params);
  EXPECT_TRUE(se3_near(p[0].pose, SE3(rows(0, 0, 1, 1, 0, 0, 0, 1, 0), Vec3(1.0, 0.0, 0.5)), 1e-15));
  EXPECT_DOUBLE_EQ(p[50].pose.translation().z(), 0.5);  // b = 0: flat
  params.b = 2.0;
  const Path h = must_generate("horizontal_helix", params);  // a = 1: z = 0.5 cos t + 1.25
  EXPECT_DOUBLE_EQ(h[0].pose.translation().z(), 1.75);
  EXPECT_DOUBLE_EQ(h[10].pose.translation().x(), 3.0);  // b t + 1 at t = 1
}

TEST(PathGenerators, GeneratedPathsAreValid) {
  for (const auto& name : generator_names()) {
    const Path p = must_generate(name);
    const Status s = validate(p);
    EXPECT_TRUE(s.ok()) << name << ": " << s.error().message;
  }
}

TEST(PathGenerators, RejectsBadParameters) {
  const auto err = [](std::string_view name, GeneratorParams p, std::size_t max = 10'000'000) {
    const auto r = generate(name, p, max);
    EXPECT_FALSE(r.ok());
    if (r.ok()) return std::string("<ok>");
    EXPECT_EQ(r.error().code, Code::kInvalidArgument);
    return r.error().message;
  };
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(err("spiral", {}), HasSubstr("name: unknown generator 'spiral'"));
  EXPECT_THAT(err("sine", {20.0, 0.0}), HasSubstr("dt: must"));
  EXPECT_THAT(err("sine", {20.0, -0.1}), HasSubstr("dt: must"));
  EXPECT_THAT(err("sine", {20.0, nan}), HasSubstr("dt: must"));
  EXPECT_THAT(err("sine", {120.0, 60.5}), HasSubstr("dt: must be in (0, 60] s, got 60.5"));
  EXPECT_TRUE(generate("sine", {120.0, kMaxStepDuration}).ok());
  EXPECT_THAT(err("sine", {0.05, 0.1}), HasSubstr("duration: must"));
  EXPECT_THAT(err("sine", {inf, 0.1}), HasSubstr("duration: must"));
  EXPECT_THAT(err("sine", {20.0, 0.1, inf, 0.25}), HasSubstr("a: must"));
  EXPECT_THAT(err("sine", {20.0, 0.1, 0.25, -inf}), HasSubstr("b: must"));
  EXPECT_THAT(err("sine", {20.0, 0.1}, 10), HasSubstr("limit of 10"));
  EXPECT_THAT(err("sine", {1e300, 1e-300}), HasSubstr("limit"));
}

// ---- CSV -----------------------------------------------------------------------------------

TEST(PathCsv, ReadsHandWrittenFile) {
  // qw = qz = cos(pi/4): a quarter turn about z.
  const auto r = parse(
      "# a comment\n"
      "t,x,y,z,qw,qx,qy,qz\r\n"
      "\n"
      "0, 1, 2, 3, 1, 0, 0, 0\r\n"
      "  # another comment\n"
      "0.5,-1,0,2.5e-1,0.70710678118654757,0,0,0.70710678118654757\n");
  ASSERT_TRUE(r.ok()) << error_of(r);
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[0].t, 0.0);
  EXPECT_TRUE(se3_near((*r)[0].pose, SE3(Mat3::Identity(), Vec3(1, 2, 3)), 0.0));
  EXPECT_EQ((*r)[1].t, 0.5);
  EXPECT_TRUE(se3_near((*r)[1].pose, SE3(rows(0, -1, 0, 1, 0, 0, 0, 0, 1), Vec3(-1, 0, 0.25)), 1e-15));
}

TEST(PathCsv, NormalisesNearUnitQuaternion) {
  // Norm 1.0005 is within 1e-3 of 1: accepted and normalised to the identity.
  const auto r = parse("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1.0005,0,0,0\n1,0,0,0,0,0,0.9995,0\n");
  ASSERT_TRUE(r.ok()) << error_of(r);
  EXPECT_TRUE(se3_near((*r)[0].pose, SE3(), 1e-15));
  const Mat3 Ry_pi = rows(-1, 0, 0, 0, 1, 0, 0, 0, -1);
  EXPECT_TRUE(se3_near((*r)[1].pose, SE3(Ry_pi, Vec3::Zero()), 1e-15));
  EXPECT_TRUE(validate(*r).ok());
}

TEST(PathCsv, WriteThenReadRoundTrip) {
  const Path p = must_generate("vertical_helix");
  std::ostringstream out;
  io::write_path(out, p);
  EXPECT_EQ(out.str().substr(0, 20), "t,x,y,z,qw,qx,qy,qz\n");
  const auto r = parse(out.str());
  ASSERT_TRUE(r.ok()) << error_of(r);
  ASSERT_EQ(r->size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ((*r)[i].t, p[i].t) << i;                                       // 17 digits: exact
    EXPECT_EQ((*r)[i].pose.translation(), p[i].pose.translation()) << i;     // exact
    EXPECT_TRUE(se3_near((*r)[i].pose, p[i].pose, 1e-15)) << i;             // via the quaternion
  }
}

TEST(PathCsv, WritesQuaternionWithNonNegativeW) {
  // A rotation by 3 rad: Eigen may pick either sign; the file has w >= 0.
  Path p = {{0.0, SE3(lie::so3_exp(Vec3(0, 0, 3.0)), Vec3::Zero())},
            {1.0, SE3(lie::so3_exp(Vec3(0, -3.1, 0)), Vec3::Zero())}};
  std::ostringstream out;
  io::write_path(out, p);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) v.push_back(std::stod(f));
    ASSERT_EQ(v.size(), 8u);
    EXPECT_GE(v[4], 0.0) << line;
  }
}

struct BadFile {
  std::string text;
  std::string expected;  // substrings of the message, '|'-separated
};

TEST(PathCsv, RejectsBadFilesWithLineNumbers) {
  const std::string h = "t,x,y,z,qw,qx,qy,qz\n";
  const std::vector<BadFile> cases = {
      {h + "0,0,0,0,1,0,0,0\n0.1,0,0,0,1,nan,0,0\n", "test.csv:3:|column 6 (qx)|not a finite number: 'nan'"},
      {h + "0,inf,0,0,1,0,0,0\n", "test.csv:2:|column 2 (x)|not a finite number"},
      {h + "0,1e999,0,0,1,0,0,0\n", "test.csv:2:|column 2 (x)|not a finite number"},
      {h + "0,0,0,abc,1,0,0,0\n", "test.csv:2:|column 4 (z)|not a number: 'abc'"},
      {h + "0,0,,0,1,0,0,0\n", "test.csv:2:|column 3 (y)|not a number: ''"},
      {h + "0,0,0,1.5x,1,0,0,0\n", "test.csv:2:|column 4 (z)|not a number: '1.5x'"},
      {h + "0,0,0,0,1,0,0\n", "test.csv:2:|expected 8 columns|got 7"},
      {h + "0,0,0,0,1,0,0,0,9\n", "test.csv:2:|expected 8 columns|got 9"},
      {h + "0,0,0,0,1,0,0,0\n\n0,0,0,0,1,0,0,0\n", "test.csv:4:|t = 0 is not greater than the previous t = 0 (line 2)"},
      {h + "1,0,0,0,1,0,0,0\n0.5,0,0,0,1,0,0,0\n", "test.csv:3:|t = 0.5 is not greater than the previous t = 1"},
      // A step longer than kMaxStepDuration, and one whose length overflows to infinity.
      {h + "1,0,0,0,1,0,0,0\n61.5,0,0,0,1,0,0,0\n", "test.csv:3:|t = 61.5 is 60.5 s after the previous t = 1 (line 2)|at most 60 s"},
      {h + "-1e308,0,0,0,1,0,0,0\n1e308,0,0,0,1,0,0,0\n", "test.csv:3:|is inf s after the previous t = -1e+308"},
      {h + "0,0,0,0,0.5,0,0,0\n", "test.csv:2:|norm 0.5|within 0.001"},
      {h + "0,0,0,0,1,0,0.1,0\n", "test.csv:2:|quaternion|norm 1.00498"},
      {h + "0,0,0,0,0,0,0,0\n", "test.csv:2:|norm 0,"},
      {"", "test.csv: empty file|header row"},
      {"# only a comment\n\n", "test.csv: empty file"},
      {h, "test.csv: no poses after the header"},
      {"0,0,0,0,1,0,0,0\n", "test.csv:1:|missing header row"},
      {"time,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n", "test.csv:1:|bad header|got 'time,x,y,z,qw,qx,qy,qz'"},
      {"t,x,y,z,qx,qy,qz,qw\n", "test.csv:1:|bad header"},
  };
  for (const auto& c : cases) {
    const auto r = parse(c.text);
    ASSERT_FALSE(r.ok()) << "accepted: " << c.text;
    EXPECT_EQ(r.error().code, Code::kInvalidArgument);
    std::stringstream parts(c.expected);
    std::string part;
    while (std::getline(parts, part, '|')) EXPECT_THAT(r.error().message, HasSubstr(part)) << c.text;
  }
}

TEST(PathCsv, FileReaderNamesTheFile) {
  const std::string file = ::testing::TempDir() + "slithers_path_test.csv";
  {
    std::ofstream out(file);
    out << "t,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0,0\n0.1,1,2,3,1,0,0,x\n";
  }
  const auto r = io::read_path_file(file);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr(file + ":3:"));
  EXPECT_THAT(r.error().message, HasSubstr("column 8 (qz)"));
  {
    std::ofstream out(file);
    out << "t,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0,0\n";
  }
  const auto good = io::read_path_file(file);
  ASSERT_TRUE(good.ok()) << error_of(good);
  EXPECT_EQ(good->size(), 1u);
  std::remove(file.c_str());

  const auto missing = io::read_path_file("/nonexistent/dir/path.csv");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, Code::kNotFound);
  EXPECT_THAT(missing.error().message, HasSubstr("/nonexistent/dir/path.csv"));
}

// ---- validate ------------------------------------------------------------------------------

TEST(PathValidate, NamesTheBrokenField) {
  const auto msg = [](const Path& p) {
    // validate() names the field relative to the path; the caller places it (within()).
    const Status s = validate(p);
    EXPECT_FALSE(s.ok());
    return s.ok() ? std::string("<ok>") : within(s.error(), "path.poses").message;
  };
  const TimedPose good{0.0, SE3()};
  EXPECT_THAT(msg({}), HasSubstr("path.poses: must contain at least one pose"));
  const Status s = validate({good, {0.0, SE3()}});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().field, "[1].t");
  EXPECT_EQ(within(s.error(), "path.poses").field, "path.poses[1].t");
  EXPECT_THAT(msg({good, {std::nan(""), SE3()}}), HasSubstr("path.poses[1].t: must be finite"));
  EXPECT_THAT(msg({good, {0.0, SE3()}}), HasSubstr("path.poses[1].t: times must strictly increase, got 0 after 0"));
  EXPECT_THAT(msg({good, {1.0, SE3(Mat3::Identity(), Vec3(0, std::nan(""), 0))}}),
              HasSubstr("path.poses[1].pose.translation"));
  EXPECT_THAT(msg({{0.0, SE3(2.0 * Mat3::Identity(), Vec3::Zero())}}),
              HasSubstr("path.poses[0].pose.rotation: not orthonormal"));
  EXPECT_THAT(msg({{0.0, SE3(Mat3(Eigen::Vector3d(1, 1, -1).asDiagonal()), Vec3::Zero())}}),
              HasSubstr("path.poses[0].pose.rotation: a reflection"));
  Mat3 nan_rotation = Mat3::Identity();
  nan_rotation(1, 2) = std::nan("");
  EXPECT_THAT(msg({{0.0, SE3(nan_rotation, Vec3::Zero())}}), HasSubstr("path.poses[0].pose.rotation: must be finite"));
  EXPECT_TRUE(validate({good, {0.1, SE3()}}).ok());
  // At most kMaxStepDuration between poses: beyond it (here the difference of two finite times
  // overflows) a step integrates the base to a non-finite pose.
  EXPECT_TRUE(validate({good, {kMaxStepDuration, SE3()}}).ok());
  EXPECT_THAT(msg({good, {60.5, SE3()}}),
              HasSubstr("path.poses[1].t: 60.5 s after the previous pose (t = 0): a step lasts at most 60 s"));
  EXPECT_THAT(msg({{-1e308, SE3()}, {1e308, SE3()}}), HasSubstr("path.poses[1].t: inf s after the previous pose"));
  EXPECT_EQ(first_step_duration(0.0, 61.0), kDefaultStepDuration);  // validate() reports the path
  EXPECT_EQ(first_step_duration(-1e308, 1e308), kDefaultStepDuration);
  EXPECT_EQ(first_step_duration(0.0, 60.0), 60.0);
}

}  // namespace
}  // namespace slithers::path
