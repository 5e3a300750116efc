#include "vtolverify/cli.hpp"

int main(int argc, char** argv) { return vtol::run_cli(argc, argv); }
