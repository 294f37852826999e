// The model repository on its own (no gRPC): names that could leave the directory are refused by
// the repository itself, files and directories get restrictive modes whatever the umask, and
// what a crash can leave behind (temporary files, truncated files) is handled at open.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "fault_support.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers/server/model_repository.hpp"

namespace slithers::fault {
namespace {

using server::ModelRepository;

std::unique_ptr<ModelRepository> open_repo(const std::string& dir) {
  auto r = ModelRepository::open(dir);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? std::move(r).value() : nullptr;
}

/// A model with any name, bypassing model::validate (which would refuse the bad names first).
std::shared_ptr<const model::RobotModel> unchecked_model(const std::string& name) {
  auto m = variant("placeholder", 1);
  m.name = name;
  return std::make_shared<const model::RobotModel>(std::move(m));
}

std::shared_ptr<const model::RobotModel> valid_model(const std::string& name, int version = 1) {
  auto m = model::make_shared_model(variant(name, version));
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
  return m.ok() ? *m : nullptr;
}

mode_t mode_of(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 07777;
}

/// Restores the process umask when it goes out of scope.
class UmaskGuard {
 public:
  explicit UmaskGuard(mode_t m) : old_(::umask(m)) {}
  ~UmaskGuard() { ::umask(old_); }
  UmaskGuard(const UmaskGuard&) = delete;
  UmaskGuard& operator=(const UmaskGuard&) = delete;

 private:
  mode_t old_;
};

const std::vector<std::string>& escaping_names() {
  static const std::vector<std::string> names = {
      "../x", "../../etc/passwd", "a/b", "/abs", std::string("a\0b", 3), std::string(65, 'n'), "", ".", "..",
      "a\\b", "x y", "caf\xc3\xa9"};
  return names;
}

std::string printable(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c >= 0x20 && c < 0x7f) {
      out += c;
    } else {
      out += "\\x" + std::to_string(static_cast<unsigned>(static_cast<unsigned char>(c)));
    }
  }
  return "'" + out + "'";
}

TEST(RepositoryNames, PutRefusesNamesThatCouldLeaveTheDirectory) {
  ScratchDir root;
  const std::string dir = root.file("models");
  auto repo = open_repo(dir);
  ASSERT_NE(repo, nullptr);
  for (const auto& name : escaping_names()) {
    auto r = repo->put(unchecked_model(name));
    ASSERT_FALSE(r.ok()) << printable(name) << " was stored";
    EXPECT_EQ(r.error().code, Code::kInvalidArgument) << printable(name) << ": " << r.error().message;
    EXPECT_NE(r.error().message.find("model.name"), std::string::npos) << r.error().message;
    EXPECT_FALSE(repo->get(name).has_value()) << printable(name);
  }
  // Nothing was written anywhere: not in the directory, not next to it, not above it.
  EXPECT_TRUE(list_dir(dir).empty());
  EXPECT_EQ(list_dir(root.path()), std::vector<std::string>{"models"});
}

TEST(RepositoryNames, RemoveAndFileOfRefuseNamesThatCouldLeaveTheDirectory) {
  ScratchDir root;
  const std::string dir = root.file("models");
  auto repo = open_repo(dir);
  ASSERT_NE(repo, nullptr);
  // A file outside the directory that "../victim" would address.
  { std::ofstream(root.file("victim.json")) << "{}"; }
  for (const auto& name : escaping_names()) {
    const auto s = repo->remove(name);
    ASSERT_FALSE(s.ok()) << printable(name);
    EXPECT_EQ(s.error().code, Code::kInvalidArgument) << printable(name) << ": " << s.error().message;
    const auto f = repo->file_of(name);
    ASSERT_FALSE(f.ok()) << printable(name) << " -> " << *f;
    EXPECT_EQ(f.error().code, Code::kInvalidArgument) << printable(name);
  }
  EXPECT_EQ(repo->remove("../victim").error().code, Code::kInvalidArgument);
  EXPECT_TRUE(std::filesystem::exists(root.file("victim.json")));
}

TEST(RepositoryNames, SafeNamesMapToOneFileInsideTheDirectory) {
  ScratchDir root;
  const std::string dir = root.file("models");
  auto repo = open_repo(dir);
  ASSERT_NE(repo, nullptr);
  for (const std::string& name : std::vector<std::string>{"a", "my_robot-2.v1", ".hidden", "a..b", std::string(64, 'n')}) {
    const auto f = repo->file_of(name);
    ASSERT_TRUE(f.ok()) << name << ": " << f.error().message;
    EXPECT_EQ(*f, dir + "/" + name + ".json");
  }
  // Memory-only repository: no file at all.
  auto mem = open_repo("");
  ASSERT_NE(mem, nullptr);
  const auto f = mem->file_of("a");
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().code, Code::kFailedPrecondition);
}

TEST(RepositoryNames, HiddenNameSurvivesAReopen) {
  // ".hidden" passes every name check, so PutRobot acknowledges it: it must also load back.
  ScratchDir root;
  const std::string dir = root.file("models");
  {
    auto repo = open_repo(dir);
    ASSERT_NE(repo, nullptr);
    auto r = repo->put(valid_model(".hidden"));
    ASSERT_TRUE(r.ok()) << r.error().message;
    // A model whose name looks like a temporary file's is a model, not a leftover.
    auto r2 = repo->put(valid_model(".x.json.tmp.abc"));
    ASSERT_TRUE(r2.ok()) << r2.error().message;
  }
  auto repo = open_repo(dir);
  ASSERT_NE(repo, nullptr);
  EXPECT_TRUE(repo->get(".hidden").has_value());
  EXPECT_TRUE(repo->get(".x.json.tmp.abc").has_value());
  EXPECT_TRUE(repo->skipped_files().empty());
}

TEST(RepositoryModes, DirectoryAndFilesAreNotWorldReadableWhateverTheUmask) {
  for (const mode_t mask : {mode_t{0}, mode_t{022}, mode_t{077}}) {
    SCOPED_TRACE("umask " + std::to_string(mask));
    UmaskGuard guard(mask);
    ScratchDir root;
    const std::string dir = root.file("a/b/models");
    auto repo = open_repo(dir);
    ASSERT_NE(repo, nullptr);
    EXPECT_EQ(mode_of(dir), 0750u);
    EXPECT_EQ(mode_of(root.file("a")), 0750u);
    auto r = repo->put(valid_model("robot"));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(mode_of(dir + "/robot.json"), 0640u);
    auto r2 = repo->put(valid_model("robot", 2));  // replaced: still 0640
    ASSERT_TRUE(r2.ok()) << r2.error().message;
    EXPECT_EQ(mode_of(dir + "/robot.json"), 0640u);
  }
}

TEST(RepositoryCrashLeftovers, TemporaryFilesAreRemovedAndTruncatedFilesSkippedAtOpen) {
  ScratchDir root;
  const std::string dir = root.file("models");
  {
    auto repo = open_repo(dir);
    ASSERT_NE(repo, nullptr);
    ASSERT_TRUE(repo->put(valid_model("good")).ok());
    ASSERT_TRUE(repo->put(valid_model("torn")).ok());
  }
  // What a crash in the middle of a write could leave without atomic writes, and what it leaves
  // with them: a temporary file that was never renamed.
  const std::string whole = [&] {
    std::ifstream in(dir + "/torn.json");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  ASSERT_GT(whole.size(), 100u);
  { std::ofstream(dir + "/torn.json", std::ios::trunc) << whole.substr(0, whole.size() / 2); }
  { std::ofstream(dir + "/.good.json.tmp.Ab12Cd") << whole.substr(0, 40); }

  auto repo = open_repo(dir);
  ASSERT_NE(repo, nullptr);
  EXPECT_TRUE(repo->get("good").has_value());
  EXPECT_FALSE(repo->get("torn").has_value());
  ASSERT_EQ(repo->skipped_files().size(), 1u);
  EXPECT_EQ(repo->skipped_files()[0], dir + "/torn.json");
  for (const auto& f : list_dir(dir)) EXPECT_FALSE(is_repository_temp_file(f)) << "leftover " << f;
  // The torn model can be stored again and then loads.
  ASSERT_TRUE(repo->put(valid_model("torn", 3)).ok());
  auto again = open_repo(dir);
  ASSERT_NE(again, nullptr);
  ASSERT_TRUE(again->get("torn").has_value());
  EXPECT_EQ(again->get("torn")->model->description, variant("torn", 3).description);
}

}  // namespace
}  // namespace slithers::fault
