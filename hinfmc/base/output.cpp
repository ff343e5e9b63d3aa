#include "hinfmc/base/output.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hinfmc/base/directory_layout.hpp"
#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

namespace fs = std::filesystem;

Json to_json(const Eigen::MatrixXd& matrix) {
  Json rows = Json::array();
  for (Eigen::Index i = 0; i < matrix.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index j = 0; j < matrix.cols(); ++j) row.push_back(matrix(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

Json vector_to_json(const Eigen::VectorXd& vector) {
  Json values = Json::array();
  for (Eigen::Index i = 0; i < vector.size(); ++i) values.push_back(vector[i]);
  return values;
}

namespace {

/// What a campaign directory owns: a user-named output may not be any of these.
constexpr const char* kCampaignFiles[] = {"results.sqlite",     "results.sqlite-journal",
                                          "results.sqlite-wal", "results.sqlite-shm",
                                          "summary.json",       "report.md",
                                          "report.html",        "tables.tex",
                                          "tables.csv",         kCampaignLockFile};
constexpr const char* kReproductionFiles[] = {"reproduction.md", "reproduction.html"};

bool holds_campaign(const fs::path& dir) {
  std::error_code error;
  return fs::exists(dir / "results.sqlite", error);
}

bool holds_reproduction(const fs::path& dir) {
  return holds_campaign(dir / kFaithfulDir) || holds_campaign(dir / kRigorousDir);
}

template <std::size_t N>
bool is_one_of(const std::string& name, const char* const (&names)[N]) {
  for (const char* owned : names)
    if (name == owned) return true;
  return false;
}

/// The path with its symlinks resolved, a dangling link's target included (the path itself
/// when that fails).
fs::path resolved(const fs::path& path) {
  std::error_code error;
  fs::path current = fs::absolute(path, error);
  if (error) return path;
  // weakly_canonical stops at a dangling link; follow the links by hand first.
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(current, error)); ++hops) {
    const fs::path target = fs::read_symlink(current, error);
    if (error) return path;
    current = target.is_absolute() ? target : current.parent_path() / target;
  }
  const fs::path canonical = fs::weakly_canonical(current, error);
  return error ? path : canonical;
}

/// Whether the path itself (no link followed) names an open descriptor (/dev/stdout,
/// /dev/fd/N, /proc/PID/fd/N).
bool is_descriptor_name(const std::string& path) {
  std::error_code error;
  const std::string absolute = fs::absolute(fs::path(path), error).lexically_normal().string();
  if (absolute == "/dev/stdout" || absolute == "/dev/stderr" || absolute.rfind("/dev/fd/", 0) == 0)
    return true;
  if (absolute.rfind("/proc/", 0) != 0) return false;
  const std::size_t fd = absolute.find("/fd/");
  return fd != std::string::npos && absolute.find('/', fd + 4) == std::string::npos;
}

/// The descriptor name the path is or leads to through symbolic links (a link to /dev/stdout
/// included), or "" when it leads to none.
std::string descriptor_name(const std::string& path) {
  std::error_code error;
  fs::path current = fs::absolute(path, error);
  if (error) return "";
  for (int hops = 0; hops < 40; ++hops) {
    if (is_descriptor_name(current.string())) return current.lexically_normal().string();
    if (!fs::is_symlink(fs::symlink_status(current, error))) return "";
    const fs::path target = fs::read_symlink(current, error);
    if (error) return "";
    current = target.is_absolute() ? target : current.parent_path() / target;
  }
  return "";
}

/// Whether the path names an open descriptor, itself or through links: renaming a file over
/// its target would detach the output from the descriptor the shell redirected, so it is
/// written through even when it leads to a regular file.
bool names_a_descriptor(const std::string& path) {
  return !descriptor_name(path).empty();
}

/// This process's descriptor number that `name` (a descriptor name) denotes, or -1 when it
/// is another process's (/proc/PID/fd/N): that one can only be opened.
int own_descriptor(const std::string& name) {
  if (name == "/dev/stdout") return 1;
  if (name == "/dev/stderr") return 2;
  std::string number;
  const std::string own = "/proc/" + std::to_string(::getpid()) + "/fd/";
  for (const std::string& prefix : {std::string("/dev/fd/"), std::string("/proc/self/fd/"), own})
    if (name.rfind(prefix, 0) == 0) number = name.substr(prefix.size());
  if (number.empty() || number.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoi(number);
}

/// A stream buffer writing to a descriptor it does not own, buffered, at the descriptor's
/// own offset (what a shell's redirection set up).
class DescriptorBuffer : public std::streambuf {
 public:
  explicit DescriptorBuffer(int fd) : fd_(fd) { setp(buffer_, buffer_ + sizeof buffer_); }
  ~DescriptorBuffer() override { sync(); }

 protected:
  int_type overflow(int_type c) override {
    if (sync() != 0) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override {
    const char* next = pbase();
    while (next < pptr()) {
      const ssize_t written = ::write(fd_, next, static_cast<std::size_t>(pptr() - next));
      if (written < 0 && errno == EINTR) continue;
      if (written <= 0) return -1;
      next += written;
    }
    setp(buffer_, buffer_ + sizeof buffer_);
    return 0;
  }

 private:
  int fd_;
  char buffer_[1 << 16];
};

/// Whether `fd` is open for writing.
bool writable_descriptor(int fd) {
  const int flags = ::fcntl(fd, F_GETFL);
  return flags >= 0 && ((flags & O_ACCMODE) == O_WRONLY || (flags & O_ACCMODE) == O_RDWR);
}

/// Whether the followed target is a device, FIFO or socket (not a file a command reads).
bool is_special(const std::string& path) {
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  return !error && fs::exists(status) && !fs::is_regular_file(status) && !fs::is_directory(status);
}

/// Devices, FIFOs and sockets (followed through links), and descriptor names, are written
/// through: renaming a file over them would replace the device or detach the descriptor.
/// Anything else, /dev/shm and /proc/self/cwd/… included, is replaced atomically.
bool writes_through(const std::string& path) {
  return names_a_descriptor(path) || is_special(path);
}

/// The directory a write to `path` needs (that of a symlink's target).
void require_writable_directory(const std::string& path, const std::string& option) {
  if (path.empty()) throw InputError(option + ": expected a file path, got an empty string");
  struct stat status {};
  if (::stat(path.c_str(), &status) != 0 && errno == ELOOP)
    throw InputError(option + " " + path +
                     ": is a loop of symbolic links; expected a file path (remove the links)");
  std::error_code error;
  if (fs::is_directory(path, error))
    throw InputError(option + " " + path + ": is a directory, expected a file path");
  if (writes_through(path)) return;
  const fs::path target = resolved(path);
  const fs::path directory = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(directory, error))
    throw InputError(option + " " + path + ": directory " + directory.string() + " does not exist");
  if (::access(directory.c_str(), W_OK) != 0)
    throw InputError(option + " " + path + ": directory " + directory.string() +
                     " is not writable");
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  std::error_code error;
  return fs::equivalent(a, b, error) || resolved(a) == resolved(b);
}

void require_writable_file(const std::string& path, const std::string& option,
                           const std::vector<std::string>& reads) {
  require_writable_directory(path, option);
  // A device or FIFO is no file anything reads or owns; every other target, a descriptor
  // name leading to a regular file included, is checked where it really is.
  if (is_special(path)) return;
  for (const std::string& input : reads)
    if (same_file(path, input))
      throw InputError(option + " " + path + ": is " + input +
                       ", which this command reads; expected a different output file");
  const fs::path target = resolved(path);
  const fs::path dir = target.parent_path();
  const std::string name = target.filename().string();
  const bool owned = (holds_campaign(dir) &&
                      (is_one_of(name, kCampaignFiles) || name.rfind(".report-", 0) == 0)) ||
                     (dir.filename() == "fig" && holds_campaign(dir.parent_path())) ||
                     (holds_reproduction(dir) && is_one_of(name, kReproductionFiles));
  if (owned)
    throw InputError(option + " " + path + ": belongs to the campaign in " +
                     (dir.filename() == "fig" ? dir.parent_path() : dir).string() +
                     "; expected a file outside what a campaign owns");
}

void require_foreign_output_directory(const std::string& dir, const std::string& option) {
  if (holds_campaign(dir) || holds_reproduction(dir))
    throw InputError(option + " " + dir +
                     ": holds a campaign; expected a directory of its own for this output");
}

namespace {

/// What `dir` holds, in words ("the campaign"), or nullptr when it holds no hinfmc output.
const char* owner_of(const fs::path& dir) {
  std::error_code error;
  if (holds_campaign(dir)) return "the campaign";
  if (holds_reproduction(dir)) return "the reproduction";
  // Two files each, so that an unrelated file of the same name is no output of hinfmc's.
  if (fs::exists(dir / "worst_case.json", error) && fs::exists(dir / "history.csv", error))
    return "the worst-case search";
  if (fs::exists(dir / "trial.json", error) && fs::exists(dir / "series.csv", error))
    return "the trial";
  return nullptr;
}

constexpr std::size_t kMaxOwnershipEntries = 100000;

}  // namespace

void require_own_output_directory(const std::string& dir, const std::string& option,
                                  OwnedOutput kind) {
  std::error_code error;
  const fs::path self = fs::weakly_canonical(fs::absolute(dir, error), error);
  const std::string expected = "; expected a directory of its own for this output";
  for (fs::path above = self.parent_path(); !above.empty(); above = above.parent_path()) {
    if (const char* owner = owner_of(above))
      throw InputError(option + " " + dir + ": lies inside " + owner + " in " + above.string() +
                       expected);
    if (above == above.root_path()) break;
  }
  if (!fs::is_directory(self, error)) return;
  std::size_t entries = 0;
  fs::recursive_directory_iterator walk(self, fs::directory_options::skip_permission_denied, error);
  for (; !error && walk != fs::recursive_directory_iterator(); walk.increment(error)) {
    if (++entries > kMaxOwnershipEntries)
      throw InputError(option + " " + dir + ": holds more than " +
                       std::to_string(kMaxOwnershipEntries) +
                       " files to check for other outputs; expected a new or empty directory");
    const fs::directory_entry& entry = *walk;
    std::error_code entry_error;  // an entry that vanished or cannot be read ends nothing
    if (entry.is_symlink(entry_error) || !entry.is_directory(entry_error)) continue;
    const fs::path& below = entry.path();
    // A reproduction's own two campaigns are its parts, not another output.
    const bool own_part = kind == OwnedOutput::Reproduction && below.parent_path() == self &&
                          (below.filename() == kFaithfulDir || below.filename() == kRigorousDir);
    if (own_part) {
      walk.disable_recursion_pending();
      continue;
    }
    if (const char* owner = owner_of(below))
      throw InputError(option + " " + dir + ": holds " + owner + " in " + below.string() +
                       expected);
  }
}

std::string shell_word(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of(
                                          "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                          "0123456789/._+-=,:@%") == std::string::npos;
  if (plain) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

void require_figure_directory(const std::string& dir, const std::string& option) {
  const fs::path figures = fs::path(dir) / "fig";
  std::error_code error;
  if (fs::exists(figures, error) && !fs::is_directory(figures, error))
    throw InputError(option + " " + dir + ": " + figures.string() +
                     " is not a directory; the report needs it for its figures (move it away)");
}

void write_file_atomically(const std::string& path, const std::string& content,
                           const std::string& option) {
  AtomicFile file(path, option);
  file.stream() << content;
  file.commit();
}

AtomicFile::AtomicFile(const std::string& path, const std::string& option)
    : path_(path), option_(option) {
  require_writable_directory(path, option);
  if (const int fd = own_descriptor(descriptor_name(path)); fd >= 0) {
    // One of this process's descriptors: written through it, never reopened.
    if (!writable_descriptor(fd))
      throw InputError(option + " " + path + ": descriptor " + std::to_string(fd) +
                       " is not open for writing");
    descriptor_ = std::make_unique<DescriptorBuffer>(fd);
    through_.rdbuf(descriptor_.get());
    stream_ = &through_;
    return;
  }
  if (writes_through(path)) {
    // A device, FIFO or another process's descriptor: written into directly.
    out_.open(path, std::ios::binary);
  } else {
    // A symlink stays a symlink: its target is what gets replaced.
    std::error_code error;
    target_ = fs::is_symlink(fs::symlink_status(path, error)) ? resolved(path).string() : path;
    temporary_ = target_ + ".tmp." + std::to_string(::getpid());
    out_.open(temporary_, std::ios::binary | std::ios::trunc);
  }
  if (!out_) throw InputError(option + " " + path + ": cannot write: " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (!committed_ && !temporary_.empty()) {
    out_.close();
    std::remove(temporary_.c_str());
  }
}

void AtomicFile::commit() {
  // The path was checked when the file was opened: a write that fails now (a full disk, a
  // device that takes nothing) is the storage's failure, exit 1, not bad input.
  if (descriptor_) {
    through_.flush();
    if (!through_)
      throw StorageFailure(option_ + " " + path_ + ": cannot write: " + std::strerror(errno));
    committed_ = true;
    return;
  }
  out_.flush();
  const bool written = static_cast<bool>(out_);
  out_.close();
  if (!written || out_.fail())
    throw StorageFailure(option_ + " " + path_ + ": cannot write: " + std::strerror(errno));
  if (temporary_.empty()) {  // written through
    committed_ = true;
    return;
  }
  if (std::rename(temporary_.c_str(), target_.c_str()) != 0)
    throw StorageFailure(option_ + " " + path_ + ": cannot replace: " + std::strerror(errno));
  committed_ = true;
}

std::string read_text_file(const std::string& path, const std::string& what,
                           std::uintmax_t max_bytes) {
  const auto too_large = [&] {
    const std::string limit = max_bytes % (std::uintmax_t{1} << 20) == 0
                                  ? std::to_string(max_bytes >> 20) + " MiB"
                                  : std::to_string(max_bytes) + " bytes";
    return InputError(path + ": larger than " + limit + " (" + std::to_string(max_bytes) +
                      " bytes), the limit of a " + what);
  };
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (fs::is_directory(status)) throw InputError(path + ": is a directory, expected the " + what);
  // A regular file is sized before it is read; anything else (a pipe, /dev/zero) is read in
  // chunks up to the limit.
  if (fs::is_regular_file(status)) {
    const std::uintmax_t size = fs::file_size(path, error);
    if (!error && size > max_bytes) throw too_large();
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the " + what);
  std::string text;
  std::string chunk(std::size_t{1} << 16, '\0');
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto n = static_cast<std::uintmax_t>(in.gcount());
    if (n > max_bytes - text.size()) throw too_large();
    text.append(chunk, 0, static_cast<std::size_t>(n));
  }
  if (in.bad()) throw InputError(path + ": cannot read the " + what);
  return text;
}

}  // namespace hinfmc::study
