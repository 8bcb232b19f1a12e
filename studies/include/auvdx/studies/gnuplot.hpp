#pragma once
/// \file gnuplot.hpp
/// Figures are rendered by gnuplot (Debian gnuplot-nox) as SVG and PNG. When gnuplot is
/// missing, commands still write their tables and HTML (without figures) and say so.
#include <string>

#include "auvdx/studies/html.hpp"
#include <vector>

namespace auvdx::studies {

/// True when a `gnuplot` executable is on PATH (checked once).
bool gnuplot_available();

/// Runs `script` with gnuplot in directory `workdir`. Returns false (and fills `error`) on
/// failure; never throws.
bool run_gnuplot(const std::string& script, const std::string& workdir, std::string* error);

/// Renders one plot body twice, to `stem.svg` and `stem.png` in `workdir`, with the given
/// terminal size in pixels. `body` is gnuplot commands after `set terminal/output`.
/// Returns the files written (empty on failure or without gnuplot).
std::vector<std::string> render_svg_png(const std::string& body, const std::string& workdir,
                                        const std::string& stem, int width, int height,
                                        std::string* error);

}  // namespace auvdx::studies
