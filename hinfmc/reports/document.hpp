#pragma once
// The document model of the reports: a page is built once as a list of blocks and rendered
// twice, as CommonMark and as one HTML5 page (inline style, no remote resource; its figures
// are files beside it, so copy fig/ with the page), so report.md and report.html
// (and reproduction.md and reproduction.html) always carry the same content in the same
// order. Every piece of text handed in is plain text; the renderers escape it, so input
// such as a solver's reason or a configuration value can never turn into markup.
//
// Thread safety: a Document is a plain value; distinct Documents may be used from
// distinct threads, one Document from one thread at a time. The free functions are pure.
#include <string>
#include <vector>

namespace hinfmc::reports {

/// HTML-escapes text (&, <, >, ", '), for element content and quoted attribute values.
std::string html_escape(const std::string& text);

/// Backslash-escapes the characters CommonMark could read as inline markup (\ ` * _ [ ] < >
/// | & #; all ASCII punctuation, which CommonMark allows to be escaped anywhere) and turns
/// newlines into spaces, so the text stays on one line (a table cell, a heading).
std::string md_escape(const std::string& text);

/// A table: a header row and body rows of cells (plain text). An empty caption is omitted.
struct Table {
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

/// A figure drawn as fig/<stem>.svg with a fig/<stem>.png beside it, relative to the page.
struct Figure {
  std::string stem;           ///< file name without extension, inside fig/
  std::string alt;            ///< short description for alt text
  std::string caption;        ///< what the figure shows; the Document numbers it
  int width = 0, height = 0;  ///< pixels, written to <img> only when both are positive
};

class Document {
 public:
  /// A heading of `level` 1..6; a non-empty `id` becomes the HTML anchor.
  void heading(int level, std::string text, std::string id = "");
  void paragraph(std::string text);
  /// An unordered list, one item a line (Markdown "- ", HTML <ul><li>).
  void bullets(std::vector<std::string> items);
  void table(Table table);
  /// Text shown verbatim in a fixed-width font, line breaks kept (a fenced code block,
  /// HTML <pre>), e.g. a matrix.
  void preformatted(std::string text);
  /// Figures are numbered 1, 2, ... in the order they are added.
  void figure(Figure figure);

  std::string markdown() const;
  /// The whole page, titled `title`, its stylesheet inline; it references no remote
  /// resource, only the figures' files.
  std::string html(const std::string& title) const;

 private:
  enum class Kind { Heading, Paragraph, Bullets, Table, Preformatted, Figure };
  struct Block {
    explicit Block(Kind k) : kind(k) {}
    Kind kind;
    int level = 0;
    std::string text, id;
    std::vector<std::string> items;
    Table table;
    Figure figure;
    int figure_number = 0;
  };
  std::vector<Block> blocks_;
  int figures_ = 0;
  bool has_preformatted_ = false;
};

}  // namespace hinfmc::reports
