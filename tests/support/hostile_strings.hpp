#pragma once
// Strings built to escape from a gnuplot script or a shell command, shared by the gnuplot
// writer's tests, the command-line tests and the fuzzer's seed corpus. Each holds the
// marker CANARY where a command would create a file: hostile(canary) puts a path there, and
// a test passes only if that file never appears. Every string here runs its command when
// written into a gnuplot script unescaped (GnuplotQuoting.EveryHostileStringIsLiveUnescaped
// checks it), so a test that finds no canary has tested something.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hinfmc::testing {

/// The hostile strings with `canary` (an absolute path) in place of CANARY.
inline std::vector<std::string> hostile_strings(const std::string& canary) {
  const std::vector<std::string> templates = {
      // A newline ends the command; the next line is a command of its own.
      "title\nsystem \"touch CANARY\"\n",
      "title'\nsystem 'touch CANARY'\nprint '",
      "title\"\nsystem \"touch CANARY\"\nprint \"",
      "title\r\n! touch CANARY\n",
      // Quotes closed early, then a command on the same line.
      "x'; system 'touch CANARY'; print '",
      "x\"; system \"touch CANARY\"; print \"",
      // Backquotes are command substitution, inside double quotes too.
      "`touch CANARY`",
      "a`touch CANARY`b",
      "\"`touch CANARY`\"",
      // gnuplot opens a file name starting with < or | as a pipe.
      "<touch CANARY",
      "|touch CANARY",
      "< touch CANARY; echo 1 2",
  };
  std::vector<std::string> strings;
  for (std::string text : templates) {
    const std::size_t at = text.find("CANARY");
    if (at != std::string::npos) text.replace(at, 6, canary);
    strings.push_back(text);
  }
  return strings;
}

/// Strings that trip naive quoting without running a command in gnuplot: quotes, a trailing
/// backslash (joins the next line), control bytes, UTF-8 and bytes that are not UTF-8,
/// macros, shell syntax, gnuplot's enhanced-text markup, a long one.
inline std::vector<std::string> awkward_strings() {
  return {"'", "\"", "\\", "x\\", "''", "\\'", "\\\"", "a\tb", "\x01\x02\x7f", "H∞ θ₁ ‖ΔA‖",
          "\xff\xfe\xfd", "\xe2\x88", "x_1^{2} @&~", "@CMD", "$(touch x); y", "50 % {}[]",
          "#comment", std::string(600, 'x') + "'",
          // an escaped byte followed by digits: each escape must end where gnuplot ends it
          "\x01"
          "0\x02\x7f\x1b\x01\x02\x87",
          "a\t4711",
          "\x1b"
          "0123",
          "\xe2\x88\x9e"
          "1"};
}

/// A file's bytes ("" when it does not exist).
inline std::string slurp_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

}  // namespace hinfmc::testing
