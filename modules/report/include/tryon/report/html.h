#pragma once
// Building blocks of self-contained HTML pages: escaping, base64 data URIs
// for embedded PNG pictures, tables and inline SVG line plots. Output is
// deterministic (numbers are printed with a fixed format).
#include <string>
#include <utility>
#include <vector>

namespace tryon::report {

/// Text with & < > " ' replaced by their entities (safe in element content
/// and in quoted attribute values).
std::string html_escape(const std::string& text);

/// RFC 4648 base64 (with padding) of arbitrary bytes.
std::string base64_encode(const std::string& bytes);

/// "data:image/png;base64,..." for PNG file content. Throws InvalidInput if
/// the bytes do not start with the PNG signature.
std::string png_data_uri(const std::string& png_bytes);

/// A number as the page shows it: integers without a decimal point, others
/// with 6 significant digits ("0.00123", "1.5e-07"); non-finite as "n/a".
std::string format_number(double value);

/// One table cell: its HTML content (already escaped) and, when the value
/// comes from a report field, that field's JSON pointer (written as the
/// cell's data-field attribute, so a page can be checked against its data).
struct TableCell {
  TableCell(std::string html_ = "", std::string field_ = "", bool numeric_ = false, std::string value_ = "")
      : html(std::move(html_)), field(std::move(field_)), numeric(numeric_), value(std::move(value_)) {}
  std::string html;
  std::string field;
  bool numeric = false;  ///< right-aligned, tabular digits
  /// When `html` shows the field's value formatted ("1,128", "4.2 mm"), the
  /// value as report_value_text writes it, kept in a data-value attribute.
  std::string value;
};

/// <table> with a header row (escaped here) and body rows, in a box that
/// scrolls sideways when the table is wider than the page. Each row's
/// entry of `row_attributes`, when given, is written into its <tr> as is
/// (e.g. data-frame="12"; the caller escapes it).
std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<TableCell>>& rows,
                       const std::vector<std::string>& row_attributes = {});

struct PlotSeries {
  std::string name;        ///< legend text
  std::vector<double> y;   ///< one value per x; non-finite values leave a gap
  std::string colour = "#1f77b4";  ///< any SVG colour
};

struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<double> x;  ///< increasing
  std::vector<PlotSeries> series;
  int width = 640;   ///< pixels
  int height = 220;  ///< pixels
  std::string field;  ///< data-field attribute of the <svg> (JSON pointer pattern, "*" for every element)
  /// x is an output frame index: the <svg> carries data-x-lo, data-x-hi,
  /// data-plot-left and data-plot-width, so that a click maps to a frame.
  bool x_is_frame = false;
};

/// An inline <svg> line plot with axes, ticks at "nice" values (1, 2, 5 x
/// 10^k), a legend and one polyline per series. Y always includes 0.
/// Throws InvalidInput if a series' length differs from x's, or x is empty.
std::string svg_line_plot(const LinePlot& plot);

}  // namespace tryon::report
