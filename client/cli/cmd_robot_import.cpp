// slithers robot import FILE.urdf: upload a URDF for the server to import, or with --output
// convert it locally (core's importer, no server) to a model file.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"
#include "robot_models.hpp"
#include "slithers/core/model/urdf.hpp"

namespace slithers::cli {
namespace {

struct ImportFlags {
  std::string file, name, base_link, tip_link, base_kind = "fixed", base_limits, base_max_accel, description,
      output;
};

int robot_import(const Context& ctx, const ImportFlags& f) {
  model::UrdfImportOptions opts;
  opts.name = f.name;
  opts.base_link = f.base_link;
  opts.tip_link = f.tip_link;
  auto kind = model::parse_base_kind(f.base_kind);
  if (!kind) return usage_error(Error{kind.error().code, "--base-kind: " + kind.error().message});
  opts.base_kind = *kind;
  // Syntax and counts only: the importer (core here, convert on the server) checks the values.
  const int nb = model::base_variable_count(opts.base_kind);
  const std::string for_base = fmt::format("for a {} base", model::to_string(opts.base_kind));
  if (!f.base_limits.empty()) {
    auto iv = parse_intervals(f.base_limits, "--base-limits", nb, for_base);
    if (!iv) return usage_error(iv.error());
    opts.base_velocity = std::move(iv).value();
  }
  if (!f.base_max_accel.empty()) {
    auto a = parse_list(f.base_max_accel, "--base-max-accel", nb, for_base);
    if (!a) return usage_error(a.error());
    opts.base_max_acceleration = std::move(a).value();
  }
  auto text = read_text_file(f.file);
  if (!text) return report_file_error(text.error());

  if (!f.output.empty()) {
    // Local conversion with the core importer: no server involved.
    auto m = model::load_urdf(*text, opts);
    if (!m) {
      std::cerr << "slithers: error: " << f.file << ": " << m.error().message << "\n";
      return kExitBadFile;
    }
    if (!f.description.empty()) m->description = f.description;
    if (Status s = model::validate(*m); !s) {
      std::cerr << "slithers: error: " << f.file << ": imported model is invalid: " << s.error().message << "\n";
      return kExitBadFile;
    }
    if (Status s = write_text_file(f.output, model_json(*m)); !s) {
      std::cerr << "slithers: error: " << s.error().message << "\n";
      return kExitFailure;
    }
    std::cout << fmt::format("wrote model '{}' ({} base, {} variables, {} joints) to {}\n", m->name,
                             model::to_string(m->base_kind), m->num_variables(), m->num_joints(), f.output);
    return kExitOk;
  }
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto r = c->put_robot_urdf(*text, opts, f.description);
  if (!r) return report_error(fmt::format("robot import {}", f.file), r.error(), ctx.global.server);
  std::cout << fmt::format("{} robot '{}' from {} ({} base, {} variables, {} joints)\n",
                           r->created ? "created" : "replaced", r->model.name, f.file,
                           model::to_string(r->model.base_kind), r->model.num_variables(), r->model.num_joints());
  return kExitOk;
}

}  // namespace

void add_robot_import_command(CLI::App& robot, Context& ctx) {
  auto f = std::make_shared<ImportFlags>();
  auto* cmd = robot.add_subcommand(
      "import", "Import a URDF: upload it to the server, or with --output convert it locally to a model file");
  cmd->add_option("FILE", f->file, "URDF file")->required();
  cmd->add_option("--name", f->name, "Model name (default: the URDF robot's name)");
  cmd->add_option("--base-link", f->base_link, "Frame of the mobile base, where the arm chain starts (default: root)");
  cmd->add_option("--tip-link", f->tip_link, "End-effector link (default: end of the longest chain)");
  cmd->add_option("--base-kind", f->base_kind, "Mobile base kind")
      ->capture_default_str()
      ->check(CLI::IsMember({"fixed", "differential_drive", "holonomic"}));
  cmd->add_option("--base-limits", f->base_limits,
                  "Base velocity bounds LO:HI per base variable, (omega,v) or (omega,vx,vy); X means -X:X");
  cmd->add_option("--base-max-accel", f->base_max_accel, "Base acceleration bounds, one per base variable");
  cmd->add_option("--description", f->description, "Description stored with the model");
  cmd->add_option("--output,-o", f->output, "Write the model file here (local conversion, no server)");
  on_run(*cmd, ctx, [&ctx, f] { return robot_import(ctx, *f); });
}

}  // namespace slithers::cli
