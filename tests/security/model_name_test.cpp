// Model names that could escape the model directory are rejected over gRPC with INVALID_ARGUMENT,
// and no file appears anywhere (inside or outside the model directory).
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "security_support.hpp"

namespace slithers::testing {
namespace {

std::vector<std::string> hostile_names() {
  return {"../x",          "../../x",      "a/b",           "/etc/passwd", std::string("a\0b", 3),
          std::string(300, 'a'), "..",     ".",             "a\\b",        "x/../../y",
          "..\\x",         "",             "name with space", "tab\tname",  "new\nline"};
}

std::string printable(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c >= 0x20 && c < 0x7f) {
      out += c;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    }
  }
  return out.size() > 40 ? out.substr(0, 40) + "...(" + std::to_string(s.size()) + " chars)" : out;
}

struct FileStamp {
  bool exists = false;
  long long size = 0, mtime = 0;
  bool operator==(const FileStamp&) const = default;
};
FileStamp stamp(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  return {true, static_cast<long long>(st.st_size), static_cast<long long>(st.st_mtime)};
}

class ModelNameTest : public ::testing::Test {
 protected:
  void SetUp() override {
    models_ = dir_.file("store/models");
    std::filesystem::create_directories(models_);
    server_ = start_server(base_config(models_));
    ASSERT_NE(server_, nullptr);
    stub_ = plaintext_stub(server_->port());
  }
  TempDir dir_;
  std::string models_;
  std::unique_ptr<server::Server> server_;
  std::unique_ptr<v1::PlannerService::Stub> stub_;
};

TEST_F(ModelNameTest, HostileNamesAreInvalidArgumentAndWriteNothing) {
  const auto root_before = snapshot(dir_.path());
  const auto passwd_before = stamp("/etc/passwd");
  for (const auto& name : hostile_names()) {
    SCOPED_TRACE("name '" + printable(name) + "'");
    const auto put = put_robot(*stub_, model_named(name), std::nullopt);
    EXPECT_EQ(put.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << put.error_message();
    EXPECT_TRUE(contains(put.error_message(), "name")) << put.error_message();
    const auto del = delete_robot(*stub_, name, std::nullopt);
    EXPECT_EQ(del.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << del.error_message();
    {
      grpc::ClientContext ctx;
      v1::GetRobotRequest req;
      req.set_name(name);
      v1::GetRobotResponse resp;
      EXPECT_EQ(stub_->GetRobot(&ctx, req, &resp).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    }
    {
      grpc::ClientContext ctx;
      v1::PlanRequest req;
      req.set_robot_name(name);
      auto* g = req.mutable_path()->mutable_generator();
      g->set_name("sine");
      g->set_duration(1.0);
      g->set_dt(0.1);
      auto reader = stub_->Plan(&ctx, req);
      v1::PlanResponse resp;
      while (reader->Read(&resp)) {
      }
      const auto st = reader->Finish();
      EXPECT_TRUE(st.error_code() == grpc::StatusCode::INVALID_ARGUMENT) << st.error_message();
    }
  }
  EXPECT_EQ(snapshot(dir_.path()), root_before);  // nothing inside or beside the model dir
  EXPECT_TRUE(std::filesystem::is_empty(models_));
  EXPECT_EQ(stamp("/etc/passwd"), passwd_before);
  EXPECT_FALSE(std::filesystem::exists(dir_.file("store/x")));
  EXPECT_FALSE(std::filesystem::exists(dir_.file("x")));
  EXPECT_FALSE(server_->models().get("x").has_value());
}

TEST_F(ModelNameTest, LongestAllowedNameIsAccepted) {
  // 64 characters (convert::kMaxModelNameLength) is fine, 65 is not: the limit is where it says.
  const std::string ok(64, 'n');
  const auto put = put_robot(*stub_, model_named(ok), std::nullopt);
  ASSERT_TRUE(put.ok()) << put.error_message();
  EXPECT_TRUE(std::filesystem::exists(models_ + "/" + ok + ".json"));
  EXPECT_EQ(put_robot(*stub_, model_named(std::string(65, 'n')), std::nullopt).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  // Dots inside a name are fine and stay in the directory.
  ASSERT_TRUE(put_robot(*stub_, model_named("a..b"), std::nullopt).ok());
  EXPECT_TRUE(std::filesystem::exists(models_ + "/a..b.json"));
}

}  // namespace
}  // namespace slithers::testing
