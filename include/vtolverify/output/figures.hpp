#pragma once
// Figures: gnuplot, headless, through gnuplot-iostream.
//
// Each figure NAME is three files a user can restyle and re-render with plain gnuplot:
//   NAME.dat  the data, in blocks (gnuplot `index`), each with a comment naming its columns;
//   NAME.gp   the script (`gnuplot NAME.gp` writes NAME.png with pngcairo and NAME.svg);
// and the rendered NAME.png, NAME.svg. The gnuplot executable is `gnuplot` on PATH, or
// VTOLVERIFY_GNUPLOT when set. A figure that could not be drawn (gnuplot missing, or its
// script failed) is reported with the reason; nothing else depends on it.
#include <filesystem>
#include <string>
#include <vector>

namespace vtol {

struct DataBlock {
  std::string comment;                    // what the block holds, with the columns and units
  // A non-finite value means "no value" and is written as the word `undef`, which gnuplot
  // reads as invalid and skips (a gap in a line, a blank pixel); no NaN reaches a file.
  // An empty row is a blank line.
  std::vector<std::vector<double>> rows;
};

struct Figure {
  std::string section;      // where the report shows it
  std::string name;         // file stem
  std::string caption;      // one line for the report
  int width = 1200, height = 800;  // pixels of the PNG
  std::string body;         // gnuplot commands after the terminal is set; the data file is `data`
  std::vector<DataBlock> blocks;
};

struct FigureResult {
  std::string section, name, caption;
  bool ok = false;
  std::string error;        // why it is missing
  int width = 0, height = 0;
  bool embed = true;        // false: a document links the PNG instead of embedding it
};

/// The gnuplot executable found (VTOLVERIFY_GNUPLOT or `gnuplot` on PATH), or "" if none.
std::string find_gnuplot();

/// Writes NAME.dat and NAME.gp into `dir` and renders NAME.png and NAME.svg with `gnuplot`
/// (from find_gnuplot(); "" means unavailable, and only the data and script are written).
FigureResult render_figure(const Figure& f, const std::filesystem::path& dir, const std::string& gnuplot);

/// Width and height of a PNG file, and the number of distinct RGBA colours in it (decoded
/// with zlib; 8-bit RGB, RGBA, grey or palette, non-interlaced). Returns false if the file
/// is not such a PNG.
bool png_info(const std::filesystem::path& png, int& width, int& height, long& distinct_colours);

}  // namespace vtol
