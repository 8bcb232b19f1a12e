#pragma once
/// \file html.hpp
/// The one HTML page writer and the one stylesheet of every report auvdx writes (reproduce,
/// tune, sweep report). A page is built from sections; text is escaped unless a method says
/// it takes markup.
#include <string>
#include <vector>

namespace auvdx::studies {

/// Escapes &, <, >, " and ' for HTML text and attribute values.
std::string html_escape(const std::string& s);

/// The stylesheet shared by every report.
const std::string& report_stylesheet();

class HtmlPage {
 public:
  explicit HtmlPage(std::string title);

  /// <h1>…<h3> (escaped text).
  HtmlPage& heading(int level, const std::string& text);
  /// A paragraph of escaped text.
  HtmlPage& paragraph(const std::string& text);
  /// A paragraph of trusted markup (the caller escapes what it inserts).
  HtmlPage& paragraph_html(const std::string& html);
  /// A bullet list of escaped items.
  HtmlPage& list(const std::vector<std::string>& items);
  /// A table: header cells and rows of cells, all escaped. `numeric` right-aligns the cells
  /// after the first column; `cell_class(row, col)` may name a class per cell ("" = none).
  struct Table {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    bool numeric = false;
    std::vector<std::vector<std::string>> cell_class;  ///< empty, or one class per cell
  };
  HtmlPage& table(const Table& t);
  /// A figure: image `src` (relative link), caption and alternative text, escaped.
  HtmlPage& figure(const std::string& src, const std::string& caption);
  /// Trusted markup appended as is.
  HtmlPage& raw(const std::string& html);

  /// The whole document: doctype, head with the stylesheet, body.
  std::string str() const;

 private:
  std::string title_;
  std::string body_;
};

}  // namespace auvdx::studies
