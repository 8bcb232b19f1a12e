#include "auvdx/studies/gnuplot.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace auvdx::studies {

namespace fs = std::filesystem;

bool gnuplot_available() {
  static const bool available = [] {
    if (const char* force = std::getenv("AUVDX_NO_GNUPLOT"); force && *force) return false;
    const char* path = std::getenv("PATH");
    if (!path) return false;
    std::string p(path);
    std::size_t start = 0;
    while (start <= p.size()) {
      const std::size_t end = p.find(':', start);
      const std::string dir =
          p.substr(start, end == std::string::npos ? std::string::npos : end - start);
      if (!dir.empty() && ::access((dir + "/gnuplot").c_str(), X_OK) == 0) return true;
      if (end == std::string::npos) break;
      start = end + 1;
    }
    return false;
  }();
  return available;
}

namespace {

/// Runs `gnuplot SCRIPT` in `wd` with stdout and stderr to `log`, without a shell (paths
/// may hold any character). Returns true on exit status 0.
bool spawn_gnuplot(const std::string& wd, const std::string& script, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) {
    // Child: only async-signal-safe calls before exec.
    if (::chdir(wd.c_str()) != 0) ::_exit(126);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    ::execlp("gnuplot", "gnuplot", script.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return false;
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

bool run_gnuplot(const std::string& script, const std::string& workdir, std::string* error) {
  if (!gnuplot_available()) {
    if (error) *error = "gnuplot not found on PATH (install Debian package gnuplot-nox)";
    return false;
  }
  // The script name is unique per process and call, so threads may render into one directory.
  static std::atomic<long> counter{0};
  const std::string wd = fs::absolute(workdir).string();
  const std::string script_path = (fs::path(wd) / (".plot." + std::to_string(::getpid()) + "." +
                                                   std::to_string(counter.fetch_add(1)) + ".gp"))
                                      .string();
  {
    std::ofstream out(script_path);
    out << script;
    out.flush();
    if (!out) {
      if (error) *error = "cannot write the gnuplot script in " + wd;
      return false;
    }
  }
  const std::string log = script_path + ".log";
  const bool ok = spawn_gnuplot(wd, script_path, log);
  if (!ok && error) {
    std::ifstream in(log);
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    *error = "gnuplot failed: " + all.substr(0, 2000);
  }
  std::error_code ec;
  fs::remove(script_path, ec);
  fs::remove(log, ec);
  return ok;
}

std::vector<std::string> render_svg_png(const std::string& body, const std::string& workdir,
                                        const std::string& stem, int width, int height,
                                        std::string* error) {
  const std::string size = std::to_string(width) + "," + std::to_string(height);
  // Write to temporary names, then rename, so a failed render leaves no partial figure.
  const std::string script = "set terminal svg size " + size +
                             " dynamic enhanced font 'Sans,11' background '#ffffff'\n"
                             "set output '" +
                             stem + ".svg.tmp'\n" + body +
                             "\nunset output\n"
                             "set terminal pngcairo size " +
                             size +
                             " enhanced font 'Sans,10'\n"
                             "set output '" +
                             stem + ".png.tmp'\n" + body + "\nunset output\n";
  if (!run_gnuplot(script, workdir, error)) {
    std::error_code ec;
    fs::remove(fs::path(workdir) / (stem + ".svg.tmp"), ec);
    fs::remove(fs::path(workdir) / (stem + ".png.tmp"), ec);
    return {};
  }
  std::vector<std::string> out;
  for (const char* ext : {".svg", ".png"}) {
    const fs::path tmp = fs::path(workdir) / (stem + ext + ".tmp");
    const fs::path dst = fs::path(workdir) / (stem + ext);
    std::error_code ec;
    if (fs::exists(tmp, ec)) {
      fs::rename(tmp, dst, ec);
      if (!ec) out.push_back(dst.string());
    }
  }
  return out;
}

}  // namespace auvdx::studies
