#include "slithers/server/model_repository.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "slithers/convert/convert.hpp"
#include "slithers/core/io/file.hpp"

namespace slithers::server {

Error not_found_robot(std::string_view name, std::string_view field) {
  return Error{Code::kNotFound, fmt::format("{}: no hosted robot '{}' (ListRobots lists the hosted models)", field,
                                            name)};
}

namespace {

constexpr mode_t kFileMode = 0640;
constexpr mode_t kDirMode = 0750;
constexpr const char* kTempMarker = ".tmp.";
/// Longest model name (convert::kMaxModelNameLength, checked again here).
constexpr std::size_t kMaxNameLength = 64;
static_assert(kMaxNameLength == convert::kMaxModelNameLength);

/// The code of an I/O failure of the repository with errno `err`.
Code io_code(int err) {
  if (err == ENOSPC || err == EDQUOT) return Code::kResourceExhausted;
  // Read-only, inaccessible or vanished directory: the server is fine, its repository is not.
  if (err == EROFS || err == EACCES || err == EPERM || err == ENOENT || err == ENOTDIR) return Code::kFailedPrecondition;
  return Code::kInternal;
}

/// An I/O failure of the repository in `dir`. The message names the directory first, then what
/// failed and the system's reason.
Error io_error(int err, const std::string& dir, const std::string& what) {
  return Error{io_code(err), fmt::format("model repository '{}': {}: {}", dir, what, std::strerror(err))};
}

Status fsync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return io_error(errno, dir, "open the directory");
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return io_error(err, dir, "fsync the directory");
  return Status::Ok();
}

Status make_dirs(const std::string& dir) {
  std::string partial;
  std::size_t pos = 0;
  while (pos != std::string::npos) {
    pos = dir.find('/', pos + 1);
    partial = dir.substr(0, pos);
    if (partial.empty()) continue;
    if (::mkdir(partial.c_str(), kDirMode) == 0) {
      // mkdir applies the umask; the mode of a directory created here is exactly kDirMode.
      if (::chmod(partial.c_str(), kDirMode) != 0) return io_error(errno, dir, fmt::format("chmod '{}'", partial));
    } else if (errno != EEXIST) {
      return io_error(errno, dir, fmt::format("create directory '{}'", partial));
    }
  }
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return io_error(errno, dir, "stat");
  if (!S_ISDIR(st.st_mode)) return Error{Code::kFailedPrecondition, fmt::format("model repository: '{}' is not a directory", dir)};
  return Status::Ok();
}

/// Writes `data` to dir/name atomically (io::write_file_atomic: temp file in the same directory,
/// fsync, rename, fsync dir), with the mode kFileMode.
Status write_atomically(const std::string& dir, const std::string& name, const std::string& data) {
  if (auto s = io::write_file_atomic(fmt::format("{}/{}", dir, name), data, {.mode = kFileMode}); !s) {
    const Code code = io_code(errno);
    return Error{code, fmt::format("model repository '{}': {}", dir, s.error().message)};
  }
  return Status::Ok();
}

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// A temporary file of write_atomically: ".<name>.json.tmp.XXXXXX". The suffix has no '.',
/// so a temporary file never ends in ".json" (and a model file named ".x.tmp.y.json" is no temp).
bool is_temp_file(const std::string& f) {
  return f.front() == '.' && f.find(kTempMarker) != std::string::npos && !ends_with(f, ".json");
}

}  // namespace

Result<std::unique_ptr<ModelRepository>> ModelRepository::open(const std::string& dir, RepositoryLimits limits) {
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  std::unique_ptr<ModelRepository> repo(new ModelRepository(d, limits));
  for (const auto& name : model::builtin_model_names()) {
    auto m = model::builtin_model(name);
    if (!m) return std::move(m).error();
    auto shared = model::make_shared_model(std::move(m).value());
    if (!shared) return std::move(shared).error();
    repo->models_[name] = Entry{std::move(shared).value(), true};
  }
  if (!d.empty()) {
    if (auto s = make_dirs(d); !s) return s.error();
    if (auto s = repo->load(); !s) return s.error();
    if (repo->stored_bytes_.size() > limits.max_models || repo->total_bytes_ > limits.max_repository_bytes) {
      spdlog::warn("model repository: '{}' holds {} models, {} bytes: beyond --max-models {} or --max-repository-bytes "
                   "{}; PutRobot of new models is refused until models are deleted",
                   d, repo->stored_bytes_.size(), repo->total_bytes_, limits.max_models, limits.max_repository_bytes);
    }
  }
  return repo;
}

Status ModelRepository::check_name(std::string_view name, std::string_view field) {
  // Independent of the request validation on purpose: this is the last check before a name
  // becomes a path.
  if (name.empty()) return Error{Code::kInvalidArgument, fmt::format("{}: must not be empty", field)};
  if (name.size() > kMaxNameLength) {
    return Error{Code::kInvalidArgument,
                 fmt::format("{}: at most {} characters, got {}", field, kMaxNameLength, name.size())};
  }
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    if (!ok) {
      return Error{Code::kInvalidArgument,
                   fmt::format("{}: character 0x{:02x} not allowed in a model name (use [A-Za-z0-9_.-])", field,
                               static_cast<unsigned>(static_cast<unsigned char>(c)))};
    }
  }
  if (name == "." || name == "..") {
    return Error{Code::kInvalidArgument, fmt::format("{}: '{}' is not a model name", field, name)};
  }
  return Status::Ok();
}

Result<std::string> ModelRepository::file_of(const std::string& name) const {
  if (auto s = check_name(name); !s) return s.error();
  if (dir_.empty()) return Error{Code::kFailedPrecondition, "model repository: memory only, no directory"};
  return fmt::format("{}/{}.json", dir_, name);
}

Status ModelRepository::load() {
  DIR* dp = ::opendir(dir_.c_str());
  if (dp == nullptr) return io_error(errno, dir_, "list the directory");
  std::vector<std::string> files;
  while (const dirent* e = ::readdir(dp)) {
    const std::string f = e->d_name;
    if (f == "." || f == "..") continue;
    if (is_temp_file(f)) {
      // Left over by a write interrupted before its rename: never acknowledged, safe to drop.
      const std::string p = fmt::format("{}/{}", dir_, f);
      if (::unlink(p.c_str()) == 0) spdlog::warn("model repository: removed leftover temporary file '{}'", p);
      continue;
    }
    // Every "<name>.json", hidden ones too: ".x" is a valid model name and PutRobot stores it.
    if (!ends_with(f, ".json")) continue;
    files.push_back(f);
  }
  ::closedir(dp);
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const std::string p = fmt::format("{}/{}", dir_, f);
    const std::string stem = f.substr(0, f.size() - 5);
    const auto skip = [&](const std::string& why) {
      spdlog::error("model repository: skipping '{}': {}", p, why);
      skipped_.push_back(p);
    };
    auto text = io::read_file(p, io::kMaxTextFileBytes);
    if (!text) {
      skip(text.error().message);
      continue;
    }
    auto pm = convert::model_from_json(*text, p);
    if (!pm) {
      skip(pm.error().message);
      continue;
    }
    auto m = convert::model_from_proto(*pm, "model");
    if (!m) {
      skip(m.error().message);
      continue;
    }
    if ((*m)->name != stem) {
      skip(fmt::format("model name '{}' does not match the file name (expected '{}.json')", (*m)->name, (*m)->name));
      continue;
    }
    if (auto it = models_.find(stem); it != models_.end() && it->second.builtin) {
      skip(fmt::format("'{}' is a built-in model and cannot be replaced", stem));
      continue;
    }
    models_[stem] = Entry{std::move(m).value(), false};
    stored_bytes_[stem] = text->size();
    total_bytes_ += text->size();
    spdlog::info("model repository: loaded '{}' from '{}'", stem, p);
  }
  return Status::Ok();
}

std::optional<ModelRepository::Entry> ModelRepository::get(const std::string& name) const {
  std::shared_lock lock(mu_);
  const auto it = models_.find(name);
  if (it == models_.end()) return std::nullopt;
  return it->second;
}

std::vector<ModelRepository::Entry> ModelRepository::list() const {
  std::shared_lock lock(mu_);
  std::vector<Entry> out;
  out.reserve(models_.size());
  for (const auto& [name, e] : models_) out.push_back(e);
  return out;
}

std::vector<std::string> ModelRepository::names() const {
  std::shared_lock lock(mu_);
  std::vector<std::string> out;
  for (const auto& [name, e] : models_) out.push_back(name);
  return out;
}

Result<bool> ModelRepository::put(std::shared_ptr<const model::RobotModel> m) {
  if (!m) return Error{Code::kInternal, "model repository: null model"};
  if (auto s = check_name(m->name, "model.name"); !s) return s.error();
  std::lock_guard write_lock(write_mu_);
  bool created = true;
  {
    std::shared_lock lock(mu_);
    if (const auto it = models_.find(m->name); it != models_.end()) {
      if (it->second.builtin) {
        return Error{Code::kFailedPrecondition,
                     fmt::format("model.name: '{}' is a built-in model and cannot be replaced", m->name)};
      }
      created = false;
    }
  }
  const std::string json = convert::model_to_json(convert::to_proto(*m));
  if (json.size() > limits_.max_model_bytes) {
    return Error{Code::kResourceExhausted,
                 fmt::format("model: {} bytes stored, more than the {} a hosted model may have (--max-model-bytes)",
                             json.size(), limits_.max_model_bytes)};
  }
  const auto old = stored_bytes_.find(m->name);
  const std::size_t old_bytes = old == stored_bytes_.end() ? 0 : old->second;
  if (created && stored_bytes_.size() >= limits_.max_models) {
    return Error{Code::kResourceExhausted,
                 fmt::format("model repository: {} models hosted, the most allowed (--max-models {}); delete one first",
                             stored_bytes_.size(), limits_.max_models)};
  }
  if (total_bytes_ - old_bytes + json.size() > limits_.max_repository_bytes) {
    return Error{Code::kResourceExhausted,
                 fmt::format("model repository: {} bytes stored; this model's {} more would exceed the {} allowed "
                             "(--max-repository-bytes); delete models first",
                             total_bytes_, json.size() - std::min(json.size(), old_bytes), limits_.max_repository_bytes)};
  }
  if (!dir_.empty()) {
    if (auto s = write_atomically(dir_, m->name + ".json", json); !s) return s.error();
  }
  total_bytes_ = total_bytes_ - old_bytes + json.size();
  stored_bytes_[m->name] = json.size();
  const std::string name = m->name;  // (the assignment below moves m before the key is read)
  std::unique_lock lock(mu_);
  models_[name] = Entry{std::move(m), false};
  return created;
}

Status ModelRepository::remove(const std::string& name) {
  if (auto s = check_name(name); !s) return s;
  std::lock_guard write_lock(write_mu_);
  {
    std::shared_lock lock(mu_);
    const auto it = models_.find(name);
    if (it == models_.end()) return not_found_robot(name, "name");
    if (it->second.builtin) {
      return Error{Code::kFailedPrecondition, fmt::format("name: '{}' is a built-in model and cannot be deleted", name)};
    }
  }
  if (!dir_.empty()) {
    auto p = file_of(name);
    if (!p) return p.error();
    if (::unlink(p->c_str()) != 0 && errno != ENOENT) return io_error(errno, dir_, fmt::format("delete '{}'", *p));
    if (auto s = fsync_dir(dir_); !s) return s;
  }
  if (const auto it = stored_bytes_.find(name); it != stored_bytes_.end()) {
    total_bytes_ -= it->second;
    stored_bytes_.erase(it);
  }
  std::unique_lock lock(mu_);
  models_.erase(name);
  return Status::Ok();
}

}  // namespace slithers::server
