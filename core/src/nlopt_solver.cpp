// NLopt backends. Every algorithm minimises the same smoothed exact penalty
//   f(u) + sqrt(||c(u)||^2 + eps^2) - eps,  lower <= u <= upper,
// with analytic gradients. eps is small enough that a reachable goal is met to ~eps * |z| / W
// (z: the multiplier), far below the step tolerance scale of the reports. NLopt's exceptions are
// caught here and nowhere else.

#include <nlopt.hpp>

#include <cmath>
#include <exception>
#include <vector>

#include "planner_problem.hpp"

namespace slithers::optim::detail {

namespace {

constexpr double kSmoothing = 1e-7;

struct Context {
  const StepProblem* p;
  kinematics::StepKinematics kin;
  int evaluations = 0;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  const StepProblem& p = *ctx->p;
  ++ctx->evaluations;
  const VecN u = Eigen::Map<const Eigen::VectorXd>(x, static_cast<Eigen::Index>(n));
  lie::Vec6 e;
  Mat6N J;
  p.error_and_jacobian(u, ctx->kin, e, J);
  const lie::Vec6 c = p.weights.asDiagonal() * e;
  const double s = std::sqrt(c.squaredNorm() + kSmoothing * kSmoothing);
  if (grad != nullptr) {
    VecN g = p.grad_f(u, &ctx->kin.J_body);
    g.noalias() += (p.weights.asDiagonal() * J).transpose() * (c / s);
    Eigen::Map<Eigen::VectorXd>(grad, static_cast<Eigen::Index>(n)) = g;
  }
  return p.f(u) + s - kSmoothing;
}

nlopt::algorithm to_nlopt(Algorithm a) {
  switch (a) {
    case Algorithm::kNloptSlsqp: return nlopt::LD_SLSQP;
    case Algorithm::kNloptLbfgs: return nlopt::LD_LBFGS;
    case Algorithm::kNloptMma: return nlopt::LD_MMA;
    case Algorithm::kNloptCcsaq: return nlopt::LD_CCSAQ;
    case Algorithm::kNewton: break;
  }
  return nlopt::LD_SLSQP;
}

}  // namespace

SolveOutcome solve_nlopt(const StepProblem& p, const VecN& u0, Algorithm algorithm) {
  SolveOutcome out;
  const auto n = static_cast<unsigned>(p.n());
  std::vector<double> x(n), lb(n), ub(n);
  const VecN start = p.clamp(u0);
  for (unsigned i = 0; i < n; ++i) {
    x[i] = start(i);
    lb[i] = p.lower(i);
    ub[i] = p.upper(i);
  }
  Context ctx{&p, {}, 0};
  try {
    nlopt::opt opt(to_nlopt(algorithm), n);
    opt.set_lower_bounds(lb);
    opt.set_upper_bounds(ub);
    opt.set_min_objective(objective, &ctx);
    opt.set_xtol_abs(1e-12);
    opt.set_ftol_abs(1e-15);
    opt.set_maxeval(p.max_iterations);
    double fval = 0.0;
    const nlopt::result r = opt.optimize(x, fval);
    out.status = r == nlopt::MAXEVAL_REACHED ? StepStatus::kMaxIterations : StepStatus::kConverged;
  } catch (const nlopt::roundoff_limited&) {
    out.status = StepStatus::kConverged;  // x holds the best point found
  } catch (const std::exception&) {
    out.status = StepStatus::kFailed;
  }
  out.u = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(n));
  out.iterations = ctx.evaluations;
  if (!out.u.allFinite()) {
    out.u = start;
    out.status = StepStatus::kFailed;
    return out;
  }
  const lie::Vec6 e = p.error(out.u);
  if (out.status != StepStatus::kFailed) {
    if (e.lpNorm<Eigen::Infinity>() <= p.tolerance)
      out.status = StepStatus::kConverged;
    else if (out.status == StepStatus::kConverged)
      out.status = StepStatus::kBestEffort;
  }
  return out;
}

}  // namespace slithers::optim::detail
