#pragma once
namespace hinfmc::cli {

/// Entry point of the hinfmc executable. Returns the process exit code: 0 success,
/// 2 bad usage or bad input (one line on stderr naming it), 3 no certified synthesis.
int run_cli(int argc, char** argv);

}  // namespace hinfmc::cli
