#pragma once
/// \file gnuplot.hpp
/// Figures are rendered by gnuplot (Debian gnuplot-nox) as SVG and PNG. When gnuplot is
/// missing, commands still write their tables and HTML (without figures) and say so.
///
/// Text is data, never gnuplot code: every string that enters a gnuplot script (a title, a
/// label, a legend entry, a file name) goes through gp_quote, or gp_data_text inside an
/// inline data block. Names and units read back from a study directory may hold quotes, line
/// breaks, backquotes, `system`, `@` macros or `set output`: quoted, they are drawn as written
/// and run nothing. Numbers enter a script only as the writers format them (finite values).
#include <string>
#include <string_view>
#include <utility>

namespace auvdx::studies {

/// `s` as a gnuplot single-quoted string literal, the one way a text reaches a gnuplot
/// command. Inside '…' gnuplot expands no backquoted command, no @macro and no backslash
/// escape, so only two things need care: a quote is doubled, and a line break or any other
/// control character (which would end the command and start another) becomes a space.
std::string gp_quote(std::string_view s);

/// `s` with gnuplot's enhanced-text markup escaped (\ ^ _ { } @ & ~ each get a backslash), for
/// a label drawn by an enhanced terminal: "RMS_e_L" is drawn as written, not with subscripts.
/// The result still goes through gp_quote.
std::string gp_enhanced_literal(std::string_view s);

/// `s` as a double-quoted text field of an inline data block ($d << EOD … EOD): a double
/// quote becomes a single one and a control character a space, so the field can neither end
/// early nor start a new line (which could end the data block and be read as a command).
std::string gp_data_text(std::string_view s);

/// True when a `gnuplot` executable is on PATH (checked once).
bool gnuplot_available();

/// How one gnuplot process ended.
struct GnuplotRun {
  bool ok = false;    ///< exited with status 0
  std::string cause;  ///< when not ok: a sentence (e.g. "gnuplot was killed by signal 9")
  std::string log;    ///< what gnuplot printed (stdout and stderr), never shown as it is
};

/// Runs `script` with gnuplot in directory `workdir` (the script and its log are temporary
/// files there). The child has no shell, reads no terminal and dies with the calling thread
/// (it never outlives a killed auvdx); a file-size limit ends it. Never throws.
GnuplotRun run_gnuplot(const std::string& script, const std::string& workdir);

/// The last message of gnuplot's log that names a script line (the error that stopped it,
/// after any warnings: "… line 12: x range is invalid"): the line and the message without
/// the echoed script text; {0, ""} if none.
std::pair<int, std::string> gnuplot_error_line(const std::string& log);

}  // namespace auvdx::studies
