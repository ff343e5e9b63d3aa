#pragma once
// Writing results without ever damaging what is already there: every file is written to a
// temporary sibling and renamed over the target only once complete, so a failed or
// interrupted write leaves the previous file intact.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "vocabulary/number_format.hpp"

namespace hinfmc::study {

using Json = nlohmann::ordered_json;

/// Row-major nested array [[a00, a01, ...], ...]; a vector becomes a flat array.
Json to_json(const Eigen::MatrixXd& matrix);
Json vector_to_json(const Eigen::VectorXd& vector);

using vocabulary::full_precision;
using vocabulary::json_number;

/// Atomically replaces `path` with `content`. InputError naming `option` (e.g. "--json")
/// and the path when the directory does not exist or is not writable.
void write_file_atomically(const std::string& path, const std::string& content,
                           const std::string& option);

/// Reads a whole file; InputError naming the path (and `what` it is) when it is missing or
/// unreadable.
std::string read_text_file(const std::string& path, const std::string& what);

/// Checks up front that `path` could be written (its directory exists and is writable),
/// so a long computation is not wasted on an unwritable target. InputError otherwise.
void require_writable_file(const std::string& path, const std::string& option);

}  // namespace hinfmc::study
