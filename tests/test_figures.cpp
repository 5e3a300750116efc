// Figures: the files beside each figure, valid non-blank PNGs of the stated size, and the
// behaviour when gnuplot is missing or a script fails.
#define BOOST_TEST_MODULE figures
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "vtolverify/output/figures.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "vtolverify_test_figures" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Figure sine_figure() {
  Figure f{"test", "sine", "a sine and a cosine", 640, 480, "set grid\nplot data using 1:2 w l lw 2 title 'sin', data using 1:3 w l lw 2 title 'cos'\n", {}};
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
