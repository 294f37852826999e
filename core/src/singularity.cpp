#include "singularity.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace slithers::optim::detail {

namespace {

/// The r = min(6, nj) singular values of Js (6 x nj) in decreasing order and, with `vectors`,
/// their left and right singular vectors (columns 0 .. r-1 of U and V).
struct SingularTriplets {
  int r = 0;
  Eigen::Matrix<double, 6, 1> sigma;
  lie::Mat6 U;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, model::kMaxVariables, 6> V;
};

/// From the symmetric eigendecomposition of the smaller Gram matrix (Js^T Js, or Js Js^T for
/// nj > 6), sigma_k = sqrt(lambda_k) and the other side's vectors Js v_k / sigma_k (or
/// Js^T u_k / sigma_k): ~4x cheaper than a Jacobi SVD of a 6 x 6 matrix (1.3 against 5.0 us).
/// Where the smallest singular value is below 1e-6 of the largest, the squares carry too few
/// digits for it and its other-side vector, and a Jacobi SVD gives them.
using Gram = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;

/// The Gram matrix of Js's smaller side: Js^T Js (nj x nj) up to 6 joints, Js Js^T (6 x 6) above.
Gram gram_of(const Mat6N& Js) {
  return Js.cols() > 6 ? Gram(Js * Js.transpose()) : Gram(Js.transpose() * Js);
}

/// `G` is gram_of(Js).
SingularTriplets singular_triplets(const Mat6N& Js, const Gram& G, bool vectors) {
  const int nj = static_cast<int>(Js.cols());
  SingularTriplets t;
  t.r = std::min(6, nj);
  const int r = t.r;
  const bool wide = nj > 6;  // more joints than twist directions
  const Eigen::SelfAdjointEigenSolver<Gram> eig(G, vectors ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
  const int m = static_cast<int>(G.rows());  // eigenvalues ascending: the largest r of them
  for (int k = 0; k < r; ++k) t.sigma(k) = std::sqrt(std::max(0.0, eig.eigenvalues()(m - 1 - k)));
  if (eig.info() != Eigen::Success || !(t.sigma(r - 1) >= 1e-6 * t.sigma(0))) {
    const Eigen::JacobiSVD<Mat6N> svd(Js, vectors ? Eigen::ComputeFullU | Eigen::ComputeFullV : 0);
    t.sigma.head(r) = svd.singularValues().head(r);
    if (vectors) {
      t.U.leftCols(r) = svd.matrixU().leftCols(r);
      t.V = svd.matrixV().leftCols(r);
    }
    return t;
  }
  if (!vectors) return t;
  t.V.resize(nj, r);
  for (int k = 0; k < r; ++k) {
    const auto w = eig.eigenvectors().col(m - 1 - k);
    if (wide) {
      t.U.col(k) = w;
      t.V.col(k) = Js.transpose() * t.U.col(k) / t.sigma(k);
    } else {
      t.V.col(k) = w;
      t.U.col(k) = Js * t.V.col(k) / t.sigma(k);
    }
  }
  return t;
}

/// d sigma_k / dq (nj) of D B, from the singular vectors u_k, v_k of D B: (D u_k)^T [a_i, b_i]
/// with a_i = sum_{j<i} v_kj b_j (singularity_measure); [a, b] = [a_w x b_w; a_w x b_v + a_v x b_w].
VecN singular_value_gradient(const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& B,
                             const SingularTriplets& t, int k, double inv_length) {
  lie::Vec6 du = t.U.col(k);
  du.tail<3>() *= inv_length;  // D u
  const VecN v = t.V.col(k);
  const int nj = static_cast<int>(B.cols());
  VecN ds(nj);
  lie::Vec6 a = lie::Vec6::Zero();
  for (int i = 0; i < nj; ++i) {
    const lie::Vec3 aw = a.head<3>(), av = a.tail<3>();
    const lie::Vec3 bw = B.col(i).head<3>(), bv = B.col(i).tail<3>();
    ds(i) = du.head<3>().dot(aw.cross(bw)) + du.tail<3>().dot(aw.cross(bv) + av.cross(bw));
    a += v(i) * B.col(i);
  }
  return ds;
}

}  // namespace

double arm_length_scale(const model::RobotModel& model) {
  const lie::Vec3 p = model.home.translation();
  double L = 0.0;
  for (const auto& joint : model.joints) {
    if (joint.type != model::JointType::kRevolute) continue;
    const lie::Vec3 w = joint.screw.head<3>();
    const lie::Vec3 q = w.cross(joint.screw.tail<3>());  // the axis point nearest the origin
    L = std::max(L, (p - q).cross(w).norm());
  }
  // Below 1 mm the arm has no length to speak of: the linear rows are left in metres.
  return L >= 1e-3 ? L : 1.0;
}

Mat6N arm_body_jacobian(const model::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  Mat6N J = kinematics::arm_space_jacobian(model, q);
  const lie::SE3 base_T_ee = kinematics::arm_fk(model, q);
  for (int c = 0; c < J.cols(); ++c) J.col(c) = base_T_ee.adjoint_inv_apply(J.col(c));
  return J;
}

double singularity_measure(const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& B, double inv_length,
                           VecN* grad) {
  const int nj = static_cast<int>(B.cols());
  if (nj == 0) {
    if (grad != nullptr) grad->resize(0);
    return 0.0;
  }
  Mat6N Js = B;
  Js.bottomRows<3>() *= inv_length;
  const int k = std::min(6, nj) - 1;  // singular values are sorted in decreasing order
  const SingularTriplets t = singular_triplets(Js, gram_of(Js), grad != nullptr);
  if (grad != nullptr) *grad = singular_value_gradient(B, t, k, inv_length);
  return t.sigma(k);
}

double SingularityMargin::cost(const model::RobotModel& model, const VecN& u, const Mat6N* J_body, VecN* grad,
                               GaussNewtonFactor* gn) const {
  if (gn != nullptr) gn->resize(0, 0);
  if (!active()) return 0.0;
  const int nb = model.num_base(), nj = model.num_joints();
  if (nj == 0) return 0.0;
  Mat6N Js = J_body != nullptr ? Mat6N(J_body->rightCols(nj)) : arm_body_jacobian(model, u.tail(nj));
  const Mat6N B = Js;
  Js.bottomRows<3>() *= inv_length;
  const int r = std::min(6, nj);  // the singular values that can vanish
  // Every one of them above the margin (the usual case away from a singularity) iff the Gram
  // matrix of the smaller side less margin^2 I is positive definite: one Cholesky of at most 6 x 6
  // instead of an SVD (the same plans). Measured with the margin at weight 1000, against the SVD
  // alone in the same session: step_stats random --singularity 1000, median step 63 -> 43 us,
  // p90 533 -> 375 us, iteration histogram identical; on the paper runs (step_stats paper
  // --singularity 1000 --repeat 3) no change, as their arms sit at the margin, where the SVD
  // (62 % of the time there, perf) is still needed.
  const Gram G = gram_of(Js);
  {
    Gram shifted = G;
    shifted.diagonal().array() -= margin * margin;
    if (Eigen::LLT<Gram>(shifted).info() == Eigen::Success) return 0.0;
  }
  const bool derivatives = grad != nullptr || gn != nullptr;
  const SingularTriplets svd = singular_triplets(Js, G, derivatives);
  double value = 0.0;
  int active_count = 0;
  for (int k = 0; k < r; ++k) active_count += svd.sigma(k) < margin ? 1 : 0;
  if (active_count == 0) return 0.0;
  if (gn != nullptr) gn->setZero(nb + nj, active_count);
  int col = 0;
  for (int k = 0; k < r; ++k) {
    const double gap = margin - svd.sigma(k);
    if (!(gap > 0.0)) continue;
    value += 0.5 * weight * gap * gap;
    if (!derivatives) continue;
    const VecN ds = singular_value_gradient(B, svd, k, inv_length);
    if (grad != nullptr) grad->tail(nj) -= (weight * gap) * ds;
    if (gn != nullptr) gn->col(col++).tail(nj) = std::sqrt(weight) * ds;
  }
  return value;
}

MatN SingularityMargin::hessian(const model::RobotModel& model, const VecN& u) const {
  const int n = static_cast<int>(u.size());
  MatN K = MatN::Zero(n, n);
  if (!active()) return K;
  VecN g0 = VecN::Zero(n);
  cost(model, u, nullptr, &g0);
  for (int j = model.num_base(); j < n; ++j) {
    VecN up = u;
    up(j) += 1e-7 * (1.0 + std::abs(u(j)));
    VecN gp = VecN::Zero(n);
    cost(model, up, nullptr, &gp);
    K.col(j) = (gp - g0) / (up(j) - u(j));  // the representable step
  }
  const MatN Ks = 0.5 * (K + K.transpose());
  return Ks;
}

}  // namespace slithers::optim::detail
