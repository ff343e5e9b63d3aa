#include "hinfmc/reports/document.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace hinfmc::reports {

namespace {

/// md_escape() for text that starts a block (a paragraph, a list item). Inline escaping is
/// not enough there: at the start of a line CommonMark also reads "- ", "+ ", "~~~" and
/// "12." or "12)" as block markers, and leading indentation as a code block. Leading blanks
/// carry no content in either rendering, so they are dropped; the markers are escaped.
std::string md_block_text(const std::string& text) {
  std::string out = md_escape(text.substr(std::min(text.find_first_not_of(" \t"), text.size())));
  if (!out.empty() && (out[0] == '-' || out[0] == '+' || out[0] == '~')) return '\\' + out;
  std::size_t digits = 0;
  while (digits < out.size() && std::isdigit(static_cast<unsigned char>(out[digits]))) ++digits;
  // An ordered-list marker has 1 to 9 digits.
  if (digits >= 1 && digits <= 9 && digits < out.size() &&
      (out[digits] == '.' || out[digits] == ')'))
    out.insert(digits, 1, '\\');
  return out;
}

/// A backtick fence longer than any run of backticks in `text`, so no line of the text can
/// close the code block early.
std::string code_fence(const std::string& text) {
  std::size_t longest = 0, run = 0;
  for (char c : text) {
    run = c == '`' ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  return std::string(std::max<std::size_t>(3, longest + 1), '`');
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  return out;
}

std::string md_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\\' || c == '`' || c == '*' || c == '_' || c == '[' || c == ']' || c == '<' ||
        c == '>' || c == '|' || c == '&' || c == '#')
      out += '\\';
    out += c == '\n' ? ' ' : c;
  }
  return out;
}

void Document::heading(int level, std::string text, std::string id) {
  if (level < 1 || level > 6)
    throw std::invalid_argument("Document::heading: level " + std::to_string(level) + " for \"" +
                                text + "\": must be 1..6");
  Block b{Kind::Heading};
  b.level = level;
  b.text = std::move(text);
  b.id = std::move(id);
  blocks_.push_back(std::move(b));
}

void Document::paragraph(std::string text) {
  Block b{Kind::Paragraph};
  b.text = std::move(text);
  blocks_.push_back(std::move(b));
}

void Document::bullets(std::vector<std::string> items) {
  Block b{Kind::Bullets};
  b.items = std::move(items);
  blocks_.push_back(std::move(b));
}

void Document::table(Table table) {
  Block b{Kind::Table};
  b.table = std::move(table);
  blocks_.push_back(std::move(b));
}

void Document::preformatted(std::string text) {
  Block b{Kind::Preformatted};
  b.text = std::move(text);
  blocks_.push_back(std::move(b));
  has_preformatted_ = true;
}

void Document::figure(Figure figure) {
  Block b{Kind::Figure};
  b.figure = std::move(figure);
  b.figure_number = ++figures_;
  blocks_.push_back(std::move(b));
}

std::string Document::markdown() const {
  std::ostringstream md;
  for (const Block& b : blocks_) {
    switch (b.kind) {
      case Kind::Heading:
        md << std::string(static_cast<std::size_t>(b.level), '#') << ' ' << md_escape(b.text)
           << "\n\n";
        break;
      case Kind::Paragraph:
        md << md_block_text(b.text) << "\n\n";
        break;
      case Kind::Bullets:
        for (const auto& item : b.items) md << "- " << md_block_text(item) << '\n';
        md << '\n';
        break;
      case Kind::Table: {
        const Table& t = b.table;
        if (!t.caption.empty()) md << "**" << md_escape(t.caption) << "**\n\n";
        md << '|';
        for (const auto& h : t.header) md << ' ' << md_escape(h) << " |";
        md << "\n|";
        for (std::size_t i = 0; i < t.header.size(); ++i) md << " --- |";
        md << '\n';
        for (const auto& row : t.rows) {
          md << '|';
          for (const auto& cell : row) md << ' ' << md_escape(cell) << " |";
          md << '\n';
        }
        md << '\n';
        break;
      }
      case Kind::Preformatted: {
        // The content of a fenced block is literal in CommonMark: nothing to escape.
        const std::string fence = code_fence(b.text);
        md << fence << '\n' << b.text;
        if (!b.text.empty() && b.text.back() != '\n') md << '\n';
        md << fence << "\n\n";
        break;
      }
      case Kind::Figure:
        md << "![" << md_escape(b.figure.alt) << "](fig/" << b.figure.stem << ".svg)\n\n"
           << "*Figure " << b.figure_number << ". " << md_escape(b.figure.caption)
           << "* (PNG: [fig/" << b.figure.stem << ".png](fig/" << b.figure.stem << ".png))\n\n";
        break;
    }
  }
  return md.str();
}

std::string Document::html(const std::string& title) const {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>" << html_escape(title) << "</title>\n<style>\n"
    << "body { font-family: system-ui, sans-serif; margin: 0 auto; max-width: 72rem; "
       "padding: 1rem 2rem; line-height: 1.45; color: #222; }\n"
    << "h1, h2, h3 { line-height: 1.2; }\nh2 { border-bottom: 1px solid #ccc; margin-top: "
       "2.5rem; }\n"
    << ".scroll { overflow-x: auto; margin: 0.8rem 0 1.4rem; }\n"
    << "table { border-collapse: collapse; font-variant-numeric: tabular-nums; font-size: "
       "0.9rem; }\n"
    << "caption { text-align: left; font-weight: 600; padding-bottom: 0.3rem; }\n"
    << "th, td { border: 1px solid #ccc; padding: 0.2rem 0.55rem; text-align: left; "
       "vertical-align: top; }\n"
    << "thead th { background: #f0f2f5; }\ntbody tr:nth-child(even) { background: #fafafa; "
       "}\n"
    << "figure { margin: 1.2rem 0 2rem; }\nfigure img { max-width: 100%; height: auto; "
       "border: 1px solid #ddd; }\n"
    << "figcaption { font-size: 0.9rem; color: #444; max-width: 60rem; }\n";
  // Only pages with a preformatted block carry its rule, so a page without one (the
  // campaign report) is the same byte for byte as before the block kind existed.
  if (has_preformatted_)
    h << "pre { background: #f6f8fa; padding: 0.5rem 0.8rem; overflow-x: auto; font-size: "
         "0.9rem; }\n";
  h << "</style>\n</head>\n<body>\n<main>\n";
  for (const Block& b : blocks_) {
    switch (b.kind) {
      case Kind::Heading:
        h << "<h" << b.level;
        if (!b.id.empty()) h << " id=\"" << html_escape(b.id) << '"';
        h << '>' << html_escape(b.text) << "</h" << b.level << ">\n";
        break;
      case Kind::Paragraph:
        h << "<p>" << html_escape(b.text) << "</p>\n";
        break;
      case Kind::Bullets:
        h << "<ul>\n";
        for (const auto& item : b.items) h << "<li>" << html_escape(item) << "</li>\n";
        h << "</ul>\n";
        break;
      case Kind::Table: {
        const Table& t = b.table;
        h << "<div class=\"scroll\">\n<table>\n";
        if (!t.caption.empty()) h << "<caption>" << html_escape(t.caption) << "</caption>\n";
        h << "<thead>\n<tr>";
        for (const auto& header : t.header) h << "<th>" << html_escape(header) << "</th>";
        h << "</tr>\n</thead>\n<tbody>\n";
        for (const auto& row : t.rows) {
          h << "<tr>";
          for (const auto& cell : row) h << "<td>" << html_escape(cell) << "</td>";
          h << "</tr>\n";
        }
        h << "</tbody>\n</table>\n</div>\n";
        break;
      }
      case Kind::Preformatted:
        // An HTML parser drops one newline right after <pre>; a second one keeps a leading
        // blank line of the text.
        h << "<pre>" << (!b.text.empty() && b.text[0] == '\n' ? "\n" : "") << html_escape(b.text)
          << "</pre>\n";
        break;
      case Kind::Figure: {
        const std::string stem = html_escape(b.figure.stem);
        h << "<figure id=\"fig-" << stem << "\">\n<a href=\"fig/" << stem
          << ".png\"><img src=\"fig/" << stem << ".svg\" alt=\"" << html_escape(b.figure.alt)
          << '"';
        if (b.figure.width > 0 && b.figure.height > 0)
          h << " width=\"" << b.figure.width << "\" height=\"" << b.figure.height << '"';
        h << "></a>\n<figcaption>Figure " << b.figure_number << ". "
          << html_escape(b.figure.caption) << "</figcaption>\n</figure>\n";
        break;
      }
    }
  }
  h << "</main>\n</body>\n</html>\n";
  return h.str();
}

}  // namespace hinfmc::reports
