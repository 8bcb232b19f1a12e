// Fuzz target: `auvdx report`'s figures from what a sweep directory holds — summary.json and
// the store's fingerprint and records (auvdx::studies::sweep_table, then report_figure_script,
// without running gnuplot). The input is summary.json, a line "--- store ---", the store's
// fingerprint (JSON, one line), then one line per row (point = line number): a record as the
// store holds it ("{…}"), or "STATUS NAME=VALUE …" encoded here by the sweep's codec
// (encode_outcome; other indices NaN), so that the figures see any numbers; a line starting
// with '!' is a record whose store checksum does not hold. Whatever the input, the gnuplot
// script has only the command shapes the report writes: every text from the files inside one
// single-quoted string that closes on its line, and outside strings only the report's own
// gnuplot words and finite numbers (no `system`, backquote, @ macro, double quote, comment or
// line break from the data); the data files hold only numbers (NaN, inf included); the figure
// files have plain names. (The record decoder itself is fuzzed by fuzz_outcome and
// fuzz_store_record.)
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/study.hpp"
#include "auvdx/studies/sweep_report.hpp"
#include "fuzz_support.hpp"

namespace {

using auvdx::fuzz::finding;

/// The words the report's scripts use outside strings (gnuplot commands and options).
const std::set<std::string>& report_words() {
  static const std::set<std::string> w{
      "set",     "unset",       "reset",   "terminal",   "svg",     "pngcairo", "size",
      "dynamic", "enhanced",    "font",    "background", "output",  "title",    "notitle",
      "xlabel",  "ylabel",      "cblabel", "xrange",     "yrange",  "cbrange",  "key",
      "outside", "bottom",      "center",  "horizontal", "palette", "defined",  "logscale",
      "cb",      "plot",        "using",   "with",       "image",   "lines",    "lw",
      "lc",      "rgb",         "points",  "pt",         "ps",      "grid",     "datafile",
      "missing", "linespoints", "YMARK",   "dt",         "label",   "at",       "graph"};
  return w;
}

/// Checks one command (continuation lines joined) of the script.
void check_command(const std::string& cmd) {
  std::size_t i = 0;
  while (i < cmd.size()) {
    const char c = cmd[i];
    if (c == '\'') {
      // A single-quoted string: '' is a quote inside; it must close in this command.
      ++i;
      for (;;) {
        if (i >= cmd.size()) finding("a string that does not close: " + cmd);
        if (cmd[i] == '\'' && i + 1 < cmd.size() && cmd[i + 1] == '\'') {
          i += 2;
          continue;
        }
        if (cmd[i] == '\'') break;
        ++i;
      }
      ++i;
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               (c == '.' && i + 1 < cmd.size() &&
                std::isdigit(static_cast<unsigned char>(cmd[i + 1])))) {
      // A number, as the writers format it: digits, a point, an exponent.
      while (i < cmd.size() && (std::isdigit(static_cast<unsigned char>(cmd[i])) || cmd[i] == '.'))
        ++i;
      if (i < cmd.size() && (cmd[i] == 'e' || cmd[i] == 'E')) {
        ++i;
        if (i < cmd.size() && (cmd[i] == '+' || cmd[i] == '-')) ++i;
        if (i >= cmd.size() || !std::isdigit(static_cast<unsigned char>(cmd[i])))
          finding("a malformed number: " + cmd);
        while (i < cmd.size() && std::isdigit(static_cast<unsigned char>(cmd[i]))) ++i;
      }
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = i;
      while (j < cmd.size() && (std::isalnum(static_cast<unsigned char>(cmd[j])) || cmd[j] == '_'))
        ++j;
      const std::string word = cmd.substr(i, j - i);
      if (!report_words().count(word)) finding("word '" + word + "' outside a string: " + cmd);
      i = j;
    } else if (std::string(" :[](),-+*=").find(c) != std::string::npos) {
      ++i;
    } else {
      finding(std::string("character '") + c + "' outside a string: " + cmd);
    }
  }
}

void check_script(const std::string& script) {
  for (char c : script)
    if (static_cast<unsigned char>(c) < 0x20 && c != '\n')
      finding("a control character in the script");
  std::size_t start = 0;
  std::string cmd;
  while (start < script.size()) {
    std::size_t nl = script.find('\n', start);
    if (nl == std::string::npos) nl = script.size();
    std::string line = script.substr(start, nl - start);
    start = nl + 1;
    // The report's plot commands continue with ", \" at the end of a line.
    if (!line.empty() && line.back() == '\\') {
      line.pop_back();
      cmd += line;
      continue;
    }
    cmd += line;
    check_command(cmd);
    cmd.clear();
  }
  if (!cmd.empty()) finding("the script ends in a continued line");
}

void check_data(const std::string& name, const std::string& content) {
  for (std::size_t i = 0; i < content.size(); ++i) {
    const char c = content[i];
    if (std::isdigit(static_cast<unsigned char>(c)) ||
        std::string(" \n.+-eE").find(c) != std::string::npos)
      continue;
    // Not-a-number and infinity as the writers print them: gnuplot reads them as no point.
    bool special = false;
    for (const char* w : {"NaN", "nan", "inf"}) {
      if (content.compare(i, 3, w) == 0) {
        i += 2;
        special = true;
        break;
      }
    }
    if (special) continue;
    finding("data file " + name + " holds '" + std::string(1, c) + "'");
  }
}

void check_name(const std::string& name) {
  if (name.empty()) finding("an empty file name");
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.')
      finding("file name '" + name + "' is not plain");
  if (name.front() == '.' || name.find("..") != std::string::npos)
    finding("file name '" + name + "' is hidden or climbs");
}

/// One row's record: as given, or "STATUS NAME=VALUE …" encoded by the sweep's codec.
std::string record_of(const std::string& line) {
  if (line.empty() || line.front() == '{') return line;
  std::istringstream in(line);
  std::string status, item;
  in >> status;
  auvdx::studies::RunOutcome r;
  r.status = auvdx::studies::parse_run_status(status, "fuzz");
  if (r.status == auvdx::studies::RunStatus::kInfeasible) return encode_outcome(r);
  const std::vector<std::string> names = auvdx::Indices::names();
  r.indices.assign(names.size(), NAN);
  while (in >> item) {
    const std::size_t eq = item.find('=');
    const auto it = std::find(names.begin(), names.end(), item.substr(0, eq));
    if (eq == std::string::npos || it == names.end()) continue;
    r.indices[it - names.begin()] = std::strtod(item.c_str() + eq + 1, nullptr);
  }
  return encode_outcome(r);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return auvdx::fuzz::run(data, size, [](const std::string& t) {
    static const std::string sep = "\n--- store ---\n";
    const std::size_t at = t.find(sep);
    const std::string summary = t.substr(0, at);
    std::istringstream rest(at == std::string::npos ? std::string() : t.substr(at + sep.size()));
    std::string fp_line, line;
    std::getline(rest, fp_line);
    auvdx::studies::StoreMetadata md;
    md.study = "sweep";
    md.fingerprint = nlohmann::json::parse(fp_line, nullptr, false);
    std::vector<auvdx::studies::StoredRecord> records;
    for (std::size_t p = 0; std::getline(rest, line) && p < 100000; ++p) {
      const bool intact = line.empty() || line.front() != '!';
      auvdx::studies::StoredRecord r{p, record_of(intact ? line : line.substr(1)), false};
      r.intact = intact;
      records.push_back(std::move(r));
    }
    md.points = records.size();
    const auvdx::studies::SweepTable table =
        auvdx::studies::sweep_table(summary, md, records, "fuzz");
    // The index of the sweep's first requirement with its requirements (as `auvdx report
    // DIR`), then other columns with none.
    const auvdx::Requirements none;
    std::vector<std::pair<std::string, const auvdx::Requirements*>> runs;
    const std::string first =
        table.requirements.empty() ? "" : auvdx::index_info(table.requirements.all[0].index).name;
    if (!first.empty()) runs.emplace_back(first, &table.requirements);
    for (const std::string& c : table.columns)
      if (c != first && c.rfind("RMS", 0) == 0) runs.emplace_back(c, &none);
    for (const auto& [index, req] : runs) {
      try {
        table.column(index);
      } catch (const auvdx::InputError&) {
        continue;  // not a column: the report refuses it before drawing
      }
      const auvdx::studies::ReportFigureScript s =
          auvdx::studies::report_figure_script(table, index, *req);
      check_script(s.script);
      for (const auto& [name, content] : s.data_files) {
        check_name(name);
        check_data(name, content);
      }
      for (const auto& f : s.figures) check_name(f.stem);
    }
  });
}
