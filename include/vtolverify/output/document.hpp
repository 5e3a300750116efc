#pragma once
// A document for people and its renderings: headings, paragraphs, preformatted text, tables
// and figures, rendered as Markdown, as one self-contained HTML page (figures embedded as
// base64 PNG) and each table as CSV. The report and the campaign summary are built as one.
#include <string>
#include <vector>

#include "vtolverify/output/figures.hpp"

namespace vtol {

struct Table {
  std::string name;  // CSV file stem
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct Block {
  enum Kind { heading, para, table, pre, image } kind = para;
  int level = 2;
  std::string text;
  Table tab;
  FigureResult fig{};
  std::string png_base64;  // for the self-contained HTML
};

class Document {
 public:
  void h(int level, std::string text) { add(Block::heading, level, std::move(text)); }
  void p(std::string text) { add(Block::para, 0, std::move(text)); }
  void pre(std::string text) { add(Block::pre, 0, std::move(text)); }
  void table(Table t) { add(Block::table, 0, {}).tab = std::move(t); }
  void image(const FigureResult& f, std::string b64) {
    Block& b = add(Block::image, 0, {});
    b.fig = f;
    b.png_base64 = std::move(b64);
  }
  const std::vector<Block>& blocks() const { return blocks_; }

 private:
  Block& add(Block::Kind kind, int level, std::string text) {
    Block& b = blocks_.emplace_back();
    b.kind = kind;
    b.level = level;
    b.text = std::move(text);
    return b;
  }
  std::vector<Block> blocks_;
};

/// The document as Markdown (figures linked from figures/NAME.png).
std::string render_md(const Document& doc);

/// The document as one HTML page with `title`; a table cell that starts with a verdict
/// ("holds", "fails", "not testable", "pass", "FAIL") is coloured by it.
std::string render_html(const Document& doc, const std::string& title);

/// A table as CSV (RFC 4180 quoting: fields with a comma, quote or newline are quoted).
std::string render_csv(const Table& t);

/// `s` with &, <, > and " escaped for HTML text and attribute values.
std::string html_escape(const std::string& s);

/// RFC 4648 base64 of `in` (for data: URIs).
std::string base64(const std::string& in);

}  // namespace vtol
