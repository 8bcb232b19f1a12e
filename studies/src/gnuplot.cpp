#include "auvdx/studies/gnuplot.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace auvdx::studies {

namespace fs = std::filesystem;

namespace {

/// A control character (a line break among them) ends a gnuplot command or data line.
bool is_control(char c) {
  const auto u = static_cast<unsigned char>(c);
  return u < 0x20 || u == 0x7f;
}

}  // namespace

std::string gp_quote(std::string_view s) {
  std::string o = "'";
  for (char c : s) {
    if (c == '\'')
      o += "''";
    else
      o += is_control(c) ? ' ' : c;
  }
  return o + "'";
}

std::string gp_enhanced_literal(std::string_view s) {
  std::string o;
  for (char c : s) {
    if (std::strchr("\\^_{}@&~", c) != nullptr && c != '\0') o += '\\';
    o += c;
  }
  return o;
}

std::string gp_data_text(std::string_view s) {
  std::string o = "\"";
  for (char c : s) o += c == '"' ? '\'' : is_control(c) ? ' ' : c;
  return o + "\"";
}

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

/// Runs `gnuplot SCRIPT` in `wd` with stdin from /dev/null and stdout and stderr to `log`,
/// without a shell (paths may hold any character). Returns the wait status, or -1 when no
/// child could be started.
int spawn_gnuplot(const std::string& wd, const std::string& script, const std::string& log) {
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    // Child: only async-signal-safe calls before exec. It dies with the thread that started
    // it (a killed auvdx leaves no gnuplot writing into its staging directory); if that
    // thread is already gone, the parent check ends it at once.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(125);
    // The parent ignores SIGXFSZ; gnuplot must not (a file-size limit ends it, so a cut
    // figure is never reported as drawn).
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    ::sigaction(SIGXFSZ, &dfl, nullptr);
    if (::chdir(wd.c_str()) != 0) ::_exit(126);
    const int in = ::open("/dev/null", O_RDONLY);
    if (in >= 0) ::dup2(in, STDIN_FILENO);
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
    if (errno != EINTR) return -1;
  }
  return status;
}

std::string status_cause(int status) {
  if (status < 0) return std::string("gnuplot could not be started: ") + std::strerror(errno);
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "gnuplot was killed by signal " + std::to_string(sig) +
           (sig == SIGXFSZ ? " (the file-size limit was reached)" : "");
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) return "gnuplot could not be executed";
  return "gnuplot exited with status " +
         std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : status);
}

}  // namespace

GnuplotRun run_gnuplot(const std::string& script, const std::string& workdir) {
  GnuplotRun r;
  if (!gnuplot_available()) {
    r.cause = "gnuplot not found on PATH (install Debian package gnuplot-nox)";
    return r;
  }
  // The script name is unique per process and call, so threads may render into one directory.
  static std::atomic<long> counter{0};
  std::error_code ec;
  const std::string wd = fs::absolute(workdir, ec).string();
  const std::string script_path = (fs::path(wd) / (".plot." + std::to_string(::getpid()) + "." +
                                                   std::to_string(counter.fetch_add(1)) + ".gp"))
                                      .string();
  {
    std::ofstream out(script_path, std::ios::binary);
    out << script;
    out.flush();
    if (!out) {
      r.cause = "the gnuplot script could not be written in " + wd + " (is the disk full?)";
      fs::remove(script_path, ec);
      return r;
    }
  }
  const std::string log = script_path + ".log";
  const int status = spawn_gnuplot(wd, script_path, log);
  r.ok = status >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!r.ok) r.cause = status_cause(status);
  {
    std::ifstream in(log, std::ios::binary);
    r.log.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  fs::remove(script_path, ec);
  fs::remove(log, ec);
  return r;
}

std::pair<int, std::string> gnuplot_error_line(const std::string& log) {
  std::pair<int, std::string> last{0, ""};
  std::size_t start = 0;
  while (start < log.size()) {
    std::size_t nl = log.find('\n', start);
    if (nl == std::string::npos) nl = log.size();
    const std::string line = log.substr(start, nl - start);
    start = nl + 1;
    // gnuplot names the script then the line: "/dir/.plot.1.0.gp" line 12: message
    const std::size_t at = line.find("\" line ");
    if (line.empty() || line[0] != '"' || at == std::string::npos) continue;
    const char* p = line.c_str() + at + 7;
    char* end = nullptr;
    const long n = std::strtol(p, &end, 10);
    if (end == p || end[0] != ':' || n <= 0 || n > 1000000000) continue;
    std::string msg = end + 1;
    while (!msg.empty() && msg.front() == ' ') msg.erase(0, 1);
    while (!msg.empty() && (msg.back() == ' ' || msg.back() == '\r')) msg.pop_back();
    last = {static_cast<int>(n), msg};
  }
  return last;
}

}  // namespace auvdx::studies
