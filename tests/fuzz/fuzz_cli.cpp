// Fuzz target: the command line. The input is split at NUL bytes into arguments after
// "vtolverify"; check_cli parses and validates them as run_cli would, runs nothing and
// writes nothing. Every input must give an exit status (0 or 2; the others need work to be
// done); an exception escaping or a sanitizer report is a bug.
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "vtolverify/cli/cli.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"vtolverify"};
  std::string cur;
  for (std::size_t i = 0; i < size && args.size() < 64; ++i) {
    if (data[i] == 0) {
      args.push_back(cur);
      cur.clear();
    } else {
      cur += static_cast<char>(data[i]);
    }
  }
  if (!cur.empty() || size == 0) args.push_back(cur);
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  const int rc = vtol::check_cli(static_cast<int>(argv.size()), argv.data());
  if (rc != vtol::kExitOk && rc != vtol::kExitBadInput) std::abort();
  return 0;
}
