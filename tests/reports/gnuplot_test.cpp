// plot() draws the SVG and the PNG of a figure in one gnuplot process; each file must be
// byte for byte what a fresh gnuplot process, given only that terminal, draws. Every string
// and path written into a script reaches gnuplot as data: gnuplot itself reads hostile
// strings back unchanged, and the commands they carry never run.
#include "hinfmc/reports/gnuplot.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "hinfmc/reports/figure_support.hpp"
#include "tests/support/hostile_strings.hpp"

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
    // What gnuplot said, not a status number alone.
    EXPECT_NE(std::string(e.what()).find("invalid expression"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

/// What `draw` writes to this process's standard output (descriptor 1), captured in a file.
std::string standard_output_of(const std::function<void()>& draw) {
  std::fflush(stdout);
  std::FILE* capture = std::tmpfile();
  const int saved = ::dup(STDOUT_FILENO);
  ::dup2(::fileno(capture), STDOUT_FILENO);
  draw();
  std::fflush(stdout);
  ::dup2(saved, STDOUT_FILENO);
  ::close(saved);
  std::rewind(capture);
  std::string text;
  for (int c; (c = std::fgetc(capture)) != EOF;) text += static_cast<char>(c);
  std::fclose(capture);
  return text;
}

// gnuplot's warnings stay out of the command's standard output (`--quiet` is quiet, and
// tables printed there are not interleaved with them); the figure is still drawn.
TEST(Gnuplot, WarningsDoNotReachStandardOutput) {
  const fs::path dir =
      fs::temp_directory_path() / ("hinfmc_gnuplot_warn_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = standard_output_of([&] {
    // A title ending in a backslash is "spurious" to the enhanced text parser: a warning.
    hinfmc::reports::plot("set title \"a\\\\\"\nplot x", (dir / "warned").string(), 300, 200);
  });
  EXPECT_EQ(out, "");
  EXPECT_TRUE(fs::exists(dir / "warned.svg"));
  fs::remove_all(dir);
}

/// Runs `script` in a fresh gnuplot process with `dir` as its working directory; gnuplot's
/// messages are discarded (a hostile script may well be an invalid one).
void run_gnuplot(const fs::path& dir, const std::string& script) {
  const std::string command = "cd '" + dir.string() + "' && gnuplot >/dev/null 2>&1";
  std::FILE* gnuplot = ::popen(command.c_str(), "w");
  ASSERT_NE(gnuplot, nullptr);
  std::fwrite(script.data(), 1, script.size(), gnuplot);
  ::pclose(gnuplot);
}

std::set<std::string> files_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename());
  return names;
}

/// Whether `canary` exists now or within a second: a command gnuplot starts through a pipe
/// (`set output '|cmd'`) may still be running when gnuplot has exited.
bool canary_appears(const std::string& canary) {
  for (int i = 0; i < 100; ++i) {
    if (fs::exists(canary)) return true;
    ::usleep(10000);
  }
  return false;
}

class GnuplotQuoting : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hinfmc_gnuplot_quoting_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    canary_ = (dir_ / "canary").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string canary_;
};

// The test below is only worth something if the hostile strings are live: written into a
// script the naive way (in single or double quotes, as a data file or an output file), each
// one makes gnuplot run its command.
TEST_F(GnuplotQuoting, EveryHostileStringIsLiveUnescaped) {
  const std::vector<std::pair<std::string, std::string>> naive_forms = {
      {"set title '", "'\n"},
      {"set title \"", "\"\n"},
      {"set terminal dumb\nplot '", "' using 1\n"},
      {"set terminal dumb\nset output '", "'\nplot x\n"}};
  for (const std::string& text : hinfmc::testing::hostile_strings(canary_)) {
    bool live = false;
    for (const auto& [before, after] : naive_forms) {
      if (live) break;
      run_gnuplot(dir_, before + text + after);
      live = canary_appears(canary_);
      fs::remove(canary_);
    }
    EXPECT_TRUE(live) << "not a live attack: " << text;
  }
}

// gnuplot_string(s) is a literal whose value gnuplot reads back as exactly s, in print,
// titles, labels and enhanced text, and no command in s runs.
TEST_F(GnuplotQuoting, HostileAndAwkwardStringsReadBackExactlyAndRunNothing) {
  using hinfmc::reports::gnuplot_path;
  using hinfmc::reports::gnuplot_string;
  std::vector<std::string> strings = hinfmc::testing::hostile_strings(canary_);
  for (const std::string& text : hinfmc::testing::awkward_strings()) strings.push_back(text);
  for (const std::string& text : strings) {
    const std::string printed = (dir_ / "printed.txt").string();
    const std::string script =
        "set encoding utf8\nset terminal svg enhanced\nset output " +
        gnuplot_path((dir_ / "figure.svg").string()) + "\nset title " + gnuplot_string(text) +
        "\nset label 1 " + gnuplot_string(hinfmc::reports::detail::literal(text)) +
        " at 0, 0\nset xlabel " + gnuplot_string(text) + "\nplot x title " + gnuplot_string(text) +
        "\nunset output\nset print " + gnuplot_path(printed) + "\nprint " + gnuplot_string(text) +
        "\nset print\n";
    for (const std::string& line : {std::string("\n"), std::string("`"), std::string("@")})
      ASSERT_EQ(gnuplot_string(text).find(line), std::string::npos)
          << "a raw " << line << " in the literal of " << text;
    run_gnuplot(dir_, script);
    EXPECT_FALSE(fs::exists(canary_)) << "gnuplot ran a command from " << text;
    EXPECT_EQ(hinfmc::testing::slurp_file(printed), text + "\n") << "read back wrongly: " << text;
    EXPECT_EQ(files_in(dir_), (std::set<std::string>{"figure.svg", "printed.txt"})) << text;
    fs::remove(printed);
    fs::remove(dir_ / "figure.svg");
  }
  EXPECT_FALSE(canary_appears(canary_)) << "a command gnuplot started ran late";
}

// Paths reach gnuplot through gnuplot_path: a relative path starting with < or | is a file
// name, not a pipe, and plot() writes exactly <stem>.svg and <stem>.png, nothing else.
TEST_F(GnuplotQuoting, PlotWritesHostileFileNamesAsFilesOnly) {
  std::vector<std::string> names = hinfmc::testing::hostile_strings(canary_);
  const std::size_t hostile = names.size();
  for (const std::string& text : hinfmc::testing::awkward_strings()) names.push_back(text);
  const fs::path start = fs::current_path();
  fs::current_path(dir_);
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::string name = names[i];
    for (char& c : name)
      if (c == '/' || c == '\0') c = '_';
    if (name.size() > 200) name.resize(200);  // a file name has at most 255 bytes
    // Relative names are where < and | would be pipes; absolute ones for the hostile set.
    for (const bool relative : {true, false}) {
      if (!relative && i >= hostile) continue;
      const std::string stem = relative ? name : (dir_ / name).string();
      hinfmc::reports::plot("plot x title " + hinfmc::reports::gnuplot_string(name), stem, 200,
                            150);
      EXPECT_FALSE(fs::exists(canary_)) << "gnuplot ran a command from the path " << stem;
      EXPECT_EQ(files_in(dir_), (std::set<std::string>{name + ".svg", name + ".png"})) << stem;
      for (const auto& entry : fs::directory_iterator(dir_)) fs::remove(entry.path());
    }
  }
  fs::current_path(start);
  EXPECT_FALSE(canary_appears(canary_)) << "a command gnuplot started ran late";
}

}  // namespace
