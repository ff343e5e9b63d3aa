#pragma once
// Plain text files of the report that are rewritten whole (figure data, scripts' inputs).
//
// Thread safety: one call writes one file; calls on distinct paths may run concurrently.
#include <string>

namespace hinfmc::reports::detail {

/// Writes `text` to `path` (truncating). Throws std::runtime_error naming the path.
void write_text(const std::string& path, const std::string& text);

}  // namespace hinfmc::reports::detail
