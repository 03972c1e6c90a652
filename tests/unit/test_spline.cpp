// The SO(3) x R^3 spline against independent references: the cumulative basis against the
// ordinary B-spline basis (sums), body rate and p', p'' against finite differences of the
// spline's own pose, the fit against a trajectory that is exactly a spline (recovered to
// rounding) and a closed-form motion (rate and specific force against the closed form), and
// the trajectory reader's repairs and refusals on hand-written files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "vimu/host/geometry/so3.hpp"
#include "vimu/host/spline/pose_spline.hpp"
#include "vimu/host/spline/spline_fit.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"

namespace vimu::host {
namespace {

using geometry::quaternion_exp;
using geometry::quaternion_log;

spline::PoseSpline random_spline(std::size_t n, std::int64_t start_ns, std::int64_t spacing_ns, unsigned seed) {
  std::mt19937_64 random(seed);
  std::normal_distribution<double> normal(0, 1);
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Eigen::Vector3d> positions;
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    r = r * quaternion_exp(0.2 * Eigen::Vector3d(normal(random), normal(random), normal(random)));
    p += 0.1 * Eigen::Vector3d(normal(random), normal(random), normal(random));
    rotations.push_back(r);
    positions.push_back(p);
  }
  return spline::PoseSpline(start_ns, spacing_ns, rotations, positions);
}

TEST(So3, LogInvertsExpAndIgnoresTheQuaternionSign) {
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(1e-9, -2e-9, 0), Eigen::Vector3d(0.3, -1.2, 2.0), Eigen::Vector3d(0, 0, 3.1)}) {
    EXPECT_LT((quaternion_log(quaternion_exp(v)) - v).norm(), 1e-12 * (1 + v.norm()));
    const Eigen::Quaterniond q = quaternion_exp(v);
    EXPECT_LT((quaternion_log(Eigen::Quaterniond(-q.coeffs())) - v).norm(), 1e-12 * (1 + v.norm()));
  }
}

TEST(PoseSpline, CumulativeBasisIsTheTailSumOfTheOrdinaryBasis) {
  for (double u = 0; u <= 1.0; u += 0.125) {
    const double w = 1 - u;
    // The textbook uniform cubic B-spline basis.
    const double b[4] = {w * w * w / 6, (3 * u * u * u - 6 * u * u + 4) / 6, (-3 * u * u * u + 3 * u * u + 3 * u + 1) / 6, u * u * u / 6};
    const spline::CumulativeBasis c = spline::cumulative_basis(u);
    EXPECT_NEAR(c.value[0], b[1] + b[2] + b[3], 1e-15);
    EXPECT_NEAR(c.value[1], b[2] + b[3], 1e-15);
    EXPECT_NEAR(c.value[2], b[3], 1e-15);
    // Derivatives against central differences of the values.
    const double h = 1e-6;
    const spline::CumulativeBasis plus = spline::cumulative_basis(u + h), minus = spline::cumulative_basis(u - h);
    EXPECT_LT(((plus.value - minus.value) / (2 * h) - c.first).norm(), 1e-8);
    EXPECT_LT(((plus.first - minus.first) / (2 * h) - c.second).norm(), 1e-8);
  }
}

TEST(PoseSpline, DerivativesMatchFiniteDifferencesOfThePose) {
  const std::int64_t spacing = 50'000'000;
  const spline::PoseSpline s = random_spline(12, 1'000'000'000'000LL, spacing, 3);
  const std::int64_t h = 1000;  // 1 us
  for (std::int64_t t = s.start_ns() + h; t < s.end_ns() - h; t += 7'777'777) {
    const spline::SplineState state = s.evaluate(t);
    EXPECT_LT(state.orientation.angularDistance(s.orientation(t)), 1e-14);
    EXPECT_LT((state.position_m - s.position(t)).norm(), 1e-14);
    const Eigen::Vector3d rate = quaternion_log(s.orientation(t - h).conjugate() * s.orientation(t + h)) / (2e-9 * static_cast<double>(h));
    EXPECT_LT((rate - state.angular_velocity_rad_s).norm(), 1e-5 * (1 + rate.norm())) << t;
    const Eigen::Vector3d velocity = (s.position(t + h) - s.position(t - h)) / (2e-9 * static_cast<double>(h));
    EXPECT_LT((velocity - state.velocity_m_s).norm(), 1e-5 * (1 + velocity.norm()));
    const std::int64_t h2 = 100'000;  // 0.1 ms for the second difference
    if (t - h2 >= s.start_ns() && t + h2 <= s.end_ns()) {
      const Eigen::Vector3d acceleration =
          (s.position(t + h2) - 2 * s.position(t) + s.position(t - h2)) / std::pow(1e-9 * static_cast<double>(h2), 2);
      EXPECT_LT((acceleration - state.acceleration_m_s2).norm(), 1e-3 * (1 + acceleration.norm())) << t;
    }
  }
  EXPECT_THROW(s.evaluate(s.start_ns() - 1), std::out_of_range);
  EXPECT_THROW(s.evaluate(s.end_ns() + 1), std::out_of_range);
  EXPECT_NO_THROW(s.evaluate(s.end_ns()));
}

TEST(SplineFit, RecoversATrajectoryThatIsASpline) {
  const std::int64_t spacing = 100'000'000, start = 5'000'000'000LL;
  const spline::PoseSpline truth = random_spline(20, start, spacing, 11);
  std::vector<spline::PoseStamp> poses;
  std::mt19937_64 random(5);
  std::uniform_int_distribution<std::int64_t> jitter(-2'000'000, 2'000'000);
  for (std::int64_t t = start; t <= truth.end_ns(); t += 10'000'000) {
    const std::int64_t stamp = (t == start || t == truth.end_ns()) ? t : t + jitter(random);
    poses.push_back({stamp, truth.position(stamp), truth.orientation(stamp)});
  }
  spline::FitOptions options;
  options.knot_spacing_ns = spacing;
  options.position_smoothing = 0;  // the exact spline must come back
  options.rotation_smoothing = 0;
  const spline::FitResult fit = spline::fit_pose_spline(poses, options);
  ASSERT_EQ(fit.spline.control_points(), truth.control_points());
  EXPECT_LT(fit.residual.position_max_m, 1e-10);
  EXPECT_LT(fit.residual.rotation_max_rad, 1e-10);
  for (std::size_t i = 0; i < truth.control_points(); ++i) {
    EXPECT_LT((fit.spline.positions()[i] - truth.positions()[i]).norm(), 1e-8) << i;
    EXPECT_LT(fit.spline.rotations()[i].angularDistance(truth.rotations()[i]), 1e-8) << i;
  }
}

// Closed form: R(t) = Rz(t) Rx(phi), phi = 0.3 sin 2t; p(t) = (sin t, cos 2t, t / 2).
// Body rate = Rx(phi)^T e_z + phi' e_x; specific force = R^T (p'' - g).
struct ClosedMotion {
  static Eigen::Quaterniond rotation(double t) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ())) *
           Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * std::sin(2 * t), Eigen::Vector3d::UnitX()));
  }
  static Eigen::Vector3d position(double t) { return {std::sin(t), std::cos(2 * t), t / 2}; }
  static Eigen::Vector3d rate(double t) {
    const Eigen::Quaterniond rx(Eigen::AngleAxisd(0.3 * std::sin(2 * t), Eigen::Vector3d::UnitX()));
    return rx.conjugate() * Eigen::Vector3d::UnitZ() + Eigen::Vector3d(0.6 * std::cos(2 * t), 0, 0);
  }
  static Eigen::Vector3d acceleration(double t) { return {-std::sin(t), -4 * std::cos(2 * t), 0}; }
};

TEST(SplineFit, MatchesAClosedFormMotionAndConvergesAsKnotsTighten) {
  std::vector<spline::PoseStamp> poses;
  for (std::int64_t k = 0; k <= 2000; ++k) {  // 10 s at 200 Hz
    const double t = static_cast<double>(k) * 0.005;
    poses.push_back({k * 5'000'000, ClosedMotion::position(t), ClosedMotion::rotation(t)});
  }
  const Eigen::Vector3d gravity(0, 0, -9.81);
  double previous_rate_error = 1e9;
  for (std::int64_t spacing : {200'000'000LL, 100'000'000LL, 50'000'000LL}) {
    spline::FitOptions options;
    options.knot_spacing_ns = spacing;
    const spline::FitResult fit = spline::fit_pose_spline(poses, options);
    double rate_error = 0, force_error = 0;
    for (std::int64_t t = 1'000'000'000; t <= 9'000'000'000; t += 5'000'000) {  // away from the ends
      const double ts = static_cast<double>(t) * 1e-9;
      const spline::IdealImu imu = spline::ideal_imu(fit.spline.evaluate(t), gravity);
      rate_error = std::max(rate_error, (imu.gyro_rad_s - ClosedMotion::rate(ts)).norm());
      const Eigen::Vector3d force = ClosedMotion::rotation(ts).conjugate() * (ClosedMotion::acceleration(ts) - gravity);
      force_error = std::max(force_error, (imu.specific_force_m_s2 - force).norm());
    }
    // A cubic spline's derivative error falls as spacing^3 (rate) and spacing^2 (force):
    // halving the spacing must cut the rate error by well over 2.
    EXPECT_LT(rate_error, previous_rate_error / 4) << spacing;
    previous_rate_error = rate_error;
    if (spacing == 50'000'000) {
      EXPECT_LT(rate_error, 1e-4);
      EXPECT_LT(force_error, 1e-2);
      EXPECT_LT(fit.residual.position_max_m, 1e-5);
      EXPECT_LT(fit.residual.rotation_max_rad, 1e-5);
    }
  }
}

// A gap longer than four knot spacings leaves control points with no pose in their support;
// the smoothing keeps them defined and the bridge follows a constant-velocity, constant-rate
// motion (which is what the penalty and the slerp start favour).
TEST(SplineFit, BridgesAGapWiderThanTheSplineSupport) {
  const Eigen::Vector3d velocity(0.5, -0.2, 0.1), rate(0.1, 0.3, -0.2);
  std::vector<spline::PoseStamp> poses;
  for (std::int64_t k = 0; k <= 300; ++k) {
    if (k > 100 && k < 140) continue;  // 0.39 s without poses, knots every 20 ms
    const double t = static_cast<double>(k) * 0.01;
    poses.push_back({k * 10'000'000, velocity * t, quaternion_exp(rate * t)});
  }
  spline::FitOptions options;
  options.knot_spacing_ns = 20'000'000;
  const spline::FitResult fit = spline::fit_pose_spline(poses, options);
  double worst_position = 0, worst_angle = 0;
  for (std::int64_t t = 1'000'000'000; t <= 1'400'000'000; t += 5'000'000) {
    const spline::SplineState state = fit.spline.evaluate(t);
    const double ts = static_cast<double>(t) * 1e-9;
    worst_position = std::max(worst_position, (state.position_m - velocity * ts).norm());
    worst_angle = std::max(worst_angle, state.orientation.angularDistance(quaternion_exp(rate * ts)));
    EXPECT_LT((state.angular_velocity_rad_s - rate).norm(), 1e-3) << t;
  }
  EXPECT_LT(worst_position, 1e-4);
  EXPECT_LT(worst_angle, 1e-4);
}

// q and -q are the same rotation: a file that flips the sign from row to row (common in mocap
// exports) must give the same fit.
TEST(SplineFit, IgnoresQuaternionSignFlips) {
  std::vector<spline::PoseStamp> poses, flipped;
  for (std::int64_t k = 0; k <= 600; ++k) {
    const double t = static_cast<double>(k) * 0.005;
    poses.push_back({k * 5'000'000, ClosedMotion::position(t), ClosedMotion::rotation(t)});
    flipped.push_back(poses.back());
    if (k % 2 == 1) flipped.back().orientation.coeffs() *= -1;
  }
  const spline::FitResult a = spline::fit_pose_spline(poses, {}), b = spline::fit_pose_spline(flipped, {});
  EXPECT_NEAR(a.residual.rotation_rms_rad, b.residual.rotation_rms_rad, 1e-12);
  for (std::int64_t t = 0; t <= 3'000'000'000; t += 50'000'000) {
    EXPECT_LT(a.spline.orientation(t).angularDistance(b.spline.orientation(t)), 1e-9) << t;
    EXPECT_LT((a.spline.evaluate(t).angular_velocity_rad_s - b.spline.evaluate(t).angular_velocity_rad_s).norm(), 1e-7) << t;
  }
}

TEST(SplineFit, RefusesWhatCannotCarryASpline) {
  spline::FitOptions options;
  std::vector<spline::PoseStamp> three(3);
  for (std::size_t k = 0; k < 3; ++k) three[k].time_ns = static_cast<std::int64_t>(k) * 100'000'000;
  EXPECT_THROW(spline::fit_pose_spline(three, options), std::invalid_argument);
  std::vector<spline::PoseStamp> short_span(5);
  for (std::size_t k = 0; k < 5; ++k) short_span[k].time_ns = static_cast<std::int64_t>(k) * 1'000'000;
  EXPECT_THROW(spline::fit_pose_spline(short_span, options), std::invalid_argument);
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string tum_rows(int count, double period_s, double start_s = 100.0) {
  std::string text = "# timestamp tx ty tz qx qy qz qw\n";
  char line[200];
  for (int k = 0; k < count; ++k) {
    const double t = start_s + k * period_s;
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ()));
    std::snprintf(line, sizeof line, "%.4f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", t, 0.01 * k, 0.0, 1.0, q.x(), q.y(), q.z(), q.w());
    text += line;
  }
  return text;
}

TEST(TrajectoryFile, ReadsTumWithExactStamps) {
  const std::string path = write_file("tum_ok.txt", tum_rows(20, 0.01, 1305031098.6659));
  const trajectory::Trajectory t = trajectory::read_trajectory(path, {});
  EXPECT_EQ(t.report.format, trajectory::TrajectoryFormat::Tum);
  ASSERT_EQ(t.poses.size(), 20U);
  EXPECT_EQ(t.poses[0].time_ns, 1305031098665900000LL);
  EXPECT_EQ(t.poses[1].time_ns - t.poses[0].time_ns, 10'000'000);
  EXPECT_NEAR(t.poses[5].orientation.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()))), 0, 1e-8);
  EXPECT_TRUE(t.report.notes.empty());
}

TEST(TrajectoryFile, RepairsDuplicatesAndOrderAndReportsThem) {
  std::string text = tum_rows(20, 0.01);
  // Swap two rows and repeat one.
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1)
    lines.push_back(text.substr(start, end - start + 1));
  std::swap(lines[5], lines[6]);
  lines.insert(lines.begin() + 10, lines[10]);
  std::string joined;
  for (const auto& l : lines) joined += l;
  const trajectory::Trajectory t = trajectory::read_trajectory(write_file("tum_repair.txt", joined), {});
  EXPECT_EQ(t.report.rows, 21U);
  EXPECT_EQ(t.report.out_of_order, 1U);
  EXPECT_EQ(t.report.duplicates_dropped, 1U);
  EXPECT_EQ(t.report.conflicting_duplicates, 0U);
  ASSERT_EQ(t.poses.size(), 20U);
  for (std::size_t k = 1; k < t.poses.size(); ++k) EXPECT_GT(t.poses[k].time_ns, t.poses[k - 1].time_ns);
  EXPECT_EQ(t.report.notes.size(), 2U);
}

void expect_error(const std::string& name, const std::string& text, const std::string& words,
                  const trajectory::TrajectoryReadOptions& options = {}) {
  try {
    trajectory::read_trajectory(write_file(name, text), options);
    ADD_FAILURE() << name << ": no error";
  } catch (const trajectory::DatasetError& error) {
    EXPECT_NE(std::string(error.what()).find(words), std::string::npos) << error.what();
  }
}

TEST(TrajectoryFile, RefusesBadTrajectoriesWithTheReason) {
  expect_error("few.txt", tum_rows(5, 0.01), "a spline needs at least 10");
  std::string nan_rows = tum_rows(20, 0.01);
  nan_rows += "100.2000 nan 0 1 0 0 0 1\n";
  expect_error("nan.txt", nan_rows, ":22: column 2 is nan");
  std::string gap = tum_rows(20, 0.01) + tum_rows(20, 0.01, 101.0).substr(33);
  expect_error("gap.txt", gap, "a gap of 0.81");
  trajectory::TrajectoryReadOptions wide;
  wide.max_gap_s = 1.0;
  EXPECT_EQ(trajectory::read_trajectory(write_file("gap_ok.txt", gap), wide).report.gaps, 1U);
  expect_error("norm.txt", tum_rows(20, 0.01) + "100.3 0 0 1 0 0 0 0.5\n", "quaternion norm 0.5");
  expect_error("fields.txt", tum_rows(20, 0.01) + "100.3 0 0 1\n", "expected at least 8");
  expect_error("missing.txt", "", "a spline needs");
  // Found by fuzz_trajectory_file: a stamp past int64 nanoseconds (year 2255) is refused, not wrapped.
  expect_error("far.txt", "13050310986.5 0 0 1 0 0 0 1\n", "is not a decimal number of seconds");
  expect_error("negative.txt", "-1.5 0 0 1 0 0 0 1\n", "is negative");
  // Found by fuzz_trajectory_file: EuRoC stamps near the int64 end overflowed the knot count.
  expect_error("late.csv", "9223372036854775803,1,2,0,1,0,0,0\n", "is past the year 2255");
  EXPECT_THROW(trajectory::read_trajectory("/nonexistent/trajectory.txt", {}), trajectory::DatasetError);
}

TEST(TrajectoryFile, ReadsEurocStateWithExtras) {
  std::string text = "#timestamp, p, q, v, bw, ba\n";
  for (int k = 0; k < 12; ++k) {
    text += std::to_string(1403715000000000000LL + k * 5'000'000LL) + ",1,2,3,1,0,0,0,0.5,0,0,0.01,0.02,0.03,0.1,0.2,0.3\n";
  }
  const trajectory::Trajectory t = trajectory::read_trajectory(write_file("euroc.csv", text), {});
  EXPECT_EQ(t.report.format, trajectory::TrajectoryFormat::Euroc);
  ASSERT_EQ(t.extras.size(), 12U);
  EXPECT_EQ(t.extras[3].gyro_bias_rad_s, Eigen::Vector3d(0.01, 0.02, 0.03));
  EXPECT_EQ(t.report.held_poses, 11U);
  const trajectory::StateExtras e = trajectory::interpolate_extras(t, 1403715000002500000LL);
  EXPECT_NEAR(e.velocity_m_s.x(), 0.5, 1e-12);
}

}  // namespace
}  // namespace vimu::host
