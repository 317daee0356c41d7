// Inline SVG charts for the report page: training curves (loss per epoch, log scale when the
// values span a decade or more) and small bar charts (a dictionary's quality before and after).
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace dnf::report {

struct PlotOptions {
  std::string title;
  std::string x_label = "epoch";
  std::string y_label = "loss";
  int width = 420;
  int height = 220;
};

// True when every finite value is > 0 and the largest is at least 10x the smallest.
bool wants_log_scale(const std::vector<double>& y);
// Round tick values covering [lo, hi]: about `target` steps of 1, 2 or 5 x 10^k.
std::vector<double> nice_ticks(double lo, double hi, int target);
// Powers of ten in [lo, hi] (lo > 0), with 2x and 5x in between when that range spans under two decades.
std::vector<double> log_ticks(double lo, double hi);

// y[i] is epoch i + 1. Non-finite values (and values <= 0 on a log axis) leave gaps.
std::string line_plot_svg(const std::vector<double>& y, const PlotOptions& opt);
std::string bar_chart_svg(const std::vector<std::pair<std::string, double>>& bars, const PlotOptions& opt);

}  // namespace dnf::report
