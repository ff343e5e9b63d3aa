#include "hinfmc/store/campaign_store.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/store/result_reader.hpp"

namespace hinfmc::study {

namespace fs = std::filesystem;

namespace {

/// This process's held locks: lock file → (descriptor, holders).
struct HeldLocks {
  std::mutex mutex;
  std::map<std::string, std::pair<int, int>> files;
};
HeldLocks& held_locks() {
  static HeldLocks locks;
  return locks;
}

}  // namespace

CampaignLock::CampaignLock(const std::string& dir, const std::string& option) {
  const std::string path = (fs::path(dir) / kCampaignLockFile).string();
  std::error_code error;
  const fs::path canonical_dir = fs::weakly_canonical(fs::absolute(dir, error), error);
  key_ = ((error ? fs::path(dir) : canonical_dir) / kCampaignLockFile).string();
  HeldLocks& held = held_locks();
  const std::lock_guard<std::mutex> guard(held.mutex);
  if (const auto found = held.files.find(key_); found != held.files.end()) {
    ++found->second.second;
    return;
  }
  errno = 0;
  // Never through a symbolic link, and only a file of its own: the lock is written (the
  // holder's pid), so a link planted as .hinfmc.lock would have hinfmc overwrite its target.
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0)
    throw InputError(option + " " + dir + ": cannot create the lock file " + path + ": " +
                     (errno == ELOOP ? std::string("it is a symbolic link; expected a regular "
                                                   "file or none")
                                     : std::string(std::strerror(errno))));
  struct stat status {};
  if (::fstat(fd, &status) != 0 || !S_ISREG(status.st_mode) || status.st_nlink != 1) {
    ::close(fd);
    throw InputError(option + " " + dir + ": the lock file " + path +
                     " is not a regular file of its own (a hard link or a device); expected a "
                     "regular file or none");
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    char holder[32] = {};
    const ssize_t read = ::pread(fd, holder, sizeof holder - 1, 0);
    ::close(fd);
    throw InputError(option + " " + dir + ": another hinfmc process" +
                     (read > 0
                          ? " (pid " + std::string(holder, static_cast<std::size_t>(read)) + ")"
                          : std::string()) +
                     " is writing this campaign; wait for it to end (or stop it) and run again");
  }
  // The holder's pid, for the message a second writer gets.
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(fd, 0) == 0 && ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
    // The pid is only for the message; a lock without it is still a lock.
  }
  held.files[key_] = {fd, 1};
}

CampaignLock::~CampaignLock() {
  HeldLocks& held = held_locks();
  const std::lock_guard<std::mutex> guard(held.mutex);
  const auto found = held.files.find(key_);
  if (found == held.files.end() || --found->second.second > 0) return;
  ::close(found->second.first);
  held.files.erase(found);
}

void prepare_output_directory(const std::string& out_dir) {
  const fs::path dir(out_dir);
  std::error_code error;
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir))
    throw InvalidSetting(
        "out", out_dir,
        "a directory that can be created" + (error ? " (" + error.message() + ")" : std::string()));
  if (::access(dir.c_str(), W_OK) != 0)
    throw InvalidSetting("out", out_dir, "a writable directory");
  const std::string db_path = results_database_path(out_dir);
  if (fs::exists(db_path))
    throw InvalidSetting("out", out_dir,
                         "a directory without a campaign (" + db_path +
                             " already exists: resume that campaign or choose another directory)");
}

std::unique_ptr<ResultStore> create_campaign_store(const std::string& out_dir,
                                                   const CampaignRecord& record) {
  return std::make_unique<ResultStore>(ResultStore::create(results_database_path(out_dir), record));
}

ResumedStore resume_campaign_store(const std::string& out_dir, const CampaignRecord& record) {
  const std::string db_path = results_database_path(out_dir);
  if (!fs::exists(db_path))
    throw InvalidSetting("resume", out_dir,
                         "a directory holding a campaign (" + db_path + " does not exist)");
  // SQLite needs to create its journal beside the database (an immutable or read-only
  // directory fails there, not at open).
  if (::access(out_dir.c_str(), W_OK) != 0 || ::access(db_path.c_str(), W_OK) != 0)
    throw InvalidSetting(
        "resume", out_dir,
        std::string("a writable directory and database (") + std::strerror(errno) + ")");
  ResumedStore resumed;
  resumed.store = std::make_unique<ResultStore>(ResultStore::open_existing(db_path));
  const ResultReader reader(resumed.store->database());
  const CampaignRecord stored = reader.campaign();
  if (stored.config_json != record.config_json) {
    // A campaign of an earlier hinfmc lacks keys added since; filled in, it may still match.
    nlohmann::json there;
    try {
      there = comparable_config(nlohmann::json::parse(stored.config_json));
    } catch (const nlohmann::json::exception&) {
      there = nullptr;
    }
    const std::string difference = config_difference(
        there, nlohmann::json::parse(record.config_json), "stored campaign", "this run");
    if (!difference.empty())
      throw InputError(db_path + ": was run with a different configuration (" + difference +
                       "); refusing to mix results");
  }
  if (stored.shard_index != record.shard_index || stored.shard_count != record.shard_count)
    throw InputError(db_path + ": holds shard " + std::to_string(stored.shard_index) + "/" +
                     std::to_string(stored.shard_count) + ", not the requested one");
  resumed.done = reader.completed_trials();
  resumed.finished = !stored.finished_at.empty();
  return resumed;
}

}  // namespace hinfmc::study
