#include "tryon/report/html.h"

#include "tryon/core/errors.h"

#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace tryon::report {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64_encode(const std::string& bytes) {
  // OpenSSL's encoder, in pieces a multiple of 3 bytes long (its length is an
  // int, and such pieces' encodings join without padding between them).
  constexpr std::size_t piece = 3 << 20;
  std::string out((bytes.size() + 2) / 3 * 4 + 1, '\0');  // + 1: it writes a NUL after each piece
  std::size_t written = 0;
  for (std::size_t at = 0; at < bytes.size(); at += piece) {
    const std::size_t n = std::min(piece, bytes.size() - at);
    written += static_cast<std::size_t>(EVP_EncodeBlock(reinterpret_cast<unsigned char*>(&out[written]),
                                                        reinterpret_cast<const unsigned char*>(bytes.data() + at),
                                                        static_cast<int>(n)));
  }
  out.resize(written);
  return out;
}

std::string png_data_uri(const std::string& png_bytes) {
  static constexpr unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (png_bytes.size() < 8 || !std::equal(signature, signature + 8, png_bytes.begin(),
                                          [](unsigned char a, char b) { return a == static_cast<unsigned char>(b); }))
    throw InvalidInput("png_data_uri: the bytes are not a PNG (bad signature)");
  return "data:image/png;base64," + base64_encode(png_bytes);
}

std::string format_number(double v) {
  if (!std::isfinite(v)) return "n/a";
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return std::string(buf) == "-0" ? "0" : buf;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<TableCell>>& rows,
                       const std::vector<std::string>& row_attributes) {
  std::ostringstream s;
  // Wide tables scroll inside their box, never the page.
  s << "<div class=\"scroll\"><table>\n";
  if (!header.empty()) {
    s << "<thead><tr>";
    for (const std::string& h : header) s << "<th>" << html_escape(h) << "</th>";
    s << "</tr></thead>\n";
  }
  s << "<tbody>\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    s << "<tr";
    if (r < row_attributes.size() && !row_attributes[r].empty()) s << " " << row_attributes[r];
    s << ">";
    for (const TableCell& c : rows[r]) {
      s << "<td";
      if (c.numeric) s << " class=\"n\"";
      if (!c.field.empty()) s << " data-field=\"" << html_escape(c.field) << "\"";
      if (!c.field.empty() && !c.value.empty()) s << " data-value=\"" << html_escape(c.value) << "\"";
      s << ">" << c.html << "</td>";
    }
    s << "</tr>\n";
  }
  s << "</tbody></table></div>\n";
  return s.str();
}

namespace {

// Tick spacing 1, 2 or 5 times a power of ten giving about `target` intervals.
double nice_step(double range, int target) {
  if (!(range > 0)) return 1;
  const double raw = range / target;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string coord(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

}  // namespace

std::string svg_line_plot(const LinePlot& plot) {
  if (plot.x.empty()) throw InvalidInput("svg_line_plot '" + plot.title + "': no x values");
  for (const PlotSeries& s : plot.series)
    if (s.y.size() != plot.x.size())
      throw InvalidInput("svg_line_plot '" + plot.title + "': series '" + s.name + "' has " + std::to_string(s.y.size()) +
                         " values for " + std::to_string(plot.x.size()) + " x values");
  double x_lo = plot.x.front(), x_hi = plot.x.front(), y_lo = 0, y_hi = 0;
  for (double x : plot.x)
    if (std::isfinite(x)) {
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
    }
  for (const PlotSeries& s : plot.series)
    for (double y : s.y)
      if (std::isfinite(y)) {
        y_lo = std::min(y_lo, y);
        y_hi = std::max(y_hi, y);
      }
  if (x_hi == x_lo) x_hi = x_lo + 1;
  if (y_hi == y_lo) y_hi = y_lo + 1;
  const double ystep = nice_step(y_hi - y_lo, 4);
  y_hi = std::ceil(y_hi / ystep) * ystep;
  y_lo = std::floor(y_lo / ystep) * ystep;
  const double xstep = nice_step(x_hi - x_lo, 8);

  const double left = 64, right = 12, top = 28, bottom = 40;
  const double W = std::max(plot.width, 200), H = std::max(plot.height, 120);
  const double pw = W - left - right, ph = H - top - bottom;
  auto X = [&](double x) { return left + (x - x_lo) / (x_hi - x_lo) * pw; };
  auto Y = [&](double y) { return top + (1 - (y - y_lo) / (y_hi - y_lo)) * ph; };

  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
    << " " << H << "\" class=\"plot\"";
  if (!plot.field.empty()) s << " data-field=\"" << html_escape(plot.field) << "\"";
  // Where x maps to on the drawing, for pages that act on a click.
  if (plot.x_is_frame)
    s << " data-x-lo=\"" << format_number(x_lo) << "\" data-x-hi=\"" << format_number(x_hi) << "\" data-plot-left=\""
      << coord(left) << "\" data-plot-width=\"" << coord(pw) << "\"";
  s << " font-family=\"sans-serif\" font-size=\"11\">\n";
  s << "<title>" << html_escape(plot.title) << "</title>\n";
  s << "<rect x=\"0\" y=\"0\" width=\"" << W << "\" height=\"" << H << "\" fill=\"white\"/>\n";
  s << "<text x=\"" << left << "\" y=\"16\" font-size=\"13\" font-weight=\"bold\">" << html_escape(plot.title) << "</text>\n";
  // Grid and ticks.
  for (double y = y_lo; y <= y_hi + 0.5 * ystep; y += ystep) {
    s << "<line x1=\"" << coord(left) << "\" y1=\"" << coord(Y(y)) << "\" x2=\"" << coord(left + pw) << "\" y2=\""
      << coord(Y(y)) << "\" stroke=\"#ddd\"/>";
    s << "<text x=\"" << coord(left - 6) << "\" y=\"" << coord(Y(y) + 4) << "\" text-anchor=\"end\">"
      << format_number(std::abs(y) < 1e-12 * ystep ? 0.0 : y) << "</text>\n";
  }
  for (double x = std::ceil(x_lo / xstep) * xstep; x <= x_hi + 1e-9 * xstep; x += xstep) {
    s << "<line x1=\"" << coord(X(x)) << "\" y1=\"" << coord(top + ph) << "\" x2=\"" << coord(X(x)) << "\" y2=\""
      << coord(top + ph + 4) << "\" stroke=\"#333\"/>";
    s << "<text x=\"" << coord(X(x)) << "\" y=\"" << coord(top + ph + 16) << "\" text-anchor=\"middle\">"
      << format_number(std::abs(x) < 1e-12 * xstep ? 0.0 : x) << "</text>\n";
  }
  s << "<rect x=\"" << coord(left) << "\" y=\"" << coord(top) << "\" width=\"" << coord(pw) << "\" height=\"" << coord(ph)
    << "\" fill=\"none\" stroke=\"#333\"/>\n";
  s << "<text x=\"" << coord(left + pw / 2) << "\" y=\"" << coord(H - 6) << "\" text-anchor=\"middle\">"
    << html_escape(plot.x_label) << "</text>\n";
  s << "<text transform=\"translate(14," << coord(top + ph / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
    << html_escape(plot.y_label) << "</text>\n";
  // Series: polylines broken at non-finite values; a single point becomes a dot.
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& ser = plot.series[k];
    std::vector<std::string> runs;
    std::string run;
    int run_points = 0;
    auto flush = [&]() {
      if (run_points == 1) runs.push_back("dot:" + run);
      else if (run_points > 1) runs.push_back(run);
      run.clear();
      run_points = 0;
    };
    for (std::size_t i = 0; i < plot.x.size(); ++i) {
      if (!std::isfinite(ser.y[i]) || !std::isfinite(plot.x[i])) {
        flush();
        continue;
      }
      if (run_points) run += ' ';
      run += coord(X(plot.x[i])) + "," + coord(Y(ser.y[i]));
      ++run_points;
    }
    flush();
    const std::string colour = html_escape(ser.colour);
    for (const std::string& r : runs) {
      if (r.rfind("dot:", 0) == 0) {
        const std::string p = r.substr(4);
        const auto comma = p.find(',');
        s << "<circle cx=\"" << p.substr(0, comma) << "\" cy=\"" << p.substr(comma + 1) << "\" r=\"2\" fill=\"" << colour << "\"/>\n";
      } else {
        s << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.5\" points=\"" << r << "\"/>\n";
      }
    }
    const double lx = left + 8 + 150.0 * static_cast<double>(k);
    s << "<line x1=\"" << coord(lx) << "\" y1=\"" << coord(top + 10) << "\" x2=\"" << coord(lx + 16) << "\" y2=\""
      << coord(top + 10) << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/>";
    s << "<text x=\"" << coord(lx + 20) << "\" y=\"" << coord(top + 14) << "\">" << html_escape(ser.name) << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace tryon::report
