#pragma once
// Headless gnuplot figures (gnuplot-iostream), shared by every report: the file is written to a
// temporary name beside its target and renamed once gnuplot has exited, never half-written.
#include <string>

namespace hinfcon::figure {

// A string as a gnuplot single-quoted literal.
std::string quoted(const std::string& s);
// The "set terminal …" line for a .svg or .png path of width × height pixels; throws ConfigError
// naming the path for any other extension.
std::string terminal_for(const std::string& path, int width, int height);
// Runs gnuplot with `terminal`, the output set to the temporary file, then `script` (plots with
// their inline data). Throws ConfigError naming the path and gnuplot's first message when gnuplot
// wrote nothing, or when the file cannot be renamed into place.
void render(const std::string& path, const std::string& terminal, const std::string& script);

}  // namespace hinfcon::figure
