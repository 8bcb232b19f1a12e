#pragma once
// Running the built auvdx command from a suite (AUVDX_BIN): its exit code and its output
// (stdout and stderr together), directly or under mpirun.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace auvdx::test {

struct CliResult {
  int code = -1;
  std::string out;  ///< stdout and stderr
};

/// `s` quoted for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline CliResult run_shell(const std::string& cmd) {
  CliResult r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

/// auvdx ARGS…, under `mpirun -np np` when np > 0.
inline CliResult run_auvdx(const std::vector<std::string>& args, int np = 0) {
  std::string cmd;
  if (np > 0) cmd = "mpirun --allow-run-as-root --oversubscribe -np " + std::to_string(np) + " ";
  cmd += shell_quote(AUVDX_BIN);
  for (const std::string& a : args) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  return run_shell(cmd);
}

/// A path in the temporary directory for this process's `name` (removed if it exists).
inline std::string fresh_path(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("auvdx-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d.string();
}

}  // namespace auvdx::test
