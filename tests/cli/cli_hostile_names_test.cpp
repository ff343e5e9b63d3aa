// Hostile names and paths through the executable: a campaign file, a received database and
// an output path carrying gnuplot or shell commands. Names are refused where they are read
// (exit 2, one line naming the value); paths are written as files. In no case does a
// command run (the canary file never appears) or a file appear outside the directories the
// command was given.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/name_rule.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/hostile_strings.hpp"
#include "tests/support/reseal.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

/// `text` as a TOML basic string: \" \\ and control characters escaped.
std::string toml_string(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (byte < 0x20 || byte == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", byte);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// `text` as one shell word (single quotes; a quote inside is '\'').
std::string shell_word(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// Every path below `dir`, relative to it.
std::set<std::string> tree(const fs::path& dir) {
  std::set<std::string> paths;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    paths.insert(fs::relative(entry.path(), dir).string());
  return paths;
}

/// Sets `column` of every row of `table` to the text `value` (bound, so any bytes), as an
/// edit through sqlite3 would.
void overwrite(const fs::path& database, const std::string& table, const std::string& column,
               const std::string& value) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(database.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* statement = nullptr;
  const std::string sql = "UPDATE " + table + " SET " + column + " = ?1";
  ASSERT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr), SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_bind_text(statement, 1, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
  ASSERT_EQ(sqlite3_step(statement), SQLITE_DONE) << sqlite3_errmsg(db);
  sqlite3_finalize(statement);
  sqlite3_close(db);
  reseal(database.string());
}

class HostileNames : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_directory("hostile");
    canary_ = (dir_ / "canary").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// Runs `arguments`; it must exit 2 with one line naming `named`, run no command, and
  /// leave `dir_` holding exactly `expected_tree`.
  void expect_refused(const std::string& arguments, const std::string& named,
                      const std::set<std::string>& expected_tree) {
    const CliRun run = run_hinfmc(arguments);
    EXPECT_EQ(run.exit_code, 2) << arguments << "\n" << run.err;
    EXPECT_EQ(count_lines(run.err), 1) << arguments << "\n" << run.err;
    EXPECT_NE(run.err.find(named), std::string::npos) << arguments << "\n" << run.err;
    EXPECT_FALSE(fs::exists(canary_)) << "a command ran: " << arguments;
    EXPECT_EQ(tree(dir_), expected_tree) << arguments;
  }
  fs::path dir_;
  std::string canary_;
};

TEST_F(HostileNames, ConfigurationNamesAreRefusedByRunAndTrial) {
  for (const std::string& name : hostile_strings(canary_)) {
    const std::string shown = vocabulary::printable(name);
    const std::string word = toml_string(name);
    const std::vector<std::pair<std::string, std::string>> configs = {
        {"[campaign]\ntrials = 2\nplants = [\"nlpv\"]\nname = " + word + "\n", "name"},
        {"[campaign]\ntrials = 2\nplants = [\"nlpv\"]\nscenarios = [" + word + "]\n[scenario." +
             word + "]\nduration = 1\n",
         shown},
        {"[campaign]\ntrials = 2\nplants = [\"nlpv\"]\nscenarios = [" + word + "]\n", shown},
    };
    for (const auto& [config, named] : configs) {
      std::ofstream(dir_ / "hostile.toml", std::ios::binary) << config;
      const std::string path = (dir_ / "hostile.toml").string();
      expect_refused("run " + path + " --out " + (dir_ / "out").string() + " --quiet", named,
                     {"hostile.toml"});
      expect_refused("trial --config " + path + " --out " + (dir_ / "out").string(), named,
                     {"hostile.toml"});
    }
  }
}

TEST_F(HostileNames, AnOutputPathIsAFileNameNotAScript) {
  // Output directories named after each hostile string (slashes made underscores): `trial`
  // draws its figure inside each, and nothing runs.
  std::set<std::string> expected;
  for (std::string name : hostile_strings(canary_)) {
    for (char& c : name)
      if (c == '/') c = '_';
    const CliRun run = run_hinfmc("trial --seed 3 --out " + shell_word((dir_ / name).string()));
    ASSERT_EQ(run.exit_code, 0) << name << "\n" << run.err;
    EXPECT_FALSE(fs::exists(canary_)) << "a command ran: " << name;
    EXPECT_TRUE(fs::exists(dir_ / name / "trial.svg")) << name;
    for (const auto& entry : fs::recursive_directory_iterator(dir_ / name))
      expected.insert(fs::relative(entry.path(), dir_).string());
    expected.insert(name);
  }
  EXPECT_EQ(tree(dir_), expected);
}

TEST_F(HostileNames, AReceivedDatabaseWithHostileNamesIsRefusedByEveryReader) {
  const fs::path good = dir_ / "good";
  std::ofstream(dir_ / "c.toml") << "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\n"
                                    "scenarios = [\"paper-1\"]\nestimators = [\"hinf\", \"ekf\"]\n";
  const CliRun run =
      run_hinfmc("run " + (dir_ / "c.toml").string() + " --out " + good.string() + " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::pair<std::string, std::string>> columns = {
      {"trials", "scenario"}, {"trials", "plant"}, {"trials", "measurement"}, {"campaign", "name"}};
  int edited = 0;
  for (const std::string& name : hostile_strings(canary_))
    for (const auto& [table, column] : columns) {
      // A copy of the campaign whose one column holds the hostile name.
      const fs::path received = dir_ / "received";
      fs::remove_all(received);
      fs::create_directories(received);
      for (const char* file : {"results.sqlite", ".hinfmc.lock"})
        fs::copy_file(good / file, received / file);
      overwrite(received / "results.sqlite", table, column, name);
      const std::set<std::string> before = tree(dir_);
      const std::string named = table + "." + column;
      expect_refused("report " + received.string(), named, before);
      expect_refused("export " + received.string() + " --csv " + (dir_ / "x.csv").string(), named,
                     before);
      expect_refused(
          "regress " + received.string() + " --write-baseline " + (dir_ / "b.json").string(), named,
          before);
      ++edited;
    }
  EXPECT_EQ(edited, static_cast<int>(hostile_strings(canary_).size() * columns.size()));
}

}  // namespace
}  // namespace hinfmc::testing
