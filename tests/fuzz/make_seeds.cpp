/// @file make_seeds.cpp
/// Writes the generated seed corpora of the fuzz targets (README.md):
///   slithers_fuzz_make_seeds OUT_DIR [URDF_FILE...]
/// OUT_DIR/<target>/<name> for path_csv (the three generators), trajectory_csv (a few planned
/// steps per built-in model), urdf (each URDF_FILE behind several option prefixes) and, when the
/// service is built, model_json (the built-ins as repository files) and requests (serialized
/// Plan / Track / PutRobot requests of the built-ins, generated and explicit paths, the URDFs).
/// Deterministic: the same build writes the same files.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "slithers/core/io/path_csv.hpp"
#include "slithers/core/io/trajectory_csv.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#ifdef SLITHERS_FUZZ_HAVE_CONVERT
#include "slithers/convert/convert.hpp"
#endif

namespace {

namespace fs = std::filesystem;
using namespace slithers;

fs::path g_out;
int g_count = 0;

void write(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = g_out / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
  ++g_count;
}

std::string read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

path::Path short_path(const std::string& generator, double duration = 1.0) {
  path::GeneratorParams p;
  p.duration = duration;
  return path::generate(generator, p).value();
}

void path_seeds() {
  for (const auto& g : path::generator_names()) {
    std::ostringstream out;
    io::write_path(out, short_path(g, 2.0));
    write("path_csv", g + ".csv", out.str());
  }
}

void trajectory_seeds() {
  const auto names = model::builtin_model_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    auto m = model::make_shared_model(model::builtin_model(names[i]).value()).value();
    const std::string g = path::generator_names()[i % path::generator_names().size()];
    auto steps = optim::plan_all(m, short_path(g, 0.5), {}, optim::zero_state(*m)).value();
    std::ostringstream out;
    out << static_cast<char>(i);
    io::write_trajectory_header(out, *m);
    for (const auto& s : steps) io::write_trajectory_row(out, s, *m);
    write("trajectory_csv", names[i] + ".csv", out.str());
  }
}

/// Option prefixes of fuzz_urdf.cpp: flags, base_link choice, tip_link choice.
const std::vector<std::string>& urdf_prefixes() {
  static const std::vector<std::string> p = {
      std::string("\x00\x00\x00", 3), std::string("\x01\x00\x00", 3), std::string("\x06\x00\x00", 3),
      std::string("\x35\x00\x00", 3), std::string("\x02\x01\x00", 3), std::string("\x00\x02\x07", 3),
      std::string("\x0d\x00\x00", 3)};
  return p;
}

void urdf_seeds(const std::vector<fs::path>& files) {
  for (const auto& f : files) {
    const std::string text = read(f);
    for (std::size_t i = 0; i < urdf_prefixes().size(); ++i) {
      write("urdf", f.stem().string() + "." + std::to_string(i), urdf_prefixes()[i] + text);
    }
  }
}

#ifdef SLITHERS_FUZZ_HAVE_CONVERT

void model_json_seeds() {
  for (const auto& name : model::builtin_model_names()) {
    write("model_json", name + ".json", convert::model_to_json(convert::to_proto(model::builtin_model(name).value())));
  }
}

/// Kind byte of fuzz_requests.cpp + the message.
void request(const std::string& name, char kind, const google::protobuf::MessageLite& msg) {
  // Appending (not operator+ of two temporaries) also avoids g++ 12's false -Wrestrict at -O3.
  std::string bytes(1, kind);
  bytes.append(msg.SerializeAsString());
  write("requests", name, bytes);
}

std::string framed(const google::protobuf::MessageLite& msg) {
  const std::string bytes = msg.SerializeAsString();
  const auto n = bytes.size();
  std::string out{static_cast<char>(n & 0xff), static_cast<char>((n >> 8) & 0xff)};
  out.append(bytes);
  return out;
}

void request_seeds(const std::vector<fs::path>& urdf_files) {
  const auto names = model::builtin_model_names();
  const auto generators = path::generator_names();
  int algorithm = 1;
  for (const auto& robot : names) {
    const model::RobotModel m = model::builtin_model(robot).value();
    for (const auto& g : generators) {
      v1::PlanRequest req;
      req.set_robot_name(robot);
      auto* gen = req.mutable_path()->mutable_generator();
      gen->set_name(g);
      gen->set_duration(1.0);
      gen->set_dt(0.1);
      req.mutable_options()->set_algorithm(static_cast<v1::Algorithm>(algorithm));
      algorithm = algorithm % 5 + 1;
      req.set_request_id("seed-" + robot + "-" + g);
      request("plan." + robot + "." + g, 0, req);
    }
    // Inline model, explicit poses, every option set, a start state.
    v1::PlanRequest req;
    *req.mutable_model() = convert::to_proto(m);
    for (const auto& p : short_path("sine", 0.3)) convert::to_proto(p, req.mutable_path()->mutable_poses()->add_poses());
    optim::PlannerOptions options;
    options.lambda_j = 1e-4;
    options.error_model = optim::ErrorModel::kPaper;
    *req.mutable_options() = convert::to_proto(optim::resolve(options, m).value());
    *req.mutable_start() = convert::to_proto(optim::zero_state(m));
    req.set_steady_start(0.1);
    req.set_max_steps_per_message(4);
    request("plan." + robot + ".inline", 0, req);

    v1::TrackRequest track;
    track.mutable_start()->set_robot_name(robot);
    request("track." + robot, 1, track);
    v1::TrackRequest inline_track;
    *inline_track.mutable_start()->mutable_model() = convert::to_proto(m);
    *inline_track.mutable_start()->mutable_start() = convert::to_proto(optim::zero_state(m));
    request("track." + robot + ".inline", 1, inline_track);

    // A session: start, a goal, a goal with a measured state and its own dt.
    const auto goals = short_path("horizontal_helix", 0.3);
    v1::TrackRequest g1, g2;
    g1.mutable_goal()->set_t(goals[0].t);
    convert::to_proto(goals[0].pose, g1.mutable_goal()->mutable_goal());
    g2.mutable_goal()->set_t(goals[1].t);
    g2.mutable_goal()->set_dt(0.05);
    convert::to_proto(goals[1].pose, g2.mutable_goal()->mutable_goal());
    *g2.mutable_goal()->mutable_measured() = convert::to_proto(optim::zero_state(m));
    write("requests", "session." + robot, std::string(1, 3) + framed(track) + framed(g1) + framed(g2));
    // A lookahead session: each goal with the goals after it as its preview.
    v1::TrackRequest look = track;
    look.mutable_start()->mutable_options()->set_lookahead(3);
    std::string frames = framed(look);
    for (std::size_t i = 0; i < goals.size(); ++i) {
      v1::TrackRequest g;
      g.mutable_goal()->set_t(goals[i].t);
      convert::to_proto(goals[i].pose, g.mutable_goal()->mutable_goal());
      for (std::size_t j = i + 1; j < goals.size(); ++j) {
        auto* p = g.mutable_goal()->add_preview();
        p->set_t(goals[j].t);
        convert::to_proto(goals[j].pose, p->mutable_pose());
      }
      frames += framed(g);
    }
    write("requests", "session.lookahead." + robot, std::string(1, 3) + frames);

    v1::PutRobotRequest put;
    *put.mutable_model() = convert::to_proto(m);
    put.mutable_model()->set_name("my_" + robot);
    request("put." + robot, 2, put);
  }
  for (const auto& f : urdf_files) {
    v1::PutRobotRequest put;
    put.mutable_urdf()->set_text(read(f));
    put.mutable_urdf()->set_name("urdf_" + f.stem().string());
    request("put.urdf." + f.stem().string(), 2, put);
    put.mutable_urdf()->set_base_kind(v1::BASE_KIND_HOLONOMIC);
    put.mutable_urdf()->add_base_max_acceleration(1.0);
    put.mutable_urdf()->add_base_max_acceleration(2.0);
    put.mutable_urdf()->add_base_max_acceleration(3.0);
    put.mutable_urdf()->set_description("holonomic import");
    request("put.urdf." + f.stem().string() + ".holonomic", 2, put);
  }
}

#endif

}  // namespace

/// Structure-aware seeds of deep nesting for fuzz_urdf (the bound is 1000 levels; issue 15): each
/// shape at 999 and 1001 levels, so that mutations land on both sides of it. Shapes: plain
/// elements, '/>' and '</a>' inside quoted values, markup inside comments and CDATA, a DOCTYPE
/// and a processing instruction that tinyxml ends at their first '>', and a UTF-8 lead byte
/// that takes the closing quote with it (UTF-8 mode by declaration and by byte order mark).
void deep_nesting_seeds() {
  const struct {
    const char* name;
    const char* prolog;
    const char* open;
    const char* close;
  } shapes[] = {
      {"plain", "", "<a>", "</a>"},
      {"slash_gt_in_value", "", "<a x=\"/>\">", "</a>"},
      {"slash_gt_in_single_quotes", "", "<a x='/>'>", "</a>"},
      {"end_tag_in_value", "", "<a x=\"</a>\" y='>'>", "</a>"},
      {"comment_and_cdata", "", "<a><!-- <b> --><![CDATA[<c>]]>", "</a>"},
      {"doctype_subset", "<!DOCTYPE robot [ <!ENTITY e \"x>", "<a>", "</a>"},
      {"processing_instruction", "<?pi x=\"a>", "<a>", "</a>"},
      {"utf8_lead_byte", "<?xml version=\"1.0\" encoding=\"UTF-8\"?>", "<a x=\"\xC3\"/>\">", "</a>"},
      {"utf8_bom_lead_byte", "\xEF\xBB\xBF", "<a x=\"\xF0\"/>\">", "</a>"},
      {"char_ref_across_quote", "", "<a x=\"&#x\"/>x1;\">", "</a>"},
  };
  for (const auto& s : shapes) {
    for (const int n : {999, 1001}) {
      std::string xml = std::string(s.prolog) + R"(<robot name="deep"><link name="base"/>)";
      for (int i = 0; i < n; ++i) xml += s.open;
      for (int i = 0; i < n; ++i) xml += s.close;
      xml += "</robot>";
      write("urdf", std::string("deep_") + s.name + "." + std::to_string(n), urdf_prefixes()[0] + xml);
    }
  }
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [URDF_FILE...]\n", argv[0]);
    return 2;
  }
  g_out = argv[1];
  std::vector<fs::path> urdf_files;
  for (int i = 2; i < argc; ++i) urdf_files.emplace_back(argv[i]);
  path_seeds();
  trajectory_seeds();
  urdf_seeds(urdf_files);
  deep_nesting_seeds();
#ifdef SLITHERS_FUZZ_HAVE_CONVERT
  model_json_seeds();
  request_seeds(urdf_files);
#endif
  std::printf("make_seeds: %d seeds in %s\n", g_count, g_out.c_str());
  return 0;
}
