// slithers-load: N clients, each on its own channel (its own TCP connection), stream Plan calls
// back to back against a slithers-server for a given time, then report throughput, per-step
// latency, failures by status code and (with --server-pid) the server's memory.
//
// Definitions (printed with the figures):
//  - inter-step gap: client-observed time between two consecutive step-carrying PlanResponse
//    messages of the same call (with --steps-per-message 1, the default, one message = one step).
//    It includes the server's solve, its queue, gRPC, the kernel and this client's scheduling.
//  - time to first step: from just before the client starts the Plan call to the arrival of its
//    first step (connection already established; includes request validation and the first solve).
//  - call time: from the start of a Plan call to its OK status, for calls inside the window;
//    call time / steps per call is the mean time a step takes within a stream under this load.
//  - measured window: [warm-up, duration]. Steps and latencies count when they arrive inside it;
//    call outcomes count over the whole run (a failure during warm-up is still a failure).
//  - server memory: VmRSS and VmHWM of /proc/PID/status, sampled every second. "after warm-up" is
//    the median of the first samples at or after the end of warm-up, "end" the median of the last
//    samples before the duration ran out (10 samples each, or a tenth of the samples after warm-up
//    if that is fewer, but at least 3; single samples jump with transient buffers), growth = (end - after
//    warm-up) / after warm-up. The trend is the least-squares slope
//    of the samples after warm-up (KiB per minute), a leak indicator less noisy than two points.
//
// Exit codes: 0 all calls ok and memory within the limit; 1 a call failed (status not allowed by
// --allow-code, or a broken stream: steps out of order, missing, or no summary last); 2 server
// memory grew more than --max-rss-growth-percent after warm-up, or the server process vanished;
// 3 nothing was measured (no call completed); 64 bad command line.
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "slithers/v1/planner.grpc.pb.h"

namespace {

namespace v1 = ::slithers::v1;
using Clock = std::chrono::steady_clock;

constexpr int kUsageExit = 64;

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

struct Options {
  std::string target;
  int clients = 0;
  double duration_s = 0.0;
  std::optional<double> warmup_s;
  std::string robot = "husky_ur5e";
  std::vector<std::string> paths = {"vertical_helix", "sine", "horizontal_helix"};
  double path_seconds = 30.0;  // 300 steps at dt 0.1
  double dt = 0.1;
  unsigned steps_per_message = 1;
  double call_timeout_s = 300.0;
  long server_pid = 0;
  std::string json_file;
  double max_rss_growth_percent = 20.0;
  std::set<std::string> allowed_codes;
  double progress_s = 10.0;
};

constexpr const char* kUsage =
    R"(usage: slithers-load --target HOST:PORT --clients N --duration SECONDS [options]

Streams Plan calls back to back from N clients (one channel each) for SECONDS, then prints
throughput, per-step latency (inter-step gap and time to first step), call outcomes by status
code and, with --server-pid, the server's memory. Exit 0 when every call succeeded and memory
stayed within the limit.

  --target HOST:PORT             server address (required)
  --clients N                    concurrent clients, 1..4096 (required)
  --duration SECONDS             length of the run, > 0 (required)
  --warmup SECONDS               excluded from throughput/latency and the memory baseline;
                                 0 <= warm-up < duration (default: min(10, duration / 4))
  --robot NAME                   hosted robot (default husky_ur5e)
  --path GENERATOR               vertical_helix, sine or horizontal_helix; repeat or comma-separate
                                 for several (default: all three, rotated per call)
  --path-seconds SECONDS         path length (default 30 -> 300 steps at --dt 0.1)
  --dt SECONDS                   sampling step of the path (default 0.1)
  --steps-per-message N          PlanRequest.max_steps_per_message, 1..256 (default 1)
  --call-timeout SECONDS         deadline of each Plan call (default 300)
  --server-pid PID               sample /proc/PID/status (VmRSS, VmHWM) every second
  --max-rss-growth-percent P     fail when RSS grows more than P % after warm-up (default 20)
  --allow-code CODE              a gRPC status (e.g. RESOURCE_EXHAUSTED) not counted as a failure;
                                 repeatable
  --json FILE                    also write the figures as JSON
  --progress SECONDS             progress line on stderr every SECONDS (0 = none; default 10)
  --help                         this text
)";

struct ParseOutcome {
  Options options;
  bool exit = false;
  int code = 0;
  std::string message;
};

std::optional<double> parse_double(const std::string& s) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  } catch (...) {
    return std::nullopt;
  }
}

std::optional<long> parse_long(const std::string& s) {
  try {
    std::size_t used = 0;
    const long v = std::stol(s, &used);
    if (used != s.size()) return std::nullopt;
    return v;
  } catch (...) {
    return std::nullopt;
  }
}

const std::set<std::string>& code_names() {
  static const std::set<std::string> names = {
      "CANCELLED",         "UNKNOWN",    "INVALID_ARGUMENT", "DEADLINE_EXCEEDED", "NOT_FOUND",
      "ALREADY_EXISTS",    "PERMISSION_DENIED", "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION", "ABORTED",
      "OUT_OF_RANGE",      "UNIMPLEMENTED", "INTERNAL", "UNAVAILABLE", "DATA_LOSS", "UNAUTHENTICATED"};
  return names;
}

ParseOutcome parse_options(int argc, char** argv) {
  ParseOutcome out;
  Options& o = out.options;
  const auto fail = [&](const std::string& msg) {
    out.exit = true;
    out.code = kUsageExit;
    out.message = "slithers-load: " + msg + "\n(see --help)\n";
    return out;
  };
  bool paths_given = false;
  for (int i = 1; i < argc; ++i) {
    std::string flag = argv[i];
    std::string value;
    bool has_value = false;
    if (const auto eq = flag.find('='); flag.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
      has_value = true;
    }
    if (flag == "--help" || flag == "-h") {
      out.exit = true;
      out.code = 0;
      out.message = kUsage;
      return out;
    }
    const auto need = [&]() -> std::optional<std::string> {
      if (has_value) return value;
      if (i + 1 >= argc) return std::nullopt;
      return std::string(argv[++i]);
    };
    const auto v = need();
    if (!v) return fail(flag.rfind("--", 0) == 0 ? flag + ": missing value" : "unexpected argument '" + flag + "'");
    const auto number = [&](double lo, double hi, bool lo_open) -> std::optional<double> {
      const auto d = parse_double(*v);
      if (!d || (lo_open ? *d <= lo : *d < lo) || *d > hi) return std::nullopt;
      return d;
    };
    if (flag == "--target") {
      if (v->empty()) return fail("--target: must not be empty");
      o.target = *v;
    } else if (flag == "--clients") {
      const auto n = parse_long(*v);
      if (!n || *n < 1 || *n > 4096) return fail("--clients: expected an integer in 1..4096, got '" + *v + "'");
      o.clients = static_cast<int>(*n);
    } else if (flag == "--duration") {
      const auto d = number(0.0, 1e7, true);
      if (!d) return fail("--duration: expected seconds > 0, got '" + *v + "'");
      o.duration_s = *d;
    } else if (flag == "--warmup") {
      const auto d = number(0.0, 1e7, false);
      if (!d) return fail("--warmup: expected seconds >= 0, got '" + *v + "'");
      o.warmup_s = *d;
    } else if (flag == "--robot") {
      if (v->empty()) return fail("--robot: must not be empty");
      o.robot = *v;
    } else if (flag == "--path") {
      if (!paths_given) o.paths.clear();
      paths_given = true;
      std::stringstream ss(*v);
      std::string p;
      while (std::getline(ss, p, ',')) {
        if (p != "vertical_helix" && p != "sine" && p != "horizontal_helix") {
          return fail("--path: expected vertical_helix, sine or horizontal_helix, got '" + p + "'");
        }
        o.paths.push_back(p);
      }
      if (o.paths.empty()) return fail("--path: must not be empty");
    } else if (flag == "--path-seconds") {
      const auto d = number(0.0, 1e6, true);
      if (!d) return fail("--path-seconds: expected seconds > 0, got '" + *v + "'");
      o.path_seconds = *d;
    } else if (flag == "--dt") {
      const auto d = number(0.0, 1e3, true);
      if (!d) return fail("--dt: expected seconds > 0, got '" + *v + "'");
      o.dt = *d;
    } else if (flag == "--steps-per-message") {
      const auto n = parse_long(*v);
      if (!n || *n < 1 || *n > 256) return fail("--steps-per-message: expected an integer in 1..256, got '" + *v + "'");
      o.steps_per_message = static_cast<unsigned>(*n);
    } else if (flag == "--call-timeout") {
      const auto d = number(0.0, 1e7, true);
      if (!d) return fail("--call-timeout: expected seconds > 0, got '" + *v + "'");
      o.call_timeout_s = *d;
    } else if (flag == "--server-pid") {
      const auto n = parse_long(*v);
      if (!n || *n < 1) return fail("--server-pid: expected a process id >= 1, got '" + *v + "'");
      o.server_pid = *n;
    } else if (flag == "--max-rss-growth-percent") {
      const auto d = number(0.0, 1e6, false);
      if (!d) return fail("--max-rss-growth-percent: expected a percentage >= 0, got '" + *v + "'");
      o.max_rss_growth_percent = *d;
    } else if (flag == "--allow-code") {
      if (code_names().count(*v) == 0) {
        return fail("--allow-code: expected a gRPC status name such as RESOURCE_EXHAUSTED, got '" + *v + "'");
      }
      o.allowed_codes.insert(*v);
    } else if (flag == "--json") {
      if (v->empty()) return fail("--json: must not be empty");
      o.json_file = *v;
    } else if (flag == "--progress") {
      const auto d = number(0.0, 1e7, false);
      if (!d) return fail("--progress: expected seconds >= 0, got '" + *v + "'");
      o.progress_s = *d;
    } else {
      return fail("unknown flag '" + flag + "'");
    }
  }
  if (o.target.empty()) return fail("--target is required");
  if (o.clients == 0) return fail("--clients is required");
  if (o.duration_s == 0.0) return fail("--duration is required");
  if (!o.warmup_s) o.warmup_s = std::min(10.0, o.duration_s / 4.0);
  if (*o.warmup_s >= o.duration_s) return fail("--warmup: must be less than --duration");
  if (std::lround(o.path_seconds / o.dt) < 1) return fail("--path-seconds: shorter than one --dt");
  return out;
}

// ---------------------------------------------------------------------------------------------
// Latency histogram: log-linear buckets over nanoseconds, 128 per power of two (relative bucket
// width < 0.8 %), exact below 128 ns; the maximum is kept exactly.
// ---------------------------------------------------------------------------------------------

class Histogram {
 public:
  static constexpr int kSub = 128;
  static constexpr int kSubBits = 7;

  void record(std::uint64_t ns) {
    ++counts_[index(ns)];
    ++count_;
    max_ = std::max(max_, ns);
  }
  void merge(const Histogram& o) {
    for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += o.counts_[i];
    count_ += o.count_;
    max_ = std::max(max_, o.max_);
  }
  std::uint64_t count() const { return count_; }
  std::uint64_t max() const { return max_; }
  /// The value at quantile q in (0, 1]: the midpoint of the bucket holding rank ceil(q * count).
  double quantile(double q) const {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < counts_.size(); ++i) {
      seen += counts_[i];
      if (seen >= std::max<std::uint64_t>(rank, 1)) {
        const double lo = static_cast<double>(lower(i));
        const double hi = static_cast<double>(lower(i + 1));
        return std::min((lo + hi) / 2.0, static_cast<double>(max_));
      }
    }
    return static_cast<double>(max_);
  }

 private:
  static std::size_t index(std::uint64_t v) {
    if (v < kSub) return static_cast<std::size_t>(v);
    const int msb = 63 - std::countl_zero(v);
    const int shift = msb - kSubBits;
    return static_cast<std::size_t>((shift + 1) * kSub) + static_cast<std::size_t>((v >> shift) - kSub);
  }
  static std::uint64_t lower(std::size_t i) {
    if (i < kSub) return i;
    const std::size_t shift = i / kSub - 1;
    return (static_cast<std::uint64_t>(i % kSub) + kSub) << shift;
  }
  std::vector<std::uint64_t> counts_ = std::vector<std::uint64_t>(static_cast<std::size_t>((64 - kSubBits + 1) * kSub));
  std::uint64_t count_ = 0;
  std::uint64_t max_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Clients
// ---------------------------------------------------------------------------------------------

struct ClientStats {
  Histogram gap, first, call;
  std::uint64_t steps_total = 0;   // every step received
  std::uint64_t steps_window = 0;  // steps that arrived inside the measured window
  std::uint64_t calls_ok = 0;
  std::map<std::string, std::uint64_t> failed;   // by status name ("STREAM" = broken stream)
  std::map<std::string, std::uint64_t> allowed;  // refused with an allowed status
  std::map<std::string, std::string> first_message;
};

struct Shared {
  const Options& o;
  Clock::time_point start, window_start, end;
  std::atomic<std::uint64_t> steps{0};
  std::atomic<std::uint64_t> calls{0};
  std::atomic<std::uint64_t> failures{0};
};

std::string code_name(grpc::StatusCode c) {
  switch (c) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "CODE_" + std::to_string(static_cast<int>(c));
  }
}

std::uint64_t ns_between(Clock::time_point a, Clock::time_point b) {
  return static_cast<std::uint64_t>(std::max<std::int64_t>(0, std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count()));
}

void run_client(int id, Shared& sh, ClientStats& st) {
  const Options& o = sh.o;
  grpc::ChannelArguments args;
  // A distinct argument gives every client its own subchannel, hence its own TCP connection.
  args.SetInt("slithers.load.client", id);
  args.SetMaxReceiveMessageSize(64 * 1024 * 1024);
  auto channel = grpc::CreateCustomChannel(o.target, grpc::InsecureChannelCredentials(), args);
  auto stub = v1::PlannerService::NewStub(channel);
  const auto note_failure = [&](const std::string& what, const std::string& message) {
    ++st.failed[what];
    st.first_message.emplace(what, message);
    ++sh.failures;
  };
  const long expected_steps = std::lround(o.path_seconds / o.dt);
  std::size_t k = static_cast<std::size_t>(id);
  while (Clock::now() < sh.end) {
    v1::PlanRequest req;
    req.set_robot_name(o.robot);
    auto* g = req.mutable_path()->mutable_generator();
    g->set_name(o.paths[k++ % o.paths.size()]);
    g->set_duration(o.path_seconds);
    g->set_dt(o.dt);
    req.set_max_steps_per_message(o.steps_per_message);
    req.set_request_id("load-" + std::to_string(id) + "-" + std::to_string(k));

    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() +
                     std::chrono::duration_cast<std::chrono::system_clock::duration>(
                         std::chrono::duration<double>(o.call_timeout_s)));
    const auto t_call = Clock::now();
    auto reader = stub->Plan(&ctx, req);
    v1::PlanResponse resp;
    Clock::time_point prev = t_call;
    bool have_step = false, summary_seen = false;
    std::string broken;
    long next = 0;
    while (reader->Read(&resp)) {
      const auto t = Clock::now();
      int in_message = 0;
      const auto take = [&](const v1::StepResult& s) {
        if (broken.empty() && static_cast<long>(s.step()) != next) {
          broken = "step " + std::to_string(s.step()) + " arrived where step " + std::to_string(next) + " was due";
        }
        ++next;
        ++in_message;
      };
      switch (resp.payload_case()) {
        case v1::PlanResponse::kStep: take(resp.step()); break;
        case v1::PlanResponse::kBatch:
          for (const auto& s : resp.batch().steps()) take(s);
          break;
        case v1::PlanResponse::kSummary:
          if (summary_seen && broken.empty()) broken = "two summaries";
          summary_seen = true;
          if (broken.empty() && resp.summary().steps_solved() != static_cast<std::uint64_t>(next)) {
            broken = "summary says " + std::to_string(resp.summary().steps_solved()) + " steps, " +
                     std::to_string(next) + " arrived";
          }
          break;
        case v1::PlanResponse::PAYLOAD_NOT_SET:
          if (broken.empty()) broken = "empty PlanResponse";
          break;
      }
      if (in_message == 0) continue;
      if (summary_seen && broken.empty()) broken = "a step after the summary";
      const bool in_window = t >= sh.window_start && t <= sh.end;
      if (in_window) {
        if (!have_step) {
          if (t_call >= sh.window_start) st.first.record(ns_between(t_call, t));
        } else if (prev >= sh.window_start) {
          st.gap.record(ns_between(prev, t));
        }
        st.steps_window += static_cast<std::uint64_t>(in_message);
      }
      have_step = true;
      prev = t;
      st.steps_total += static_cast<std::uint64_t>(in_message);
      sh.steps += static_cast<std::uint64_t>(in_message);
    }
    const grpc::Status status = reader->Finish();
    ++sh.calls;
    if (!status.ok()) {
      const std::string name = code_name(status.error_code());
      if (o.allowed_codes.count(name) != 0) {
        ++st.allowed[name];
      } else {
        note_failure(name, status.error_message());
      }
      // Do not spin on a server that refuses everything.
      if (status.error_code() == grpc::StatusCode::UNAVAILABLE ||
          status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      continue;
    }
    if (broken.empty() && !summary_seen) broken = "stream ended OK without a summary";
    if (broken.empty() && next != expected_steps) {
      broken = std::to_string(next) + " steps arrived, the path has " + std::to_string(expected_steps);
    }
    if (!broken.empty()) {
      note_failure("STREAM", broken);
    } else {
      ++st.calls_ok;
      const auto t_end = Clock::now();
      if (t_call >= sh.window_start && t_end <= sh.end) st.call.record(ns_between(t_call, t_end));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Server memory
// ---------------------------------------------------------------------------------------------

struct MemSample {
  double t = 0.0;  // s since start
  long rss_kb = 0, hwm_kb = 0;
};

std::optional<MemSample> read_status(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  if (!in) return std::nullopt;
  MemSample s;
  std::string line;
  bool rss = false, hwm = false;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) rss = static_cast<bool>(std::istringstream(line.substr(6)) >> s.rss_kb);
    if (line.rfind("VmHWM:", 0) == 0) hwm = static_cast<bool>(std::istringstream(line.substr(6)) >> s.hwm_kb);
  }
  if (!rss || !hwm) return std::nullopt;  // a zombie has no VmRSS
  return s;
}

struct MemReport {
  bool sampled = false;
  bool vanished = false;
  long peak_rss_kb = 0, hwm_kb = 0, after_warmup_kb = 0, end_kb = 0;
  double growth_percent = 0.0;
  std::size_t samples = 0;
  double trend_kib_per_min = 0.0;
  std::size_t trend_samples = 0;
  std::size_t ends_n = 0;  // samples in the median at each end
};

/// Least-squares slope of rss_kb over t (KiB/s) for the samples with t >= from.
double slope(const std::vector<MemSample>& samples, double from, std::size_t* used) {
  double n = 0, st = 0, sr = 0, stt = 0, str = 0;
  for (const auto& s : samples) {
    if (s.t < from) continue;
    const double r = static_cast<double>(s.rss_kb);
    n += 1;
    st += s.t;
    sr += r;
    stt += s.t * s.t;
    str += s.t * r;
  }
  *used = static_cast<std::size_t>(n);
  const double den = n * stt - st * st;
  return n >= 2 && den > 0 ? (n * str - st * sr) / den : 0.0;
}

// ---------------------------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------------------------

std::string us(double ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", ns / 1000.0);
  return buf;
}

std::string mib(long kb) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", static_cast<double>(kb) / 1024.0);
  return buf;
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const auto parsed = parse_options(argc, argv);
  if (parsed.exit) {
    std::fputs(parsed.message.c_str(), parsed.code == 0 ? stdout : stderr);
    return parsed.code;
  }
  const Options& o = parsed.options;
  if (o.server_pid != 0 && !read_status(o.server_pid)) {
    std::fprintf(stderr, "slithers-load: --server-pid: cannot read VmRSS/VmHWM from /proc/%ld/status\n", o.server_pid);
    return kUsageExit;
  }
  const auto dur = [](double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); };

  Shared sh{o, {}, {}, {}};
  sh.start = Clock::now();
  sh.window_start = sh.start + dur(*o.warmup_s);
  sh.end = sh.start + dur(o.duration_s);
  const long steps_per_call = std::lround(o.path_seconds / o.dt);

  std::vector<ClientStats> stats(static_cast<std::size_t>(o.clients));
  std::vector<std::thread> threads;
  threads.reserve(stats.size());
  for (int i = 0; i < o.clients; ++i) {
    threads.emplace_back([&, i] { run_client(i, sh, stats[static_cast<std::size_t>(i)]); });
  }

  // Memory sampling and progress on this thread, once a second, until the duration ran out.
  std::vector<MemSample> samples;
  bool vanished = false;
  auto next_progress = sh.start + dur(o.progress_s);
  for (auto tick = sh.start; tick <= sh.end; tick += std::chrono::seconds(1)) {
    std::this_thread::sleep_until(tick);
    const double t = std::chrono::duration<double>(Clock::now() - sh.start).count();
    if (o.server_pid != 0 && !vanished) {
      if (auto s = read_status(o.server_pid)) {
        s->t = t;
        samples.push_back(*s);
      } else {
        vanished = true;
        std::fprintf(stderr, "slithers-load: the server (pid %ld) is gone at t = %.0f s\n", o.server_pid, t);
      }
    }
    if (o.progress_s > 0 && Clock::now() >= next_progress) {
      next_progress += dur(o.progress_s);
      std::fprintf(stderr, "  t=%5.0f s  steps %llu  calls %llu  failed %llu%s%s MiB\n", t,
                   static_cast<unsigned long long>(sh.steps.load()), static_cast<unsigned long long>(sh.calls.load()),
                   static_cast<unsigned long long>(sh.failures.load()), samples.empty() ? "" : "  server RSS ",
                   samples.empty() ? "" : mib(samples.back().rss_kb).c_str());
    }
  }
  for (auto& th : threads) th.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - sh.start).count();

  ClientStats all;
  for (const auto& s : stats) {
    all.gap.merge(s.gap);
    all.first.merge(s.first);
    all.call.merge(s.call);
    all.steps_total += s.steps_total;
    all.steps_window += s.steps_window;
    all.calls_ok += s.calls_ok;
    for (const auto& [k, v] : s.failed) all.failed[k] += v;
    for (const auto& [k, v] : s.allowed) all.allowed[k] += v;
    for (const auto& [k, v] : s.first_message) all.first_message.emplace(k, v);
  }
  std::uint64_t failed = 0, allowed = 0;
  for (const auto& [k, v] : all.failed) failed += v;
  for (const auto& [k, v] : all.allowed) allowed += v;
  const double window_s = o.duration_s - *o.warmup_s;
  const double steps_per_s = static_cast<double>(all.steps_window) / window_s;

  MemReport mem;
  if (o.server_pid != 0) {
    mem.vanished = vanished;
    mem.samples = samples.size();
    if (!samples.empty()) {
      mem.sampled = true;
      for (const auto& s : samples) mem.peak_rss_kb = std::max(mem.peak_rss_kb, s.rss_kb);
      mem.hwm_kb = samples.back().hwm_kb;
      // Single samples jump by a few MiB with transient buffers: both ends are the median of a
      // short run of samples (10, or a tenth of the window's samples if fewer, at least 3).
      std::vector<MemSample> window;
      for (const auto& smp : samples) {
        if (smp.t >= *o.warmup_s) window.push_back(smp);
      }
      if (window.empty()) window.push_back(samples.back());
      mem.ends_n = std::clamp<std::size_t>(window.size() / 10, std::min<std::size_t>(3, window.size()), 10);
      const auto median_rss = [](std::vector<MemSample> v) {
        std::sort(v.begin(), v.end(), [](const MemSample& a, const MemSample& b) { return a.rss_kb < b.rss_kb; });
        return v[v.size() / 2].rss_kb;
      };
      const auto n = static_cast<std::ptrdiff_t>(mem.ends_n);
      mem.after_warmup_kb = median_rss({window.begin(), window.begin() + n});
      mem.end_kb = median_rss({window.end() - n, window.end()});
      mem.trend_kib_per_min = 60.0 * slope(samples, *o.warmup_s, &mem.trend_samples);
      mem.growth_percent = mem.after_warmup_kb > 0 ? 100.0 * static_cast<double>(mem.end_kb - mem.after_warmup_kb) /
                                                         static_cast<double>(mem.after_warmup_kb)
                                                   : 0.0;
    }
  }
  const bool mem_fail = o.server_pid != 0 && (mem.vanished || !mem.sampled || mem.growth_percent > o.max_rss_growth_percent);
  const bool nothing = all.calls_ok == 0;
  const int exit_code = failed > 0 ? 1 : mem_fail ? 2 : nothing ? 3 : 0;

  // ----- human summary -----
  std::printf("slithers-load: %d clients x %.0f s (warm-up %.0f s, measured window %.0f s) against %s\n", o.clients,
              o.duration_s, *o.warmup_s, window_s, o.target.c_str());
  std::printf("  robot %s, paths %s, %ld steps per call (%.0f s at dt %g), %u step(s) per message; ran %.1f s\n",
              o.robot.c_str(), join(o.paths, ",").c_str(), steps_per_call, o.path_seconds, o.dt, o.steps_per_message,
              elapsed);
  std::printf("calls: %llu ok, %llu failed", static_cast<unsigned long long>(all.calls_ok),
              static_cast<unsigned long long>(failed));
  if (allowed > 0) std::printf(", %llu refused with an allowed status", static_cast<unsigned long long>(allowed));
  std::printf("\n");
  for (const auto& [k, v] : all.failed) {
    std::printf("  failed %-20s %llu  (first: %s)\n", k.c_str(), static_cast<unsigned long long>(v),
                all.first_message[k].c_str());
  }
  for (const auto& [k, v] : all.allowed) {
    std::printf("  allowed %-19s %llu\n", k.c_str(), static_cast<unsigned long long>(v));
  }
  std::printf("steps: %llu received in total, %llu in the measured window = %.0f steps/s\n",
              static_cast<unsigned long long>(all.steps_total), static_cast<unsigned long long>(all.steps_window),
              steps_per_s);
  std::printf("latency, client-observed, measured window (us):\n");
  std::printf("  inter-step gap (between consecutive step messages of one call): p50 %s  p90 %s  p99 %s  max %s  (n=%llu)\n",
              us(all.gap.quantile(0.50)).c_str(), us(all.gap.quantile(0.90)).c_str(), us(all.gap.quantile(0.99)).c_str(),
              us(static_cast<double>(all.gap.max())).c_str(), static_cast<unsigned long long>(all.gap.count()));
  std::printf("  time to first step (call start to first step):              p50 %s  p90 %s  p99 %s  max %s  (n=%llu)\n",
              us(all.first.quantile(0.50)).c_str(), us(all.first.quantile(0.90)).c_str(),
              us(all.first.quantile(0.99)).c_str(), us(static_cast<double>(all.first.max())).c_str(),
              static_cast<unsigned long long>(all.first.count()));
  std::printf("  call time (Plan start to OK status; %ld steps):              p50 %s  p90 %s  p99 %s  max %s  (n=%llu)\n",
              steps_per_call, us(all.call.quantile(0.50)).c_str(), us(all.call.quantile(0.90)).c_str(),
              us(all.call.quantile(0.99)).c_str(), us(static_cast<double>(all.call.max())).c_str(),
              static_cast<unsigned long long>(all.call.count()));
  if (all.call.count() > 0) {
    std::printf("  = %.1f us per step within a stream at the median call (inter-step gaps below ~10 us are steps\n"
                "    already buffered on the client: the solver ran ahead of this reader)\n",
                all.call.quantile(0.5) / 1e3 / static_cast<double>(steps_per_call));
  }
  if (o.server_pid != 0) {
    if (mem.sampled) {
      std::printf("server memory (pid %ld, /proc status every 1 s, %zu samples): peak VmRSS %s MiB, VmHWM %s MiB, "
                  "after warm-up %s MiB, end %s MiB (medians of %zu samples), growth %+.1f %% (limit %.1f %%)\n",
                  o.server_pid, mem.samples, mib(mem.peak_rss_kb).c_str(), mib(mem.hwm_kb).c_str(),
                  mib(mem.after_warmup_kb).c_str(), mib(mem.end_kb).c_str(), mem.ends_n, mem.growth_percent,
                  o.max_rss_growth_percent);
      std::printf("  trend after warm-up: %+.1f KiB/min (least squares over %zu samples)\n", mem.trend_kib_per_min,
                  mem.trend_samples);
    }
    if (mem.vanished) std::printf("server memory: the server process vanished during the run\n");
  }
  std::printf("result: %s\n", exit_code == 0   ? "OK"
                              : exit_code == 1 ? "FAIL (calls failed)"
                              : exit_code == 2 ? "FAIL (server memory)"
                                               : "FAIL (no call completed)");
  std::fflush(stdout);

  // ----- JSON -----
  if (!o.json_file.empty()) {
    std::ofstream js(o.json_file);
    if (!js) {
      std::fprintf(stderr, "slithers-load: --json: cannot write '%s'\n", o.json_file.c_str());
      return exit_code == 0 ? 1 : exit_code;
    }
    const auto hist = [](const Histogram& h) {
      std::ostringstream s;
      s << "{\"n\": " << h.count() << ", \"p50_us\": " << h.quantile(0.5) / 1e3 << ", \"p90_us\": " << h.quantile(0.9) / 1e3
        << ", \"p99_us\": " << h.quantile(0.99) / 1e3 << ", \"max_us\": " << static_cast<double>(h.max()) / 1e3 << "}";
      return s.str();
    };
    const auto counts = [&](const std::map<std::string, std::uint64_t>& m) {
      std::ostringstream s;
      s << "{";
      bool first = true;
      for (const auto& [k, v] : m) {
        s << (first ? "" : ", ") << "\"" << json_escape(k) << "\": " << v;
        first = false;
      }
      s << "}";
      return s.str();
    };
    js << "{\n  \"target\": \"" << json_escape(o.target) << "\",\n  \"clients\": " << o.clients
       << ",\n  \"duration_s\": " << o.duration_s << ",\n  \"warmup_s\": " << *o.warmup_s
       << ",\n  \"elapsed_s\": " << elapsed << ",\n  \"robot\": \"" << json_escape(o.robot) << "\",\n  \"paths\": [";
    for (std::size_t i = 0; i < o.paths.size(); ++i) js << (i ? ", " : "") << "\"" << o.paths[i] << "\"";
    js << "],\n  \"steps_per_call\": " << steps_per_call << ",\n  \"steps_per_message\": " << o.steps_per_message
       << ",\n  \"calls_ok\": " << all.calls_ok << ",\n  \"calls_failed\": " << failed
       << ",\n  \"failed_by_status\": " << counts(all.failed) << ",\n  \"allowed_by_status\": " << counts(all.allowed)
       << ",\n  \"steps_total\": " << all.steps_total << ",\n  \"steps_window\": " << all.steps_window
       << ",\n  \"steps_per_s\": " << steps_per_s << ",\n  \"inter_step_gap\": " << hist(all.gap)
       << ",\n  \"time_to_first_step\": " << hist(all.first) << ",\n  \"call_time\": " << hist(all.call);
    if (o.server_pid != 0) {
      js << ",\n  \"server_memory\": {\"pid\": " << o.server_pid << ", \"samples\": " << mem.samples
         << ", \"vanished\": " << (mem.vanished ? "true" : "false") << ", \"peak_rss_kib\": " << mem.peak_rss_kb
         << ", \"hwm_kib\": " << mem.hwm_kb << ", \"after_warmup_kib\": " << mem.after_warmup_kb
         << ", \"end_kib\": " << mem.end_kb << ", \"growth_percent\": " << mem.growth_percent
         << ", \"limit_percent\": " << o.max_rss_growth_percent << ", \"trend_kib_per_min\": " << mem.trend_kib_per_min
         << ",\n    \"rss_kib_by_second\": [";
      for (std::size_t i = 0; i < samples.size(); ++i) js << (i ? ", " : "") << samples[i].rss_kb;
      js << "]}";
    }
    js << ",\n  \"exit_code\": " << exit_code << "\n}\n";
  }
  return exit_code;
}
