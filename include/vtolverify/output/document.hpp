#pragma once
// A document for people and its renderings: headings with anchors, Markdown paragraphs,
// tables, figures, collapsible blocks and a table of contents, rendered
//   - as Markdown (report.md: figures linked from figures/NAME.png, anchors as <a id>),
//   - as one HTML page (report.html: Markdown text rendered by md4c, the GitHub dialect;
//     figures embedded as base64 PNG unless marked not to be, then linked), and
//   - each table as CSV.
// Text in paragraphs, list items and Markdown blocks is Markdown written by the suite (or
// verification/errata.md); table cells and headings are plain text and are escaped.
#include <string>
#include <vector>

#include "vtolverify/output/figures.hpp"

namespace vtol {

struct Table {
  std::string name;  // CSV file stem
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // Cells rendered as inline Markdown (links, emphasis) instead of escaped text.
  bool markdown_cells = false;
};

struct Block {
  enum Kind { heading, para, markdown, table, pre, image, details_begin, details_end, toc } kind = para;
  int level = 2;         // heading level; for `markdown`, how many levels its headings move down
  std::string text;      // heading text, Markdown, preformatted text, or a details summary
  std::string id;        // heading anchor ("" none)
  Table tab;
  FigureResult fig{};
  std::string png_base64;  // embedded figures, for the self-contained HTML
};

class Document {
 public:
  /// A heading; with `id` it gets that anchor and appears in the table of contents (level <= 2).
  void h(int level, std::string text, std::string id = {});
  /// A paragraph of Markdown.
  void p(std::string markdown);
  /// A whole Markdown document (e.g. the errata ledger), its headings moved down `shift` levels.
  void markdown(std::string text, int shift);
  void pre(std::string text);
  void table(Table t);
  void image(const FigureResult& f, std::string png_base64);
  /// A collapsible block, closed by default, with a one-line plain-text `summary`.
  void details_begin(std::string summary);
  void details_end();
  /// Where the table of contents goes: every heading of level <= 2 that has an id.
  void toc();
  const std::vector<Block>& blocks() const { return blocks_; }

 private:
  Block& add(Block::Kind kind);
  std::vector<Block> blocks_;
};

/// The document as Markdown (GitHub dialect).
std::string render_md(const Document& doc);

/// The document as one HTML page with `title`; a table cell that starts with a verdict
/// ("holds", "fails", "not testable", "pass", "FAIL") is coloured by it.
/// Throws std::runtime_error if md4c cannot render a Markdown text.
std::string render_html(const Document& doc, const std::string& title);

/// A table as CSV (RFC 4180 quoting: fields with a comma, quote or newline are quoted).
std::string render_csv(const Table& t);

/// Markdown (GitHub dialect: tables, autolinks, strikethrough) as HTML, by md4c.
std::string markdown_to_html(const std::string& markdown);

/// `s` with &, <, > and " escaped for HTML text and attribute values.
std::string html_escape(const std::string& s);

/// RFC 4648 base64 of `in` (for data: URIs).
std::string base64(const std::string& in);

}  // namespace vtol
