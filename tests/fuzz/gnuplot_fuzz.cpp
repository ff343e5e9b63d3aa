// libFuzzer target for the gnuplot writer: any bytes, used as a figure's title, axis label
// and file name, must draw the figure and run no command. A run aborts (libFuzzer keeps the
// input) when the canary file appears or a file appears beside the figure's own.
//   Input: up to three fields separated by 0x1f (title, label, file name); the token CANARY
//   in an input stands for the canary's absolute path, so seeds can aim at it.
//   `gnuplot_fuzz --write-seeds DIR` writes the hostile strings of the tests as seeds.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "hinfmc/reports/figure_support.hpp"
#include "hinfmc/reports/gnuplot.hpp"
#include "tests/support/hostile_strings.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path& work_directory() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("hinfmc_gnuplot_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string with_canary(std::string text, const std::string& canary) {
  for (std::size_t at = text.find("CANARY"); at != std::string::npos;
       at = text.find("CANARY", at + canary.size()))
    text.replace(at, 6, canary);
  return text;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  for (int i = 1; i + 1 < *argc; ++i)
    if (std::strcmp((*argv)[i], "--write-seeds") == 0) {
      const fs::path dir = (*argv)[i + 1];
      fs::create_directories(dir);
      int n = 0;
      std::vector<std::string> seeds = hinfmc::testing::hostile_strings("CANARY");
      for (const std::string& text : hinfmc::testing::awkward_strings()) seeds.push_back(text);
      for (const std::string& text : seeds)
        std::ofstream(dir / ("seed-" + std::to_string(n++)), std::ios::binary)
            << text << '\x1f' << text << '\x1f' << text;
      std::exit(0);
    }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path& dir = work_directory();
  const std::string canary = (dir / "canary").string();
  const std::string input =
      with_canary(std::string(reinterpret_cast<const char*>(data), size), canary);
  std::vector<std::string> fields(1);
  for (char c : input)
    if (c == '\x1f' && fields.size() < 3)
      fields.emplace_back();
    else
      fields.back() += c;
  while (fields.size() < 3) fields.push_back(fields.back());
  std::string name = fields[2];
  for (char& c : name)
    if (c == '/' || c == '\0') c = '_';
  if (name.empty() || name == "." || name == "..") name = "figure";
  if (name.size() > 200) name.resize(200);
  const fs::path figure = dir / "figure";
  fs::create_directories(figure);

  using namespace hinfmc::reports;
  detail::DataFile data_file((figure / (name + ".dat")).string());
  const int block = data_file.add(fields[0], {{0, 1}, {1, 2}, {2, 1.5}});
  data_file.write();
  const std::string script = std::string(detail::kScriptHead) + "set title " +
                             gnuplot_string(detail::literal(fields[0])) + "\nset xlabel " +
                             gnuplot_string(fields[1]) + "\nplot " + data_file.source(block) +
                             " using 1:2 with lines title " + gnuplot_string(fields[0]) + "\n";
  try {
    plot(script, (figure / name).string(), 320, 240);
  } catch (const std::runtime_error&) {
    // gnuplot may refuse odd text (e.g. an invalid UTF-8 title); not running it is fine.
  }
  if (fs::exists(canary)) {
    std::fprintf(stderr, "gnuplot ran a command from the input\n");
    std::abort();
  }
  std::set<std::string> allowed = {name + ".dat", name + ".svg", name + ".png"};
  for (const auto& entry : fs::directory_iterator(figure))
    if (!allowed.count(entry.path().filename())) {
      std::fprintf(stderr, "a file appeared beside the figure: %s\n", entry.path().c_str());
      std::abort();
    }
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path() != figure) {
      std::fprintf(stderr, "a file appeared outside the figure's directory: %s\n",
                   entry.path().c_str());
      std::abort();
    }
  fs::remove_all(figure);
  return 0;
}
