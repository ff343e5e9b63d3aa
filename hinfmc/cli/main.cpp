#include "hinfmc/cli/cli.hpp"

int main(int argc, char** argv) {
  return hinfmc::cli::run_cli(argc, argv);
}
