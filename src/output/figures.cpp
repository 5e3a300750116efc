#include "vtolverify/output/figures.hpp"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <gnuplot-iostream.h>

#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/io/files.hpp"

namespace vtol {

namespace fs = std::filesystem;

std::string find_gnuplot() {
  if (const char* env = std::getenv("VTOLVERIFY_GNUPLOT")) {
    const std::string p = env;
    return !p.empty() && access(p.c_str(), X_OK) == 0 ? p : std::string();
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string d;
  while (std::getline(dirs, d, ':')) {
    if (d.empty()) continue;
    const fs::path candidate = fs::path(d) / "gnuplot";
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

namespace {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Plotting precision: 7 significant digits, the shortest form (%g drops trailing zeros).
std::string plot_number(double v) {
  if (!std::isfinite(v)) return "undef";
  if (v == 0.0) return "0";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", v);
  return buf;
}

std::string data_text(const std::string& first_line, const std::vector<DataBlock>& blocks) {
  std::string out = "# " + first_line + "\n";
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    if (b) out += "\n\n";
    out += "# index " + std::to_string(b) + ": " + blocks[b].comment + "\n";
    for (const auto& row : blocks[b].rows) {
      if (row.empty()) {
        out += '\n';
        continue;
      }
      for (std::size_t i = 0; i < row.size(); ++i) {
        if (i) out += ' ';
        out += plot_number(row[i]);
      }
      out += '\n';
    }
  }
  return out;
}

std::string script_text(const Figure& f) {
  const std::string size = std::to_string(f.width) + "," + std::to_string(f.height);
  std::string s = "# vtolverify figure " + f.name + ": " + f.caption + "\n" +
                  "# Re-render from this directory with: gnuplot " + f.name + ".gp\n" +
                  "load 'style.gp'\n";
  if (!f.blocks.empty()) s += "data = '" + f.name + ".dat'\n";
  for (const auto& d : f.shared) s += d->var + " = '" + d->name + "'  # shared with other figures\n";
  // vtolverify renders into temporaries (out_png, out_svg) and renames them.
  s += "if (!exists('out_png')) out_png = '" + f.name + ".png'\n" +
       "if (!exists('out_svg')) out_svg = '" + f.name + ".svg'\n" +
       "set terminal pngcairo noenhanced size " + size + " font style_font\n" +
       "set output out_png\n" + f.body + "\nunset multiplot\nset output\n" +
       // reset clears the style's line styles and settings: load it again for the SVG.
       "reset\nload 'style.gp'\nset terminal svg noenhanced size " + size + " font style_font\n" +
       "set output out_svg\n" + f.body + "\nunset multiplot\nset output\n";
  return s;
}

// What this process has written: style.gp per directory, and each shared file with the
// DataFile it came from (an expired or different object means the file is written again).
std::mutex written_mutex;
std::set<fs::path> styled_dirs;
std::map<fs::path, std::weak_ptr<const DataFile>> written_files;

fs::path key_of(const fs::path& p) { return fs::absolute(p).lexically_normal(); }

void write_style_and_shared(const Figure& f, const fs::path& dir) {
  const std::lock_guard<std::mutex> lock(written_mutex);
  const fs::path style = dir / "style.gp";
  if (!styled_dirs.count(key_of(dir)) || !fs::exists(style)) {
    write_file_atomic(style, figure_style());
    styled_dirs.insert(key_of(dir));
  } else {
    record_output(style);  // written earlier in this process: still this run's output (io manifests)
  }
  for (const auto& d : f.shared) {
    const fs::path p = dir / d->name;
    const auto it = written_files.find(key_of(p));
    const bool same = it != written_files.end() && !it->second.owner_before(d) && !d.owner_before(it->second);
    if (same && fs::exists(p)) {
      record_output(p);
      continue;
    }
    write_file_atomic(p, data_text("vtolverify data shared by several figures: " + d->comment, d->blocks));
    written_files[key_of(p)] = d;
  }
}

}  // namespace

FigureResult render_figure(const Figure& f, const fs::path& dir, const std::string& gnuplot) {
  FigureResult r{f.section, f.name, f.caption, false, "", f.width, f.height, f.embed, {}};
  write_style_and_shared(f, dir);
  std::error_code ec;
  if (!f.blocks.empty()) {
    write_file_atomic(dir / (f.name + ".dat"), data_text("vtolverify figure " + f.name + ": " + f.caption, f.blocks));
    r.data_files.push_back(f.name + ".dat");
  } else if (std::none_of(f.shared.begin(), f.shared.end(), [&](const auto& d) { return d->name == f.name + ".dat"; })) {
    fs::remove(dir / (f.name + ".dat"), ec);  // left by an earlier version of the figure
  }
  for (const auto& d : f.shared) r.data_files.push_back(d->name);
  write_file_atomic(dir / (f.name + ".gp"), script_text(f));
  if (gnuplot.empty()) {
    r.error = "gnuplot not found (install gnuplot-nox, or set VTOLVERIFY_GNUPLOT)";
    return r;
  }
  const fs::path final_png = dir / (f.name + ".png"), final_svg = dir / (f.name + ".svg");
  // Temporaries unique to this process: two reports into one directory never share one.
  const std::string pid = std::to_string(::getpid());
  const fs::path png = dir / ("." + f.name + ".png.tmp." + pid), svg = dir / ("." + f.name + ".svg.tmp." + pid);
  const fs::path log = dir / (f.name + ".log");
  // The figure as it is now: a failure leaves no picture from an earlier run behind.
  auto drop_all = [&] {
    for (const fs::path& p : {png, svg, final_png, final_svg}) fs::remove(p, ec);
  };
  {
    // gnuplot-iostream owns the pipe; closing it waits for gnuplot to finish.
    // gnuplot in a session of its own (setsid): a Ctrl-C at the terminal reaches vtolverify,
    // which stops cleanly, and not the figure being drawn.
    Gnuplot gp("cd " + shell_quote(dir.string()) + " && exec setsid --wait " + shell_quote(gnuplot) + " 2> " +
               shell_quote(log.filename().string()));
    gp << "out_png = '" << png.filename().string() << "'\nout_svg = '" << svg.filename().string() << "'\n";
    gp << "load '" << f.name << ".gp'\n";
    gp.flush();
  }
  std::ifstream in(log);
  std::stringstream errs;
  errs << in.rdbuf();
  const std::string text = errs.str();
  int w = 0, h = 0;
  long colours = 0;
  if (stop_requested() && !fs::exists(png)) {  // cut short by a signal: the old figure stays
    for (const fs::path& p : {png, svg}) fs::remove(p, ec);
    r.error = "not drawn: interrupted";
    return r;
  }
  if (!fs::exists(png) || !png_info(png, w, h, colours)) {
    drop_all();
    r.error = "gnuplot did not produce " + final_png.filename().string() + (text.empty() ? "" : ": " + text.substr(0, 300));
    return r;
  }
  if (text.find("error") != std::string::npos || text.find("rror") != std::string::npos) {
    drop_all();
    r.error = "gnuplot reported: " + text.substr(0, 300);
    return r;
  }
  fs::rename(png, final_png, ec);
  if (!ec && fs::exists(svg)) fs::rename(svg, final_svg, ec);
  if (ec) {
    drop_all();
    r.error = "cannot rename the rendered figure into place: " + ec.message();
    return r;
  }
  fs::remove(log, ec);
  record_output(final_png);  // renamed into place, not written by write_file_atomic (io manifests)
  if (fs::exists(final_svg)) record_output(final_svg);
  r.ok = true;
  return r;
}

bool png_info(const fs::path& png, int& width, int& height, long& distinct_colours) {
  std::ifstream in(png, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  if (bytes.size() < 33 || bytes.compare(0, 8, std::string(reinterpret_cast<const char*>(sig), 8)) != 0) return false;
  auto u32 = [&](std::size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(bytes[at])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 2])) << 8) |
           static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 3]));
  };
  std::size_t pos = 8;
  int depth = 0, ctype = 0, interlace = 0;
  std::string idat, palette;
  while (pos + 8 <= bytes.size()) {
    const std::size_t len = u32(pos);
    const std::string type = bytes.substr(pos + 4, 4);
    if (pos + 12 + len > bytes.size()) return false;
    const std::string body = bytes.substr(pos + 8, len);
    if (type == "IHDR") {
      width = static_cast<int>(u32(pos + 8));
      height = static_cast<int>(u32(pos + 12));
      depth = static_cast<unsigned char>(body[8]);
      ctype = static_cast<unsigned char>(body[9]);
      interlace = static_cast<unsigned char>(body[12]);
    } else if (type == "PLTE") {
      palette = body;
    } else if (type == "IDAT") {
      idat += body;
    } else if (type == "IEND") {
      break;
    }
    pos += 12 + len;
  }
  const int channels = ctype == 2 ? 3 : ctype == 6 ? 4 : ctype == 0 ? 1 : ctype == 3 ? 1 : ctype == 4 ? 2 : 0;
  if (depth != 8 || channels == 0 || interlace != 0 || width <= 0 || height <= 0) return false;
  const std::size_t stride = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  std::vector<unsigned char> raw((stride + 1) * static_cast<std::size_t>(height));
  uLongf raw_len = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &raw_len, reinterpret_cast<const Bytef*>(idat.data()), static_cast<uLong>(idat.size())) != Z_OK ||
      raw_len != raw.size()) {
    return false;
  }
  // Undo the per-row filters (PNG specification, section 9).
  std::vector<unsigned char> prev(stride, 0), cur(stride);
  std::set<unsigned> colours;
  const std::size_t bpp = static_cast<std::size_t>(channels);
  for (int y = 0; y < height; ++y) {
    const unsigned char* row = raw.data() + static_cast<std::size_t>(y) * (stride + 1);
    const int filter = row[0];
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= bpp ? cur[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
      int pred = 0;
      switch (filter) {
        case 0: pred = 0; break;
        case 1: pred = a; break;
        case 2: pred = b; break;
        case 3: pred = (a + b) / 2; break;
        case 4: {
          const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
          break;
        }
        default: return false;
      }
      cur[i] = static_cast<unsigned char>(row[1 + i] + pred);
    }
    for (int x = 0; x < width; ++x) {
      unsigned v = 0;
      for (int ch = 0; ch < channels; ++ch) v = (v << 8) | cur[static_cast<std::size_t>(x * channels + ch)];
      colours.insert(v);
    }
    prev.swap(cur);
  }
  distinct_colours = static_cast<long>(colours.size());
  return true;
}

}  // namespace vtol
