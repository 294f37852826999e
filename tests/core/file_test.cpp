// io::read_file and io::write_file_atomic: every error path, a byte-exact round trip, the file
// mode, and no temporary file left behind after a failed write.

#include "slithers/core/io/file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace slithers::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// A fresh directory under the system's temporary directory, removed with its contents.
class FileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("slithers_file_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    return out;
  }

  fs::path dir_;
};

/// before + "'" + path + "'" + after (built by appending: GCC 12's -Wrestrict misfires on
/// "literal" + std::string).
std::string quoted(std::string_view before, const std::string& path, std::string_view after) {
  std::string s(before);
  s += '\'';
  s += path;
  s += '\'';
  s += after;
  return s;
}

mode_t mode_of(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 07777;
}

TEST_F(FileTest, MissingFileIsNotFound) {
  const std::string path = file("absent.txt");
  auto r = read_file(path, 100);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kNotFound);
  EXPECT_THAT(r.error().message, HasSubstr(quoted("cannot read ", path, ": No such file or directory")));
}

TEST_F(FileTest, DirectoryIsInvalidArgument) {
  auto r = read_file(dir_.string(), 100);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_THAT(r.error().message, HasSubstr(quoted("", dir_.string(), " is a directory, not a regular file")));
}

TEST_F(FileTest, FifoIsNotARegularFile) {
  const std::string path = file("fifo");
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  auto r = read_file(path, 100);  // returns at once: no writer is waited for
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_THAT(r.error().message, HasSubstr(quoted("", path, " is not a regular file")));
}

TEST_F(FileTest, FileAboveTheCapIsInvalidArgument) {
  const std::string path = file("big.txt");
  std::ofstream(path) << std::string(101, 'x');
  auto r = read_file(path, 100);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_THAT(r.error().message, HasSubstr(quoted("", path, " is 101 bytes, at most 100 expected")));
  EXPECT_TRUE(read_file(path, 101).ok());
}

TEST_F(FileTest, RoundTripIsByteExact) {
  std::string bytes = "line 1\r\nline 2\n";
  bytes += std::string("\0\xff\xEF\xBB\xBF", 5);
  bytes += std::string(200'000, 'z');  // more than one read
  const std::string path = file("data.bin");
  ASSERT_TRUE(write_file_atomic(path, bytes).ok());
  auto r = read_file(path, bytes.size());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(*r, bytes);
  EXPECT_THAT(entries(), ::testing::ElementsAre("data.bin"));
}

TEST_F(FileTest, EmptyContentsAndReplacingAFile) {
  const std::string path = file("out.txt");
  ASSERT_TRUE(write_file_atomic(path, "old contents").ok());
  ASSERT_TRUE(write_file_atomic(path, "").ok());
  auto r = read_file(path, 10);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(*r, "");
}

TEST_F(FileTest, BareFileNameIsWrittenInTheWorkingDirectory) {
  const fs::path before = fs::current_path();
  fs::current_path(dir_);
  const Status s = write_file_atomic("here.txt", "x");
  fs::current_path(before);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_THAT(entries(), ::testing::ElementsAre("here.txt"));
}

TEST_F(FileTest, ModeIsExactWhenGivenElseTheUmasks) {
  const mode_t old_mask = ::umask(022);
  const std::string given = file("given.txt");
  const std::string plain = file("plain.txt");
  const Status a = write_file_atomic(given, "x", {.mode = 0640});
  const Status b = write_file_atomic(plain, "x");
  ::umask(old_mask);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(mode_of(given), 0640u);
  EXPECT_EQ(mode_of(plain), 0644u);
}

/// write_file_atomic(path) fails with INTERNAL, errno `err`, and a message naming the path and
/// strerror(err).
::testing::AssertionResult write_fails_with(const std::string& path, int err) {
  errno = 0;
  const Status s = write_file_atomic(path, "x");
  const int got = errno;
  if (s.ok()) return ::testing::AssertionFailure() << "wrote " << path;
  const std::string& m = s.error().message;
  if (s.error().code != Code::kInternal || got != err || m.find(quoted("cannot write ", path, "")) == std::string::npos ||
      m.find(std::strerror(err)) == std::string::npos) {
    return ::testing::AssertionFailure() << code_name(s.error().code) << ", errno " << got << " (want " << err
                                         << "): " << m;
  }
  return ::testing::AssertionSuccess() << m;
}

TEST_F(FileTest, MissingDirectoryIsInternalWithErrno) {
  EXPECT_TRUE(write_fails_with(file("no/such/dir/out.txt"), ENOENT));
}

TEST_F(FileTest, UnwritableDirectoryIsInternal) {
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
  const std::string path = file("out.txt");
  if (::geteuid() != 0) {
    EXPECT_TRUE(write_fails_with(path, EACCES));
  } else {
    // Root may write anywhere: the write is tried by a child that has dropped to nobody, for
    // whom the directory (root's, r-x for its owner only) is closed.
    const pid_t child = ::fork();
    ASSERT_GE(child, 0) << std::strerror(errno);
    if (child == 0) {
      constexpr uid_t kNobody = 65534;
      if (::setgid(kNobody) != 0 || ::setuid(kNobody) != 0) ::_exit(2);
      const auto r = write_fails_with(path, EACCES);
      if (!r) std::fprintf(stderr, "%s\n", r.message());
      ::_exit(r ? 0 : 1);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << "1: the write did not fail with EACCES as nobody; 2: could not drop to nobody";
  }
  EXPECT_TRUE(entries().empty());
}

TEST_F(FileTest, FailedRenameLeavesNoTemporaryFile) {
  // The target is a non-empty directory: the temporary file is written, then rename fails.
  const std::string path = file("target");
  fs::create_directories(dir_ / "target" / "inside");
  const Status s = write_file_atomic(path, "contents");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, Code::kInternal);
  EXPECT_THAT(s.error().message, HasSubstr(quoted("cannot write ", path, ": rename")));
  EXPECT_THAT(entries(), ::testing::ElementsAre("target"));
}

TEST_F(FileTest, PathWithoutAFileNameIsInvalidArgument) {
  for (const std::string& path : {std::string(), dir_.string() + "/"}) {
    const Status s = write_file_atomic(path, "x");
    ASSERT_FALSE(s.ok()) << path;
    EXPECT_EQ(s.error().code, Code::kInvalidArgument) << path;
    EXPECT_THAT(s.error().message, HasSubstr("expected a file name"));
  }
  EXPECT_TRUE(entries().empty());
}

}  // namespace
}  // namespace slithers::io
