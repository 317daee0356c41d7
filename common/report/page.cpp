// index.html of the report (see page.hpp).
#include "common/report/page.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/report/assets.hpp"
#include "common/report/html.hpp"
#include "common/report/metrics_html.hpp"
#include "common/report/plot.hpp"

namespace dnf::report {
using nlohmann::json;

namespace {
std::string cell_html(const std::optional<ViewCell>& c, const std::string& kind) {
  if (!c) return "<figure class=\"cell empty " + kind + "\"><p>no " + kind + " animal</p></figure>";
  return "<figure class=\"cell " + c->kind + "\" data-model=\"" + escape(c->id) + "\" data-kind=\"" + c->kind +
         "\"><canvas class=\"view\" width=\"320\" height=\"240\"></canvas><figcaption>" + c->caption +
         "</figcaption></figure>";
}

std::string animals_section(const PageInput& in) {
  std::ostringstream s;
  s << "<section id=\"animals\"><h2>Animals</h2>";
  if (in.pairs.empty()) {
    s << "<p class=\"note\">Nothing to show yet: no generated or training animals were found.</p></section>";
    return s.str();
  }
  s << "<p class=\"hint\">Drag to turn an animal, scroll to zoom, right-drag to move. Each model is framed by its "
       "own bounds over all frames: generated animals are in the normalised space of the training data, training "
       "animals in their own units. Play/pause and the slider drive every animal.</p>"
    << "<div class=\"controls\"><button id=\"play\" type=\"button\" aria-pressed=\"true\">Pause</button>"
    << "<input id=\"frame\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" step=\"1\" aria-label=\"frame\">"
    << "<span id=\"frame-label\"></span></div>"
    << "<noscript><p class=\"note\">The viewer needs JavaScript.</p></noscript>"
    << "<div class=\"pairs\">";
  for (const ViewPair& p : in.pairs) {
    s << "<div><div class=\"pairs-head\"><span>generated</span><span>"
      << (in.nearest_pairs ? "nearest training sequence" : "training") << "</span></div><div class=\"pair\">"
      << cell_html(p.generated, "generated") << cell_html(p.training, "training") << "</div></div>";
  }
  s << "</div>";
  if (in.preview)
    s << "<h3>Contact sheet</h3><p class=\"hint\">preview.png of the run: generated rows on top, training rows "
         "below.</p><img class=\"sheet\" src=\"preview.png\" alt=\"contact sheet of generated and training animals\">";
  s << "</section>";
  return s.str();
}

std::string metrics_section(const PageInput& in) {
  std::string s = "<section id=\"metrics\"><h2>Metrics</h2>";
  if (!in.run->metrics) return s + "<p class=\"note\">No metrics.json in this run yet (make metrics).</p></section>";
  s += "<p class=\"hint\">From metrics.json (<a href=\"metrics.json\">a copy</a>): generated animals against the "
       "test split.</p>";
  return s + metrics_html(*in.run->metrics) + "</section>";
}

// The dictionary's quality: one row per measure, columns field / before / after.
std::string quality_html(const json& q) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::pair<std::string, double>> bars;
  auto row = [&](const std::string& name, const json& v) {
    std::vector<std::string> r = {"<b>" + escape(name) + "</b>"};
    for (const char* k : {"field", "before", "after"})
      r.push_back(v.contains(k) && v[k].is_number() ? format_number(v[k].get<double>()) : "&ndash;");
    rows.push_back(r);
  };
  row(q.value("metric", "quality"), q);
  for (const char* k : {"field", "before", "after"})
    if (q.contains(k) && q[k].is_number()) bars.push_back({k, q[k].get<double>()});
  json extra = json::object();
  for (auto it = q.begin(); it != q.end(); ++it) {
    if (it->is_object() && (it->contains("before") || it->contains("after"))) {
      row(it.key(), *it);
    } else if (it.key() != "metric" && it.key() != "field" && it.key() != "before" && it.key() != "after") {
      extra[it.key()] = *it;
    }
  }
  std::string s = "<h4>Quality: code-only field, dictionary before and after fine-tuning</h4>" +
                  table_html({"measure", "field", "before", "after"}, rows);
  if (!bars.empty()) {
    PlotOptions o;
    o.title = q.value("metric", "quality") + " (mean over instances)";
    o.x_label = "";
    o.y_label = "error";
    o.height = 180;
    s += bar_chart_svg(bars, o);
  }
  return extra.empty() ? s : s + json_html(extra);
}

std::string training_section(const PageInput& in) {
  std::ostringstream s;
  s << "<section id=\"training\"><h2>Training curves</h2>"
    << "<p class=\"hint\">Mean step loss per epoch, from the <code>loss</code> dataset of each file.</p><div class=\"cards\">";
  int cards = 0;
  for (const StageFile& f : in.files) {
    if (f.loss.empty() && f.quality.is_null()) continue;
    ++cards;
    const std::string program = program_of(f.producer);
    s << "<div class=\"card\"><h3>" << escape(program.empty() ? f.path : program) << "</h3><div class=\"file\">"
      << escape(f.path) << " &middot; " << escape(f.format) << "</div>";
    if (!f.loss.empty()) {
      const auto best = std::min_element(f.loss.begin(), f.loss.end());
      s << "<div class=\"file\">" << f.loss.size() << " epochs &middot; last " << format_number(f.loss.back())
        << " &middot; lowest " << format_number(*best) << " (epoch " << (best - f.loss.begin() + 1) << ")</div>";
      PlotOptions o;
      o.title = "loss per epoch";
      s << line_plot_svg(f.loss, o);
    }
    if (f.quality.is_object()) s << quality_html(f.quality);
    s << "</div>";
  }
  s << "</div>";
  if (cards == 0) s << "<p class=\"note\">No training outputs with a loss curve in this run yet (make priors).</p>";
  s << "</section>";
  return s.str();
}

std::string relative_to(const std::string& path, const std::string& dir) {
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  return path.rfind(d + "/", 0) == 0 ? path.substr(d.size() + 1) : path;
}

std::string times_section(const PageInput& in) {
  std::ostringstream s;
  s << "<section id=\"times\"><h2>Stage times</h2>";
  const auto& times = in.run->stage_times;
  if (times.empty()) {
    s << "<p class=\"note\">No stage times recorded (logs/stage-times.tsv, written by the make rules).</p></section>";
    return s.str();
  }
  double total = 0, longest = 0;
  for (const auto& t : times) total += t.seconds, longest = std::max(longest, t.seconds);
  std::vector<std::vector<std::string>> rows;
  for (const auto& t : times) {
    const int width = longest > 0 ? static_cast<int>(160 * t.seconds / longest + 0.5) : 0;
    rows.push_back({escape(t.stage), "<code>" + escape(relative_to(t.target, in.run->dir)) + "</code>",
                    format_number(std::round(t.seconds * 10) / 10),
                    "<span class=\"timebar\" style=\"width:" + std::to_string(width) + "px\"></span>"});
  }
  rows.push_back({"<b>total</b>", "", "<b>" + format_number(std::round(total * 10) / 10) + "</b>", ""});
  s << "<p class=\"hint\">Wall-clock seconds of each make rule's program (the last run of each target; stages "
       "run in parallel under make -j, so the total can exceed the elapsed time).</p>"
    << table_html({"stage", "target", "seconds", ""}, rows, "times") << "</section>";
  return s.str();
}

std::string provenance_section(const PageInput& in) {
  std::ostringstream s;
  s << "<section id=\"provenance\"><h2>Provenance</h2>";
  const std::string preset = preset_name(in.files);
  s << "<p>Preset: <b>" << (preset.empty() ? "unknown" : escape(preset)) << "</b></p>";
  if (!in.preset_sections.empty()) {
    s << "<details><summary>The preset sections the stages read (.preset/)</summary>";
    for (const auto& [name, text] : in.preset_sections) s << "<h4>" << escape(name) << "</h4><pre>" << escape(text) << "</pre>";
    s << "</details>";
  }
  s << "<p class=\"hint\">The root attributes every output stores: the program, its command line, its resolved "
       "options (config) and seed.</p>";
  std::vector<std::vector<std::string>> rows;
  for (const StageFile& f : in.files) {
    std::string file = "<code>" + escape(f.path) + "</code>";
    if (f.similar > 0) file += "<br><span class=\"hint\">and " + std::to_string(f.similar) + " more like it</span>";
    rows.push_back({file, escape(f.producer), std::to_string(f.seed),
                    "<pre>" + escape(f.command) + "</pre><details><summary>config</summary><pre>" +
                        escape(f.config.dump(2)) + "</pre></details>"});
  }
  if (rows.empty()) {
    s << "<p class=\"note\">No outputs with provenance in this run yet.</p>";
  } else {
    s << table_html({"file", "producer", "seed", "command and config"}, rows, "provenance");
  }
  s << "</section>";
  return s.str();
}
}  // namespace

std::string preset_name(const std::vector<StageFile>& files) {
  for (const StageFile& f : files) {
    std::istringstream words(f.command);
    for (std::string w, prev; words >> w; prev = w) {
      if (prev == "--preset") return w;
      if (w.rfind("--preset=", 0) == 0) return w.substr(9);
    }
  }
  return "";
}

std::string page_html(const PageInput& in) {
  std::ostringstream s;
  const auto training = std::count_if(in.model_ids.begin(), in.model_ids.end(),
                                      [](const std::string& id) { return id.rfind(kTrainingPrefix, 0) == 0; });
  const std::string preset = preset_name(in.files);
  s << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
    << "<title>dnf4d report: " << escape(in.title) << "</title><style>" << page_style() << "</style></head><body>"
    << "<header><h1>dnf4d run report: " << escape(in.title) << "</h1><p class=\"sub\">"
    << (preset.empty() ? "" : "preset " + escape(preset) + " &middot; ") << in.run->generated.size()
    << " generated animal(s) &middot; " << in.run->training.size() << " training sequence(s), " << training
    << " shown</p><nav><a href=\"#animals\">Animals</a><a href=\"#metrics\">Metrics</a>"
    << "<a href=\"#training\">Training curves</a><a href=\"#times\">Stage times</a>"
    << "<a href=\"#provenance\">Provenance</a></nav></header><main>";
  if (!in.run->notes.empty()) {
    s << "<section id=\"notes\"><ul class=\"notes\">";
    for (const auto& n : in.run->notes) s << "<li>" << escape(n) << "</li>";
    s << "</ul></section>";
  }
  s << animals_section(in) << metrics_section(in) << training_section(in) << times_section(in)
    << provenance_section(in) << "</main><footer>Made by <code>" << escape(in.command)
    << "</code>. The 3D viewer uses three.js (MIT licence, in viewer.js).</footer>";
  for (const auto& id : in.model_ids) s << "<script src=\"models/" << escape(id) << ".glb.js\"></script>";
  s << "<script src=\"viewer.js\"></script></body></html>\n";
  return s.str();
}

}  // namespace dnf::report
