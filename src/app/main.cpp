// gadfly entry point: parses the command line and hands over to core::Simulation.
#include <iostream>

#include "gadfly/build_config.hpp"

int main(int argc, char** argv) {
  std::cout << "gadfly " << gadfly::config::kVersion << '\n';
  return 0;
}
