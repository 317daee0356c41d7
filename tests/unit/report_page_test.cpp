// The report page's building blocks: HTML escaping and generic JSON tables, base64 (RFC 4648
// test vectors), SVG plots (ticks, log scale, gaps), and the metrics section with intervals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "common/io/error.hpp"
#include "common/report/html.hpp"
#include "common/report/metrics_html.hpp"
#include "common/report/models.hpp"
#include "common/report/plot.hpp"

using namespace dnf::report;
using nlohmann::json;

namespace {
int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}
std::vector<char> bytes(const std::string& s) { return {s.begin(), s.end()}; }
}  // namespace

TEST(ReportHtml, EscapesMarkupAndQuotes) {
  EXPECT_EQ(escape("<a href=\"x\">'&'</a>"), "&lt;a href=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/a&gt;");
}

TEST(ReportHtml, FormatsNumbers) {
  EXPECT_EQ(format_number(3), "3");
  EXPECT_EQ(format_number(0.012345), "0.01235");
  EXPECT_EQ(format_number(1.5e-5), "1.5e-05");
  EXPECT_EQ(format_number(NAN), "NaN");
}

TEST(ReportHtml, ArrayOfObjectsIsOneTableWithEveryKey) {
  const json rows = json::parse(R"([{"name": "a", "cd": 0.5}, {"name": "b<", "copy": true}])");
  const std::string t = json_html(rows);
  EXPECT_EQ(count(t, "<th>"), 3);  // name, cd, copy
  EXPECT_NE(t.find("b&lt;"), std::string::npos);
  EXPECT_NE(t.find("yes"), std::string::npos);
  EXPECT_EQ(count(t, "<tr>"), 3);
}

TEST(ReportModels, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(base64(bytes("")), "");
  EXPECT_EQ(base64(bytes("f")), "Zg==");
  EXPECT_EQ(base64(bytes("fo")), "Zm8=");
  EXPECT_EQ(base64(bytes("foo")), "Zm9v");
  EXPECT_EQ(base64(bytes("foob")), "Zm9vYg==");
  EXPECT_EQ(base64(bytes("fooba")), "Zm9vYmE=");
  EXPECT_EQ(base64(bytes("foobar")), "Zm9vYmFy");
  EXPECT_EQ(base64({'\xff', '\xfe', '\x00'}), "//4A");
}

TEST(ReportModels, IdsAreSafeFileNames) {
  EXPECT_EQ(model_id("g-", "sample 0/1\"x"), "g-sample_0_1_x");
  EXPECT_EQ(model_id("t-", "animal00_walk.v2"), "t-animal00_walk.v2");
}

TEST(ReportModels, RejectsWhatIsNotAGlb) {
  EXPECT_THROW(check_glb(bytes("not a glb at all, sorry"), "x.glb"), dnf::InputError);
  std::vector<char> header(24, 0);
  const uint32_t words[] = {0x46546C67, 2, 999, 4, 0x4E4F534A};
  std::memcpy(header.data(), words, sizeof words);
  EXPECT_THROW(check_glb(header, "x.glb"), dnf::InputError);  // length says 999 bytes
}

TEST(ReportPlot, NiceTicksAreRoundSteps) {
  EXPECT_EQ(nice_ticks(0, 1, 4), (std::vector<double>{0, 0.5, 1}));
  EXPECT_EQ(nice_ticks(1, 9, 4), (std::vector<double>{2, 4, 6, 8}));
}

TEST(ReportPlot, LogTicksAreDecadesOrFiner) {
  const auto decades = log_ticks(0.003, 2);
  ASSERT_EQ(decades.size(), 3u);
  EXPECT_NEAR(decades[0], 0.01, 1e-15);
  EXPECT_NEAR(decades[2], 1, 1e-15);
  const auto fine = log_ticks(0.15, 3);
  ASSERT_EQ(fine.size(), 4u);
  EXPECT_NEAR(fine[0], 0.2, 1e-12);
  EXPECT_NEAR(fine[3], 2, 1e-12);
}

TEST(ReportPlot, LogScaleOnlyForPositiveValuesSpanningADecade) {
  EXPECT_TRUE(wants_log_scale({1.0, 0.5, 0.05}));
  EXPECT_FALSE(wants_log_scale({1.0, 0.5, 0.2}));
  EXPECT_FALSE(wants_log_scale({1.0, -0.1, 0.01}));
  EXPECT_TRUE(wants_log_scale({1.0, NAN, 0.01}));
}

TEST(ReportPlot, NonFiniteValuesLeaveGaps) {
  const std::string svg = line_plot_svg({4, 3, NAN, 2, 1}, {});
  EXPECT_EQ(count(svg, "<polyline"), 2);
  EXPECT_EQ(svg.find("log scale"), std::string::npos);
  EXPECT_NE(line_plot_svg({1, 0.1, 0.01}, {}).find("log scale"), std::string::npos);
  EXPECT_NE(line_plot_svg({NAN}, {}).find("no finite values"), std::string::npos);
  EXPECT_NE(line_plot_svg({0.5}, {}).find("<circle"), std::string::npos);
}

TEST(ReportPlot, PointsSpanThePlotArea) {
  PlotOptions o;
  o.width = 300;
  const std::string svg = line_plot_svg({2, 1}, o);
  // Epoch 1 at the left edge of the area (x = 62), the last at the right (300 - 12).
  EXPECT_NE(svg.find("points=\"62.0,"), std::string::npos) << svg;
  EXPECT_NE(svg.find(" 288.0,"), std::string::npos) << svg;
}

TEST(ReportMetrics, IntervalsInTheShapesAFileMayUse) {
  EXPECT_TRUE(as_interval(json::parse("[0.1, 0.2]")));
  const auto a = as_interval(json::parse(R"({"lower": 1, "upper": 2, "level": 0.95})"));
  ASSERT_TRUE(a);
  EXPECT_EQ(a->lo, 1);
  EXPECT_EQ(a->level, 0.95);
  EXPECT_TRUE(as_interval(json::parse(R"({"value": 3, "ci95": {"lo": 2, "hi": 4}})")));
  EXPECT_FALSE(as_interval(json::parse("[1, 2, 3]")));
  EXPECT_FALSE(as_interval(json::parse(R"({"value": 3})")));

  const json m = json::parse(R"({"MMD-CD": 0.5, "MMD-CD_ci": [0.4, 0.6], "COV-CD": {"value": 0.7, "ci": [0.6, 0.8]},
                                 "ci": {"1-NNA-CD": {"low": 0.4, "high": 0.9}}})");
  EXPECT_EQ(metric_interval(m, "MMD-CD")->hi, 0.6);
  EXPECT_EQ(metric_interval(m, "COV-CD")->lo, 0.6);
  EXPECT_EQ(metric_interval(m, "1-NNA-CD")->hi, 0.9);
  EXPECT_FALSE(metric_interval(m, "MMD-EMD"));
  EXPECT_EQ(*metric_value(m["COV-CD"]), 0.7);
}

TEST(ReportMetrics, TableHasEveryDistanceAndTheIntervals) {
  const json m = json::parse(R"({"format": "dnf.metrics", "MMD-CD": 0.0123, "COV-CD": 0.5, "1-NNA-CD": 0.75,
      "MMD-EMD": {"value": 0.2, "ci": [0.1, 0.3]}, "COV-EMD": 0.25, "1-NNA-EMD": 0.8,
      "reported": {"MMD-CD x 1e3": 12.3, "COV-CD %": 50},
      "counts": {"generated": 2, "reference": 4}, "motion": {"speed": 1.5}, "ties": "lowest index"})");
  const std::string html = metrics_html(m);
  for (const char* k : {"MMD-CD", "COV-CD", "1-NNA-CD", "MMD-EMD", "COV-EMD", "1-NNA-EMD"})
    EXPECT_NE(html.find(std::string("<b>") + k + "</b>"), std::string::npos) << k;
  EXPECT_NE(html.find("[0.1, 0.3]"), std::string::npos);
  EXPECT_NE(html.find("12.3 (x 1e3)"), std::string::npos);
  EXPECT_NE(html.find("More results</h3><h4>motion</h4>"), std::string::npos);
  EXPECT_NE(html.find("speed"), std::string::npos);
  EXPECT_NE(html.find("lowest index"), std::string::npos);
  EXPECT_LT(html.find("MMD-CD"), html.find("MMD-EMD"));  // Chamfer first
}

TEST(ReportMetrics, TrainingDataYardstickIsAColumn) {
  const json m = json::parse(R"({"format": "dnf.metrics", "MMD-CD": 0.0123, "COV-CD": 0.5, "1-NNA-CD": 0.75,
      "train_draws": {"draws": 200, "size": 4, "MMD-CD": {"mean": 0.0078, "sd": 0.001, "range": [0.0056, 0.0108]},
                      "COV-CD": {"mean": 0.579, "sd": 0.07, "range": [0.4545, 0.7273]}}})");
  const std::string html = metrics_html(m);
  EXPECT_NE(html.find("training data: mean [range] of 200 draws"), std::string::npos) << html;
  EXPECT_NE(html.find("0.579 [0.4545, 0.7273]"), std::string::npos) << html;
  EXPECT_EQ(html.find("<h4>train_draws</h4>"), std::string::npos);  // shown in the table, not listed again
  // A metric the yardstick lacks gets a dash; a file without it has no such column.
  EXPECT_NE(html.find("&ndash;"), std::string::npos);
  json plain = m;
  plain.erase("train_draws");
  EXPECT_EQ(metrics_html(plain).find("training data"), std::string::npos);
}

TEST(ReportMetrics, SaysWhenTheFileHasNoMetrics) {
  EXPECT_NE(metrics_html(json::parse(R"({"format": "dnf.metrics"})")).find("no MMD / COV / 1-NNA"), std::string::npos);
}
