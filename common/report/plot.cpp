// Inline SVG charts (see plot.hpp). Coordinates are in SVG user units; the page scales them.
#include "common/report/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/report/html.hpp"

namespace dnf::report {
namespace {
constexpr double kLeft = 62, kRight = 12, kTop = 24, kBottom = 38;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}
std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string open_svg(const PlotOptions& opt, const std::string& kind) {
  const std::string label = escape(opt.title.empty() ? kind : opt.title);
  std::string s = "<svg class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " +
                  std::to_string(opt.width) + " " + std::to_string(opt.height) + "\" width=\"" +
                  std::to_string(opt.width) + "\" height=\"" + std::to_string(opt.height) +
                  "\" role=\"img\" aria-label=\"" + label + "\"><title>" + label + "</title>";
  if (!opt.title.empty())
    s += "<text class=\"plot-title\" x=\"" + num(kLeft) + "\" y=\"16\">" + escape(opt.title) + "</text>";
  return s;
}

std::string axis_labels(const PlotOptions& opt, double x0, double x1, double y0, double y1) {
  std::string s;
  s += "<text class=\"axis-label\" x=\"" + num((x0 + x1) / 2) + "\" y=\"" + num(opt.height - 4.0) +
       "\" text-anchor=\"middle\">" + escape(opt.x_label) + "</text>";
  s += "<text class=\"axis-label\" transform=\"translate(12 " + num((y0 + y1) / 2) +
       ") rotate(-90)\" text-anchor=\"middle\">" + escape(opt.y_label) + "</text>";
  return s;
}
}  // namespace

bool wants_log_scale(const std::vector<double>& y) {
  double lo = INFINITY, hi = -INFINITY;
  for (double v : y) {
    if (!std::isfinite(v)) continue;
    if (v <= 0) return false;
    lo = std::min(lo, v), hi = std::max(hi, v);
  }
  return std::isfinite(lo) && hi >= 10 * lo;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || target < 1) return {lo};
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) { step = m * mag; break; }
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step)
    ticks.push_back(std::fabs(t) < step * 1e-9 ? 0.0 : t);
  return ticks;
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(lo > 0) || !(hi >= lo)) return ticks;
  const bool fine = std::log10(hi / lo) < 2;
  for (int k = static_cast<int>(std::floor(std::log10(lo))); k <= static_cast<int>(std::ceil(std::log10(hi))); ++k)
    for (double m : fine ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
      const double t = m * std::pow(10.0, k);
      if (t >= lo * (1 - 1e-9) && t <= hi * (1 + 1e-9)) ticks.push_back(t);
    }
  return ticks;
}

std::string line_plot_svg(const std::vector<double>& y, const PlotOptions& opt) {
  std::string s = open_svg(opt, "line plot");
  const double x0 = kLeft, x1 = opt.width - kRight, y0 = kTop, y1 = opt.height - kBottom;
  const bool log = wants_log_scale(y);
  double lo = INFINITY, hi = -INFINITY;
  for (double v : y)
    if (std::isfinite(v) && (!log || v > 0)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) {
    s += "<text class=\"plot-empty\" x=\"" + num((x0 + x1) / 2) + "\" y=\"" + num((y0 + y1) / 2) +
         "\" text-anchor=\"middle\">no finite values</text></svg>";
    return s;
  }
  auto scale = [&](double v) { return log ? std::log10(v) : v; };
  double slo = scale(lo), shi = scale(hi);
  if (shi - slo < 1e-12) slo -= 0.5 * (std::fabs(slo) + 1e-6), shi += 0.5 * (std::fabs(shi) + 1e-6);
  const double pad = 0.05 * (shi - slo);
  slo -= pad, shi += pad;
  auto py = [&](double v) { return y1 - (scale(v) - slo) / (shi - slo) * (y1 - y0); };
  const size_t n = y.size();
  auto px = [&](double epoch) { return n > 1 ? x0 + (epoch - 1) / (n - 1) * (x1 - x0) : (x0 + x1) / 2; };

  s += "<rect class=\"plot-area\" x=\"" + num(x0) + "\" y=\"" + num(y0) + "\" width=\"" + num(x1 - x0) +
       "\" height=\"" + num(y1 - y0) + "\"/>";
  const std::vector<double> yt = log ? log_ticks(std::pow(10.0, slo), std::pow(10.0, shi)) : nice_ticks(slo, shi, 4);
  for (double t : yt) {
    const double yy = py(t);
    s += "<line class=\"grid\" x1=\"" + num(x0) + "\" x2=\"" + num(x1) + "\" y1=\"" + num(yy) + "\" y2=\"" + num(yy) + "\"/>";
    s += "<text class=\"tick\" x=\"" + num(x0 - 4) + "\" y=\"" + num(yy + 3.5) + "\" text-anchor=\"end\">" +
         tick_label(t) + "</text>";
  }
  for (double t : nice_ticks(1, std::max<double>(n, 1), 5)) {
    if (t < 1 || t != std::floor(t)) continue;
    s += "<text class=\"tick\" x=\"" + num(px(t)) + "\" y=\"" + num(y1 + 14) + "\" text-anchor=\"middle\">" +
         tick_label(t) + "</text>";
  }
  // Long runs are thinned to about one point per SVG unit; the last epoch is always drawn.
  const size_t stride = std::max<size_t>(1, n / 800);
  std::string points;
  auto flush = [&] {
    if (points.empty()) return;
    s += "<polyline class=\"curve\" points=\"" + points + "\"/>";
    points.clear();
  };
  std::vector<size_t> drawn;
  for (size_t i = 0; i < n; i += stride) drawn.push_back(i);
  if (drawn.back() != n - 1) drawn.push_back(n - 1);
  for (size_t i : drawn) {
    const double v = y[i];
    if (!std::isfinite(v) || (log && v <= 0)) {
      flush();
    } else {
      points += (points.empty() ? "" : " ") + num(px(i + 1.0)) + "," + num(py(v));
    }
  }
  flush();
  if (n == 1 && std::isfinite(y[0]))
    s += "<circle class=\"curve-dot\" cx=\"" + num(px(1)) + "\" cy=\"" + num(py(y[0])) + "\" r=\"3\"/>";
  s += axis_labels(opt, x0, x1, y0, y1);
  if (log) s += "<text class=\"tick scale\" x=\"" + num(x1) + "\" y=\"16\" text-anchor=\"end\">log scale</text>";
  return s + "</svg>";
}

std::string bar_chart_svg(const std::vector<std::pair<std::string, double>>& bars, const PlotOptions& opt) {
  std::string s = open_svg(opt, "bar chart");
  const double x0 = kLeft, x1 = opt.width - kRight, y0 = kTop, y1 = opt.height - kBottom;
  double hi = 0;
  for (const auto& b : bars)
    if (std::isfinite(b.second)) hi = std::max(hi, b.second);
  if (!(hi > 0)) hi = 1;
  // Headroom for the value printed above the tallest bar.
  const std::vector<double> ticks = nice_ticks(0, hi * 1.2, 4);
  const double top = std::max(ticks.back(), hi * 1.2);
  auto py = [&](double v) { return y1 - v / top * (y1 - y0); };
  s += "<rect class=\"plot-area\" x=\"" + num(x0) + "\" y=\"" + num(y0) + "\" width=\"" + num(x1 - x0) +
       "\" height=\"" + num(y1 - y0) + "\"/>";
  for (double t : ticks) {
    s += "<line class=\"grid\" x1=\"" + num(x0) + "\" x2=\"" + num(x1) + "\" y1=\"" + num(py(t)) + "\" y2=\"" +
         num(py(t)) + "\"/>";
    s += "<text class=\"tick\" x=\"" + num(x0 - 4) + "\" y=\"" + num(py(t) + 3.5) + "\" text-anchor=\"end\">" +
         tick_label(t) + "</text>";
  }
  const double slot = (x1 - x0) / std::max<size_t>(1, bars.size());
  for (size_t i = 0; i < bars.size(); ++i) {
    const double v = bars[i].second, cx = x0 + (i + 0.5) * slot;
    if (std::isfinite(v) && v >= 0) {
      s += "<rect class=\"bar bar" + std::to_string(i) + "\" x=\"" + num(cx - slot * 0.3) + "\" y=\"" + num(py(v)) +
           "\" width=\"" + num(slot * 0.6) + "\" height=\"" + num(y1 - py(v)) + "\"><title>" +
           escape(bars[i].first) + ": " + tick_label(v) + "</title></rect>";
      s += "<text class=\"tick\" x=\"" + num(cx) + "\" y=\"" + num(py(v) - 3) + "\" text-anchor=\"middle\">" +
           tick_label(v) + "</text>";
    }
    s += "<text class=\"tick\" x=\"" + num(cx) + "\" y=\"" + num(y1 + 14) + "\" text-anchor=\"middle\">" +
         escape(bars[i].first) + "</text>";
  }
  s += axis_labels(opt, x0, x1, y0, y1);
  return s + "</svg>";
}

}  // namespace dnf::report
