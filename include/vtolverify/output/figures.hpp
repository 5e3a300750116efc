#pragma once
// Figures: gnuplot, headless, through gnuplot-iostream.
//
// Each figure NAME is a script a user can restyle and re-render with plain gnuplot, in one
// directory with its data and the shared style:
//   NAME.gp   the script: `cd figures && gnuplot NAME.gp` writes NAME.png (pngcairo) and
//             NAME.svg. It starts with `load 'style.gp'`, then names its data files;
//   style.gp  fonts, colours, line styles (`ls N`), keys, grid and panel margins of every
//             figure: the text of plots/style.gp, compiled in and written once per directory.
//             The renderer sets only the terminal, its size, and its font to `style_font`;
//   NAME.dat  the figure's own data, if it has any, read by the script as `data`;
//   a shared data file (DataFile): blocks that several figures plot, written once per
//             directory under its own name and read by each of those scripts under the
//             variable DataFile::var (e.g. `flights = 'flights_paper84.dat'`), so a series
//             drawn by four figures is stored once.
// Data files hold blocks (gnuplot `index`), each with a comment naming its columns, values
// printed to 7 significant digits (plotting precision; the runs' CSV and JSON are exact).
// The gnuplot executable is `gnuplot` on PATH, or VTOLVERIFY_GNUPLOT when set. A figure
// that could not be drawn (gnuplot missing, or its script failed) is reported with the
// reason; nothing else depends on it.
//
// Every figure gets an SVG too, worth its size once long series are thinned before they
// reach a Figure: the report keeps at most 1000 points per whole-flight curve (finer than a
// pixel at the page's width), and its largest SVG is under 400 KB. A figure a reader needs
// only on demand sets `embed = false`: the report links its PNG instead of embedding it.
#include <filesystem>
#include <memory>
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

// Blocks that several figures read (see the header): one file, written once per directory.
struct DataFile {
  std::string name;     // file name, e.g. "flights_paper84.dat"
  std::string var;      // the gnuplot variable holding it in the scripts, e.g. "flights"
  std::string comment;  // the file's first line
  std::vector<DataBlock> blocks;
};

struct Figure {
  std::string section;      // where the report shows it
  std::string name;         // file stem
  std::string caption;      // one line for the report
  int width = 1200, height = 800;  // pixels of the PNG
  std::string body;         // gnuplot commands after the terminal is set
  std::vector<DataBlock> blocks;  // NAME.dat, the script's `data` (no blocks: no NAME.dat)
  std::vector<std::shared_ptr<const DataFile>> shared = {};  // each the script's DataFile::var
  bool embed = true;        // false: the report links the PNG file instead of embedding it
};

struct FigureResult {
  std::string section, name, caption;
  bool ok = false;
  std::string error;        // why it is missing
  int width = 0, height = 0;
  bool embed = true;        // false: the report links the PNG file instead of embedding it
  std::vector<std::string> data_files = {};  // the data files its script reads, NAME.dat first
};

/// The gnuplot executable found (VTOLVERIFY_GNUPLOT or `gnuplot` on PATH), or "" if none.
std::string find_gnuplot();

/// The text of plots/style.gp, as compiled in.
const char* figure_style();

/// Writes style.gp, NAME.gp and the data files into `dir` (style.gp once per directory, and
/// each DataFile object once per directory, in this process) and renders NAME.png and NAME.svg with `gnuplot` (from
/// find_gnuplot(); "" means unavailable, and only the style, data and script are written).
/// Safe to call from several threads at once for one directory.
FigureResult render_figure(const Figure& f, const std::filesystem::path& dir, const std::string& gnuplot);

/// Width and height of a PNG file, and the number of distinct RGBA colours in it (decoded
/// with zlib; 8-bit RGB, RGBA, grey or palette, non-interlaced). Returns false if the file
/// is not such a PNG.
bool png_info(const std::filesystem::path& png, int& width, int& height, long& distinct_colours);

}  // namespace vtol
