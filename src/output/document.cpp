#include "vtolverify/output/document.hpp"

#include <md4c-html.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vtol {

Block& Document::add(Block::Kind kind) {
  Block& b = blocks_.emplace_back();
  b.kind = kind;
  return b;
}

void Document::h(int level, std::string text, std::string id) {
  Block& b = add(Block::heading);
  b.level = level;
  b.text = std::move(text);
  b.id = std::move(id);
}
void Document::p(std::string markdown) { add(Block::para).text = std::move(markdown); }
void Document::markdown(std::string text, int shift) {
  Block& b = add(Block::markdown);
  b.text = std::move(text);
  b.level = shift;
}
void Document::pre(std::string text) { add(Block::pre).text = std::move(text); }
void Document::table(Table t) { add(Block::table).tab = std::move(t); }
void Document::image(const FigureResult& f, std::string png_base64) {
  Block& b = add(Block::image);
  b.fig = f;
  b.png_base64 = std::move(png_base64);
}
void Document::details_begin(std::string summary) { add(Block::details_begin).text = std::move(summary); }
void Document::details_end() { add(Block::details_end); }
void Document::toc() { add(Block::toc); }

namespace {

std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string verdict_class(const std::string& cell) {
  if (cell.rfind("holds", 0) == 0 || cell == "pass") return " class=\"ok\"";
  if (cell.rfind("fails", 0) == 0 || cell == "FAIL") return " class=\"bad\"";
  if (cell.rfind("not testable", 0) == 0) return " class=\"na\"";
  return "";
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// Headings of a Markdown text moved down `shift` levels (ATX headings outside code fences).
std::string shift_headings(const std::string& md, int shift) {
  std::istringstream in(md);
  std::string line, out;
  bool fenced = false;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0 || line.rfind("~~~", 0) == 0) fenced = !fenced;
    if (!fenced && !line.empty() && line[0] == '#') line = std::string(static_cast<std::size_t>(shift), '#') + line;
    out += line + "\n";
  }
  return out;
}

// The headings the table of contents lists.
std::vector<const Block*> toc_entries(const Document& doc) {
  std::vector<const Block*> out;
  for (const Block& b : doc.blocks()) {
    if (b.kind == Block::heading && !b.id.empty() && b.level <= 2) out.push_back(&b);
  }
  return out;
}

// The data files a figure's script reads (NAME.dat first, then files shared with others).
std::string figure_links_md(const FigureResult& f) {
  const std::string n = "figures/" + f.name;
  std::string out = "([PNG](" + n + ".png), [SVG](" + n + ".svg), [script](" + n + ".gp)";
  for (const std::string& dat : f.data_files) out += ", [data](figures/" + dat + ")";
  return out + ")";
}

std::string figure_links_html(const FigureResult& f) {
  const std::string n = "figures/" + html_escape(f.name);
  std::string out = "(<a href=\"" + n + ".png\">PNG</a>, <a href=\"" + n + ".svg\">SVG</a>, <a href=\"" + n + ".gp\">script</a>";
  for (const std::string& dat : f.data_files) out += ", <a href=\"figures/" + html_escape(dat) + "\">data</a>";
  return out + ")";
}

void table_md(const Table& t, std::string& out) {
  if (!t.caption.empty()) out += "*" + t.caption + "* (data: `" + t.name + ".csv`)\n\n";
  out += "|";
  for (const auto& hd : t.header) out.append(" ").append(md_cell(hd)).append(" |");
  out += "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& row : t.rows) {
    out += "|";
    for (const auto& c : row) out.append(" ").append(md_cell(c)).append(" |");
    out += "\n";
  }
  out += "\n";
}

// One cell's Markdown as inline HTML (md4c wraps a paragraph in <p>: removed).
std::string inline_html(const std::string& md) {
  std::string h = markdown_to_html(md);
  if (h.rfind("<p>", 0) == 0) h.erase(0, 3);
  while (!h.empty() && (h.back() == '\n')) h.pop_back();
  if (h.size() >= 4 && h.compare(h.size() - 4, 4, "</p>") == 0) h.erase(h.size() - 4);
  return h;
}

void table_html(const Table& t, std::string& out) {
  out += "<table>";
  if (!t.caption.empty()) out += "<caption>" + html_escape(t.caption) + " (data: " + html_escape(t.name) + ".csv)</caption>";
  out += "\n<tr>";
  for (const auto& hd : t.header) out += "<th>" + html_escape(hd) + "</th>";
  out += "</tr>\n";
  for (const auto& row : t.rows) {
    out += "<tr>";
    for (const auto& c : row) out += "<td" + verdict_class(c) + ">" + (t.markdown_cells ? inline_html(c) : html_escape(c)) + "</td>";
    out += "</tr>\n";
  }
  out += "</table>\n";
}

constexpr const char* kStyle =
    "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;"
    "line-height:1.45;color:#222}\n"
    "table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.85em}\n"
    "th,td{border:1px solid #bbb;padding:3px 7px;text-align:left;vertical-align:top}\n"
    "th{background:#eef}\ntd.ok{background:#e3f6e3}\ntd.bad{background:#fbe3e3}\ntd.na{background:#f3f3f3}\n"
    "pre{background:#f6f6f6;padding:1em;overflow-x:auto;font-size:0.85em;white-space:pre-wrap}\n"
    "caption{caption-side:top;text-align:left;font-style:italic;padding:4px 0}\n"
    "figure{margin:1em 0 2em}\nfigcaption{font-style:italic;font-size:0.9em}\np.missing{color:#a00}\n"
    "details{margin:0.3em 0 1em}\nsummary{cursor:pointer;color:#245}\n"
    "nav.toc ul{columns:2;margin:0.3em 0 1em}\nh3{margin-bottom:0.2em}\n"
    "@media print{details{display:block}details>summary{display:none}}\n";

}  // namespace

std::string markdown_to_html(const std::string& markdown) {
  std::string out;
  auto append = [](const MD_CHAR* text, MD_SIZE size, void* user) { static_cast<std::string*>(user)->append(text, size); };
  if (md_html(markdown.data(), static_cast<MD_SIZE>(markdown.size()), append, &out, MD_DIALECT_GITHUB, 0) != 0) {
    throw std::runtime_error("md4c could not render a Markdown text (" + std::to_string(markdown.size()) + " bytes)");
  }
  return out;
}

std::string render_md(const Document& doc) {
  std::string out;
  for (const Block& b : doc.blocks()) {
    switch (b.kind) {
      case Block::heading:
        if (!b.id.empty()) out += "<a id=\"" + b.id + "\"></a>\n\n";
        out += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text + "\n\n";
        break;
      case Block::para: out += b.text + "\n\n"; break;
      case Block::markdown: out += shift_headings(b.text, b.level) + "\n"; break;
      case Block::pre: out += "```text\n" + b.text + (b.text.ends_with("\n") ? "" : "\n") + "```\n\n"; break;
      case Block::details_begin: out += "<details><summary>" + html_escape(b.text) + "</summary>\n\n"; break;
      case Block::details_end: out += "</details>\n\n"; break;
      case Block::toc:
        for (const Block* e : toc_entries(doc)) out += "- [" + e->text + "](#" + e->id + ")\n";
        out += "\n";
        break;
      case Block::image:
        if (!b.fig.ok) {
          out += "*Figure " + b.fig.name + " is missing:* " + b.fig.error + "\n\n";
        } else if (b.fig.embed) {
          out += "![" + b.fig.caption + "](figures/" + b.fig.name + ".png)\n\n*Figure " + b.fig.name + ":* " +
                 b.fig.caption + " " + figure_links_md(b.fig) + "\n\n";
        } else {
          out += "- *Figure " + b.fig.name + ":* " + b.fig.caption + " " + figure_links_md(b.fig) + "\n\n";
        }
        break;
      case Block::table: table_md(b.tab, out); break;
    }
  }
  return out;
}

std::string render_html(const Document& doc, const std::string& title) {
  std::string out = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" + html_escape(title) +
                    "</title>\n<style>\n" + kStyle + "</style></head><body>\n";
  for (const Block& b : doc.blocks()) {
    switch (b.kind) {
      case Block::heading: {
        const std::string tag = "h" + std::to_string(std::clamp(b.level, 1, 6));
        const std::string id = b.id.empty() ? "" : " id=\"" + html_escape(b.id) + "\"";
        out += "<" + tag + id + ">" + html_escape(b.text) + "</" + tag + ">\n";
        break;
      }
      case Block::para: out += markdown_to_html(b.text); break;
      case Block::markdown: out += markdown_to_html(shift_headings(b.text, b.level)); break;
      case Block::pre: out += "<pre>" + html_escape(b.text) + "</pre>\n"; break;
      case Block::details_begin: out += "<details><summary>" + html_escape(b.text) + "</summary>\n"; break;
      case Block::details_end: out += "</details>\n"; break;
      case Block::toc:
        out += "<nav class=\"toc\"><ul>\n";
        for (const Block* e : toc_entries(doc)) {
          out += "<li><a href=\"#" + html_escape(e->id) + "\">" + html_escape(e->text) + "</a></li>\n";
        }
        out += "</ul></nav>\n";
        break;
      case Block::image:
        if (!b.fig.ok) {
          out += "<p class=\"missing\">Figure " + html_escape(b.fig.name) + " is missing: " + html_escape(b.fig.error) + "</p>\n";
        } else if (b.fig.embed) {
          out += "<figure><img alt=\"" + html_escape(b.fig.caption) + "\" style=\"max-width:100%\" src=\"data:image/png;base64," +
                 b.png_base64 + "\"><figcaption>Figure " + html_escape(b.fig.name) + ": " + html_escape(b.fig.caption) + " " +
                 figure_links_html(b.fig) + "</figcaption></figure>\n";
        } else {
          out += "<p class=\"figlink\">Figure " + html_escape(b.fig.name) + ": " + html_escape(b.fig.caption) + " " +
                 figure_links_html(b.fig) + "</p>\n";
        }
        break;
      case Block::table: table_html(b.tab, out); break;
    }
  }
  out += "</body></html>\n";
  return out;
}

std::string render_csv(const Table& t) {
  std::string out;
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict, PR 105329) on "," + string.
  for (std::size_t i = 0; i < t.header.size(); ++i) out.append(i ? "," : "").append(csv_field(t.header[i]));
  out += "\n";
  for (const auto& row : t.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) out.append(i ? "," : "").append(csv_field(row[i]));
    out += "\n";
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += t[v >> 18];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += t[v >> 18];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace vtol
