#pragma once
/// @file trajectory_csv.hpp
/// The trajectory CSV every tool writes, one row per solved step, header row:
///   step,t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,<one column per model variable>,
///   ee_x,ee_y,ee_z,ee_qw,ee_qx,ee_qy,ee_qz,goal_x,goal_y,goal_z,goal_qw,goal_qx,goal_qy,goal_qz,
///   pos_err_m,rot_err_rad,solve_time_us,iterations,status,active_bounds,start_outside,
///   singular_value_ratio
/// Base pose: the mobile base in the world after the step. Quaternions Hamilton, w first, w >= 0.
/// Numbers with 17 significant digits (round-trip exact).
/// active_bounds: the variables at a side of the step's box (StepResult::active_bounds), as
///   `<variable>:<position|velocity|acceleration>:<lower|upper>` joined by ';', empty for none.
/// start_outside: the start/measured state's variables outside their bounds
///   (StepResult::start_outside), as `<variable>:<position|velocity>:<amount>` joined by ';'.
/// singular_value_ratio: StepResult::singular_value_ratio, empty for a converged step.
/// The last three columns came later: a file without them (or without the last) reads as steps
/// without that information; columns after them (a later writer's) are ignored.

#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/step.hpp"
#include "slithers/core/result.hpp"

namespace slithers::io {

std::vector<std::string> trajectory_columns(const model::RobotModel& model);
void write_trajectory_header(std::ostream& out, const model::RobotModel& model);
void write_trajectory_row(std::ostream& out, const optim::StepResult& step, const model::RobotModel& model);

/// The `active_bounds` and `start_outside` cell texts (variable names from `model`; null or an
/// index out of range: "u<i>"). Also what the CLI prints for a step.
std::string format_active_bounds(const std::vector<optim::ActiveBound>& bounds, const model::RobotModel* model);
std::string format_state_excess(const std::vector<optim::StateExcess>& excess, const model::RobotModel* model);

/// Reads a trajectory CSV written for `model` (checks the header names the model's variables).
/// Errors name the line and column.
Result<std::vector<optim::StepResult>> read_trajectory(std::istream& in, const model::RobotModel& model,
                                                       std::string_view source_name = "<input>");
/// read_trajectory on the file `file_path` (io::read_file: NOT_FOUND for a missing file).
Result<std::vector<optim::StepResult>> read_trajectory_file(const std::string& file_path,
                                                            const model::RobotModel& model);

}  // namespace slithers::io
