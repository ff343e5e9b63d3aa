#include "study/cli.hpp"

int main(int argc, char** argv) {
  return hinfmc::study::run_cli(argc, argv);
}
