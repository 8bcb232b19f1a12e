// The one HTML page writer and stylesheet of every report.
#include "auvdx/studies/html.hpp"

namespace auvdx::studies {

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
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
  }
  return out;
}

const std::string& report_stylesheet() {
  static const std::string css =
      "body{font-family:sans-serif;margin:2em auto;max-width:1500px;line-height:1.45;"
      "padding:0 1em}\n"
      "table{border-collapse:collapse;font-size:13px;margin:0.5em 0}\n"
      "td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}\n"
      "th{background:#f0f0f0}\n"
      "table.num td{text-align:right} table.num td:first-child{text-align:left}\n"
      "td.dev{background:#fde2e2;font-weight:bold}\n"
      ".lost{color:#b00000;font-weight:bold} .ok{color:#006000}\n"
      "figure{display:inline-block;margin:6px;max-width:460px;vertical-align:top}\n"
      "figure img{width:100%;border:1px solid #ddd} figcaption{font-size:12px;color:#444}\n"
      ".scroll{overflow-x:auto}\n";
  return css;
}

HtmlPage::HtmlPage(std::string title) : title_(std::move(title)) {}

HtmlPage& HtmlPage::heading(int level, const std::string& text) {
  const std::string l = std::to_string(level < 1 ? 1 : level > 3 ? 3 : level);
  body_ += "<h" + l + ">" + html_escape(text) + "</h" + l + ">\n";
  return *this;
}

HtmlPage& HtmlPage::paragraph(const std::string& text) {
  body_ += "<p>" + html_escape(text) + "</p>\n";
  return *this;
}

HtmlPage& HtmlPage::paragraph_html(const std::string& html) {
  body_ += "<p>" + html + "</p>\n";
  return *this;
}

HtmlPage& HtmlPage::list(const std::vector<std::string>& items) {
  body_ += "<ul>\n";
  for (const std::string& i : items) body_ += "<li>" + html_escape(i) + "</li>\n";
  body_ += "</ul>\n";
  return *this;
}

HtmlPage& HtmlPage::table(const Table& t) {
  body_ += t.numeric ? "<div class=\"scroll\"><table class=\"num\">\n<tr>"
                     : "<div class=\"scroll\"><table>\n<tr>";
  for (const std::string& h : t.header) body_ += "<th>" + html_escape(h) + "</th>";
  body_ += "</tr>\n";
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    body_ += "<tr>";
    for (std::size_t c = 0; c < t.rows[r].size(); ++c) {
      const std::string cls =
          r < t.cell_class.size() && c < t.cell_class[r].size() ? t.cell_class[r][c] : "";
      body_ += cls.empty() ? "<td>" : "<td class=\"" + html_escape(cls) + "\">";
      body_ += html_escape(t.rows[r][c]) + "</td>";
    }
    body_ += "</tr>\n";
  }
  body_ += "</table></div>\n";
  return *this;
}

HtmlPage& HtmlPage::figure(const std::string& src, const std::string& caption) {
  body_ += "<figure><img src=\"" + html_escape(src) + "\" alt=\"" + html_escape(caption) +
           "\"><figcaption>" + html_escape(caption) + "</figcaption></figure>\n";
  return *this;
}

HtmlPage& HtmlPage::raw(const std::string& html) {
  body_ += html;
  return *this;
}

std::string HtmlPage::str() const {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" +
         html_escape(title_) + "</title>\n<style>\n" + report_stylesheet() +
         "</style></head><body>\n" + body_ + "</body></html>\n";
}

}  // namespace auvdx::studies
