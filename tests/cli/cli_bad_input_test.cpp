// The bad-input suite: hostile configuration files, malformed matrices, bad arguments,
// unusable paths and damaged databases, through every subcommand that reads them. Each
// must exit 2 with one line naming the input, never crash, and leave existing outputs alone.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/cli_runner.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

class BadInputSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("hinfmc_bad_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // An existing campaign and outputs that no failing command may touch.
    std::ofstream(path("good.toml")) << "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\n";
    const CliRun run =
        run_hinfmc("run " + path("good.toml") + " --out " + path("existing") + " --quiet");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    std::ofstream(path("out.json")) << "keep me\n";
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static std::string file(const std::string& name, const std::string& content) {
    std::ofstream(path(name), std::ios::binary) << content;
    return path(name);
  }
  /// Snapshot of every file that must survive.
  static std::vector<std::string> snapshot() {
    return {slurp(path("existing/results.sqlite")), slurp(path("existing/summary.json")),
            slurp(path("existing/report.html")), slurp(path("good.toml")), slurp(path("out.json"))};
  }
  static void expect_refused(const std::string& arguments, const std::string& named) {
    const auto before = snapshot();
    const CliRun run = run_hinfmc(arguments);
    EXPECT_EQ(run.exit_code, 2) << arguments << "\n" << run.err;
    EXPECT_EQ(count_lines(run.err), 1) << arguments << "\n" << run.err;
    EXPECT_NE(run.err.find(named), std::string::npos) << arguments << "\n" << run.err;
    EXPECT_EQ(snapshot(), before) << arguments;
  }
  static fs::path dir_;
};
fs::path BadInputSuite::dir_;

TEST_F(BadInputSuite, HostileConfigurationFiles) {
  std::string deep = "x = ";
  for (int i = 0; i < 5000; ++i) deep += "[";
  std::string deep_tables;
  for (int i = 0; i < 300; ++i) deep_tables += (i ? "." : "[") + std::string("t");
  deep_tables += "]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[campaign]\ntrials = \"ten\"\n", "trials"},
      {"[campaign]\ntrials = 10.5\n", "trials"},
      {"[arm]\npayload = nan\n", "payload"},
      // Coincident vertices: with rho = "measured" every estimator was NaN from step one.
      {"[polytope]\noperating_points = [[0.3, 0.2], [0.3, 0.2]]\n"
       "[scenario.paper-1]\nrho = \"measured\"\n",
       "expected distinct operating points"},
      {"[arm]\ngravity = inf\n", "gravity"},
      {"[arm]\nlink_mass = [1, -inf]\n", "link_mass"},
      {"[uncertainty]\ndelta_a_bound = -nan\n", "delta_a_bound"},
      {"[campaign]\ntrials = 9223372036854775807\n", "trials"},
      {"[campaign]\ntrials = 100000001\n", "trials"},
      {deep, "deep.toml"},
      {deep_tables, "deep.toml"},
      {"[campaign]\nseed = 1\nfoo = 2\n", "foo: unknown key"},
      // The value as written: a float keeps its point and digits.
      {"[campaign]\nseed = 3.0\n", "seed = 3.0: expected an integer"},
      // Sample counts that would wrap or vanish (N = T/dt beyond 1e8).
      {"[scenario.x]\ndt = 1e-300\n", "dt = 1e-300: expected a step giving at most 1e8"},
      // Two steps six digits cannot tell apart are shown with all of theirs.
      {"[synthesis]\ndt = 0.0100000001\n", "dt = 0.01: expected the [synthesis] dt = 0.0100000001"},
      {"[scenario.x]\nduration = 4295\ndt = 1e-6\n", "dt = 1e-06: expected a step giving"},
      {"[metrics]\nburn_in = 1\n", "renamed: the steady-state window starts at steady_from"},
      {"[campaign]\nmeasurements = [\"full\", \"rates\"]\n", "measurements"},
      {"[scenario.x]\ninput = \"force\"\n", "input"},
      {"[synthesis]\nL_phi = \"range\"\n", "L_phi"},
      {"[campaign]\nname = \"\xff\xfe\xfd\"\n", "deep.toml"},
      {"\xef\xbb\xbf[campaign]\ntrials = \x80\n", "deep.toml"},
      {"", "empty"},
      {"   \n# only a comment\n", "empty"},
      {"[campaign]\n[campaign]\n", "deep.toml"},
      {"[scenario.x]\ndt = 0\n", "dt"},
      {"[scenario.x]\nB = [[1], [2]]\n", "B"},
      {"[ekf]\nvariant = \"unscented\"\n", "variant"},
  };
  for (const auto& [content, named] : cases) {
    const std::string campaign = file("deep.toml", content);
    expect_refused("run " + campaign + " --out " + path("fresh"), named);
    EXPECT_FALSE(fs::exists(path("fresh/results.sqlite")));
  }
}

TEST_F(BadInputSuite, MalformedMatrices) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[polytope]\nA = [[[0,1,0],[0,0,1],[1,1,1]], [[0,1,0],[0,0,1],[1,1,1]]]\n", "A"},
      {"[polytope]\nA = [[[0,1,0,0],[0,0,1,0],[0,0,0,1],[1,1,1,1]]]\n", "A"},
      {"[polytope]\nA = [[[0,1,0,0],[0,0,1,0],[0,0,0,1],[1,1,1,nan]], "
       "[[0,1,0,0],[0,0,1,0],[0,0,0,1],[1,1,1,1]]]\n",
       "A"},
      {"[polytope]\nA = [[[0,1,0,0],[0,0,1,0],[0,0,0,1],[1,1,1,\"x\"]], "
       "[[0,1,0,0],[0,0,1,0],[0,0,0,1],[1,1,1,1]]]\n",
       "A"},
      {"[synthesis]\nQ = [[1,2,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n", "symmetric"},
      {"[synthesis]\nQ = [[-1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n", "positive definite"},
      {"[synthesis]\nQ = [[1,0,0],[0,1,0],[0,0,1]]\n", "Q"},
      {"[polytope]\noperating_points = [[0, 0, 0], [1, 1, 1]]\n", "operating_points"},
  };
  for (const auto& [content, named] : cases) {
    const std::string config = file("matrix.toml", content);
    expect_refused("synth --config " + config + " --json " + path("out.json"), named);
    expect_refused("run " + config + " --out " + path("fresh"), named);
  }
}

TEST_F(BadInputSuite, BadArgumentsAndPaths) {
  const std::string good = path("good.toml");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"run " + good + " --out " + path("x") + " --threads 0", "--threads"},
      {"run " + good + " --out " + path("x") + " --threads -2", "--threads"},
      {"run " + good + " --out " + path("x") + " --trials 1e3", "--trials"},
      {"run " + good + " --out " + path("x") + " --shard 1", "--shard"},
      {"run " + good + " --out " + path("x") + " --shard -1/2", "--shard"},
      {"run " + good + " --out " + path("x") + " --bogus", "--bogus"},
      {"run " + path("missing.toml") + " --out " + path("x"), "missing.toml"},
      {"run " + good + " --out " + path("out.json"), "--out"},
      {"run " + good + " --out /proc/version/x", "--out"},
      {"synth --lf -1 --json " + path("out.json"), "--lf"},
      // Below the threshold the LMI solver resolves (was exit 3 or an uncertified design).
      {"synth --lf 1e-9 --json " + path("out.json"), "--lf"},
      {"synth --lf 1e-300 --json " + path("out.json"), "--lf"},
      {"synth --formulation lmi --json " + path("out.json"), "--formulation"},
      {"synth --disk maybe --json " + path("out.json"), "--disk"},
      {"synth --kappa 0 --json " + path("out.json"), "--kappa"},
      {"synth --json /proc/version/out.json", "--json"},
      {"trial --scenario paper-1 --out " + path("out.json"), "--out"},
      {"export " + path("existing") + " --csv /proc/version/x.csv", "--csv"},
      {"export " + path("nothing") + " --csv " + path("x.csv"), "results.sqlite"},
      {"report " + path("nothing"), "results.sqlite"},
      {"merge --out " + path("m") + " " + path("nothing"), "results.sqlite"},
      {"reproduce --out " + path("r") + " --trials 1", "--trials"},
      {"reproduce --out " + path("r") + " --seed x", "--seed"},
      {"run " + path("") + " --out " + path("x"),
       "is a directory, expected the configuration file"},
      // Numbers are digits: no blank, no '+', no wrap of a negative seed to 2^64 − 5.
      {"reproduce --out " + path("r") + " --seed ' -5'", "--seed"},
      {"trial --scenario paper-1 --plant nlpv --seed ' 5' --out " + path("t"), "--seed"},
      {"run " + good + " --out " + path("x") + " --trials ' 5'", "--trials"},
      {"run " + good + " --out " + path("x") + " --trials +5", "--trials"},
      {"run " + good + " --out " + path("x") + " --threads ' 2'", "--threads"},
      {"synth --lf ' 0.5' --json " + path("out.json"), "--lf"},
      {"synth --lf +0.5 --json " + path("out.json"), "--lf"},
  };
  for (const auto& [arguments, named] : cases) expect_refused(arguments, named);
}

TEST_F(BadInputSuite, OutputPathsNeverNameAnInputOrACampaignFile) {
  const std::string good = path("good.toml"), campaign = path("existing");
  fs::remove(path("db_link"));
  fs::create_symlink(campaign + "/results.sqlite", path("db_link"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      // Before the fix each of these renamed its output over the file and exited 0.
      {"export " + campaign + " --csv " + campaign + "/results.sqlite", "which this command reads"},
      {"export " + campaign + " --csv " + path("db_link"), "which this command reads"},
      {"export " + campaign + " --csv " + campaign + "/summary.json", "belongs to the campaign"},
      {"export " + campaign + " --csv " + campaign + "/fig/a.svg", "belongs to the campaign"},
      {"regress " + campaign + " --write-baseline " + campaign + "/report.html",
       "belongs to the campaign"},
      {"synth --config " + good + " --json " + good, "which this command reads"},
      {"synth --json " + path("s.json") + " --export-sdpa " + path("s.json"),
       "is also the --json file"},
      {"linearize --config " + good + " --json " + good, "which this command reads"},
      {"trial --scenario paper-1 --plant nlpv --out " + campaign, "holds a campaign"},
      {"worst-case " + good + " --estimator hinf --out " + campaign, "holds a campaign"},
  };
  for (const auto& [arguments, named] : cases) expect_refused(arguments, named);
  EXPECT_TRUE(fs::is_symlink(path("db_link")));
  // Paths under /proc or /dev that lead to ordinary files get the same checks (a first
  // version wrote through anything under /dev or /proc, unchecked).
  expect_refused("export " + campaign + " --csv /proc/self/cwd/" +
                     fs::relative(campaign + "/results.sqlite", fs::current_path()).string(),
                 "which this command reads");
  if (fs::is_directory("/dev/shm")) {
    const std::string shm = "/dev/shm/hinfmc_bad_" + std::to_string(::getpid());
    fs::remove_all(shm);
    fs::copy(campaign, shm, fs::copy_options::recursive);
    const std::string before = slurp(shm + "/results.sqlite");
    const CliRun run = run_hinfmc("export " + shm + " --csv " + shm + "/results.sqlite");
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_EQ(slurp(shm + "/results.sqlite"), before);
    fs::remove_all(shm);
  }
}

TEST_F(BadInputSuite, SymlinkAndFifoOutputsAreWrittenThroughNotReplaced) {
  const std::string campaign = path("existing");
  // A symlink stays a link; its (here not yet existing) target gets the CSV.
  fs::remove(path("link.csv"));
  fs::remove(path("target.csv"));
  fs::create_symlink("target.csv", path("link.csv"));
  CliRun run = run_hinfmc("export " + campaign + " --csv " + path("link.csv"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::is_symlink(path("link.csv")));
  EXPECT_EQ(slurp(path("target.csv")).rfind("trial,plant,", 0), 0u);
  // A FIFO is written into, not renamed over: a reader at its other end gets the rows.
  fs::remove(path("fifo"));
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0600), 0);
  const std::string received = path("fifo_received.csv");
  ASSERT_EQ(std::system(("timeout 20 cat " + path("fifo") + " > " + received + " &").c_str()), 0);
  run = run_hinfmc("export " + campaign + " --csv " + path("fifo"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::is_fifo(path("fifo")));
  for (int i = 0; i < 100 && slurp(received) != slurp(path("target.csv")); ++i) ::usleep(20000);
  EXPECT_EQ(slurp(received), slurp(path("target.csv")));
  // /dev/stdout is written through to the redirected descriptor.
  run = run_hinfmc("export " + campaign + " --csv /dev/stdout");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, slurp(path("target.csv")));
}

// An output given as a loop of symbolic links is refused (the links stay links); standard
// output, named or reached through a link, is written at its offset: what the caller wrote
// before and after stays around the CSV.
TEST_F(BadInputSuite, ALinkLoopIsRefusedAndStandardOutputIsWrittenInPlace) {
  const std::string campaign = path("existing");
  for (const char* name : {"loop_a", "loop_b"}) fs::remove(path(name));
  fs::create_symlink(path("loop_b"), path("loop_a"));
  fs::create_symlink(path("loop_a"), path("loop_b"));
  expect_refused("export " + campaign + " --csv " + path("loop_a"), "loop of symbolic links");
  EXPECT_TRUE(fs::is_symlink(path("loop_a")) && fs::is_symlink(path("loop_b")));

  ASSERT_EQ(run_hinfmc("export " + campaign + " --csv " + path("plain.csv")).exit_code, 0);
  const std::string csv = slurp(path("plain.csv"));
  ASSERT_GT(csv.size(), 100u);
  fs::remove(path("to_stdout"));
  fs::create_symlink("/dev/stdout", path("to_stdout"));
  for (const std::string& target : {std::string("/dev/stdout"), path("to_stdout")}) {
    const std::string captured = path("captured.txt");
    const std::string command = "{ echo before; " + std::string(HINFMC_EXECUTABLE) + " export " +
                                campaign + " --csv " + target + "; echo after; } > " + captured;
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    EXPECT_EQ(slurp(captured), "before\n" + csv + "after\n") << target;
  }
}

// A configuration named like one of the command's own outputs, figures included, is an input
// the command would overwrite: refused before anything is written, the file unchanged.
TEST_F(BadInputSuite, AConfigurationNamedLikeAnOutputFigureIsRefused) {
  const std::string config = "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\n";
  for (const char* name : {"trial.svg", "trial.png", "trial.json", "series.csv"}) {
    fs::remove_all(path("as_output"));
    fs::create_directories(path("as_output"));
    const std::string input = file(std::string("as_output/") + name, config);
    expect_refused("trial --config " + input + " --out " + path("as_output"), "--out");
    EXPECT_EQ(slurp(input), config) << name;
  }
  for (const char* name : {"fig/history.svg", "fig/worst_trial.png", "worst_case.json"}) {
    fs::remove_all(path("as_output"));
    fs::create_directories(path("as_output/fig"));
    const std::string input = file(std::string("as_output/") + name, config);
    expect_refused("worst-case " + input + " --out " + path("as_output") + " --evaluations 20",
                   "--out");
    EXPECT_EQ(slurp(input), config) << name;
  }
}

// A lock file planted as a symbolic or hard link to another file: every command that takes
// the lock (report, run --resume, a fresh run into the directory) refuses with exit 2, and
// the other file keeps its bytes (the lock would be written with a pid).
TEST_F(BadInputSuite, ALockFileThatIsALinkIsRefusedAndItsTargetKept) {
  const std::string precious = file("precious.txt", "precious bytes\n");
  for (const bool symbolic : {true, false}) {
    const std::string copy = path(symbolic ? "linked_sym" : "linked_hard");
    fs::remove_all(copy);
    fs::create_directories(copy);
    fs::copy_file(path("existing/results.sqlite"), copy + "/results.sqlite");
    if (symbolic)
      fs::create_symlink(precious, copy + "/.hinfmc.lock");
    else
      fs::create_hard_link(precious, copy + "/.hinfmc.lock");
    expect_refused("report " + copy, "lock file");
    expect_refused("run " + path("good.toml") + " --resume --out " + copy, "lock file");
    fs::remove(copy + "/results.sqlite");
    expect_refused("run " + path("good.toml") + " --out " + copy + " --quiet", "lock file");
    EXPECT_EQ(slurp(precious), "precious bytes\n") << (symbolic ? "symbolic" : "hard");
    EXPECT_EQ(symbolic, fs::is_symlink(copy + "/.hinfmc.lock"));
  }
}

TEST_F(BadInputSuite, WhatWasExitOneInternalErrorIsExitTwoNamingTheInput) {
  const std::string good = path("good.toml");
  // An --out longer than PATH_MAX (it was "internal error").
  expect_refused("run " + good + " --out " + path(std::string(4085, 'a')) + " --quiet", "--out");
  // DIR/fig a file: refused before any trial (the report failed after the whole run).
  fs::create_directories(path("figfile"));
  file("figfile/fig", "not a directory\n");
  expect_refused("run " + good + " --out " + path("figfile") + " --quiet",
                 "fig is not a directory");
  EXPECT_FALSE(fs::exists(path("figfile/results.sqlite")));
  // A tampered design list, for every reader of the campaign row.
  for (const char* design : {"{broken", "[{\"sweep_point\": \"x\"}]", "[1, 2]"}) {
    fs::remove_all(path("tampered"));
    fs::copy(path("existing"), path("tampered"), fs::copy_options::recursive);
    fs::remove(path("tampered/.hinfmc.lock"));
    const std::string sql = "sqlite3 " + path("tampered/results.sqlite") +
                            " \"UPDATE campaign SET design_json = '" + design + "'\"";
    ASSERT_EQ(std::system(sql.c_str()), 0);
    expect_refused("report " + path("tampered"), "a damaged or edited database");
  }
  // The plant leaving its envelope in every calibration trial, and in `trial`: named (it was
  // "internal error" in between).
  const std::string wild = file("wild.toml",
                                "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\n"
                                "scenarios = [\"paper-1\"]\n[ekf]\nnoise = \"tuned\"\n"
                                "[uncertainty]\ndelta_a_bound = 1e6\n");
  expect_refused("run " + wild + " --out " + path("wild_run") + " --quiet",
                 "leaves its envelope in every calibration trial");
  EXPECT_FALSE(fs::exists(path("wild_run")));
  expect_refused(
      "trial --config " + wild + " --scenario paper-1 --plant nlpv --out " + path("wild_trial"),
      "the plant left its envelope");
  // --resume in a directory whose files cannot be created (immutable, where chattr works).
  fs::remove_all(path("frozen"));
  fs::copy(path("existing"), path("frozen"), fs::copy_options::recursive);
  if (std::system(("chattr +i " + path("frozen") + " 2>/dev/null").c_str()) == 0) {
    expect_refused("run " + good + " --out " + path("frozen") + " --resume --quiet", "writable");
    ASSERT_EQ(std::system(("chattr -i " + path("frozen")).c_str()), 0);
  }
}

TEST_F(BadInputSuite, FailuresElsewhereAreHonestToo) {
  // A full stdout is a failure (exit 1 naming it), not a success with the tables lost.
  // (run_hinfmc redirects stdout itself, so the shell is called directly.)
  const std::string out_err = path("full.err");
  const int status = std::system((std::string(HINFMC_EXECUTABLE) + " synth --json " +
                                  path("s_full.json") + " > /dev/full 2> " + out_err)
                                     .c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(slurp(out_err).find("cannot write to standard output"), std::string::npos)
      << slurp(out_err);
  // A run refused by its design (exit 3) leaves no empty output directory.
  const std::string infeasible = file("infeasible_dir.toml", "[synthesis]\nL_f = 1e4\n");
  EXPECT_EQ(run_hinfmc("run " + infeasible + " --out " + path("never") + " --quiet").exit_code, 3);
  EXPECT_FALSE(fs::exists(path("never")));
  // One trial: the CI is undefined and printed as such, never as "± 0.0000".
  const std::string one = file("one.toml", "[campaign]\ntrials = 1\nplants = [\"nlpv\"]\n");
  const CliRun single = run_hinfmc("run " + one + " --out " + path("one") + " --threads 1");
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_EQ(single.out.find("±0.0000"), std::string::npos) << single.out;
  EXPECT_NE(single.out.find("±n/a"), std::string::npos) << single.out;
  // A killed report's staging directory is cleared by the next report, and no SVG names it.
  fs::create_directories(path("one/.report-staging-left/fig"));
  file("one/.report-staging-left/fig/big.dat", std::string(1000, 'x'));
  ASSERT_EQ(run_hinfmc("report " + path("one")).exit_code, 0);
  EXPECT_FALSE(fs::exists(path("one/.report-staging-left")));
  for (const auto& entry : fs::directory_iterator(path("one/fig"))) {
    if (entry.path().extension() != ".svg") continue;
    EXPECT_EQ(slurp(entry.path().string()).find(".report-staging-"), std::string::npos)
        << entry.path();
  }
}

TEST_F(BadInputSuite, TruncatedOrForeignDatabasesForEveryReader) {
  fs::create_directories(path("foreign"));
  ASSERT_EQ(
      std::system(("sqlite3 " + path("foreign/results.sqlite") + " 'CREATE TABLE x(y);'").c_str()),
      0);
  fs::create_directories(path("truncated"));
  fs::copy_file(path("existing/results.sqlite"), path("truncated/results.sqlite"));
  fs::resize_file(path("truncated/results.sqlite"), 1000);
  fs::create_directories(path("text"));
  file("text/results.sqlite", "this is not a database at all, just text\n");
  for (const char* dir : {"foreign", "truncated", "text"}) {
    const std::string db = path(std::string(dir) + "/results.sqlite");
    const std::string before = slurp(db);
    expect_refused("export " + path(dir) + " --csv " + path("x.csv"), "results.sqlite");
    expect_refused("report " + path(dir), "results.sqlite");
    expect_refused("regress " + path(dir) + " --write-baseline " + path("b.json"),
                   "results.sqlite");
    expect_refused("merge --out " + path(std::string("merged_") + dir) + " " + path(dir),
                   "results.sqlite");
    expect_refused("run " + path("good.toml") + " --resume --out " + path(dir), "results.sqlite");
    EXPECT_EQ(slurp(db), before) << dir;
  }
}

TEST_F(BadInputSuite, NumericalGuardsSurfaceAsStatuses) {
  // A huge L_f makes the LMI infeasible: synth and run exit 3 with the reason, no gains.
  const std::string infeasible = file("infeasible.toml", "[synthesis]\nL_f = 1e4\n");
  const CliRun synth = run_hinfmc("synth --config " + infeasible + " --json " + path("inf.json"));
  EXPECT_EQ(synth.exit_code, 3) << synth.err;
  EXPECT_NE(synth.err.find("infeasible"), std::string::npos) << synth.err;
  const std::string json = slurp(path("inf.json"));
  EXPECT_NE(json.find("\"status\": \"infeasible\""), std::string::npos);
  EXPECT_NE(json.find("\"L\": []"), std::string::npos);
  const CliRun run = run_hinfmc("run " + infeasible + " --out " + path("inf_run") + " --quiet");
  EXPECT_EQ(run.exit_code, 3) << run.err;
  EXPECT_EQ(count_lines(run.err), 1) << run.err;
  EXPECT_FALSE(fs::exists(path("inf_run/results.sqlite")));
  // Badly conditioned vertices (entries ~1e7): a clean status either way, never a crash,
  // and gains only with a certificate.
  const std::string stiff =
      file("stiff.toml",
           "[polytope]\nA = [[[0,1,0,0],[-1e7,-1,5,0],[0,0,0,1],[1e7,0,-3e7,-2]], "
           "[[0,1,0,0],[-2e7,-1,4,0],[0,0,0,1],[1e7,0,-3e7,-2]]]\n");
  const CliRun conditioned =
      run_hinfmc("synth --config " + stiff + " --json " + path("stiff.json"));
  EXPECT_TRUE(conditioned.exit_code == 0 || conditioned.exit_code == 3) << conditioned.err;
  const std::string stiff_json = slurp(path("stiff.json"));
  if (conditioned.exit_code == 0)
    EXPECT_NE(stiff_json.find("\"feasible\": true"), std::string::npos);
  else
    EXPECT_NE(stiff_json.find("\"L\": []"), std::string::npos);
}

}  // namespace
}  // namespace hinfmc::testing
