#include "hinfcon/analysis/figure.h"

#include <gnuplot-iostream.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "hinfcon/common/error.h"

namespace hinfcon::figure {

namespace {

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

std::string terminal_for(const std::string& path, int width, int height) {
  const std::string ext = std::filesystem::path(path).extension().string();
  const std::string size = std::to_string(width) + "," + std::to_string(height);
  if (ext == ".svg")
    return "set terminal svg size " + size +
           " dynamic enhanced font 'Helvetica,12' background rgb 'white'";
  if (ext == ".png") return "set terminal pngcairo size " + size + " enhanced font 'Helvetica,11'";
  throw ConfigError("figure " + path + ": expected a .svg or .png file name");
}

void render(const std::string& path, const std::string& terminal, const std::string& script) {
  const std::string tmp = path + ".tmp" + std::filesystem::path(path).extension().string();
  const std::string log = path + ".gnuplot.log";
  std::remove(tmp.c_str());
  {
    Gnuplot gp(std::string(HINFCON_GNUPLOT) + " 2>" + shell_quoted(log));
    gp << terminal << "\nset output " << quoted(tmp) << "\n" << script << "unset output\n";
  }  // the Gnuplot destructor waits for gnuplot to exit: the file is complete
  std::ifstream in(log);
  std::string first;
  std::getline(in, first);
  in.close();
  std::remove(log.c_str());
  std::error_code ec;
  if (!std::filesystem::exists(tmp) || std::filesystem::file_size(tmp, ec) == 0 || ec) {
    std::remove(tmp.c_str());
    throw ConfigError("figure " + path + ": gnuplot wrote nothing" +
                      (first.empty() ? std::string() : ": " + first));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw ConfigError("figure " + path + ": cannot rename the temporary file into place");
  }
}

}  // namespace hinfcon::figure
