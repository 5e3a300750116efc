#pragma once
// Helpers shared by the test executables.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace vtol::test {

/// A scratch directory for test `name` of suite `suite`, emptied:
/// <tmp>/vtolverify-test-<suite>-<pid>/<name> (the pid keeps concurrent runs apart). Its parent
/// exists; the directory itself too when `create` (else a command under test creates it).
inline std::filesystem::path scratch_dir(const std::string& suite, const std::string& name, bool create) {
  namespace fs = std::filesystem;
  const fs::path p = fs::temp_directory_path() / ("vtolverify-test-" + suite + "-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(create ? p : p.parent_path());
  return p;
}

/// The bytes of file `p` ("" if it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

struct ShellResult {
  int status = -1;     // the exit status; -1 when the command could not run or was killed
  std::string output;  // what it wrote (the caller redirects stderr with 2>&1)
};

/// Runs `cmd` through the shell and reads its standard output to the end.
inline ShellResult run_shell(const std::string& cmd) {
  ShellResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = fread(buf.data(), 1, buf.size(), p)) > 0;) r.output.append(buf.data(), n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

/// A CSV file as rows of named fields (no field of the suite's CSV files holds a comma; a
/// trailing comma is an empty last field).
inline std::vector<std::map<std::string, std::string>> read_csv(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::string> head;
  std::vector<std::map<std::string, std::string>> out;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (!l.empty() && l.back() == ',') f.emplace_back();
    return f;
  };
  if (std::getline(in, line)) head = split(line);
  while (std::getline(in, line)) {
    const auto f = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < head.size() && i < f.size(); ++i) row[head[i]] = f[i];
    out.push_back(row);
  }
  return out;
}

}  // namespace vtol::test
