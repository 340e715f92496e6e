// The study's web page (pages.h).
#include "analysis/pages.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "analysis/claims.h"
#include "analysis/interval_text.h"
#include "base/statistics.h"
#include "base/atomic_file.h"
#include "base/fnv1a.h"
#include "base/json_file.h"
#include "base/number_text.h"
#include "sim/media.h"
#include "sim/world.h"

namespace lookat::analysis {
namespace fs = std::filesystem;
using base::fixed;

namespace {

// Colours that stay apart for the seven spaces and print in grey (Okabe–Ito).
constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442"};

std::string number(double v) { return std::isfinite(v) ? fixed(v, 2) : "-"; }

std::string cell_id(const std::string& task, const CellResult& c) {
  std::string id = task + "_" + c.space + (c.rotation_frame == spaces::kDefaultRotationFrameName ? "" : "_" + c.rotation_frame) +
                   (c.camera == robot::mjcf::kEgoCamera ? "" : "_" + c.camera);
  std::replace(id.begin(), id.end(), ':', '_');
  return id;
}

// "L_E", "M_E @wrist": a cell within its task.
std::string space_label(const CellResult& c) {
  return c.space + (c.rotation_frame == spaces::kDefaultRotationFrameName ? "" : " " + c.rotation_frame) +
         (c.camera == robot::mjcf::kEgoCamera ? "" : " @" + c.camera);
}

// "pick_place L_E": as the study's progress names its stages.
std::string cell_title(const std::string& task, const CellResult& c) { return task + " " + space_label(c); }

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Each test video of a cell re-encoded into report/videos/; returns the
// page's path of each (relative to report/), in the cell's order. A copy is
// made again only when its source changed: report/videos/sources.json keeps
// each copy's source hash (FNV-1a), since a clone's file times say nothing.
// Where the source is gone (a clone without a run's videos) the copy stays.
std::vector<std::pair<const RolloutVideo*, std::string>> page_videos(const fs::path& study, const fs::path& report_dir,
                                                                   const std::string& id, const CellResult& c) {
  const fs::path manifest_file = report_dir / "videos" / "sources.json";
  nlohmann::ordered_json manifest =
      fs::exists(manifest_file) ? nlohmann::ordered_json::parse(base::read_text_file(manifest_file))
                                : nlohmann::ordered_json::object();
  const nlohmann::ordered_json before = manifest;
  std::vector<std::pair<const RolloutVideo*, std::string>> out;
  for (const RolloutVideo& v : c.videos) {
    const fs::path source = study / v.path;
    const std::string file = id + "_seed_" + std::to_string(v.seed) + ".mp4";
    const fs::path target = report_dir / "videos" / file;
    if (fs::exists(source)) {
      base::Fnv1a hash;
      hash.mix(base::read_text_file(source));
      const bool known = manifest.contains(file);
      // A copy from before the manifest is taken as made from today's source.
      if (!fs::exists(target) || (known && manifest[file] != hash.text())) {
        fs::create_directories(target.parent_path());
        sim::transcode_for_web(source, target);
      }
      manifest[file] = hash.text();
    }
    if (fs::exists(target)) out.emplace_back(&v, "videos/" + file);
  }
  if (manifest != before) base::write_file_atomically(manifest_file, manifest.dump(2) + "\n", true);
  return out;
}

const char* kStyle = R"(body{font:15px/1.45 system-ui,sans-serif;margin:0 auto;max-width:1100px;padding:0 1.5em 3em;color:#222}
h1{font-size:1.6em;margin-top:1.2em}h2{margin-top:2em;border-bottom:1px solid #ddd}h3{margin-top:1.4em}
table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #ddd;padding:.25em .6em;text-align:left}
th{background:#f4f4f4}td.n{text-align:right;font-variant-numeric:tabular-nums}.best{font-weight:bold}
.status{background:#fff4d6;padding:.6em 1em;border-left:4px solid #e6a700}
.gallery{display:flex;flex-wrap:wrap;gap:1em}.gallery figure{margin:0;width:330px}
video{width:330px;background:#000}figcaption{font-size:.85em;color:#444}
.ok{color:#007a3d}.fail{color:#b00020}pre{background:#f7f7f7;padding:.8em;overflow:auto;font-size:.85em}
svg{display:block;margin:.5em 0}svg text{font:12px system-ui,sans-serif}nav a{margin-right:1em})";

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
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

std::string svg_interval_chart(const std::vector<IntervalRow>& rows, const std::string& reference_name) {
  constexpr int kLabel = 190, kPlot = 520, kRow = 24, kTop = 10, kAxis = 34;
  const int height = kTop + kRow * static_cast<int>(rows.size()) + kAxis;
  const auto x = [&](double v) { return kLabel + std::clamp(v, 0.0, 1.0) * kPlot; };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kLabel + kPlot + 20 << "\" height=\"" << height
      << "\" role=\"img\">";
  for (int tick = 0; tick <= 10; tick += 2) {
    const double gx = x(tick / 10.0);
    svg << "<line x1=\"" << gx << "\" y1=\"" << kTop << "\" x2=\"" << gx << "\" y2=\"" << height - kAxis
        << "\" stroke=\"#e4e4e4\"/><text x=\"" << gx << "\" y=\"" << height - kAxis + 16
        << "\" text-anchor=\"middle\">" << fixed(tick / 10.0, 1) << "</text>";
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    const IntervalRow& r = rows[i];
    const double y = kTop + kRow * (i + 0.5);
    svg << "<text x=\"" << kLabel - 8 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">" << html_escape(r.label)
        << "</text><line x1=\"" << x(r.low) << "\" y1=\"" << y << "\" x2=\"" << x(r.high) << "\" y2=\"" << y
        << "\" stroke=\"#0072B2\" stroke-width=\"2\"/><circle cx=\"" << x(r.value) << "\" cy=\"" << y
        << "\" r=\"5\" fill=\"#0072B2\"><title>" << html_escape(r.label) << ": " << fixed(r.value, 2) << " ["
        << fixed(r.low, 2) << ", " << fixed(r.high, 2) << "]</title></circle>";
    if (std::isfinite(r.reference)) {
      svg << "<path d=\"M" << x(r.reference) << " " << y - 6 << " l6 6 l-6 6 l-6 -6 z\" fill=\"none\" stroke=\"#D55E00\""
          << " stroke-width=\"1.5\"><title>" << html_escape(reference_name) << ": " << fixed(r.reference, 2)
          << "</title></path>";
    }
  }
  const bool references = std::any_of(rows.begin(), rows.end(), [](const IntervalRow& r) { return std::isfinite(r.reference); });
  svg << "<text x=\"" << x(0.5) << "\" y=\"" << height - 4 << "\" text-anchor=\"middle\">success rate, 95 % interval"
      << (references && !reference_name.empty() ? "; \xE2\x97\x87 " + html_escape(reference_name) : "") << "</text></svg>";
  return svg.str();
}

std::string svg_xy_chart(const std::vector<Series>& series, const std::string& x_label, const std::string& y_label,
                         bool lines) {
  constexpr int kLeft = 50, kPlot = 460, kHeight = 260, kTop = 12, kBottom = 40, kLegend = 210;
  double x_min = INFINITY, x_max = -INFINITY;
  for (const Series& s : series) {
    for (double px : s.x) {
      x_min = std::min(x_min, px);
      x_max = std::max(x_max, px);
    }
  }
  if (!std::isfinite(x_min)) x_min = 0, x_max = 1;
  if (x_max - x_min < 1e-9) x_min -= 0.5, x_max += 0.5;
  const double pad = 0.05 * (x_max - x_min);
  x_min -= pad;
  x_max += pad;
  const auto x = [&](double v) { return kLeft + (v - x_min) / (x_max - x_min) * kPlot; };
  const auto y = [&](double v) { return kTop + (1.0 - std::clamp(v, 0.0, 1.0)) * (kHeight - kTop - kBottom); };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kLeft + kPlot + kLegend << "\" height=\"" << kHeight
      << "\" role=\"img\">";
  for (int tick = 0; tick <= 10; tick += 2) {
    svg << "<line x1=\"" << kLeft << "\" y1=\"" << y(tick / 10.0) << "\" x2=\"" << kLeft + kPlot << "\" y2=\""
        << y(tick / 10.0) << "\" stroke=\"#e4e4e4\"/><text x=\"" << kLeft - 6 << "\" y=\"" << y(tick / 10.0) + 4
        << "\" text-anchor=\"end\">" << fixed(tick / 10.0, 1) << "</text>";
  }
  for (int tick = 0; tick <= 4; ++tick) {
    const double v = x_min + pad + tick * (x_max - x_min - 2 * pad) / 4;
    svg << "<text x=\"" << x(v) << "\" y=\"" << kHeight - kBottom + 16 << "\" text-anchor=\"middle\">"
        << (std::abs(v - std::round(v)) < 1e-9 ? std::to_string(static_cast<long>(std::round(v))) : fixed(v, 2))
        << "</text>";
  }
  for (size_t i = 0; i < series.size(); ++i) {
    const Series& s = series[i];
    const char* colour = kColours[i % std::size(kColours)];
    const size_t n = std::min(s.x.size(), s.y.size());
    if (lines && n > 1) {
      svg << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"";
      for (size_t k = 0; k < n; ++k) svg << x(s.x[k]) << "," << y(s.y[k]) << " ";
      svg << "\"/>";
    }
    for (size_t k = 0; k < n; ++k) {
      svg << "<circle cx=\"" << x(s.x[k]) << "\" cy=\"" << y(s.y[k]) << "\" r=\"4\" fill=\"" << colour << "\"><title>"
          << html_escape(s.label) << ": " << fixed(s.x[k], 2) << ", " << fixed(s.y[k], 2) << "</title></circle>";
      if (!lines) {
        svg << "<text x=\"" << x(s.x[k]) + 6 << "\" y=\"" << y(s.y[k]) - 6 << "\">" << html_escape(s.label) << "</text>";
      }
    }
    if (lines) {
      const int ly = kTop + 16 * static_cast<int>(i) + 8;
      svg << "<line x1=\"" << kLeft + kPlot + 14 << "\" y1=\"" << ly << "\" x2=\"" << kLeft + kPlot + 34 << "\" y2=\"" << ly
          << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/><text x=\"" << kLeft + kPlot + 40 << "\" y=\"" << ly + 4
          << "\">" << html_escape(s.label) << "</text>";
    }
  }
  svg << "<text x=\"" << kLeft + kPlot / 2 << "\" y=\"" << kHeight - 6 << "\" text-anchor=\"middle\">" << html_escape(x_label)
      << "</text><text transform=\"translate(12," << (kHeight - kBottom) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << html_escape(y_label) << "</text></svg>";
  return svg.str();
}

fs::path write_report_page(const fs::path& study, const StudyReport& report) {
  const fs::path dir = study / "report";
  fs::create_directories(dir);
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << html_escape(report.title)
       << "</title><meta name=\"viewport\" content=\"width=device-width\"><style>" << kStyle << "</style></head><body>\n"
       << "<h1>" << html_escape(report.title) << "</h1>\n";
  if (!report.status.empty()) html << "<p class=\"status\">" << html_escape(report.status) << "</p>\n";
  html << "<p>" << html_escape(report.setup) << "</p>\n<nav><a href=\"#table-i\">Table I</a><a href=\"#curves\">Curves</a>"
       << "<a href=\"#frequency\">HFC</a><a href=\"#claims\">Claims</a><a href=\"#ablations\">Ablations</a>"
       << "<a href=\"#cells\">Cells</a><a href=\"#config\">Configuration</a></nav>\n";

  // Table I, with its intervals as a chart.
  html << "<h2 id=\"table-i\">Table I: test success at each cell's chosen checkpoint</h2>\n";
  for (const TaskResult& t : report.tasks) {
    const CellResult* best = best_cell(t);
    std::vector<IntervalRow> rows;
    html << "<h3>" << html_escape(t.task) << " (" << t.epochs << " epochs, " << t.demos << " demonstrations)</h3>\n"
         << "<table class=\"table-one\"><tr><th>Space</th><th>Camera</th><th>Chosen epoch</th><th>Success (95 % CI)</th>"
            "<th>Within 500 steps</th><th>Mean duration (steps)</th><th>Target in view</th><th>Paper</th></tr>\n";
    for (const CellResult& c : t.cells) {
      if (!c.test) continue;
      const EvalPoint& e = *c.test;
      html << "<tr data-task=\"" << html_escape(t.task) << "\" data-space=\"" << html_escape(c.space) << "\" data-camera=\""
           << html_escape(c.camera) << "\"><td><a href=\"#cell-" << cell_id(t.task, c) << "\">" << html_escape(c.space)
           << "</a></td><td>" << html_escape(c.camera) << "</td><td class=\"n\">" << e.epoch << "</td><td class=\"n success"
           << (best == &c ? " best" : "") << "\">" << success_text(e) << "</td><td class=\"n\">" << number(e.success_paper_limit)
           << "</td><td class=\"n\">" << (e.success > 0 ? fixed(e.duration_mean, 1) : "-") << "</td><td class=\"n\">"
           << number(e.target_in_view) << "</td><td class=\"n\">" << number(paper_success(t.task, c.space)) << "</td></tr>\n";
      rows.push_back({space_label(c), e.success, e.ci_low, e.ci_high, paper_success(t.task, c.space)});
    }
    html << "</table>\n" << svg_interval_chart(rows, "the paper") << "\n";
  }

  html << "<h2 id=\"curves\">Success versus training epochs</h2>\n<p>"
       << (report.seeds.validated() ? "On the validation seeds, which choose each cell's checkpoint."
                                    : "On the test seeds (this study has no validation seeds).")
       << "</p>\n";
  for (const TaskResult& t : report.tasks) {
    std::vector<Series> curves;
    for (const CellResult& c : t.cells) {
      Series s{space_label(c), {}, {}};
      for (const EvalPoint& e : c.evals) {
        s.x.push_back(e.epoch);
        s.y.push_back(e.success);
      }
      if (!s.x.empty()) curves.push_back(s);
    }
    html << "<h3>" << html_escape(t.task) << "</h3>\n" << svg_xy_chart(curves, "epoch", "success rate", true) << "\n";
  }

  html << "<h2 id=\"frequency\">High-frequency content against success</h2>\n";
  for (const TaskResult& t : report.tasks) {
    std::vector<Series> points;
    for (const CellResult& c : t.cells) {
      if (c.test && std::isfinite(c.hfc)) points.push_back({space_label(c), {c.hfc}, {c.test->success}});
    }
    if (points.empty()) continue;
    html << "<h3>" << html_escape(t.task) << "</h3>\n" << svg_xy_chart(points, "HFC", "test success rate", false);
    if (!t.heatmap.empty()) {
      const fs::path heatmap = study / t.heatmap;
      if (fs::exists(heatmap)) {
        fs::copy_file(heatmap, dir / ("heatmap_" + t.task + ".png"), fs::copy_options::overwrite_existing);
        html << "<img src=\"heatmap_" << html_escape(t.task) << ".png\" alt=\"frequency heatmap, " << html_escape(t.task)
             << "\" width=\"640\">\n";
      }
    }
  }

  std::vector<Claim> claims;
  for (const TaskResult& t : report.tasks) {
    for (Claim& c : test_claims(t)) claims.push_back(std::move(c));
  }
  html << "<h2 id=\"claims\">The paper's claims, tested</h2>\n";
  if (claims.empty()) {
    html << "<p>No claim can be tested yet: they need the cells' test evaluations.</p>\n";
  } else {
    html << "<p>A claim holds when its 95 % interval excludes 0 in the paper's direction, is contradicted when it "
            "excludes 0 the other way, and is not shown otherwise (REPORT.md says how each interval is made).</p>\n"
            "<table class=\"claims\"><tr><th>Task</th><th>Claim</th><th>Comparison</th><th>Estimate (95 % CI)</th>"
            "<th>Interval</th><th>Verdict</th></tr>\n";
    for (const Claim& c : claims) {
      html << "<tr><td>" << html_escape(c.task) << "</td><td>" << html_escape(c.claim) << "</td><td>"
           << html_escape(c.comparison) << "</td><td class=\"n\">"
           << signed_interval(c.shown, c.shown_low, c.shown_high) << "</td><td>" << html_escape(c.interval)
           << "</td><td>" << html_escape(to_string(c.verdict)) << "</td></tr>\n";
    }
    html << "</table>\n";
  }

  html << "<h2 id=\"ablations\">Ablations</h2>\n";
  bool any_ablation = false;
  for (const TaskResult& t : report.tasks) {
    for (const CellResult& c : t.cells) {
      if (!c.test || (c.ablated.empty() && c.held.empty())) continue;
      if (!any_ablation) {
        html << "<p>Each cell's chosen checkpoint on the same test seeds with one thing changed; the difference from "
                "its own success has Newcombe's paired 95 % interval. REPORT.md says what each can and cannot show.</p>\n";
      }
      any_ablation = true;
      std::vector<IntervalRow> rows{{"own", c.test->success, c.test->ci_low, c.test->ci_high}};
      html << "<h3>" << html_escape(cell_title(t.task, c)) << "</h3>\n<table class=\"ablations\"><tr><th>Change</th>"
              "<th>Success (95 % CI)</th><th>Difference from its own</th></tr>\n";
      const auto row = [&](const std::string& name, const EvalPoint& e) {
        html << "<tr data-ablation=\"" << html_escape(name) << "\"><td>" << html_escape(name) << "</td><td class=\"n\">"
             << success_text(e) << "</td><td class=\"n\">" << signed_interval(ablation_difference(*c.test, e))
             << "</td></tr>\n";
        rows.push_back({name, e.success, e.ci_low, e.ci_high});
      };
      for (const AblatedEval& a : c.ablated) row(a.name, a.eval);
      for (const HeldViewpoint& h : c.held) row("held after " + fixed(h.hold_after_s, 1) + " s", h.eval);
      html << "</table>\n" << svg_interval_chart(rows) << "\n";
    }
  }
  if (!any_ablation) html << "<p>This study ran no ablations.</p>\n";

  html << "<h2 id=\"cells\">Cells</h2>\n";
  for (const TaskResult& t : report.tasks) {
    for (const CellResult& c : t.cells) {
      const std::string id = cell_id(t.task, c);
      html << "<section id=\"cell-" << id << "\"><h3>" << html_escape(cell_title(t.task, c)) << "</h3>\n";
      if (c.test) {
        html << "<p>Chosen epoch " << c.test->epoch << "; test success " << success_text(*c.test) << " over "
             << c.test->episodes << " rollouts";
        if (c.chosen && report.seeds.validated()) html << "; validation success " << success_text(*c.chosen);
        html << ".</p>\n";
      } else {
        html << "<p>Not yet evaluated on the test seeds.</p>\n";
      }
      const auto videos = page_videos(study, dir, id, c);
      if (!videos.empty()) {
        html << "<div class=\"gallery\">\n";
        for (const auto& [video, path] : videos) {
          const RolloutVideo& v = *video;
          html << "<figure><video controls muted preload=\"metadata\" src=\"" << html_escape(path)
               << "\"></video><figcaption>seed " << v.seed << " · <span class=\"" << (v.success ? "ok\">success" : "fail\">failure")
               << "</span> · " << v.steps << " steps (" << fixed(v.steps / sim::kControlHz, 1) << " s) · target in view "
               << number(v.target_in_view) << "</figcaption></figure>\n";
        }
        html << "</div>\n";
      }
      std::vector<std::pair<std::string, double>> stages;
      const std::string prefix = cell_title(t.task, c) + " ";
      for (const auto& [stage, seconds] : report.timings) {
        if (stage.rfind(prefix, 0) == 0) stages.push_back({stage, seconds});
      }
      if (!stages.empty()) {
        html << "<details><summary>Timings</summary><table>";
        for (const auto& [stage, seconds] : stages) {
          html << "<tr><td>" << html_escape(stage) << "</td><td class=\"n\">" << fixed(seconds, 0) << " s</td></tr>";
        }
        html << "</table></details>\n";
      }
      if (!c.run.empty() && fs::exists(study / c.run / "config.yaml")) {
        html << "<details><summary>Policy configuration</summary><pre>" << html_escape(read_file(study / c.run / "config.yaml"))
             << "</pre></details>\n";
      }
      html << "</section>\n";
    }
  }

  html << "<h2 id=\"config\">Configuration</h2>\n<p>Reproduce with <code>" << html_escape(report.rerun) << "</code>.</p>\n<pre>"
       << html_escape(report.config_yaml) << "</pre>\n";
  if (!report.provenance.empty()) html << "<h3>Binary</h3><pre>" << html_escape(report.provenance) << "</pre>\n";
  html << "</body></html>\n";
  base::write_file_atomically(dir / "index.html", html.str(), /*force=*/true);
  return dir / "index.html";
}

}  // namespace lookat::analysis
