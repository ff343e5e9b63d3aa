#include "reports/gnuplot.hpp"

#include <pthread.h>
#include <signal.h>

#include <csignal>
#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace hinfmc::reports {

std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += '\'';
    out += c;
  }
  return out + "'";
}

void plot(const std::string& script, const std::string& stem, int width, int height) {
  const std::string size = std::to_string(width) + "," + std::to_string(height);
  const std::string terminals[2][2] = {
      {"set terminal svg size " + size + " dynamic enhanced font 'Helvetica,12'", ".svg"},
      {"set terminal pngcairo size " + size + " enhanced font 'Helvetica,10'", ".png"}};
  for (const auto& terminal : terminals) {
    const std::string output = stem + terminal[1];
    const std::string full =
        terminal[0] + "\nset output " + quoted(output) + "\n" + script + "\nunset output\n";
    // If gnuplot is missing or dies early, writing to the pipe raises SIGPIPE, whose default
    // action kills the process without a word (figures are drawn from several threads, so a
    // per-thread mask is not enough). Ignoring it process-wide turns that into a failed
    // write, reported below through gnuplot's exit status.
    static const bool sigpipe_ignored = (std::signal(SIGPIPE, SIG_IGN), true);
    (void)sigpipe_ignored;
    FILE* gnuplot = ::popen("gnuplot 2>&1", "w");
    if (!gnuplot) throw std::runtime_error("cannot start gnuplot");
    std::fwrite(full.data(), 1, full.size(), gnuplot);
    const int status = ::pclose(gnuplot);
    if (status != 0)
      throw std::runtime_error("gnuplot failed (status " + std::to_string(status) +
                               ") while drawing " + output);
  }
}

}  // namespace hinfmc::reports
