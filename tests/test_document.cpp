// The document model and its renderings: Markdown through md4c, anchors and the table of
// contents, collapsible blocks, tables with Markdown cells, embedded and linked figures.
// Expected HTML is written out by hand from the GitHub dialect's rules.
#define BOOST_TEST_MODULE document
#include <boost/test/unit_test.hpp>

#include <regex>
#include <set>
#include <string>

#include "vtolverify/output/document.hpp"

using namespace vtol;

namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

// Every href="#x" of a page names an id="x" of the same page.
std::set<std::string> dangling_links(const std::string& html) {
  std::set<std::string> ids, out;
  const std::regex id_re("id=\"([^\"]+)\""), href_re("href=\"#([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), id_re); it != std::sregex_iterator(); ++it) ids.insert((*it)[1]);
  for (auto it = std::sregex_iterator(html.begin(), html.end(), href_re); it != std::sregex_iterator(); ++it) {
    if (!ids.count((*it)[1])) out.insert((*it)[1]);
  }
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(markdown_is_rendered_by_md4c_in_the_github_dialect) {
  const std::string h = markdown_to_html("Some **bold**, `code` and a [link](#x).\n\n| a | b |\n|---|---|\n| 1 | 2 |\n");
  BOOST_TEST(h.find("<strong>bold</strong>") != std::string::npos);
  BOOST_TEST(h.find("<code>code</code>") != std::string::npos);
  BOOST_TEST(h.find("<a href=\"#x\">link</a>") != std::string::npos);
  BOOST_TEST(h.find("<table>") != std::string::npos);  // GitHub tables (CommonMark alone has none)
  BOOST_TEST(h.find("<td>2</td>") != std::string::npos);
  // Intraword underscores stay literal: k_z1 is not emphasis.
  BOOST_TEST(markdown_to_html("k_z1 and t_s").find("<em>") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(headings_anchor_the_table_of_contents) {
  Document d;
  d.h(1, "Title");
  d.toc();
  d.h(2, "First", "first");
  d.p("text");
  d.h(3, "Deeper", "deeper");  // anchored, but below the contents' level
  d.h(2, "Second <b>", "second");
  d.h(2, "Unanchored");  // not in the contents: there is nothing to link to
  const std::string html = render_html(d, "t");
  BOOST_TEST(html.find("<h2 id=\"first\">First</h2>") != std::string::npos);
  BOOST_TEST(html.find("<h2 id=\"second\">Second &lt;b&gt;</h2>") != std::string::npos);
  BOOST_TEST(html.find("<li><a href=\"#first\">First</a></li>") != std::string::npos);
  BOOST_TEST(html.find("<li><a href=\"#second\">Second &lt;b&gt;</a></li>") != std::string::npos);
  BOOST_TEST(html.find("href=\"#deeper\"") == std::string::npos);
  BOOST_TEST(html.find("Unanchored</a>") == std::string::npos);
  BOOST_TEST(html.find("href=\"#\"") == std::string::npos);
  BOOST_TEST(dangling_links(html).empty());
  const std::string md = render_md(d);
  BOOST_TEST(md.find("- [First](#first)\n- [Second <b>](#second)\n") != std::string::npos);
  BOOST_TEST(md.find("<a id=\"first\"></a>\n\n## First\n") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(details_are_collapsed_and_balanced) {
  Document d;
  d.details_begin("More & more");
  d.p("hidden");
  d.details_end();
  const std::string html = render_html(d, "t");
  BOOST_TEST(html.find("<details><summary>More &amp; more</summary>\n<p>hidden</p>\n</details>") != std::string::npos);
  BOOST_TEST(html.find("<details open") == std::string::npos);
  BOOST_TEST(count(render_md(d), "<details>") == count(render_md(d), "</details>"));
}

BOOST_AUTO_TEST_CASE(markdown_blocks_shift_headings_outside_code) {
  Document d;
  d.markdown("# Ledger\n\n## E1 entry\n\n```text\n# not a heading\n```\n", 2);
  const std::string html = render_html(d, "t");
  BOOST_TEST(html.find("<h3>Ledger</h3>") != std::string::npos);
  BOOST_TEST(html.find("<h4>E1 entry</h4>") != std::string::npos);
  BOOST_TEST(html.find("># not a heading") != std::string::npos);  // the line as written, first in its code block
  BOOST_TEST(html.find("## not a heading") == std::string::npos);
  BOOST_TEST(html.find("<pre><code") != std::string::npos);  // the fence is code, not a heading
}

BOOST_AUTO_TEST_CASE(table_cells_plain_or_markdown) {
  Document d;
  Table plain{"p", "", {"h"}, {{"a <b> & c"}, {"fails"}}};
  Table md{"m", "", {"h"}, {{"[F1](#F1)"}}};
  md.markdown_cells = true;
  d.table(plain);
  d.table(md);
  const std::string html = render_html(d, "t");
  BOOST_TEST(html.find("<td>a &lt;b&gt; &amp; c</td>") != std::string::npos);
  BOOST_TEST(html.find("<td class=\"bad\">fails</td>") != std::string::npos);
  BOOST_TEST(html.find("<td><a href=\"#F1\">F1</a></td>") != std::string::npos);
  BOOST_TEST(render_csv(plain) == "h\na <b> & c\nfails\n");
}

BOOST_AUTO_TEST_CASE(figures_embedded_or_linked) {
  Document d;
  FigureResult in{"s", "inline_fig", "shown", true, "", 10, 10};
  FigureResult out{"s", "linked_fig", "on demand", true, "", 10, 10};
  out.embed = false;
  FigureResult missing{"s", "gone", "never", false, "gnuplot missing", 0, 0};
  d.image(in, "QUJD");
  d.image(out, "");
  d.image(missing, "");
  const std::string html = render_html(d, "t");
  BOOST_TEST(count(html, "data:image/png;base64,") == 1u);
  BOOST_TEST(html.find("src=\"data:image/png;base64,QUJD\"") != std::string::npos);
  BOOST_TEST(html.find("<a href=\"figures/linked_fig.png\">PNG</a>") != std::string::npos);
  BOOST_TEST(html.find("Figure gone is missing: gnuplot missing") != std::string::npos);
  const std::string md = render_md(d);
  BOOST_TEST(md.find("![shown](figures/inline_fig.png)") != std::string::npos);
  BOOST_TEST(md.find("![on demand]") == std::string::npos);
  BOOST_TEST(md.find("[PNG](figures/linked_fig.png)") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(base64_by_rfc4648_vectors) {
  BOOST_TEST(base64("") == "");
  BOOST_TEST(base64("f") == "Zg==");
  BOOST_TEST(base64("fo") == "Zm8=");
  BOOST_TEST(base64("foo") == "Zm9v");
  BOOST_TEST(base64("foobar") == "Zm9vYmFy");
}
