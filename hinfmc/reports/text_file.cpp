#include "hinfmc/reports/text_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::reports::detail {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  // The report's own file in its staging directory: a failure is the storage's (exit 1).
  if (!out) throw study::StorageFailure("cannot write " + path + ": " + std::strerror(errno));
}

}  // namespace hinfmc::reports::detail
