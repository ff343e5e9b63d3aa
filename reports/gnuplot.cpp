#include "reports/gnuplot.hpp"

#include <cstdio>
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
    FILE* gnuplot = ::popen("gnuplot 2>&1", "w");
    if (!gnuplot) throw std::runtime_error("cannot start gnuplot");
    const std::string full =
        terminal[0] + "\nset output " + quoted(output) + "\n" + script + "\nunset output\n";
    std::fwrite(full.data(), 1, full.size(), gnuplot);
    const int status = ::pclose(gnuplot);
    if (status != 0)
      throw std::runtime_error("gnuplot failed (status " + std::to_string(status) +
                               ") while drawing " + output);
  }
}

}  // namespace hinfmc::reports
