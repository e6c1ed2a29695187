// Plots for the benchmarks: a gnuplot script (data inline as datablocks) run
// by Debian's gnuplot into a PNG. Header-only; the benchmarks that draw
// plots include it.
//
// The terminal is pngcairo when this gnuplot has it (antialiased, the
// better looking one), else png. A missing gnuplot is an error the caller
// reports (the tables are still printed); it never stops a benchmark.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace restyle::bench {

// A gnuplot datablock: "$name << EOD" ... "EOD", one row a line.
inline std::string datablock(const std::string& name, const std::vector<std::string>& rows) {
  std::string s = "$" + name + " << EOD\n";
  for (const std::string& r : rows) s += r + "\n";
  return s + "EOD\n";
}

// Runs `script` (everything after the terminal and output lines) into
// `png`, width x height pixels. false with a reason in error.
inline bool gnuplot(const std::string& script, const std::string& png, std::string& error, int width = 900,
                    int height = 560) {
  static const int cairo = std::system("gnuplot -e 'set terminal pngcairo' >/dev/null 2>&1");
  char path[] = "/tmp/restyle-plot-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) {
    error = "cannot create a temporary file for gnuplot";
    return false;
  }
  FILE* f = fdopen(fd, "w");
  if (!f) {
    close(fd);
    unlink(path);
    error = "cannot write a temporary file for gnuplot";
    return false;
  }
  std::fprintf(f, "set terminal %s size %d,%d%s\nset output '%s'\nset termoption noenhanced\n%s", cairo == 0 ? "pngcairo" : "png", width,
               height, cairo == 0 ? " font 'Sans,10'" : "", png.c_str(), script.c_str());
  std::fclose(f);
  const std::string cmd = std::string("gnuplot '") + path + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  if (p) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
  }
  const int rc = p ? pclose(p) : -1;
  unlink(path);
  if (rc != 0) {
    error = "gnuplot failed (is gnuplot-nox installed?) for " + png + (out.empty() ? "" : ": " + out);
    return false;
  }
  return true;
}

}  // namespace restyle::bench
