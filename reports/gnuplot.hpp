#pragma once
// Figures are drawn by gnuplot (Debian gnuplot-nox), never by hand: a figure is a gnuplot
// script run once per terminal (SVG, then PNG via pngcairo).
#include <string>

namespace hinfmc::reports {

/// Runs `script` (gnuplot commands after the terminal/output lines) twice, writing
/// `stem`.svg and `stem`.png with the given size in pixels. Throws std::runtime_error
/// with gnuplot's message when gnuplot is missing or fails. One gnuplot process per figure:
/// a process that drew an earlier figure carries terminal state into the next one (the SVG
/// terminal's stroke colour), which would make a figure's bytes depend on what was drawn
/// before it.
void plot(const std::string& script, const std::string& stem, int width, int height);

/// Quotes a string for a gnuplot script (single quotes, doubled inside).
std::string quoted(const std::string& text);

}  // namespace hinfmc::reports
