// The document model on its own: text that looks like Markdown block markup stays text,
// a preformatted block survives backticks and a leading blank line in both renderings,
// every block kind yields a page check_html.py accepts, and bad input is refused by name.
#include "hinfmc/reports/document.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace {

namespace fs = std::filesystem;
using hinfmc::reports::Document;

TEST(Document, BlockMarkersAtTheStartOfAParagraphOrItemAreEscaped) {
  Document doc;
  doc.paragraph("2024. was the year");
  doc.paragraph("  - not a list");
  doc.bullets({"1) first", "+ plus", "plain *bold* [link]"});
  EXPECT_EQ(doc.markdown(),
            "2024\\. was the year\n\n"
            "\\- not a list\n\n"
            "- 1\\) first\n- \\+ plus\n- plain \\*bold\\* \\[link\\]\n\n");
}

TEST(Document, PreformattedTextIsVerbatimInBothRenderings) {
  Document doc;
  const std::string text = "\nline with ``` inside\n  <indented> & kept";
  doc.preformatted(text);
  // The fence is longer than the longest run of backticks, and the text is not escaped.
  EXPECT_EQ(doc.markdown(), "````\n" + text + "\n````\n\n");
  const std::string html = doc.html("t");
  // One extra newline after <pre>, because the HTML parser drops the first one.
  EXPECT_NE(html.find("<pre>\n\nline with ``` inside\n  &lt;indented&gt; &amp; kept</pre>\n"),
            std::string::npos);
  EXPECT_NE(html.find("pre { "), std::string::npos);
  EXPECT_EQ(Document().html("t").find("pre { "), std::string::npos)
      << "a page without a preformatted block has no rule for it";
}

TEST(Document, EveryKindMakesAWellFormedPage) {
  Document doc;
  doc.heading(1, "Title <&>", "top");
  doc.paragraph("Text & \"quotes\"");
  doc.bullets({"a < b", "c > d"});
  doc.table({"Caption", {"h1", "h2"}, {{"1", "2"}, {"3", "4"}}});
  doc.preformatted("x = 1\ny = 2\n");
  doc.figure({"plot", "alt & text", "first", 640, 480});
  doc.figure({"plot2", "alt", "second", 0, 0});
  const std::string md = doc.markdown();
  EXPECT_NE(md.find("*Figure 1. first*"), std::string::npos);
  EXPECT_NE(md.find("*Figure 2. second*"), std::string::npos);
  EXPECT_NE(md.find("**Caption**\n\n| h1 | h2 |\n| --- | --- |\n| 1 | 2 |\n"), std::string::npos);

  std::string pattern = (fs::temp_directory_path() / "hinfmc-document-XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  std::ofstream(dir / "page.html") << doc.html("A & B");
  FILE* pipe = ::popen(
      (std::string("python3 ") + HINFMC_CHECK_HTML + " '" + (dir / "page.html").string() + "'")
          .c_str(),
      "r");
  ASSERT_NE(pipe, nullptr);
  std::string refs;
  char buffer[256];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) refs.append(buffer, n);
  const int status = ::pclose(pipe);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "check_html.py rejected the page";
  // Each figure references its SVG and links its PNG.
  EXPECT_EQ(refs, "fig/plot.png\nfig/plot.svg\nfig/plot2.png\nfig/plot2.svg\n");
  fs::remove_all(dir);
}

TEST(Document, AHeadingLevelOutsideOneToSixIsRefused) {
  Document doc;
  try {
    doc.heading(7, "Too deep");
    ADD_FAILURE() << "level 7 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("level 7"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Too deep"), std::string::npos) << e.what();
  }
  EXPECT_THROW(doc.heading(0, "x"), std::invalid_argument);
}

}  // namespace
