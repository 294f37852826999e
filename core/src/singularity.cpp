#include "singularity.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace slithers::optim::detail {

namespace {

/// d sigma_k / dq (nj) of D B, from the SVD of D B with full U and V: (D u_k)^T [a_i, b_i] with
/// a_i = sum_{j<i} v_kj b_j (singularity_measure); [a, b] = [a_w x b_w; a_w x b_v + a_v x b_w].
VecN singular_value_gradient(const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& B,
                             const Eigen::JacobiSVD<Mat6N>& svd, int k, double inv_length) {
  lie::Vec6 du = svd.matrixU().col(k);
  du.tail<3>() *= inv_length;  // D u
  const VecN v = svd.matrixV().col(k);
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
  if (grad == nullptr) return Eigen::JacobiSVD<Mat6N>(Js).singularValues()(k);
  const Eigen::JacobiSVD<Mat6N> svd(Js, Eigen::ComputeFullU | Eigen::ComputeFullV);
  *grad = singular_value_gradient(B, svd, k, inv_length);
  return svd.singularValues()(k);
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
  {
    MatN gram = nj <= 6 ? MatN(Js.transpose() * Js) : MatN(Js * Js.transpose());
    gram.diagonal().array() -= margin * margin;
    if (Eigen::LLT<MatN>(gram).info() == Eigen::Success) return 0.0;
  }
  const bool derivatives = grad != nullptr || gn != nullptr;
  Eigen::JacobiSVD<Mat6N> svd;
  svd.compute(Js, derivatives ? Eigen::ComputeFullU | Eigen::ComputeFullV : 0);
  double value = 0.0;
  int active_count = 0;
  for (int k = 0; k < r; ++k) active_count += svd.singularValues()(k) < margin ? 1 : 0;
  if (active_count == 0) return 0.0;
  if (gn != nullptr) gn->setZero(nb + nj, active_count);
  int col = 0;
  for (int k = 0; k < r; ++k) {
    const double gap = margin - svd.singularValues()(k);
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
