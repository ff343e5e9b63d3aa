#include "hinfmc/cli/cli.hpp"

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/cli/commands.hpp"
#include "hinfmc/engine/mpi_context.hpp"
#include "hinfmc/study/version.hpp"

namespace hinfmc::cli {

using namespace hinfmc::study;

namespace {

/// CLI11 messages can span lines; the contract is one line on stderr.
std::string one_line(std::string message) {
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  while (!message.empty() && message.back() == ' ') message.pop_back();
  return message;
}

std::vector<CLI::App*> all_subcommands(CLI::App& app) {
  return app.get_subcommands([](CLI::App*) { return true; });
}

bool is_subcommand(CLI::App& app, const std::string& name) {
  for (const CLI::App* sub : all_subcommands(app))
    if (sub->get_name() == name) return true;
  return false;
}

std::string subcommand_names(CLI::App& app) {
  std::string names;
  for (const CLI::App* sub : all_subcommands(app))
    names += (names.empty() ? "" : ", ") + sub->get_name();
  return names;
}

/// `code`, or 1 when what the command printed did not reach standard output: what a command
/// prints (tables, help, its version) is part of its result, and a failed write (a full
/// disk, a closed pipe) is a failure, not a success with the output lost.
int with_output_written(int code) {
  std::cout.flush();
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::cerr << "hinfmc: cannot write to standard output"
              << (errno ? std::string(": ") + std::strerror(errno) : std::string()) << '\n';
    return 1;
  }
  return code;
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{
      "hinfmc — Monte Carlo robustness studies of a polytopic H-infinity observer "
      "versus an EKF on a Simbody 2-link arm"};
  app.set_version_flag("--version", std::string("hinfmc ") + kVersion);
  app.require_subcommand(1);
  add_linearize(app);
  add_synth(app);
  add_trial(app);
  add_run(app);
  add_export(app);
  add_merge(app);
  add_report(app);
  add_reproduce(app);
  add_regress(app);
  add_worst_case(app);

  // CLI11 would report a mistyped subcommand as "a subcommand is required"; name it.
  if (argc > 1 && argv[1][0] != '-' && !is_subcommand(app, argv[1])) {
    std::cerr << "hinfmc: unknown subcommand '" << argv[1]
              << "' (expected one of: " << subcommand_names(app) << ")\n";
    return 2;
  }

  // Under mpirun only `run` and `reproduce` are parallel; any other command runs on rank 0
  // alone (the others would race it for the directory lock and the same outputs).
  if (argc > 1 && std::string(argv[1]) != "run" && std::string(argv[1]) != "reproduce" &&
      study::MpiContext::instance().rank() != 0)
    return 0;

  // Subcommand callbacks run inside parse(), so one try maps every failure to its code.
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return with_output_written(app.exit(e));
  } catch (const CLI::CallForAllHelp& e) {
    return with_output_written(app.exit(e));
  } catch (const CLI::CallForVersion& e) {
    return with_output_written(app.exit(e));
  } catch (const CLI::ParseError& e) {
    std::cerr << "hinfmc: " << one_line(e.what()) << " (see hinfmc --help)\n";
    return 2;
  } catch (const InputError& e) {
    std::cerr << "hinfmc: " << one_line(e.what()) << '\n';
    return 2;
  } catch (const RegressionDrift& e) {
    std::cerr << "hinfmc: " << one_line(e.what()) << '\n';
    return 1;
  } catch (const StorageFailure& e) {
    std::cerr << "hinfmc: " << one_line(e.what()) << '\n';
    return 1;
  } catch (const Interrupted& e) {
    if (*e.what()) std::cerr << "hinfmc: " << one_line(e.what()) << '\n';
    return 130;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that cannot be used (permission denied, not a directory): the
    // environment's answer, not a broken invariant.
    std::cerr << "hinfmc: " << (e.path1().empty() ? std::string() : e.path1().string() + ": ")
              << one_line(e.code().message()) << '\n';
    return 2;
  } catch (const SynthesisFailure& e) {
    std::cerr << "hinfmc: " << one_line(e.what()) << '\n';
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "hinfmc: internal error: " << one_line(e.what()) << '\n';
    return 1;
  }
  return with_output_written(0);
}

}  // namespace hinfmc::cli
