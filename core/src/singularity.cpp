#include "singularity.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <vector>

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

/// Every singular value of Js above `margin`, for G = gram_of(Js): G - margin^2 I positive
/// definite (one Cholesky of at most 6 x 6).
bool all_above(const Gram& G, double margin) {
  Gram shifted = G;
  shifted.diagonal().array() -= margin * margin;
  return Eigen::LLT<Gram>(shifted).info() == Eigen::Success;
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
  if (all_above(G, margin)) return 0.0;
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

MatN SingularityMargin::hessian_by_differences(const model::RobotModel& model, const VecN& u) const {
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

MatN SingularityMargin::hessian(const model::RobotModel& model, const VecN& u) const {
  const int n = static_cast<int>(u.size());
  MatN H = MatN::Zero(n, n);
  if (!active()) return H;
  const int nj = model.num_joints();
  if (nj == 0) return H;
  const Mat6N B = arm_body_jacobian(model, u.tail(nj));
  Mat6N Js = B;
  Js.bottomRows<3>() *= inv_length;
  const Gram G = gram_of(Js);
  if (all_above(G, margin)) return H;
  const Eigen::SelfAdjointEigenSolver<Gram> eig(G);
  const int m = static_cast<int>(G.rows());
  const int r = std::min(6, nj);
  const auto& lambda = eig.eigenvalues();  // ascending; the largest r are the sigma_k^2
  // Where the squares carry too few digits (singular_triplets), differences of the gradient.
  if (eig.info() != Eigen::Success || !(lambda(m - r) > 0.0) ||
      !(std::sqrt(lambda(m - r)) >= 1e-6 * std::sqrt(std::max(lambda(m - 1), 0.0))))
    return hessian_by_differences(model, u);
  // F = sum_k phi(lambda_k(G)), phi(l) = 1/2 w (s0 - sqrt(l))^2 below s0^2 and 0 above: a spectral
  // function of the Gram matrix G (Js^T Js, or Js Js^T above 6 joints), whose Hessian is
  // (Daleckii-Krein)  H_ij = sum_k phi'(l_k) e_k^T G_ij e_k + sum_kl phi'[l_k, l_l] P^i_kl P^j_kl,
  // e_k its eigenvectors, P^i = E^T G_i E, phi'[a, b] the divided difference of phi' (phi'' where
  // a = b), so it stays finite where two singular values cross. The derivatives of the body
  // columns: d b_p / d q_i = [b_p, b_i] for i > p (singularity_measure), and so
  // d2 b_p / dq_i dq_j = [[b_p, b_j], b_i] (p < j) + [b_p, [b_i, b_j]] (i < j), for p < i.
  // [a, b] = ad(a) b by its cross products (lie::ad's 6 x 6 product rounds differently, and the
  // margin's plans on the differential-drive horizontal helix at dt 0.1 then take another branch).
  const auto bracket = [](const lie::Vec6& a, const lie::Vec6& b) {
    lie::Vec6 c;
    c.head<3>() = a.head<3>().cross(b.head<3>());
    c.tail<3>() = a.head<3>().cross(b.tail<3>()) + a.tail<3>().cross(b.head<3>());
    return c;
  };
  const auto scaled = [this](lie::Vec6 c) {
    c.tail<3>() *= inv_length;
    return c;
  };
  const auto dphi = [this](double l) {  // phi'(l)
    const double s = std::sqrt(std::max(l, 0.0));
    return s < margin ? -0.5 * weight * (margin / s - 1.0) : 0.0;
  };
  const auto d2phi = [this](double l) {  // phi''(l)
    const double s = std::sqrt(std::max(l, 0.0));
    return s < margin ? 0.25 * weight * margin / (s * s * s) : 0.0;
  };
  const bool wide = nj > 6;
  const auto& E = eig.eigenvectors();
  // Tall (nj <= 6): E = V, AE = Js V (column l: sigma_l u_l). Wide: E = U, AtE = Js^T U
  // (column l: sigma_l v_l). Per joint i, X_i = A_i V (tall) or Y_i = A_i^T U (wide), and P^i.
  using Mat66 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using MatJ6 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, model::kMaxVariables, 6>;
  std::vector<Mat66> P(static_cast<std::size_t>(nj));
  std::vector<MatJ6> XY(static_cast<std::size_t>(nj));
  Mat66 AE;    // tall: Js V (6 x m)
  MatJ6 AtE;   // wide: Js^T U (nj x m)
  if (wide) AtE = Js.transpose() * E; else AE = Js * E;
  for (int i = 0; i < nj; ++i) {
    auto& X = XY[static_cast<std::size_t>(i)];
    if (wide) {
      X.setZero(nj, m);  // row p < i: (D [b_p, b_i])^T U
      for (int p = 0; p < i; ++p) X.row(p) = scaled(bracket(B.col(p), B.col(i))).transpose() * E;
      P[static_cast<std::size_t>(i)] = X.transpose() * AtE;
    } else {
      X.resize(6, m);  // column l: D [a_i(v_l), b_i], a_i(v) = sum_{p<i} v_p b_p
      for (int l = 0; l < m; ++l) {
        lie::Vec6 a = lie::Vec6::Zero();
        for (int p = 0; p < i; ++p) a += E(p, l) * B.col(p);
        X.col(l) = scaled(bracket(a, B.col(i)));
      }
      P[static_cast<std::size_t>(i)] = X.transpose() * AE;
    }
    auto& Pi = P[static_cast<std::size_t>(i)];
    Pi += Pi.transpose().eval();
  }
  // Divided differences of phi' over the eigenvalue pairs (zero where neither is below s0^2).
  Mat66 Phi(m, m);
  const double s02 = margin * margin;
  for (int k = 0; k < m; ++k) {
    for (int l = 0; l < m; ++l) {
      const double a = lambda(k), b = lambda(l);
      if (a >= s02 && b >= s02) {
        Phi(k, l) = 0.0;
      } else if (std::abs(a - b) <= 1e-9 * std::max(a, b)) {
        Phi(k, l) = d2phi(0.5 * (a + b));
      } else {
        Phi(k, l) = (dphi(a) - dphi(b)) / (a - b);
      }
    }
  }
  // Wide: the Gram matrix has m = 6 eigenvalues, all singular values; tall: m = nj = r.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, model::kMaxVariables, model::kMaxVariables> Hj(nj, nj);
  for (int i = 0; i < nj; ++i)
    for (int j = 0; j <= i; ++j)
      Hj(i, j) = (Phi.array() * P[static_cast<std::size_t>(i)].array() * P[static_cast<std::size_t>(j)].array()).sum();
  // The explicit second-order part, for each singular value below the margin:
  // e_k^T G_ij e_k = 2 x_k . (A_ij w_k) + 2 X_i(:, k) . X_j(:, k), with (x_k, w_k) = (Js v_k, v_k)
  // tall, (u_k, Js^T u_k) wide, and A_ij w = D ([[a_min(i,j)(w), b_j], b_i] + [a_i(w), [b_i, b_j]] (i < j)).
  for (int k = 0; k < m; ++k) {
    const double f1 = dphi(lambda(k));
    if (f1 == 0.0) continue;
    lie::Vec6 x;
    VecN w(nj);
    if (wide) {
      x = E.col(k);
      w = AtE.col(k);
    } else {
      x = AE.col(k);
      w = E.col(k);
    }
    lie::Vec6 xd = x;
    xd.tail<3>() *= inv_length;  // x . (D c) = (D x) . c
    std::vector<lie::Vec6> a(static_cast<std::size_t>(nj) + 1, lie::Vec6::Zero());  // prefix sums a_p(w)
    for (int p = 0; p < nj; ++p) a[static_cast<std::size_t>(p) + 1] = a[static_cast<std::size_t>(p)] + w(p) * B.col(p);
    for (int i = 0; i < nj; ++i) {
      for (int j = 0; j <= i; ++j) {
        // j <= i: min(i, j) = j, and the second term is absent (it needs i < j).
        const lie::Vec6 Aw = bracket(bracket(a[static_cast<std::size_t>(j)], B.col(j)), B.col(i));
        const double explicit_part = 2.0 * xd.dot(Aw) + 2.0 * XY[static_cast<std::size_t>(i)].col(k).dot(XY[static_cast<std::size_t>(j)].col(k));
        Hj(i, j) += f1 * explicit_part;
      }
    }
  }
  Hj.triangularView<Eigen::StrictlyUpper>() = Hj.transpose();
  H.bottomRightCorner(nj, nj) = Hj;
  return H;
}

}  // namespace slithers::optim::detail
