#include "vtolverify/cli/cli.hpp"
#include "vtolverify/io/interrupt.hpp"

int main(int argc, char** argv) {
  vtol::install_interrupt_handlers();  // SIGINT/SIGTERM: stop cleanly (interrupt.hpp)
  return vtol::run_cli(argc, argv);
}
