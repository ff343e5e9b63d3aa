#include "hinfmc/reports/gnuplot.hpp"

#include <pthread.h>
#include <signal.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace hinfmc::reports {

std::string gnuplot_string(const std::string& text) {
  static const char* const kVerbatim = " .,:_+-=()/%[]{}^~";
  std::string out = "\"";
  for (char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    const bool verbatim = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
                          (c >= '0' && c <= '9') || (c != '\0' && std::strchr(kVerbatim, c));
    if (verbatim) {
      out += c;
    } else {
      // gnuplot reads an escape that starts with 0 as up to four octal digits, any other as
      // up to three: a byte below 0100 gets a leading 0, so that no escape can swallow a
      // digit written after it ("\001" then "0" would read as "\0010", a backspace).
      if (byte < 0100)
        out += "\\0";
      else
        out += '\\';
      out += static_cast<char>('0' + (byte >> 6));
      out += static_cast<char>('0' + ((byte >> 3) & 7));
      out += static_cast<char>('0' + (byte & 7));
    }
  }
  return out + "\"";
}

std::string gnuplot_path(const std::string& path) {
  const bool plain = !path.empty() && (path[0] == '/' || path.rfind("./", 0) == 0);
  return gnuplot_string(plain ? path : "./" + path);
}

namespace {

/// Starts gnuplot reading commands from a pipe. If gnuplot is missing or dies early,
/// writing to the pipe raises SIGPIPE, whose default action kills the process without a
/// word (figures are drawn from several threads, so a per-thread mask is not enough).
/// Ignoring it process-wide turns that into a failed write, reported through gnuplot's
/// exit status.
std::FILE* start_gnuplot() {
  static const bool sigpipe_ignored = (std::signal(SIGPIPE, SIG_IGN), true);
  (void)sigpipe_ignored;
  std::FILE* gnuplot = ::popen("gnuplot 2>&1", "w");
  if (!gnuplot) throw std::runtime_error("cannot start gnuplot");
  return gnuplot;
}

/// The figure's commands: the script once per terminal, each pass after `reset` (every
/// setting but terminal and output back to its default), so that one process draws both
/// files exactly as two fresh processes did (tests/reports/gnuplot_test.cpp, byte for
/// byte): starting gnuplot costs about as much as drawing.
std::string figure_commands(const std::string& script, const std::string& stem, int width,
                            int height) {
  const std::string size = std::to_string(width) + "," + std::to_string(height);
  const std::string terminals[2][2] = {
      {"set terminal svg size " + size + " dynamic enhanced font 'Helvetica,12'", ".svg"},
      {"set terminal pngcairo size " + size + " enhanced font 'Helvetica,10'", ".png"}};
  std::string commands;
  for (const auto& terminal : terminals)
    commands += "reset\n" + terminal[0] + "\nset output " + gnuplot_path(stem + terminal[1]) +
                "\n" + script + "\nunset output\n";
  return commands;
}

}  // namespace

void plot(const std::string& script, const std::string& stem, int width, int height) {
  const std::string commands = figure_commands(script, stem, width, height);
  std::FILE* gnuplot = start_gnuplot();
  std::fwrite(commands.data(), 1, commands.size(), gnuplot);
  const int status = ::pclose(gnuplot);
  if (status != 0)
    throw std::runtime_error("gnuplot failed (status " + std::to_string(status) +
                             ") while drawing " + stem + ".svg and .png");
}

}  // namespace hinfmc::reports
