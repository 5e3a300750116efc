#pragma once
// Helpers shared by the test executables.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace vtol::test {

/// The bytes of file `p` ("" if it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace vtol::test
