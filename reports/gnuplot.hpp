#pragma once
// Figures are drawn by gnuplot (Debian gnuplot-nox), never by hand: a figure is a gnuplot
// script run once per terminal (SVG, then PNG via pngcairo).
#include <string>

namespace hinfmc::reports {

/// Runs `script` (gnuplot commands after the terminal/output lines) twice, writing
/// `stem`.svg and `stem`.png with the given size in pixels. Throws std::runtime_error
/// with gnuplot's message when gnuplot is missing or fails.
void plot(const std::string& script, const std::string& stem, int width, int height);

/// Quotes a string for a gnuplot script (single quotes, doubled inside).
std::string quoted(const std::string& text);

}  // namespace hinfmc::reports
