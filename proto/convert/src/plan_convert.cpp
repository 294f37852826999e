#include "slithers/convert/convert.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "fields.hpp"

namespace slithers::convert {

using detail::join;
using detail::invalid;
using detail::vector_from_proto;
using detail::vector_to_proto;

// ----- planning inputs -----

v1::PlannerOptions to_proto(const optim::PlannerOptions& o) {
  v1::PlannerOptions out;
  out.set_dt(o.dt);
  vector_to_proto(o.lambda_e, out.mutable_lambda_e());
  vector_to_proto(o.lambda_v, out.mutable_lambda_v());
  vector_to_proto(o.lambda_p, out.mutable_lambda_p());
  vector_to_proto(o.posture, out.mutable_posture());
  out.set_lambda_j(o.lambda_j);
  out.set_error_model(to_proto(o.error_model));
  out.set_algorithm(to_proto(o.algorithm));
  out.set_tolerance(o.tolerance);
  out.set_max_iterations(o.max_iterations);
  out.set_lookahead(o.lookahead);
  out.set_singularity_weight(o.singularity_weight);
  out.set_singularity_margin(o.singularity_margin);
  return out;
}

Result<optim::ResolvedOptions> options_from_proto(const v1::PlannerOptions& po, const model::RobotModel& model,
                                                  std::string_view field, double default_dt,
                                                  const optim::State* start) {
  // Shape only (how many values, which enum): optim::resolve() checks the values, once.
  optim::PlannerOptions o;
  o.dt = po.has_dt() ? po.dt() : default_dt;
  if (po.lambda_e_size() != 0) {
    if (po.lambda_e_size() != 6) {
      return invalid(join(field, "lambda_e"), fmt::format("expected 6 values [rx, ry, rz, x, y, z] or none, got {}",
                                                          po.lambda_e_size()));
    }
    o.lambda_e = Eigen::Map<const lie::Vec6>(po.lambda_e().data());
  }
  const auto per_variable = [&](const google::protobuf::RepeatedField<double>& values, std::string_view name,
                                Eigen::VectorXd& target) -> Status {
    if (values.empty()) return Status::Ok();
    if (values.size() != model.num_variables()) {
      return invalid(join(field, name), fmt::format("expected {} values (one per variable of '{}') or none, got {}",
                                                    model.num_variables(), model.name, values.size()));
    }
    target = Eigen::Map<const Eigen::VectorXd>(values.data(), values.size());
    return Status::Ok();
  };
  if (auto s = per_variable(po.lambda_v(), "lambda_v", o.lambda_v); !s) return s.error();
  if (auto s = per_variable(po.lambda_p(), "lambda_p", o.lambda_p); !s) return s.error();
  if (auto s = per_variable(po.posture(), "posture", o.posture); !s) return s.error();
  if (po.has_lambda_j()) o.lambda_j = po.lambda_j();
  switch (po.error_model()) {
    case v1::ERROR_MODEL_UNSPECIFIED: break;
    case v1::ERROR_MODEL_GEODESIC: o.error_model = optim::ErrorModel::kGeodesic; break;
    case v1::ERROR_MODEL_PAPER: o.error_model = optim::ErrorModel::kPaper; break;
    default:
      return invalid(join(field, "error_model"), fmt::format("unknown error model {}", static_cast<int>(po.error_model())));
  }
  switch (po.algorithm()) {
    case v1::ALGORITHM_UNSPECIFIED: break;
    case v1::ALGORITHM_NEWTON: o.algorithm = optim::Algorithm::kNewton; break;
    case v1::ALGORITHM_NLOPT_SLSQP: o.algorithm = optim::Algorithm::kNloptSlsqp; break;
    case v1::ALGORITHM_NLOPT_LBFGS: o.algorithm = optim::Algorithm::kNloptLbfgs; break;
    case v1::ALGORITHM_NLOPT_MMA: o.algorithm = optim::Algorithm::kNloptMma; break;
    case v1::ALGORITHM_NLOPT_CCSAQ: o.algorithm = optim::Algorithm::kNloptCcsaq; break;
    default:
      return invalid(join(field, "algorithm"), fmt::format("unknown algorithm {}", static_cast<int>(po.algorithm())));
  }
  if (po.has_tolerance()) o.tolerance = po.tolerance();
  if (po.has_max_iterations()) o.max_iterations = po.max_iterations();
  if (po.has_lookahead()) o.lookahead = po.lookahead();
  if (po.has_singularity_weight()) o.singularity_weight = po.singularity_weight();
  if (po.has_singularity_margin()) o.singularity_margin = po.singularity_margin();
  auto resolved = optim::resolve(o, model, start);
  if (!resolved) return within(std::move(resolved).error(), field);
  return resolved;
}

v1::State to_proto(const optim::State& state) {
  v1::State out;
  to_proto(state.world_T_base, out.mutable_base_pose());
  vector_to_proto(state.u, out.mutable_u());
  return out;
}

Result<optim::State> state_from_proto(const v1::State& ps, const model::RobotModel& model, std::string_view field) {
  if (!ps.has_base_pose()) return invalid(join(field, "base_pose"), "required (world_T_base)");
  auto base = pose_from_proto(ps.base_pose(), join(field, "base_pose"));
  if (!base) return std::move(base).error();
  if (ps.u_size() != model.num_variables()) {
    return invalid(join(field, "u"), fmt::format("expected {} values (one per variable of '{}'), got {}",
                                                 model.num_variables(), model.name, ps.u_size()));
  }
  auto u = vector_from_proto(ps.u(), join(field, "u"));
  if (!u) return std::move(u).error();
  optim::State s{*base, *u};
  if (auto st = optim::validate(s, model); !st) return within(st.error(), field);
  return s;
}

double default_dt(const v1::PathSpec& path) {
  // An invalid generator dt is reported by path_from_proto as path.generator.dt, invalid times
  // of an explicit path as path.poses.poses[i].t.
  if (path.has_generator() && path.generator().has_dt() && path.generator().dt() > 0.0 &&
      path.generator().dt() <= path::kMaxStepDuration) {
    return path.generator().dt();
  }
  if (path.has_poses() && path.poses().poses_size() >= 2) {
    return path::first_step_duration(path.poses().poses(0).t(), path.poses().poses(1).t());
  }
  return path::kDefaultStepDuration;
}

Result<path::Path> path_from_proto(const v1::PathSpec& ps, double options_dt, std::size_t max_length,
                                   std::string_view field) {
  switch (ps.kind_case()) {
    case v1::PathSpec::kPoses: {
      const std::string pf = join(field, "poses.poses");
      const auto& poses = ps.poses().poses();
      if (poses.empty()) return invalid(pf, "must contain at least one pose, got 0");
      if (static_cast<std::size_t>(poses.size()) > max_length) {
        return Error{Code::kResourceExhausted,
                     fmt::format("{}: {} poses, more than the server's limit of {}", pf, poses.size(), max_length)};
      }
      path::Path out;
      out.reserve(static_cast<std::size_t>(poses.size()));
      for (int i = 0; i < poses.size(); ++i) {
        const std::string f = fmt::format("{}[{}]", pf, i);
        const auto& tp = poses[i];
        if (!tp.has_pose()) return invalid(f + ".pose", "required");
        auto pose = pose_from_proto(tp.pose(), f + ".pose");
        if (!pose) return std::move(pose).error();
        out.push_back({tp.t(), *pose});
      }
      if (auto s = path::validate(out); !s) return within(s.error(), pf);
      return out;
    }
    case v1::PathSpec::kGenerator: {
      const auto& g = ps.generator();
      const std::string gf = join(field, "generator");
      // Shape here; path::generate() checks the values.
      path::GeneratorParams params;
      params.dt = g.has_dt() ? g.dt() : options_dt;
      if (g.has_duration()) params.duration = g.duration();
      if (g.has_a()) params.a = g.a();
      if (g.has_b()) params.b = g.b();
      // The server's limit is a resource limit, not a bad value (a non-finite count is left to generate()).
      const double samples = std::round(params.duration / params.dt);
      if (std::isfinite(samples) && samples > static_cast<double>(max_length)) {
        return Error{Code::kResourceExhausted,
                     fmt::format("{}: duration / dt = {} samples, more than the server's limit of {}", gf, samples,
                                 max_length)};
      }
      auto path = path::generate(g.name(), params, max_length);
      if (!path) return within(std::move(path).error(), gf);
      return path;
    }
    case v1::PathSpec::KIND_NOT_SET: break;
  }
  return invalid(field, "required: set poses (explicit timed poses) or generator");
}

void to_proto(const path::TimedPose& pose, v1::TimedPose* out) {
  out->set_t(pose.t);
  to_proto(pose.pose, out->mutable_pose());
}

}  // namespace slithers::convert
