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

/// `text` as a gnuplot string literal whose value is exactly `text`, whatever it holds. This
/// is the one way a string enters a gnuplot script. gnuplot reads a script line by line, runs
/// `system`, `!` and backquotes, expands `@macros` and continues a line ending in a
/// backslash, so a raw newline, quote, backquote or backslash in a name would let a hostile
/// campaign file or database run commands. The literal is double-quoted and every byte
/// outside letters, digits, space and `.,:_+-=()/%[]{}^~` is written as an octal escape of
/// exactly the length gnuplot reads (four digits below 0100, three above), so a digit after
/// it stays a digit — UTF-8 too, byte by byte: gnuplot's scanner may step over what it takes for
/// a multi-byte character, closing quote included — so no byte of the script outside the
/// quotes comes from `text` (tests/reports/gnuplot_test.cpp reads hostile
/// strings back through gnuplot).
std::string gnuplot_string(const std::string& text);

/// A file path as a gnuplot string literal (gnuplot_string) that gnuplot opens as a file:
/// gnuplot runs a file name starting with `<` (input) or `|` (output) as a shell command and
/// gives `-`, `+`, `++` and the empty name special meanings, so a relative path is written as
/// `./path`.
std::string gnuplot_path(const std::string& path);

}  // namespace hinfmc::reports
