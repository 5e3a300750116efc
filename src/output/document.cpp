#include "vtolverify/output/document.hpp"

#include <algorithm>
#include <string>

namespace vtol {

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

}  // namespace

std::string render_md(const Document& doc) {
  std::string out;
  for (const Block& b : doc.blocks()) {
    switch (b.kind) {
      case Block::heading: out += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text + "\n\n"; break;
      case Block::para: out += b.text + "\n\n"; break;
      case Block::pre: out += "```text\n" + b.text + (b.text.ends_with("\n") ? "" : "\n") + "```\n\n"; break;
      case Block::image:
        if (b.fig.ok) {
          out += "![" + b.fig.caption + "](figures/" + b.fig.name + ".png)\n\n*Figure " + b.fig.name + ":* " + b.fig.caption +
                 " ([SVG](figures/" + b.fig.name + ".svg), [script](figures/" + b.fig.name + ".gp), [data](figures/" +
                 b.fig.name + ".dat))\n\n";
        } else {
          out += "*Figure " + b.fig.name + " is missing:* " + b.fig.error + "\n\n";
        }
        break;
      case Block::table: {
        if (!b.tab.caption.empty()) out += "*" + b.tab.caption + "* (data: `" + b.tab.name + ".csv`)\n\n";
        out += "|";
        for (const auto& hd : b.tab.header) out.append(" ").append(md_cell(hd)).append(" |");
        out += "\n|";
        for (std::size_t i = 0; i < b.tab.header.size(); ++i) out += "---|";
        out += "\n";
        for (const auto& row : b.tab.rows) {
          out += "|";
          for (const auto& c : row) out.append(" ").append(md_cell(c)).append(" |");
          out += "\n";
        }
        out += "\n";
        break;
      }
    }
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

std::string render_html(const Document& doc, const std::string& title) {
  std::string out =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" + html_escape(title) +
      "</title>\n<style>\n"
      "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;"
      "line-height:1.45;color:#222}\n"
      "table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.85em}\n"
      "th,td{border:1px solid #bbb;padding:3px 7px;text-align:left;vertical-align:top}\n"
      "th{background:#eef}\ntd.ok{background:#e3f6e3}\ntd.bad{background:#fbe3e3}\ntd.na{background:#f3f3f3}\n"
      "pre{background:#f6f6f6;padding:1em;overflow-x:auto;font-size:0.85em;white-space:pre-wrap}\n"
      "caption{caption-side:top;text-align:left;font-style:italic;padding:4px 0}\n"
      "figure{margin:1em 0 2em}\nfigcaption{font-style:italic;font-size:0.9em}\np.missing{color:#a00}\n"
      "</style></head><body>\n";
  for (const Block& b : doc.blocks()) {
    switch (b.kind) {
      case Block::heading: {
        const std::string tag = "h" + std::to_string(std::clamp(b.level, 1, 6));
        out += "<" + tag + ">" + html_escape(b.text) + "</" + tag + ">\n";
        break;
      }
      case Block::para: out += "<p>" + html_escape(b.text) + "</p>\n"; break;
      case Block::pre: out += "<pre>" + html_escape(b.text) + "</pre>\n"; break;
      case Block::image:
        if (b.fig.ok) {
          out += "<figure><img alt=\"" + html_escape(b.fig.caption) + "\" style=\"max-width:100%\" src=\"data:image/png;base64," +
                 b.png_base64 + "\"><figcaption>Figure " + html_escape(b.fig.name) + ": " + html_escape(b.fig.caption) +
                 " (<a href=\"figures/" + html_escape(b.fig.name) + ".svg\">SVG</a>, <a href=\"figures/" + html_escape(b.fig.name) +
                 ".gp\">script</a>, <a href=\"figures/" + html_escape(b.fig.name) + ".dat\">data</a>)</figcaption></figure>\n";
        } else {
          out += "<p class=\"missing\">Figure " + html_escape(b.fig.name) + " is missing: " + html_escape(b.fig.error) + "</p>\n";
        }
        break;
      case Block::table: {
        out += "<table>";
        if (!b.tab.caption.empty()) {
          out += "<caption>" + html_escape(b.tab.caption) + " (data: " + html_escape(b.tab.name) + ".csv)</caption>";
        }
        out += "\n<tr>";
        for (const auto& hd : b.tab.header) out += "<th>" + html_escape(hd) + "</th>";
        out += "</tr>\n";
        for (const auto& row : b.tab.rows) {
          out += "<tr>";
          for (const auto& c : row) out += "<td" + verdict_class(c) + ">" + html_escape(c) + "</td>";
          out += "</tr>\n";
        }
        out += "</table>\n";
        break;
      }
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
