#pragma once
/// Test helpers: pose comparison on the group, seeded randomness, paths to the repository's test
/// data (tests/data: the reference URDFs; docs/reference: the paper's figures). Nothing outside
/// the checkout is read (scripts/check-self-contained.sh guards this).

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>

#include "slithers/core/lie/se3.hpp"

namespace slithers::testing {

inline constexpr std::uint32_t kSeed = 20241020;

inline std::string source_dir() { return SLITHERS_SOURCE_DIR; }
/// tests/data/urdf/<file>: the reference robot descriptions (with their licences).
inline std::string urdf_file(const std::string& file) { return source_dir() + "/tests/data/urdf/" + file; }
/// docs/reference/PAPER.md: the paper's setup and Table I as published.
inline std::string paper_md() { return source_dir() + "/docs/reference/PAPER.md"; }

/// ||Log(a^-1 b)|| <= tol, printing both sides on failure (manif isManifNear style).
inline ::testing::AssertionResult se3_near(const lie::SE3& a, const lie::SE3& b, double tol) {
  const lie::Vec6 d = (a.inverse() * b).log();
  if (d.allFinite() && d.norm() <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "poses differ by |log(a^-1 b)| = " << d.norm() << " > " << tol
                                       << "\n a.R=\n" << a.rotation() << "\n a.t=" << a.translation().transpose()
                                       << "\n b.R=\n" << b.rotation() << "\n b.t=" << b.translation().transpose();
}

template <typename A, typename B>
::testing::AssertionResult matrix_near(const A& a, const B& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "size mismatch " << a.rows() << "x" << a.cols() << " vs "
                                         << b.rows() << "x" << b.cols();
  const double d = (a - b).cwiseAbs().maxCoeff();
  if (d <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max |a-b| = " << d << " > " << tol << "\n a=\n" << a << "\n b=\n" << b;
}

inline lie::Vec3 random_vec3(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

inline lie::SE3 random_pose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return lie::SE3(q, random_vec3(rng, 2.0));
}

}  // namespace slithers::testing
