// Figures: the files beside each figure, valid non-blank PNGs of the stated size, the shared
// style and data files, and the behaviour when gnuplot is missing or a script fails.
#define BOOST_TEST_MODULE figures
#include <boost/test/unit_test.hpp>

#include "test_util.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "vtolverify/output/figures.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& name) { return vtol::test::scratch_dir("figures", name, true); }

Figure sine_figure() {
  Figure f{"test", "sine", "a sine and a cosine", 640, 480, "plot data using 1:2 with lines ls 1 title 'sin', data using 1:3 with lines ls 2 title 'cos'\n", {}};
  DataBlock b{"columns: t, sin t, cos t", {}};
  for (int i = 0; i <= 100; ++i) b.rows.push_back({0.1 * i, std::sin(0.1 * i), std::cos(0.1 * i)});
  f.blocks.push_back(b);
  return f;
}

long data_rows(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  long n = 0;
  while (std::getline(in, line)) n += !line.empty() && line[0] != '#';
  return n;
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_figure_is_a_png_an_svg_a_script_and_its_data) {
  const std::string gp = find_gnuplot();
  BOOST_TEST_REQUIRE(!gp.empty(), "gnuplot must be installed for this test (scripts/deps)");
  const fs::path d = fresh("ok");
  const FigureResult r = render_figure(sine_figure(), d, gp);
  BOOST_TEST(r.ok, r.error);
  int w = 0, h = 0;
  long colours = 0;
  BOOST_TEST_REQUIRE(png_info(d / "sine.png", w, h, colours));
  BOOST_TEST(w == 640);  // the size the figure asked for, as gnuplot wrote it
  BOOST_TEST(h == 480);
  // Two coloured curves, antialiased, on white with a grid: far more than a handful of
  // colours; a blank image has one.
  BOOST_TEST(colours > 16, "distinct colours " << colours);
  BOOST_TEST(fs::file_size(d / "sine.svg") > 1000u);
  BOOST_TEST(data_rows(d / "sine.dat") == 101);
  std::ifstream script(d / "sine.gp");
  std::stringstream ss;
  ss << script.rdbuf();
  BOOST_TEST(ss.str().find("data = 'sine.dat'") != std::string::npos);
  BOOST_TEST(ss.str().find("pngcairo") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(png_decoder_against_a_blank_image) {
  const std::string gp = find_gnuplot();
  BOOST_TEST_REQUIRE(!gp.empty());
  const fs::path d = fresh("blank");
  Figure f{"test", "blank", "nothing drawn", 320, 200, "unset border\nunset tics\nunset key\nplot [0:1][0:1] -1 notitle\n", {}};
  BOOST_TEST(render_figure(f, d, gp).ok);
  int w = 0, h = 0;
  long colours = 0;
  BOOST_TEST_REQUIRE(png_info(d / "blank.png", w, h, colours));
  BOOST_TEST(w == 320);
  BOOST_TEST(h == 200);
  BOOST_TEST(colours <= 2, "a blank plot has the background colour only; got " << colours);
  BOOST_TEST(!png_info(d / "blank.gp", w, h, colours));  // not a PNG
}

BOOST_AUTO_TEST_CASE(missing_gnuplot_keeps_data_and_script_and_says_why) {
  const fs::path d = fresh("missing");
  const FigureResult r = render_figure(sine_figure(), d, "");
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.error.find("gnuplot not found") != std::string::npos);
  BOOST_TEST(fs::exists(d / "sine.dat"));
  BOOST_TEST(fs::exists(d / "sine.gp"));
  BOOST_TEST(!fs::exists(d / "sine.png"));
  setenv("VTOLVERIFY_GNUPLOT", "/nonexistent/gnuplot", 1);
  BOOST_TEST(find_gnuplot().empty());
  unsetenv("VTOLVERIFY_GNUPLOT");
}

BOOST_AUTO_TEST_CASE(a_failing_script_is_reported) {
  const std::string gp = find_gnuplot();
  BOOST_TEST_REQUIRE(!gp.empty());
  const fs::path d = fresh("fail");
  Figure f = sine_figure();
  f.body = "plot data using 1:2 with nonsense_style\n";
  const FigureResult r = render_figure(f, d, gp);
  BOOST_TEST(!r.ok);
  BOOST_TEST(r.error.find("gnuplot") != std::string::npos, r.error);
}

namespace {

using vtol::test::slurp;

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string first_command(const std::string& script) {  // the first line that is no comment
  std::stringstream ss(script);
  std::string line;
  while (std::getline(ss, line)) {
    if (!line.empty() && line[0] != '#') return line;
  }
  return "";
}

// Two figures over one shared file (columns t, sin t, cos t), the second with its own data too.
std::shared_ptr<DataFile> waves() {
  auto d = std::make_shared<DataFile>();
  d->name = "waves.dat";
  d->var = "waves";
  d->comment = "a sine and a cosine";
  DataBlock b{"columns: t, sin t, cos t", {}};
  for (int i = 0; i <= 100; ++i) b.rows.push_back({0.1 * i, std::sin(0.1 * i), i == 50 ? NAN : std::cos(0.1 * i)});
  d->blocks.push_back(b);
  return d;
}

}  // namespace

BOOST_AUTO_TEST_CASE(every_script_loads_the_shared_style) {
  const std::string gp = find_gnuplot();
  BOOST_TEST_REQUIRE(!gp.empty());
  const fs::path d = fresh("style");
  BOOST_TEST(render_figure(sine_figure(), d, gp).ok);
  BOOST_TEST(first_command(slurp(d / "sine.gp")) == "load 'style.gp'");
  BOOST_TEST(slurp(d / "style.gp") == std::string(figure_style()));
  // The style holds the fonts, line styles and palette; the script sets only the terminal.
  for (const char* s : {"style_font", "set linetype 1 ", "set style line 10 ", "set palette", "set key"}) {
    BOOST_TEST(std::string(figure_style()).find(s) != std::string::npos, s);
  }
  const std::string script = slurp(d / "sine.gp");
  BOOST_TEST(script.find("font style_font") != std::string::npos);
  BOOST_TEST(script.find("DejaVu") == std::string::npos);
  // `cd figures && gnuplot NAME.gp` re-renders the same picture, and a restyled style.gp is
  // what it uses.
  const std::string drawn = slurp(d / "sine.png");
  const std::string rerender = "cd '" + d.string() + "' && '" + gp + "' sine.gp 2>/dev/null";
  fs::remove(d / "sine.png");
  BOOST_TEST_REQUIRE(std::system(rerender.c_str()) == 0);
  BOOST_TEST((slurp(d / "sine.png") == drawn));
  write_file(d / "style.gp", std::string(figure_style()) + "set style line 1 lc rgb '#ff00ff' lw 6\n");
  BOOST_TEST_REQUIRE(std::system(rerender.c_str()) == 0);
  int w = 0, h = 0;
  long colours = 0;
  BOOST_TEST_REQUIRE(png_info(d / "sine.png", w, h, colours));
  BOOST_TEST(w == 640);
  BOOST_TEST((slurp(d / "sine.png") != drawn), "the restyled figure looks the same");
}

BOOST_AUTO_TEST_CASE(a_shared_data_file_is_written_once_and_read_by_each_script) {
  const std::string gp = find_gnuplot();
  BOOST_TEST_REQUIRE(!gp.empty());
  const fs::path d = fresh("shared");
  const std::shared_ptr<const DataFile> data = waves();
  Figure a{"test", "wave_a", "the sine", 640, 480, "plot waves using 1:2 with lines ls 1 title 'sin'\n", {}, {data}};
  Figure b{"test", "wave_b", "the cosine and a mark", 640, 480,
           "plot waves using 1:3 with lines ls 2 title 'cos', data using 1:2 with points ls 3 title 'mark'\n",
           {DataBlock{"columns: t, y", {{1.0, 0.5}, {2.0, -0.5}}}}, {data}};
  b.embed = false;
  const FigureResult ra = render_figure(a, d, gp);
  BOOST_TEST(ra.ok, ra.error);
  const std::string text = slurp(d / "waves.dat");
  // A later write would replace the file: mark it to see whether the second figure does.
  write_file(d / "waves.dat", text + "# untouched\n");
  const FigureResult rb = render_figure(b, d, gp);
  BOOST_TEST(rb.ok, rb.error);
  BOOST_TEST(slurp(d / "waves.dat") == text + "# untouched\n", "the second figure wrote the shared file again");
  BOOST_TEST(!fs::exists(d / "wave_a.dat"));  // no blocks of its own: no file of its own
  BOOST_TEST(fs::exists(d / "wave_b.dat"));
  BOOST_TEST((ra.data_files == std::vector<std::string>{"waves.dat"}));
  BOOST_TEST((rb.data_files == std::vector<std::string>{"wave_b.dat", "waves.dat"}));
  BOOST_TEST(ra.embed);
  BOOST_TEST(!rb.embed);
  for (const char* s : {"wave_a.gp", "wave_b.gp"}) BOOST_TEST(slurp(d / s).find("waves = 'waves.dat'") != std::string::npos, s);
  BOOST_TEST(slurp(d / "wave_b.gp").find("data = 'wave_b.dat'") != std::string::npos);
  // The missing value is `undef`, never nan.
  BOOST_TEST(text.find("undef") != std::string::npos);
  BOOST_TEST(text.find("nan") == std::string::npos);
  BOOST_TEST(data_rows(d / "waves.dat") == 101);
  // Another DataFile of the same name (a new report into this directory) is written anew.
  const std::shared_ptr<const DataFile> other = waves();
  Figure c = a;
  c.shared = {other};
  BOOST_TEST(render_figure(c, d, gp).ok);
  BOOST_TEST(slurp(d / "waves.dat") == text);
  // So is a shared file that was deleted.
  fs::remove(d / "waves.dat");
  BOOST_TEST(render_figure(c, d, gp).ok);
  BOOST_TEST(fs::exists(d / "waves.dat"));
}
