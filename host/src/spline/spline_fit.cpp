#include "vimu/host/spline/spline_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "vimu/host/geometry/so3.hpp"

namespace vimu::host::spline {
namespace {

using geometry::quaternion_exp;
using geometry::quaternion_log;
using Triplets = std::vector<Eigen::Triplet<double>>;

// The ordinary (non-cumulative) uniform cubic basis: p(u) = sum_m basis[m] P[i+m].
Eigen::Vector4d uniform_basis(double u) {
  const double u2 = u * u, u3 = u2 * u;
  const double w = 1 - u;
  return Eigen::Vector4d(w * w * w / 6, (3 * u3 - 6 * u2 + 4) / 6, (-3 * u3 + 3 * u2 + 3 * u + 1) / 6, u3 / 6);
}

Eigen::SparseMatrix<double> from_triplets(Eigen::Index size, const Triplets& triplets) {
  Eigen::SparseMatrix<double> matrix(size, size);
  matrix.setFromTriplets(triplets.begin(), triplets.end());
  return matrix;
}

std::vector<Eigen::Vector3d> fit_positions(const std::vector<PoseStamp>& poses, const PoseSpline& layout, double smoothing) {
  const auto n = static_cast<Eigen::Index>(layout.control_points());
  // Poses in the same segment touch the same 4 control points: sum their 4x4 blocks first,
  // so that the triplet list grows with the segments, not with the poses.
  std::vector<Eigen::Matrix4d> blocks(layout.segments(), Eigen::Matrix4d::Zero());
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
  for (const PoseStamp& pose : poses) {
    const PoseSpline::Segment s = layout.segment(pose.time_ns);
    const Eigen::Vector4d b = uniform_basis(s.u);
    const auto i = static_cast<Eigen::Index>(s.index);
    blocks[s.index] += b * b.transpose();
    for (Eigen::Index r = 0; r < 4; ++r) rhs.row(i + r) += b[r] * pose.position_m.transpose();
  }
  Triplets triplets;
  triplets.reserve(blocks.size() * 16 + static_cast<std::size_t>(n) * 9);
  for (std::size_t segment = 0; segment < blocks.size(); ++segment) {
    const auto i = static_cast<Eigen::Index>(segment);
    for (Eigen::Index r = 0; r < 4; ++r) {
      for (Eigen::Index c = 0; c < 4; ++c) triplets.emplace_back(i + r, i + c, blocks[segment](r, c));
    }
  }
  const double second_difference[3] = {1, -2, 1};
  for (Eigen::Index i = 1; i + 1 < n; ++i) {
    for (Eigen::Index r = 0; r < 3; ++r) {
      for (Eigen::Index c = 0; c < 3; ++c) {
        triplets.emplace_back(i - 1 + r, i - 1 + c, smoothing * second_difference[r] * second_difference[c]);
      }
    }
  }
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(from_triplets(n, triplets));
  if (solver.info() != Eigen::Success) throw std::invalid_argument("position fit: the normal equations are singular");
  const Eigen::MatrixXd solution = solver.solve(rhs);
  std::vector<Eigen::Vector3d> positions(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) positions[static_cast<std::size_t>(i)] = solution.row(i).transpose();
  return positions;
}

// r points at the segment's first of 4 control rotations.
Eigen::Vector3d rotation_residual(const Eigen::Quaterniond* r, std::size_t i, double u, const Eigen::Quaterniond& measured) {
  return quaternion_log(measured.conjugate() * segment_orientation(r[i], r[i + 1], r[i + 2], r[i + 3], u));
}

// The rotation's second difference at control point i (1 <= i <= n - 2): the change of the
// relative rotation from one knot to the next, ~ angular acceleration * dt^2.
Eigen::Vector3d rotation_second_difference(const Eigen::Quaterniond& before, const Eigen::Quaterniond& at,
                                           const Eigen::Quaterniond& after) {
  return quaternion_log(at.conjugate() * after) - quaternion_log(before.conjugate() * at);
}

double rotation_cost(const std::vector<Eigen::Quaterniond>& rotations, const std::vector<PoseStamp>& poses, const PoseSpline& layout,
                     double smoothing) {
  double cost = 0;
  for (std::size_t i = 1; i + 1 < rotations.size(); ++i) {
    cost += smoothing * rotation_second_difference(rotations[i - 1], rotations[i], rotations[i + 1]).squaredNorm();
  }
  for (const PoseStamp& pose : poses) {
    const PoseSpline::Segment s = layout.segment(pose.time_ns);
    cost += rotation_residual(rotations.data(), s.index, s.u, pose.orientation).squaredNorm();
  }
  return cost;
}

// Gauss-Newton on right perturbations R_m <- R_m exp(delta_m). The Jacobian is by central
// differences (step 1e-6 rad: truncation ~1e-12, far below the fit's own residuals); only
// the convergence speed depends on it, not the minimum found.
constexpr double kRotationStep = 1e-6;  // rad, for the central differences

// The pose residuals' Gauss-Newton terms: per-segment 12x12 sums (as for the positions), the
// Jacobians by central differences on the rotation manifold.
void add_pose_terms(const std::vector<Eigen::Quaterniond>& rotations, const std::vector<PoseStamp>& poses, const PoseSpline& layout,
                    Triplets& triplets, Eigen::VectorXd& gradient) {
  std::vector<Eigen::Matrix<double, 12, 12>> blocks(layout.segments(), Eigen::Matrix<double, 12, 12>::Zero());
  for (const PoseStamp& pose : poses) {
    const PoseSpline::Segment s = layout.segment(pose.time_ns);
    const Eigen::Vector3d residual = rotation_residual(rotations.data(), s.index, s.u, pose.orientation);
    Eigen::Matrix<double, 3, 12> jacobian;
    std::array<Eigen::Quaterniond, 4> local{rotations[s.index], rotations[s.index + 1], rotations[s.index + 2], rotations[s.index + 3]};
    for (std::size_t m = 0; m < 4; ++m) {
      const Eigen::Quaterniond saved = local[m];
      for (Eigen::Index axis = 0; axis < 3; ++axis) {
        const Eigen::Vector3d step = Eigen::Vector3d::Unit(axis) * kRotationStep;
        local[m] = saved * quaternion_exp(step);
        const Eigen::Vector3d plus = rotation_residual(local.data(), 0, s.u, pose.orientation);
        local[m] = saved * quaternion_exp(-step);
        const Eigen::Vector3d minus = rotation_residual(local.data(), 0, s.u, pose.orientation);
        jacobian.col(static_cast<Eigen::Index>(3 * m) + axis) = (plus - minus) / (2 * kRotationStep);
      }
      local[m] = saved;
    }
    blocks[s.index].noalias() += jacobian.transpose() * jacobian;
    gradient.segment<12>(static_cast<Eigen::Index>(3 * s.index)).noalias() += jacobian.transpose() * residual;
  }
  for (std::size_t segment = 0; segment < blocks.size(); ++segment) {
    const auto base = static_cast<Eigen::Index>(3 * segment);
    for (Eigen::Index r = 0; r < 12; ++r) {
      for (Eigen::Index c = 0; c < 12; ++c) triplets.emplace_back(base + r, base + c, blocks[segment](r, c));
    }
  }
}

// The smoothing terms (second differences of neighbouring control points), with their
// Jacobians by the same central differences.
void add_smoothing_terms(const std::vector<Eigen::Quaterniond>& rotations, double smoothing, Triplets& triplets,
                         Eigen::VectorXd& gradient) {
  const std::size_t n = rotations.size();
  for (std::size_t i = 1; i + 1 < n; ++i) {
    std::array<Eigen::Quaterniond, 3> local{rotations[i - 1], rotations[i], rotations[i + 1]};
    const Eigen::Vector3d residual = std::sqrt(smoothing) * rotation_second_difference(local[0], local[1], local[2]);
    Eigen::Matrix<double, 3, 9> jacobian;
    for (std::size_t m = 0; m < 3; ++m) {
      const Eigen::Quaterniond saved = local[m];
      for (Eigen::Index axis = 0; axis < 3; ++axis) {
        const Eigen::Vector3d step = Eigen::Vector3d::Unit(axis) * kRotationStep;
        local[m] = saved * quaternion_exp(step);
        const Eigen::Vector3d plus = rotation_second_difference(local[0], local[1], local[2]);
        local[m] = saved * quaternion_exp(-step);
        const Eigen::Vector3d minus = rotation_second_difference(local[0], local[1], local[2]);
        jacobian.col(static_cast<Eigen::Index>(3 * m) + axis) = std::sqrt(smoothing) * (plus - minus) / (2 * kRotationStep);
      }
      local[m] = saved;
    }
    const Eigen::Matrix<double, 9, 9> block = jacobian.transpose() * jacobian;
    const Eigen::Matrix<double, 9, 1> g = jacobian.transpose() * residual;
    const auto base = static_cast<Eigen::Index>(3 * (i - 1));
    for (Eigen::Index r = 0; r < 9; ++r) {
      gradient[base + r] += g[r];
      for (Eigen::Index c = 0; c < 9; ++c) triplets.emplace_back(base + r, base + c, block(r, c));
    }
  }
}

std::vector<Eigen::Quaterniond> fit_rotations(const std::vector<PoseStamp>& poses, const PoseSpline& layout, const FitOptions& options,
                                              int& iterations) {
  const std::size_t n = layout.control_points();
  std::vector<Eigen::Quaterniond> rotations(n);
  const std::int64_t dt = layout.knot_spacing_ns();
  // Control point m sits (for a uniform cubic) at the knot start + (m - 1) dt.
  for (std::size_t m = 0; m < n; ++m) {
    rotations[m] = interpolate_pose(poses, layout.start_ns() + (static_cast<std::int64_t>(m) - 1) * dt).orientation;
  }
  double damping = options.rotation_damping;
  const double smoothing = options.rotation_smoothing;
  double cost = rotation_cost(rotations, poses, layout, smoothing);
  const auto size = static_cast<Eigen::Index>(3 * n);
  iterations = 0;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    Eigen::VectorXd gradient = Eigen::VectorXd::Zero(size);
    Triplets triplets;
    triplets.reserve(layout.segments() * 144 + (n - 2) * 81);
    add_pose_terms(rotations, poses, layout, triplets, gradient);
    add_smoothing_terms(rotations, smoothing, triplets, gradient);
    const Eigen::SparseMatrix<double> normal = from_triplets(size, triplets);
    // Levenberg-Marquardt: a rejected step raises the damping, an accepted one lowers it.
    bool accepted = false;
    double largest_step = 0;
    const double previous_cost = cost;
    for (int attempt = 0; attempt < 8 && !accepted; ++attempt) {
      Eigen::SparseMatrix<double> damped = normal;
      for (Eigen::Index k = 0; k < size; ++k) damped.coeffRef(k, k) += damping;
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(damped);
      if (solver.info() != Eigen::Success) throw std::invalid_argument("rotation fit: the normal equations are singular");
      const Eigen::VectorXd delta = -solver.solve(gradient);
      std::vector<Eigen::Quaterniond> trial = rotations;
      for (std::size_t m = 0; m < n; ++m) {
        trial[m] = (trial[m] * quaternion_exp(delta.segment<3>(static_cast<Eigen::Index>(3 * m)))).normalized();
      }
      const double trial_cost = rotation_cost(trial, poses, layout, smoothing);
      if (trial_cost <= cost) {
        accepted = true;
        rotations = std::move(trial);
        largest_step = delta.cwiseAbs().maxCoeff();
        cost = trial_cost;
        damping = std::max(options.rotation_damping, damping / 10);
      } else {
        damping *= 10;
      }
    }
    iterations = iteration + 1;
    if (options.progress) options.progress(0.1 + 0.9 * iterations / options.max_iterations);
    // Converged: a negligible step, or a cost that no longer moves (rounding level).
    if (!accepted || largest_step < 1e-10 || previous_cost - cost <= 1e-12 * previous_cost) break;
  }
  return rotations;
}

}  // namespace

PoseStamp interpolate_pose(const std::vector<PoseStamp>& poses, std::int64_t time_ns) {
  if (time_ns <= poses.front().time_ns) return poses.front();
  if (time_ns >= poses.back().time_ns) return poses.back();
  const auto after =
      std::upper_bound(poses.begin(), poses.end(), time_ns, [](std::int64_t t, const PoseStamp& p) { return t < p.time_ns; });
  const PoseStamp& b = *after;
  const PoseStamp& a = *(after - 1);
  const double f = static_cast<double>(time_ns - a.time_ns) / static_cast<double>(b.time_ns - a.time_ns);
  return {time_ns, (1 - f) * a.position_m + f * b.position_m, a.orientation.slerp(f, b.orientation)};
}

FitResidual fit_residual(const PoseSpline& spline, const std::vector<PoseStamp>& poses) {
  FitResidual r;
  r.poses = poses.size();
  double position_sum = 0, rotation_sum = 0;
  for (const PoseStamp& pose : poses) {
    const double position_error = (spline.position(pose.time_ns) - pose.position_m).norm();
    const double rotation_error = quaternion_log(pose.orientation.conjugate() * spline.orientation(pose.time_ns)).norm();
    position_sum += position_error * position_error;
    rotation_sum += rotation_error * rotation_error;
    if (position_error > r.position_max_m) {
      r.position_max_m = position_error;
      r.position_max_time_ns = pose.time_ns;
    }
    if (rotation_error > r.rotation_max_rad) {
      r.rotation_max_rad = rotation_error;
      r.rotation_max_time_ns = pose.time_ns;
    }
  }
  if (!poses.empty()) {
    r.position_rms_m = std::sqrt(position_sum / static_cast<double>(poses.size()));
    r.rotation_rms_rad = std::sqrt(rotation_sum / static_cast<double>(poses.size()));
  }
  return r;
}

FitResult fit_pose_spline(const std::vector<PoseStamp>& poses, const FitOptions& options) {
  if (poses.size() < kSplineOrder) {
    throw std::invalid_argument("a spline fit needs at least 4 poses, got " + std::to_string(poses.size()));
  }
  if (options.knot_spacing_ns <= 0) throw std::invalid_argument("knot spacing must be positive");
  for (std::size_t k = 1; k < poses.size(); ++k) {
    if (poses[k].time_ns <= poses[k - 1].time_ns) throw std::invalid_argument("poses must have strictly increasing times");
  }
  const std::int64_t span = poses.back().time_ns - poses.front().time_ns;
  if (span < options.knot_spacing_ns) {
    throw std::invalid_argument("the poses span " + std::to_string(static_cast<double>(span) * 1e-9) + " s, less than one knot spacing (" +
                                std::to_string(static_cast<double>(options.knot_spacing_ns) * 1e-9) + " s)");
  }
  // ceil(span / spacing) without forming span + spacing (stamps may lie near the int64 end).
  const auto segments = static_cast<std::size_t>(span / options.knot_spacing_ns + (span % options.knot_spacing_ns != 0 ? 1 : 0));
  if (poses.front().time_ns > std::numeric_limits<std::int64_t>::max() - static_cast<std::int64_t>(segments) * options.knot_spacing_ns) {
    throw std::invalid_argument("the spline's end time would overflow int64 nanoseconds");
  }
  // Far more control points than poses is not a least-squares fit any more (and a typo such
  // as a knot spacing in ns instead of s would allocate without bound).
  if (segments > 4 * poses.size() + 16) {
    throw std::invalid_argument("knot spacing " + std::to_string(static_cast<double>(options.knot_spacing_ns) * 1e-9) + " s would give " +
                                std::to_string(segments) + " spline segments for " + std::to_string(poses.size()) +
                                " poses; use a spacing of at least the pose period");
  }
  const std::size_t n = segments + 3;
  // The layout (start, spacing, count) decides which control points a pose touches.
  const PoseSpline layout(poses.front().time_ns, options.knot_spacing_ns, std::vector<Eigen::Quaterniond>(n),
                          std::vector<Eigen::Vector3d>(n));
  FitResult result;
  int iterations = 0;
  std::vector<Eigen::Vector3d> positions = fit_positions(poses, layout, options.position_smoothing);
  if (options.progress) options.progress(0.1);
  std::vector<Eigen::Quaterniond> rotations = fit_rotations(poses, layout, options, iterations);
  result.spline = PoseSpline(layout.start_ns(), layout.knot_spacing_ns(), std::move(rotations), std::move(positions));
  result.residual = fit_residual(result.spline, poses);
  result.residual.iterations = iterations;
  if (options.progress) options.progress(1.0);
  return result;
}

}  // namespace vimu::host::spline
