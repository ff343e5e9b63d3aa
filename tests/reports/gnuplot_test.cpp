// plot() draws the SVG and the PNG of a figure in one gnuplot process; each file must be
// byte for byte what a fresh gnuplot process, given only that terminal, draws.
#include "reports/gnuplot.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

/// One fresh gnuplot process for one terminal (how every figure was drawn before).
void fresh_process(const std::string& terminal, const fs::path& output, const std::string& script) {
  std::FILE* gnuplot = ::popen("gnuplot", "w");
  ASSERT_NE(gnuplot, nullptr);
  const std::string all =
      terminal + "\nset output '" + output.string() + "'\n" + script + "\nunset output\n";
  std::fwrite(all.data(), 1, all.size(), gnuplot);
  ASSERT_EQ(::pclose(gnuplot), 0);
}

TEST(Gnuplot, OneProcessDrawsBothFilesAsTwoFreshProcessesDo) {
  const fs::path dir = fs::temp_directory_path() / ("hinfmc_gnuplot_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // Settings the first pass changes (key, grid, multiplot, styles, ranges, colours) must not
  // reach the second: a leak would show in the PNG.
  const std::string script =
      "set encoding utf8\nwidth = 2\n$points << EOD\n1 0.5\n2 0.25\n3 0.125\nEOD\n"
      "set key top left box\nset grid\nset style data linespoints\nset xrange [0:6]\n"
      "set multiplot layout 2,1 title 'two panels'\n"
      "plot sin(x) lw width lc rgb '#1f77b4' title 'sin θ', cos(x) dt 2 title 'cos', "
      "$points with points pt 7 title 'ρ'\n"
      "set logscale y\nplot exp(x) with lines lc rgb 'red' notitle\nunset multiplot\n";
  hinfmc::reports::plot(script, (dir / "both").string(), 640, 480);
  fresh_process("set terminal svg size 640,480 dynamic enhanced font 'Helvetica,12'",
                dir / "fresh.svg", script);
  fresh_process("set terminal pngcairo size 640,480 enhanced font 'Helvetica,10'",
                dir / "fresh.png", script);
  const std::string svg = read(dir / "both.svg"), png = read(dir / "both.png");
  ASSERT_GT(svg.size(), 1000u);
  ASSERT_GT(png.size(), 1000u);
  EXPECT_TRUE(svg == read(dir / "fresh.svg")) << "the SVG differs from a fresh process's";
  EXPECT_TRUE(png == read(dir / "fresh.png")) << "the PNG differs from a fresh process's";
  fs::remove_all(dir);
}

TEST(Gnuplot, AFailingScriptNamesTheFigure) {
  const fs::path dir =
      fs::temp_directory_path() / ("hinfmc_gnuplot_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  try {
    hinfmc::reports::plot("plot sin(", (dir / "broken").string(), 300, 200);
    ADD_FAILURE() << "a broken script was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.svg"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
