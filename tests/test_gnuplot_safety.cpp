// Text read back from a study directory is data, never gnuplot code: the quoting functions
// against gnuplot itself (quotes, line breaks, backslashes, `system`, backquotes, `set output`,
// @ macros), `auvdx report` on a sweep with hostile names, and the figure failures (gnuplot
// errors, cut figures, a file-size limit, a killed parent) that must fail the command and
// leave the old output set whole.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/figures.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/html.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/sweep_report.hpp"

namespace fs = std::filesystem;
using namespace auvdx::studies;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("auvdx-gnuplot-safety-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    out.insert(fs::relative(e.path(), dir).string());
  return out;
}

/// Texts that would run `touch MARK` (or write MARK) if they reached gnuplot as code.
std::vector<std::string> attacks(const fs::path& mark) {
  const std::string m = mark.string();
  return {
      "m'\nsystem 'touch " + m + "'\nset xlabel 'x",
      "cl' ; system 'touch " + m + "' ; x='",
      "`touch " + m + "`",
      "x\\' ; system 'touch " + m + "' ; y='",
      "a\\\nsystem 'touch " + m + "'",
      "x'\rset output '" + m + "'\rplot 1\r'",
      "set output '" + m + "'",
      "\" . system(\"touch " + m + "\") . \"",
      "@ATTACK and @ATTACK",
      "{/Symbol a}_b^c @x &{y} ~z \\101 \\\\",
      std::string("nul\0' ; system 'touch ", 22) + m + "' ; '",
  };
}

/// What an SVG text element holds for `s` drawn as plain text: control characters as
/// spaces, XML-escaped as gnuplot writes it.
std::string svg_text(const std::string& s) {
  std::string plain;
  for (char c : s) plain += (static_cast<unsigned char>(c) < 0x20) ? ' ' : c;
  std::string o;
  for (char c : plain) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else
      o += c;
  }
  return o;
}

}  // namespace

TEST(GnuplotQuoting, QuoteIsOneLineWithEveryQuoteDoubled) {
  for (const std::string& s : attacks("/tmp/MARK")) {
    const std::string q = gp_quote(s);
    ASSERT_GE(q.size(), 2u);
    EXPECT_EQ(q.front(), '\'');
    EXPECT_EQ(q.back(), '\'');
    const std::string inner = q.substr(1, q.size() - 2);
    for (char c : inner) EXPECT_GE(static_cast<unsigned char>(c), 0x20) << s;
    // Every quote inside comes in pairs: the literal never ends early.
    for (std::size_t i = 0; i < inner.size(); ++i) {
      if (inner[i] != '\'') continue;
      ASSERT_TRUE(i + 1 < inner.size() && inner[i + 1] == '\'') << q;
      ++i;
    }
  }
  EXPECT_EQ(gp_quote("it's"), "'it''s'");
  EXPECT_EQ(gp_quote("a\nb"), "'a b'");
  EXPECT_EQ(gp_enhanced_literal("RMS_e_L^2 {x} @a &b ~c \\d"),
            "RMS\\_e\\_L\\^2 \\{x\\} \\@a \\&b \\~c \\\\d");
  EXPECT_EQ(gp_data_text("a\"b\nEOD"), "\"a'b EOD\"");
}

// Each hostile text, quoted, as a plain title, an enhanced label, a legend entry and the label
// of a data block row: gnuplot draws it and runs nothing (no MARK file, no other file).
TEST(GnuplotQuoting, GnuplotDrawsHostileTextAsWrittenAndRunsNothing) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path dir = fresh("literal");
  const fs::path mark = dir / "MARK";
  int k = 0;
  for (const std::string& s : attacks(mark)) {
    const std::string svg = "t" + std::to_string(k++) + ".svg";
    std::string script = "ATTACK = \"x'; system 'touch " + mark.string() + "'; y='\"\n";
    script += "set terminal svg size 900,400 enhanced\nset output " + gp_quote(svg) + "\n";
    script += "set title " + gp_quote(s) + " noenhanced\n";
    script += "set xlabel " + gp_quote(gp_enhanced_literal(s)) + "\n";
    script += "$d << EOD\n" + gp_data_text(s) + " 1 2\n" + gp_data_text(s) + " 2 3\nEOD\n";
    script += "plot $d using 2:3:1 with labels noenhanced notitle, x title " + gp_quote(s) +
              " noenhanced\nunset output\n";
    const GnuplotRun r = run_gnuplot(script, dir.string());
    ASSERT_TRUE(r.ok) << s << "\n" << r.cause << "\n" << r.log;
    EXPECT_FALSE(fs::exists(mark)) << "ran a command from: " << s;
    const std::string out = slurp(dir / svg);
    EXPECT_NE(out.find(svg_text(s.substr(0, s.find('\0')))), std::string::npos)
        << "not drawn as written: " << s;
  }
  std::set<std::string> expect;
  for (int i = 0; i < k; ++i) expect.insert("t" + std::to_string(i) + ".svg");
  EXPECT_EQ(names_in(dir), expect);
}

// gnuplot's messages name the script line; the figure batch names the figure, never echoes
// the script.
TEST(GnuplotFigures, FailingFigureIsNamedAndLeavesNoFile) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path dir = fresh("failing");
  const std::vector<FigureJob> jobs{{"good", "plot x", 300, 200},
                                    {"bad", "plot 'no-such-file.dat' using 1:2", 300, 200}};
  try {
    render_figure_batch(jobs, dir.string());
    FAIL() << "a failing figure was reported as drawn";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("figure bad"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("plot '"), std::string::npos) << "script text in: " << msg;
  }
  EXPECT_TRUE(names_in(dir).empty()) << "left files behind";
}

TEST(GnuplotFigures, ErrorLineIsTheMessageThatStoppedGnuplot) {
  const std::string log =
      "\"/d/.plot.1.0.gp\" line 5: warning: Skipping data file with no valid points\n\n"
      "plot $s0 using 1:2 title 'qv'\n         ^\n"
      "\"/d/.plot.1.0.gp\" line 17: x range is invalid\n\n";
  EXPECT_EQ(gnuplot_error_line(log), (std::pair<int, std::string>{17, "x range is invalid"}));
  EXPECT_EQ(gnuplot_error_line("plot x\n ^\nno line here\n").first, 0);
}

TEST(GnuplotFigures, CutFigureIsRefused) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path dir = fresh("cut");
  // gnuplot exits 0 but the SVG stops short (as after a write error on a full disk).
  const std::vector<FigureJob> jobs{
      {"cut", "plot x\nunset output\nsystem('head -c 100 cut.svg.tmp > t && mv t cut.svg.tmp')",
       300, 200}};
  try {
    render_figure_batch(jobs, dir.string());
    FAIL() << "a cut SVG was reported as drawn";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.svg"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cut short"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(names_in(dir).empty());
}

// ---- auvdx report on a sweep directory with hostile contents -----------------------------

namespace {

struct Outcome {
  int code;
  std::string out, err;
};

/// Runs `sh -c 'PREFIX auvdx ARGS'` in `cwd`; stdout and stderr captured.
Outcome run_auvdx(const std::string& args, const fs::path& cwd, const std::string& prefix = "") {
  const fs::path o = cwd / ".out.txt", e = cwd / ".err.txt";
  const std::string cmd = "cd '" + cwd.string() + "' && " + prefix + std::string(AUVDX_BIN) + " " +
                          args + " > '" + o.string() + "' 2> '" + e.string() + "'";
  const int st = std::system(cmd.c_str());
  Outcome r{WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(o), slurp(e)};
  fs::remove(o);
  fs::remove(e);
  return r;
}

std::string q(const fs::path& p) {
  return "'" + p.string() + "'";
}

/// A finished sweep written by hand: axes (name, unit, values), controllers qv and cl unless
/// given; RMS_e_L = x + 2 y + controller number, every run ok unless `status` says otherwise.
void write_sweep(const fs::path& dir, const std::vector<std::string>& names,
                 const std::vector<std::string>& units,
                 const std::vector<std::vector<double>>& values,
                 const std::vector<std::string>& controllers = {"qv", "cl"},
                 const std::string& status = "ok") {
  fs::create_directories(dir);
  std::ostringstream js;
  js.precision(17);
  js << "{\"format\":\"auvdx-sweep-1\",\"axes\":[";
  for (std::size_t k = 0; k < names.size(); ++k) {
    js << (k ? "," : "") << "{\"name\":\"" << names[k] << "\",\"unit\":\"";
    for (char c : units[k]) {
      if (c == '\n')
        js << "\\n";
      else if (c == '"' || c == '\\')
        js << '\\' << c;
      else
        js << c;
    }
    js << "\",\"values\":[";
    for (std::size_t i = 0; i < values[k].size(); ++i) js << (i ? "," : "") << values[k][i];
    js << "]}";
  }
  js << "],\"threshold\":{\"index\":\"RMS_e_L\",\"value\":1.5}}\n";
  write(dir / "summary.json", js.str());
  // The runs, as a sweep stores them: the grid, threshold and controllers in the fingerprint,
  // one record per row. sweep.csv is only there (the report reads the store).
  nlohmann::json axes = nlohmann::json::array();
  for (std::size_t k = 0; k < names.size(); ++k)
    axes.push_back({{"name", names[k]}, {"values", values[k]}});
  const nlohmann::json fp = {{"format", "auvdx-sweep-2"},
                             {"axes", axes},
                             {"threshold", {{"index", "RMS_e_L"}, {"value", 1.5}}},
                             {"controller_order", controllers}};
  std::vector<std::size_t> dims;
  for (const auto& v : values) dims.push_back(v.size());
  const std::size_t np = grid_size(dims), nc = controllers.size();
  for (const std::string& f : store_files()) fs::remove(dir / f);
  Store store(dir.string(), make_metadata("sweep", {"sweep"}, fp, np * nc, {}), {});
  const std::vector<std::string> ix = auvdx::Indices::names();
  const auto pos = [&](const char* n) { return std::find(ix.begin(), ix.end(), n) - ix.begin(); };
  for (std::size_t p = 0; p < np; ++p) {
    const std::vector<std::size_t> c = point_coords(dims, p);
    for (std::size_t k = 0; k < nc; ++k) {
      double v = static_cast<double>(k);
      for (std::size_t a = 0; a < names.size(); ++a) v += (a + 1) * values[a][c[a]];
      RunOutcome r;
      r.status = parse_run_status(status, "test");
      if (r.status != RunStatus::kInfeasible) {
        r.indices.assign(ix.size(), 0.0);
        r.indices[pos("RMS_e_L")] = v;
        r.indices[pos("RMS_e_A")] = v / 2;
      }
      store.put(p * nc + k, {}, encode_outcome(r));
    }
  }
  write(dir / "sweep.csv", "point\n");
}

}  // namespace

// A unit in summary.json that closes the label's quote and runs `system`: drawn as written.
TEST(ReportSafety, HostileAxisUnitIsDrawnAndRunsNothing) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path root = fresh("unit"), sw = root / "sw", mark = root / "MARK";
  const std::string unit = "m'\nsystem 'touch " + mark.string() + "'\nset xlabel 'x";
  write_sweep(sw, {"x_g", "z_g"}, {unit, "m"}, {{-0.1, 0, 0.1}, {0, 0.2}});
  const Outcome o = run_auvdx("report " + q(sw), root);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_FALSE(fs::exists(mark)) << "the unit ran a command";
  EXPECT_TRUE(fs::exists(sw / "heatmap-qv.svg"));
  const std::string svg = slurp(sw / "heatmap-qv.svg");
  EXPECT_NE(svg.find("touch " + mark.string()), std::string::npos) << "label not drawn";
  // And the script gnuplot reads has that text only inside one quoted string.
  const SweepTable t = read_sweep(sw.string());
  const ReportFigureScript s = report_figure_script(t, "RMS_e_L", t.requirements);
  std::istringstream lines(s.script);
  for (std::string line; std::getline(lines, line);) {
    bool in = false;
    std::string outside;
    for (char c : line) {
      if (c == '\'')
        in = !in;
      else if (!in)
        outside += c;
    }
    EXPECT_FALSE(in) << "unterminated quote: " << line;
    EXPECT_EQ(outside.find("system"), std::string::npos) << line;
    EXPECT_EQ(outside.find('`'), std::string::npos) << line;
  }
}

// A controller name edited into a 1-D sweep's store: refused by name, nothing drawn or run.
TEST(ReportSafety, HostileControllerNameIsRefused) {
  const fs::path root = fresh("controller"), sw = root / "sw", mark = root / "MARK";
  const std::string name = "cl' ; system 'touch " + mark.string() + "' ; x='";
  write_sweep(sw, {"x_g", "z_g"}, {"m", "m"}, {{-0.1, 0, 0.1}, {0}}, {"qv", name});
  const Outcome o = run_auvdx("report " + q(sw), root);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find("store.sqlite"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("controller"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("allowed: qv, cl"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(mark));
  EXPECT_FALSE(fs::exists(sw / "report.html"));
}

TEST(ReportSafety, NonFiniteAxisValueIsRefused) {
  const fs::path root = fresh("huge"), sw = root / "sw";
  write_sweep(sw, {"x_g", "z_g"}, {"m", "m"}, {{-0.1, 1e301}, {0, 0.2}});
  const Outcome o = run_auvdx("report " + q(sw), root);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find("summary.json"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("finite"), std::string::npos) << o.err;
}

// A figure cut by a file-size limit (gnuplot may even exit 0 after a failed write) fails the
// report with exit 1 naming the figure; the old report and its figures stay as they were.
TEST(ReportSafety, FileSizeLimitFailsTheReportAndKeepsTheOldOne) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path root = fresh("ulimit"), sw = root / "sw";
  write_sweep(sw, {"x_g", "z_g"}, {"m", "m"},
              {{-0.3, -0.2, -0.1, 0, 0.1, 0.2, 0.3}, {0, 0.1, 0.2, 0.3, 0.4}});
  ASSERT_EQ(run_auvdx("report " + q(sw), root).code, 0);
  const std::string old_html = slurp(sw / "report.html"), old_png = slurp(sw / "heatmap-qv.png");
  const std::set<std::string> old_names = names_in(sw);
  // Change the data so a new report would differ, then write it under a 16 KiB limit
  // (dash counts ulimit -f in 512-byte blocks): the heat map PNGs are larger.
  write_sweep(sw, {"x_g", "z_g"}, {"m", "m"},
              {{-0.3, -0.2, -0.1, 0, 0.1, 0.2, 0.3}, {0, 0.1, 0.2, 0.3, 0.4}}, {"cl", "qv"});
  const Outcome o = run_auvdx("report " + q(sw), root, "ulimit -f 32 && exec ");
  EXPECT_EQ(o.code, 1) << o.out << o.err;
  EXPECT_NE(o.err.find("figure heatmap-"), std::string::npos) << o.err;
  EXPECT_TRUE(o.err.find("file-size limit") != std::string::npos) << o.err;
  EXPECT_EQ(slurp(sw / "report.html"), old_html);
  EXPECT_EQ(slurp(sw / "heatmap-qv.png"), old_png);
  std::set<std::string> now = names_in(sw);
  EXPECT_EQ(now, old_names);
}

namespace {

void expect_no_gnuplot_text(const std::string& err) {
  for (const char* raw : {"plot ", "^", "line ", "warning", "gnuplot", ".gp"})
    EXPECT_EQ(err.find(raw), std::string::npos) << raw << " in:\n" << err;
}

}  // namespace

// A sweep whose every run is infeasible: empty figures with a note, no gnuplot text on the
// terminal (with and without a requirement line to draw).
TEST(ReportSafety, NothingToDrawGivesNoRawGnuplotOutput) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path root = fresh("empty");
  for (const bool two_d : {false, true}) {
    const fs::path sw = root / (two_d ? "sw2" : "sw1");
    write_sweep(sw, {"x_g", "z_g"}, {"m", "m"},
                {{-0.1, 0, 0.1}, two_d ? std::vector<double>{0, 1} : std::vector<double>{0}},
                {"qv", "cl"}, "infeasible");
    for (const std::string index : {"RMS_e_L", "RMS_e_A"}) {
      const Outcome o = run_auvdx("report " + q(sw) + " --index " + index, root);
      EXPECT_EQ(o.code, 0) << o.err;
      expect_no_gnuplot_text(o.err);
      EXPECT_TRUE(fs::exists(sw / (two_d ? "heatmap-qv.svg" : "lines.svg")));
    }
  }
}

// A Monte Carlo study whose every run is infeasible (the CG far outside the hull): the
// figures without data are left out with a sentence, no gnuplot text on the terminal.
TEST(ReportSafety, AllInfeasibleMonteCarloGivesNoRawGnuplotOutput) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path root = fresh("mc-infeasible");
  write(root / "cg.yaml",
        "name: \"CG far outside the hull\"\nparameters:\n"
        "  - {name: z_g, uniform: {lo: 40, hi: 49}}\n");
  const Outcome o = run_auvdx(
      "montecarlo --scenario " + q(std::string(AUVDX_DATA_DIR) + "/scenarios/qv-linear.yaml") +
          " --uncertainty " + q(root / "cg.yaml") + " --samples 8 --out " + q(root / "mc"),
      root);
  ASSERT_EQ(o.code, 0) << o.err;
  expect_no_gnuplot_text(o.err);
  EXPECT_NE(o.err.find("not drawn"), std::string::npos) << o.err;
  EXPECT_NE(slurp(root / "mc" / "report.html").find("not drawn"), std::string::npos);
}

TEST(ReportSafety, HiddenOutNameIsRefused) {
  const fs::path root = fresh("hidden"), sw = root / "sw";
  write_sweep(sw, {"x_g", "z_g"}, {"m", "m"}, {{-0.1, 0.1}, {0, 0.2}});
  for (const std::string out : {".hidden.html", ".staging-1", ""}) {
    const Outcome o = run_auvdx("report " + q(sw) + " --out " + q(sw.string() + "/" + out), root);
    EXPECT_EQ(o.code, 2) << out << ": " << o.err;
    EXPECT_NE(o.err.find("--out"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("allowed"), std::string::npos) << o.err;
  }
  EXPECT_FALSE(fs::exists(sw / "report.html"));
}

TEST(ReportSafety, AnotherStudysDirectoryIsNamed) {
  const fs::path root = fresh("other"), mc = root / "mc";
  fs::create_directories(mc);
  write(mc / "manifest.json",
        "{\"format\":\"auvdx-output-set-1\",\"command\":\"auvdx montecarlo\",\"transaction\":"
        "\"x\",\"files\":[\"samples.csv\"]}");
  write(mc / "samples.csv", "sample\n");
  const Outcome o = run_auvdx("report " + q(mc), root);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find("montecarlo"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("not a sweep"), std::string::npos) << o.err;
  EXPECT_EQ(o.err.find("not finished"), std::string::npos) << o.err;
}

// kill -9 of auvdx while gnuplot draws: no gnuplot of it survives, no file appears afterwards.
TEST(ReportSafety, GnuplotDiesWithAKilledAuvdx) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path root = fresh("kill"), sw = root / "sw";
  std::vector<double> x, z, w;
  for (int i = 0; i < 41; ++i) x.push_back(-0.2 + 0.01 * i);
  for (int i = 0; i < 41; ++i) z.push_back(0.01 * i);
  for (int i = 0; i < 8; ++i) w.push_back(0.1 * i);
  write_sweep(sw, {"x_g", "z_g", "W"}, {"m", "m", ""}, {x, z, w});
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl(AUVDX_BIN, AUVDX_BIN, "report", sw.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait for its gnuplot child.
  pid_t child = 0;
  for (int i = 0; i < 600 && child == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (const auto& e : fs::directory_iterator("/proc")) {
      const std::string stat = slurp(e.path() / "stat");
      const std::size_t close = stat.rfind(')');
      if (close == std::string::npos || stat.find("(gnuplot)") == std::string::npos) continue;
      std::istringstream rest(stat.substr(close + 2));
      char state;
      long ppid;
      rest >> state >> ppid;
      if (ppid == pid) child = static_cast<pid_t>(std::stol(e.path().filename().string()));
    }
  }
  ASSERT_NE(child, 0) << "gnuplot never started";
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::set<std::string> after_kill = names_in(sw);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  // Gone, or a zombie nobody has reaped yet (state Z): either way it runs and writes nothing.
  const std::string stat = slurp("/proc/" + std::to_string(child) + "/stat");
  EXPECT_TRUE(stat.empty() || stat.find("(gnuplot) Z") != std::string::npos)
      << "gnuplot " << child << " outlived auvdx: " << stat.substr(0, 40);
  EXPECT_EQ(names_in(sw), after_kill) << "files appeared after auvdx was killed";
  // The next run cleans up and writes the whole report.
  EXPECT_EQ(run_auvdx("report " + q(sw), root).code, 0);
}
