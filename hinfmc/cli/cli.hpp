#pragma once
namespace hinfmc::cli {

/// Entry point of the hinfmc executable. Returns the process exit code: 0 success;
/// 1 regression drift, a storage failure mid-run, or an internal (programming) error;
/// 2 bad usage or bad input (one line on stderr naming it); 3 no certified synthesis;
/// 130 a campaign interrupted by SIGINT/SIGTERM after committing its finished blocks.
int run_cli(int argc, char** argv);

}  // namespace hinfmc::cli
