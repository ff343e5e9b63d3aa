#pragma once
// Writing results without ever damaging what is already there: every file is written to a
// temporary sibling and renamed over the target only once complete, so a failed or
// interrupted write leaves the previous file intact. A user-named output may not be a file
// the command reads or a file a campaign directory owns; a device, FIFO or anything under
// /dev or /proc is written through, and a symlink's target is replaced, never the link.
#include <Eigen/Core>
#include <cstdint>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/number_format.hpp"

namespace hinfmc::study {

using Json = nlohmann::ordered_json;

/// Row-major nested array [[a00, a01, ...], ...]; a vector becomes a flat array.
Json to_json(const Eigen::MatrixXd& matrix);
Json vector_to_json(const Eigen::VectorXd& vector);

using vocabulary::full_precision;
using vocabulary::json_number;

/// Atomically replaces `path` (a symlink's target) with `content`, or writes through to a
/// device or FIFO. InputError naming `option` (e.g. "--json") and the path when the
/// directory does not exist or is not writable, or the write fails.
void write_file_atomically(const std::string& path, const std::string& content,
                           const std::string& option);

/// A file written as it is produced (so a long series is never held in memory) and put in
/// place atomically by commit(): until then, and if commit() is never reached, `path` is
/// untouched and the temporary sibling is removed.
class AtomicFile {
 public:
  AtomicFile(const std::string& path, const std::string& option);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ostream& stream() { return *stream_; }
  /// Flushes and renames over `path`; InputError naming the option on a failed write.
  void commit();

 private:
  std::string path_, option_;
  std::string target_;     ///< what is replaced (a symlink's target)
  std::string temporary_;  ///< empty when written through
  std::ofstream out_;
  /// An open descriptor the path names (/dev/stdout, /dev/fd/N, or a link to one): written
  /// through it at its offset, never reopened, which would truncate what the caller wrote
  /// before and let the caller's later output overwrite this.
  std::unique_ptr<std::streambuf> descriptor_;
  std::ostream through_{nullptr};
  std::ostream* stream_ = &out_;
  bool committed_ = false;
};

/// Reads a whole file; InputError naming the path (and `what` it is) when it is missing,
/// unreadable, or larger than `max_bytes` (a regular file is sized before it is read, a pipe
/// or device read up to the limit, so /dev/zero cannot exhaust memory).
std::string read_text_file(const std::string& path, const std::string& what,
                           std::uintmax_t max_bytes = UINTMAX_MAX);

/// Checks up front that the user-named output `path` could be written (its directory exists
/// and is writable), so a long computation is not wasted on an unwritable target, and that
/// it names neither one of `reads` (the files the command reads) nor a file a campaign or
/// reproduction directory owns (results.sqlite, summary.json, the report, fig/…).
/// InputError naming `option` otherwise.
void require_writable_file(const std::string& path, const std::string& option,
                           const std::vector<std::string>& reads = {});

/// True when the two paths name one file (links and hard links resolved; either may not exist
/// yet).
bool same_file(const std::string& a, const std::string& b);

/// Refuses (InputError naming `option`) an output directory that holds a campaign or a
/// reproduction: a command writing its own report there would replace the campaign's.
void require_foreign_output_directory(const std::string& dir, const std::string& option);

/// What an output directory holds for hinfmc, told by its files: a campaign
/// (results.sqlite), a reproduction (a campaign in paper-faithful/ or rigorous/), a worst-case
/// search (worst_case.json) or a trial (trial.json).
enum class OwnedOutput { Campaign, Reproduction, WorstCase, Trial };

/// Directory ownership: refuses (InputError naming `option` and `dir`) an output directory
/// that lies inside a directory another hinfmc output owns (a campaign's, its fig/ included,
/// a reproduction's, a worst-case search's, a trial's), or that holds one in a sub-directory.
/// `kind` is what the command writes there; its own parts are not another's (a
/// reproduction's two campaigns). An existing `dir` is searched without following symlinks,
/// up to 100000 entries (beyond that it is refused: a new or empty directory is expected).
void require_own_output_directory(const std::string& dir, const std::string& option,
                                  OwnedOutput kind);

/// Refuses (InputError naming `option` and `dir`) a DIR/fig that exists and is not a
/// directory: the campaign report writes its figures there.
void require_figure_directory(const std::string& dir, const std::string& option);

/// `word` as one word of a POSIX shell command line, for the commands hinfmc prints to be
/// pasted: unchanged when it holds only letters, digits and `/._+-=,:@%`, else in single
/// quotes (a quote inside as '\'').
std::string shell_word(const std::string& word);

/// The advisory-lock file of a campaign directory (see campaign_store.hpp).
inline constexpr const char* kCampaignLockFile = ".hinfmc.lock";

}  // namespace hinfmc::study
