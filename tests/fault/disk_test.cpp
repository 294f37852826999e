// A full disk and a read-only or unwritable model directory: PutRobot (and DeleteRobot) fail with
// a clear error that names the directory (RESOURCE_EXHAUSTED for a full disk, FAILED_PRECONDITION
// for a read-only or unwritable one), the server keeps serving plans and keeps the models it had,
// and it recovers once the directory is writable again.
//
// The tests run as root, for whom chmod does not make a directory read-only. So:
//  - full disk: the server runs in a private mount namespace (`unshare -m`) with a 256 KiB tmpfs
//    on its model directory, filled up from outside through /proc/PID/root;
//  - read-only: a bind mount of the directory onto itself in the server's namespace, remounted
//    read-only while it runs (`nsenter -t PID -m -r mount -o remount,ro,bind`: -r takes the
//    server's root too, so the path means the same inside a chroot);
//  - unwritable: the server under uid/gid 65534 (`setpriv`) and a directory chmod 0555.
// A mechanism that is not available here is a test failure with the reason (the test command runs
// as root on Debian 12, where all three are available), never a skip.
#include <google/protobuf/util/message_differencer.h>
#include <fcntl.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "fault_support.hpp"
#include "service_test_support.hpp"
#include "slithers/convert/convert.hpp"

namespace slithers::fault {
namespace {

namespace v1 = ::slithers::v1;
using google::protobuf::util::MessageDifferencer;

struct Client {
  explicit Client(const std::string& address)
      : stub(v1::PlannerService::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()))) {}

  grpc::Status put(const model::RobotModel& m) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
    v1::PutRobotRequest req;
    *req.mutable_model() = convert::to_proto(m);
    v1::PutRobotResponse resp;
    return stub->PutRobot(&ctx, req, &resp);
  }
  grpc::Status remove(const std::string& name) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
    v1::DeleteRobotRequest req;
    req.set_name(name);
    v1::DeleteRobotResponse resp;
    return stub->DeleteRobot(&ctx, req, &resp);
  }
  std::optional<v1::RobotModel> get(const std::string& name) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
    v1::GetRobotRequest req;
    req.set_name(name);
    v1::GetRobotResponse resp;
    if (!stub->GetRobot(&ctx, req, &resp).ok()) return std::nullopt;
    return resp.model();
  }
  /// A short plan, bit-identical to the in-process planner's.
  ::testing::AssertionResult plans() {
    const auto out = testing::run_plan(*stub, testing::generated_request("husky_ur5e", "sine", 3.0, 0.1));
    if (!out.status.ok()) return ::testing::AssertionFailure() << "plan failed: " << out.status.error_message();
    if (!out.summary) return ::testing::AssertionFailure() << "plan without summary";
    return testing::steps_identical(out.steps, testing::core_plan("husky_ur5e", "sine", 3.0, 0.1));
  }

  std::unique_ptr<v1::PlannerService::Stub> stub;
};

::testing::AssertionResult same_model(const std::optional<v1::RobotModel>& got, const model::RobotModel& want) {
  if (!got) return ::testing::AssertionFailure() << "'" << want.name << "' is not hosted";
  MessageDifferencer d;
  d.set_message_field_comparison(MessageDifferencer::EQUIVALENT);  // -0.0 == unset 0
  if (!d.Compare(*got, convert::to_proto(want))) {
    return ::testing::AssertionFailure() << "'" << want.name << "' holds '" << got->description() << "', want '"
                                         << want.description << "'";
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult fails_naming_dir(const grpc::Status& s, grpc::StatusCode code, const std::string& dir) {
  if (s.ok()) return ::testing::AssertionFailure() << "succeeded";
  if (s.error_code() != code) {
    return ::testing::AssertionFailure() << "code " << s.error_code() << ", want " << code << ": " << s.error_message();
  }
  if (s.error_message().find(dir) == std::string::npos) {
    return ::testing::AssertionFailure() << "message does not name '" << dir << "': " << s.error_message();
  }
  return ::testing::AssertionSuccess() << s.error_message();
}

/// Why a mount namespace with mounts cannot be had here ("" = it can).
std::string mount_namespace_unavailable() {
  ScratchDir d;
  const auto r = run({"unshare", "-m", "--propagation", "private", "sh", "-c",
                      "mount -t tmpfs -o size=64k tmpfs \"$0\" && mount --bind \"$0\" \"$0\" && "
                      "mount -o remount,ro,bind \"$0\"",
                      d.path()});
  if (r.exit_code != 0) return "unshare -m + mount not available (exit " + std::to_string(r.exit_code) + "): " + r.output;
  return {};
}

/// Fills the file system holding `dir` (as the server sees it) until ENOSPC; bytes written.
std::size_t fill_up(const std::string& file) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return 0;
  const std::string chunk(4096, 'f');
  std::size_t total = 0;
  while (true) {
    const ssize_t n = ::write(fd, chunk.data(), chunk.size());
    if (n <= 0) break;
    total += static_cast<std::size_t>(n);
  }
  // The last partial block: byte by byte.
  while (::write(fd, "f", 1) == 1) ++total;
  ::close(fd);
  return total;
}

void expect_no_temp_files(const std::string& dir) {
  for (const auto& f : list_dir(dir)) EXPECT_FALSE(is_repository_temp_file(f)) << "leftover " << f;
}

TEST(DiskFaults, FullDiskGivesResourceExhaustedAndKeepsServing) {
  if (const auto why = mount_namespace_unavailable(); !why.empty()) FAIL() << why;
  ScratchDir scratch;
  const std::string dir = scratch.file("models");
  ASSERT_EQ(::mkdir(dir.c_str(), 0750), 0);
  auto server = Server::start(scratch.path(), {"--model-dir", dir},
                              {"unshare", "-m", "--propagation", "private", "sh", "-c",
                               "mount -t tmpfs -o size=256k,mode=0750 tmpfs \"$0\" && exec \"$@\"", dir});
  Client c(server.address());
  const std::string seen = server.seen_by_server(dir);
  const auto a = variant("kept", 1);
  ASSERT_TRUE(c.put(a).ok());
  ASSERT_TRUE(std::filesystem::exists(seen + "/kept.json")) << "not on the server's tmpfs";
  ASSERT_FALSE(std::filesystem::exists(dir + "/kept.json")) << "the tmpfs is not private to the server";

  const std::size_t filled = fill_up(seen + "/filler");
  ASSERT_GT(filled, 0u);
  ASSERT_LT(filled, 256u * 1024u);

  EXPECT_TRUE(fails_naming_dir(c.put(variant("new", 2)), grpc::StatusCode::RESOURCE_EXHAUSTED, dir));
  EXPECT_TRUE(fails_naming_dir(c.put(variant("kept", 3)), grpc::StatusCode::RESOURCE_EXHAUSTED, dir));
  // The previous models are kept, in memory and on disk; nothing half-written is left.
  EXPECT_TRUE(same_model(c.get("kept"), a));
  EXPECT_FALSE(c.get("new").has_value());
  expect_no_temp_files(seen);
  EXPECT_TRUE(c.plans());
  EXPECT_TRUE(server.exited() == false);

  // Space again: PutRobot works again.
  ASSERT_EQ(::unlink((seen + "/filler").c_str()), 0);
  EXPECT_TRUE(c.put(variant("new", 4)).ok());
  EXPECT_TRUE(same_model(c.get("new"), variant("new", 4)));
  EXPECT_EQ(server.stop(SIGTERM), 0) << server.log();
}

TEST(DiskFaults, ReadOnlyDirectoryGivesFailedPreconditionAndKeepsServing) {
  if (const auto why = mount_namespace_unavailable(); !why.empty()) FAIL() << why;
  ScratchDir scratch;
  const std::string dir = scratch.file("models");
  ASSERT_EQ(::mkdir(dir.c_str(), 0750), 0);
  auto server = Server::start(scratch.path(), {"--model-dir", dir},
                              {"unshare", "-m", "--propagation", "private", "sh", "-c",
                               "mount --bind \"$0\" \"$0\" && exec \"$@\"", dir});
  Client c(server.address());
  const auto a = variant("kept", 1);
  ASSERT_TRUE(c.put(a).ok());
  const auto ro = run({"nsenter", "-t", std::to_string(server.pid()), "-m", "-r", "mount", "-o", "remount,ro,bind", dir});
  ASSERT_EQ(ro.exit_code, 0) << "remount read-only: " << ro.output;

  EXPECT_TRUE(fails_naming_dir(c.put(variant("new", 2)), grpc::StatusCode::FAILED_PRECONDITION, dir));
  EXPECT_TRUE(fails_naming_dir(c.put(variant("kept", 3)), grpc::StatusCode::FAILED_PRECONDITION, dir));
  EXPECT_TRUE(fails_naming_dir(c.remove("kept"), grpc::StatusCode::FAILED_PRECONDITION, dir));
  EXPECT_TRUE(same_model(c.get("kept"), a));
  EXPECT_FALSE(c.get("new").has_value());
  EXPECT_TRUE(c.plans());

  const auto rw = run({"nsenter", "-t", std::to_string(server.pid()), "-m", "-r", "mount", "-o", "remount,rw,bind", dir});
  ASSERT_EQ(rw.exit_code, 0) << "remount read-write: " << rw.output;
  EXPECT_TRUE(c.put(variant("new", 4)).ok());
  EXPECT_TRUE(same_model(c.get("new"), variant("new", 4)));
  EXPECT_EQ(server.stop(SIGTERM), 0) << server.log();
  // Outside the namespace the directory is the same one (a bind mount): both files are there.
  EXPECT_TRUE(std::filesystem::exists(dir + "/kept.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/new.json"));
  expect_no_temp_files(dir);
}

TEST(DiskFaults, UnwritableDirectoryForAnUnprivilegedServer) {
  const auto probe = run({"setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", "true"});
  ASSERT_EQ(probe.exit_code, 0) << "setpriv not usable: " << probe.output;
  ScratchDir scratch;
  ASSERT_EQ(::chmod(scratch.path().c_str(), 0755), 0);
  // The unprivileged server runs a copy of the binary in the scratch directory: the build tree
  // may be where uid 65534 cannot reach it (a clone under /root, mode 0700).
  const std::string binary = scratch.file("slithers-server");
  std::filesystem::copy_file(SLITHERS_SERVER_BIN, binary);
  ASSERT_EQ(::chmod(binary.c_str(), 0755), 0);
  const auto can_exec = run({"setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", binary, "--help"});
  ASSERT_EQ(can_exec.exit_code, 0) << "uid 65534 cannot run " << binary << ": " << can_exec.output;
  const std::string dir = scratch.file("models");
  ASSERT_EQ(::mkdir(dir.c_str(), 0750), 0);
  ASSERT_EQ(::chown(dir.c_str(), 65534, 65534), 0) << std::strerror(errno);
  const std::string logs = scratch.file("logs");
  ASSERT_EQ(::mkdir(logs.c_str(), 0700), 0);
  auto server = Server::start(logs, {"--model-dir", dir},
                              {"setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"}, binary);
  Client c(server.address());
  const auto a = variant("kept", 1);
  ASSERT_TRUE(c.put(a).ok()) << server.log();
  ASSERT_EQ(::chmod(dir.c_str(), 0555), 0);

  EXPECT_TRUE(fails_naming_dir(c.put(variant("new", 2)), grpc::StatusCode::FAILED_PRECONDITION, dir));
  EXPECT_TRUE(fails_naming_dir(c.put(variant("kept", 3)), grpc::StatusCode::FAILED_PRECONDITION, dir));
  EXPECT_TRUE(same_model(c.get("kept"), a));
  EXPECT_TRUE(c.plans());

  ASSERT_EQ(::chmod(dir.c_str(), 0750), 0);
  EXPECT_TRUE(c.put(variant("new", 4)).ok());
  EXPECT_EQ(server.stop(SIGTERM), 0) << server.log();
  expect_no_temp_files(dir);
}

}  // namespace
}  // namespace slithers::fault
