/// @file replay_main.cpp
/// The regression driver: feeds files to a fuzz target's LLVMFuzzerTestOneInput without
/// libFuzzer, e.g. the committed crash inputs of regressions/<target>/ under ctest.
///   slithers_fuzz_replay_<target> PATH...   (a PATH is a file or a directory of files)
/// A missing path is reported and skipped (a target may have no regressions yet); no input at all
/// is an error. A crash aborts the process, so ctest reports the test as failed.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "fuzz_target.hpp"

namespace {

namespace fs = std::filesystem;

bool replay(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "replay: cannot read %s\n", file.c_str());
    return false;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // An allocation of exactly the input's size, so that ASan sees a read past its end.
  auto copy = std::make_unique<std::uint8_t[]>(std::max<std::size_t>(bytes.size(), 1));
  std::copy(bytes.begin(), bytes.end(), copy.get());
  std::fprintf(stderr, "replay: %s (%zu bytes)\n", file.c_str(), bytes.size());
  LLVMFuzzerTestOneInput(bytes.empty() ? nullptr : copy.get(), bytes.size());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t count = 0;
  bool ok = true;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(arg)) {
        if (entry.is_regular_file() && entry.path().filename().string().front() != '.') files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        ok = replay(f) && ok;
        ++count;
      }
    } else if (fs::is_regular_file(arg, ec)) {
      ok = replay(arg) && ok;
      ++count;
    } else {
      std::fprintf(stderr, "replay: %s: no such file or directory (skipped)\n", argv[i]);
    }
  }
  std::printf("replay: %zu inputs replayed%s\n", count, ok ? ", no crash" : ", some could not be read");
  if (count == 0) {
    std::fprintf(stderr, "replay: no input (usage: %s PATH...)\n", argc > 0 ? argv[0] : "replay");
    return 2;
  }
  return ok ? 0 : 1;
}
