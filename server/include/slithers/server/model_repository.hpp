#pragma once
/// @file model_repository.hpp
/// The hosted robot models: the built-ins plus one Protobuf-JSON file per model in a directory.
/// Writes are atomic (temporary file in the same directory, fsync, rename, fsync of the
/// directory), so a crash leaves either the old or the new file, never half of one.
/// Thread-safe: reads share a lock; writes are serialised and swap the in-memory entry only after
/// the file is durable.
///
/// Files are created 0640 and a directory the repository creates is 0750, whatever the umask.
/// Defense in depth beyond the request validation: every name that reaches the file system is
/// checked here again (check_name), so no name can address a file outside the directory.

#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <vector>

#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/result.hpp"

namespace slithers::server {

/// NOT_FOUND for a model name that is not hosted (`name` is validated, so short). The message
/// never lists the hosted models: it stays bounded whatever their number, and tells a caller
/// nothing that ListRobots would not.
Error not_found_robot(std::string_view name, std::string_view field);

/// Caps on what PutRobot may store (ServerConfig --max-model-bytes, --max-models,
/// --max-repository-bytes). Sizes are those of the models' JSON files (memory-only repositories
/// count the same bytes); built-ins are not counted.
struct RepositoryLimits {
  std::size_t max_model_bytes = std::numeric_limits<std::size_t>::max();
  std::size_t max_models = std::numeric_limits<std::size_t>::max();
  std::size_t max_repository_bytes = std::numeric_limits<std::size_t>::max();
};

class ModelRepository {
 public:
  struct Entry {
    std::shared_ptr<const model::RobotModel> model;
    bool builtin = false;
  };

  /// Loads the built-ins and, when `dir` is not empty, every `<name>.json` in it (creating the
  /// directory if missing). A corrupt file is logged and skipped; leftover temporary files of an
  /// interrupted write are removed. Fails only if the directory cannot be created or listed.
  /// Files already in the directory are loaded even beyond `limits` (a warning says so); puts are
  /// then refused until deletes bring the repository within them.
  static Result<std::unique_ptr<ModelRepository>> open(const std::string& dir, RepositoryLimits limits = {});

  std::optional<Entry> get(const std::string& name) const;
  /// Sorted by name.
  std::vector<Entry> list() const;
  std::vector<std::string> names() const;

  /// INVALID_ARGUMENT unless `name` is 1..64 characters of [A-Za-z0-9_.-] and not "." or "..":
  /// a single path component that stays inside the directory. `field` names it in the message.
  static Status check_name(std::string_view name, std::string_view field = "name");

  /// Creates or replaces a hosted model (validated by the caller: make_shared_model) and persists
  /// it. Returns true when the name is new. Built-in names: FAILED_PRECONDITION. Beyond a limit
  /// (RepositoryLimits: model size, model count, repository bytes): RESOURCE_EXHAUSTED. I/O errors:
  /// RESOURCE_EXHAUSTED for a full disk, FAILED_PRECONDITION for a read-only or inaccessible
  /// directory, INTERNAL otherwise; the hosted set is unchanged then.
  Result<bool> put(std::shared_ptr<const model::RobotModel> model);
  /// NOT_FOUND for an unknown name, FAILED_PRECONDITION for a built-in, INVALID_ARGUMENT for a
  /// name check_name refuses; I/O errors as put.
  Status remove(const std::string& name);

  /// The file that holds model `name`: `<dir>/<name>.json`. INVALID_ARGUMENT for a name
  /// check_name refuses; FAILED_PRECONDITION for a memory-only repository (empty dir).
  Result<std::string> file_of(const std::string& name) const;

  const std::string& dir() const { return dir_; }
  /// Files skipped at load (for logs and tests).
  const std::vector<std::string>& skipped_files() const { return skipped_; }

 private:
  ModelRepository(std::string dir, RepositoryLimits limits) : dir_(std::move(dir)), limits_(limits) {}
  Status load();

  std::string dir_;
  RepositoryLimits limits_;
  std::map<std::string, std::size_t> stored_bytes_;  // hosted (not built-in) name -> JSON bytes; guarded by write_mu_
  std::size_t total_bytes_ = 0;                      // sum of stored_bytes_; guarded by write_mu_
  std::vector<std::string> skipped_;
  mutable std::shared_mutex mu_;     // guards models_
  std::mutex write_mu_;              // serialises put/remove (file system + map update)
  std::map<std::string, Entry> models_;
};

}  // namespace slithers::server
