// lookat browse (browse.h).
#include "view/browse.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "base/atomic_file.h"
#include "data/dataset.h"
#include "sim/media.h"
#include "sim/world.h"
#include "spaces/spaces.h"
#include "view/episode_frames.h"
#include "view/playback.h"

namespace lookat::view {
namespace fs = std::filesystem;
namespace {

// Four decimals are finer than a plot shows and keep an episode's script small.
double rounded(double v) { return std::isfinite(v) ? std::round(v * 1e4) / 1e4 : 0.0; }

nlohmann::json rows_in_space(const spaces::Space& space, const robot::RobotModel& model,
                             const std::vector<robot::Config>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const robot::Config& c : rows) {
    const Eigen::VectorXd x = spaces::encode(space, model, c);
    nlohmann::json row = nlohmann::json::array();
    for (int d = 0; d < x.size(); ++d) row.push_back(rounded(x[d]));
    out.push_back(row);
  }
  return out;
}

// The policy's frame_stride, where the rollouts' file says it (each predicted
// action spans that many control steps); 1 otherwise.
int chunk_stride(const data::DatasetInfo& info) {
  try {
    const nlohmann::json args = nlohmann::json::parse(info.env_args);
    return args.at("env_kwargs").value("frame_stride", 1);
  } catch (const std::exception&) {
    return 1;
  }
}

// One episode: its video (the camera's view beside the overview, posed again
// from the recorded states where no images were recorded) and its script.
void write_episode(const data::DatasetReader& reader, int index, const spaces::Space& space,
                   const robot::RobotModel& model, const fs::path& out) {
  const data::DatasetInfo& info = reader.info();
  const data::Episode e = reader.episode(index, /*images=*/true);
  EpisodeFrames frames(info.task, info.camera, e, model);
  std::vector<double> in_view;
  {
    sim::Mp4Writer video(out / "videos" / ("ep_" + std::to_string(index) + ".mp4"), info.control_hz, /*crf=*/30);
    for (int t = 0; t < e.length(); ++t) {
      in_view.push_back(frames.target_visible_fraction(t) >= sim::kTargetInViewFraction ? 1.0 : 0.0);
      video.add(frames.side_by_side(t));
    }
    video.finish();
  }
  nlohmann::json gripper = nlohmann::json::array();
  for (const robot::Config& q : e.qpos) gripper.push_back(rounded(q[robot::kGripper]));
  nlohmann::json d = {{"index", index},
                      {"seed", e.seed},
                      {"success", e.success},
                      {"source", e.source},
                      {"steps", e.length()},
                      {"fps", info.control_hz},
                      {"space", std::string(space.name)},
                      {"labels", spaces::labels(space)},
                      {"state", rows_in_space(space, model, e.qpos)},
                      {"action", rows_in_space(space, model, e.actions)},
                      {"gripper", gripper},
                      {"target_in_view", in_view},
                      {"camera", info.camera}};
  if (!e.chunks.empty() && e.chunks.space == space.name) {
    nlohmann::json actions = nlohmann::json::array();
    for (double v : e.chunks.actions) actions.push_back(rounded(v));
    d["chunks"] = {{"steps", e.chunks.steps}, {"horizon", e.chunks.horizon}, {"dim", e.chunks.dim},
                   {"stride", chunk_stride(info)}, {"actions", actions}};
  }
  base::write_file_atomically(out / "episodes" / ("ep_" + std::to_string(index) + ".js"),
                              "lookat_episode(" + d.dump() + ");\n", /*force=*/true);
}

// The page: the list of episodes, the video, the scrubber and the plots,
// drawn by the script below from the picked episode's data.
const char* kPage = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>lookat browse</title>
<meta name="viewport" content="width=device-width">
<style>
body{font:14px/1.4 system-ui,sans-serif;margin:0;display:flex;height:100vh;color:#222}
#list{width:230px;overflow:auto;border-right:1px solid #ddd;margin:0;padding:0;list-style:none}
#list li{padding:.35em .7em;cursor:pointer;border-bottom:1px solid #f0f0f0}#list li.on{background:#e8f0fb}
.ok{color:#007a3d}.fail{color:#b00020}main{flex:1;overflow:auto;padding:.8em 1.2em}
video{max-width:100%;background:#000;display:block}#controls{margin:.5em 0;display:flex;gap:.8em;align-items:center}
#scrub{flex:1}svg{display:block}svg text{font:11px system-ui,sans-serif}h1{font-size:1.2em;margin:.2em 0 .5em}
</style></head><body>
<ul id="list"></ul>
<main><h1 id="title">Pick an episode</h1>
<video id="video" muted playsinline></video>
<div id="controls"><button id="play" type="button">Play</button><input id="scrub" type="range" min="0" value="0">
<span id="clock">0 / 0</span></div>
<div id="plots"></div></main>
<script>
const MANIFEST = __MANIFEST__;
const cache = {}; let pending = null, current = null;
const list = document.getElementById('list'), video = document.getElementById('video');
const scrub = document.getElementById('scrub'), clock = document.getElementById('clock');
const play = document.getElementById('play'), plots = document.getElementById('plots');
document.title = MANIFEST.title;
MANIFEST.episodes.forEach(ep => {
  const li = document.createElement('li');
  li.id = 'ep-' + ep.index;
  li.innerHTML = `#${ep.index} seed ${ep.seed} <span class="${ep.success ? 'ok' : 'fail'}">${ep.success ? 'success' : 'failure'}</span> ${ep.steps} steps`;
  li.onclick = () => pick(ep.index);
  list.appendChild(li);
});
function pick(i) {
  pending = i;
  [...list.children].forEach(li => li.classList.toggle('on', li.id === 'ep-' + i));
  if (cache[i]) return show(cache[i]);
  const s = document.createElement('script');
  s.src = 'episodes/ep_' + i + '.js';
  s.onerror = () => { document.getElementById('title').textContent = 'episode ' + i + ' could not be loaded'; };
  document.head.appendChild(s);
}
window.lookat_episode = d => { cache[d.index] = d; if (pending === d.index) show(d); };
const NS = 'http://www.w3.org/2000/svg', W = 860, ROW = 46, LEFT = 130;
function el(name, attrs, parent) {
  const e = document.createElementNS(NS, name);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
function series(svg, values, top, lo, hi, steps, colour, dash, xs) {
  const span = hi - lo || 1;
  const pts = values.map((v, k) => {
    const x = LEFT + (xs ? xs[k] : k) / Math.max(1, steps - 1) * (W - LEFT - 10);
    return x.toFixed(1) + ',' + (top + ROW - 6 - (v - lo) / span * (ROW - 12)).toFixed(1);
  }).join(' ');
  el('polyline', {points: pts, fill: 'none', stroke: colour, 'stroke-width': 1.3, 'stroke-dasharray': dash || ''}, svg);
}
function show(d) {
  current = d;
  document.getElementById('title').textContent =
    `episode ${d.index} · seed ${d.seed} · ${d.source} · ${d.success ? 'success' : 'failure'} · ${d.steps} steps at ${d.fps} Hz · ${d.space} · camera ${d.camera}`;
  video.src = 'videos/ep_' + d.index + '.mp4';
  scrub.max = d.steps - 1; scrub.value = 0;
  plots.innerHTML = '';
  const rows = d.labels.map((label, j) => ({label, state: d.state.map(r => r[j]), action: d.action.map(r => r[j]), j}));
  rows.push({label: 'gripper (m)', state: d.gripper});
  rows.push({label: 'target in view', state: d.target_in_view, lo: 0, hi: 1});
  const svg = el('svg', {width: W, height: ROW * rows.length + 20, id: 'plot'}, plots);
  rows.forEach((r, i) => {
    const top = i * ROW;
    let values = r.state.concat(r.action || []);
    const lo = r.lo ?? Math.min(...values), hi = r.hi ?? Math.max(...values);
    el('text', {x: 4, y: top + ROW / 2 + 4}, svg).textContent = r.label;
    el('text', {x: LEFT - 4, y: top + 12, 'text-anchor': 'end', fill: '#888'}, svg).textContent = (+hi).toPrecision(3);
    el('text', {x: LEFT - 4, y: top + ROW - 4, 'text-anchor': 'end', fill: '#888'}, svg).textContent = (+lo).toPrecision(3);
    el('line', {x1: LEFT, x2: W - 10, y1: top + ROW - 2, y2: top + ROW - 2, stroke: '#eee'}, svg);
    series(svg, r.state, top, lo, hi, d.steps, '#0072B2');
    if (r.action) series(svg, r.action, top, lo, hi, d.steps, '#D55E00', '3 2');
    if (d.chunks && r.j !== undefined) {
      const c = d.chunks;
      c.steps.forEach((s, k) => {
        const xs = [], vs = [];
        for (let h = 0; h < c.horizon; ++h) {
          xs.push(Math.min(d.steps - 1, s + (h + 1) * c.stride));
          vs.push(c.actions[(k * c.horizon + h) * c.dim + r.j]);
        }
        series(svg, vs, top, lo, hi, d.steps, 'rgba(0,158,115,0.45)', '', xs);
      });
    }
  });
  el('text', {x: LEFT, y: ROW * rows.length + 14}, svg).textContent =
    'blue: state, orange dashed: commanded action' + (d.chunks ? ', green: the predicted chunks' : '') + ' (each row on its own scale)';
  el('line', {id: 'cursor', x1: LEFT, x2: LEFT, y1: 0, y2: ROW * rows.length, stroke: '#000', 'stroke-width': 1}, svg);
  moveTo(0);
}
function moveTo(frame) {
  if (!current) return;
  const x = LEFT + frame / Math.max(1, current.steps - 1) * (W - LEFT - 10);
  const cursor = document.getElementById('cursor');
  cursor.setAttribute('x1', x); cursor.setAttribute('x2', x);
  scrub.value = frame;
  clock.textContent = `${frame} / ${current.steps - 1}`;
}
video.addEventListener('timeupdate', () => current && moveTo(Math.min(current.steps - 1, Math.round(video.currentTime * current.fps))));
scrub.addEventListener('input', () => { if (current) { video.currentTime = scrub.value / current.fps; moveTo(+scrub.value); } });
play.onclick = () => { if (video.paused) video.play(); else video.pause(); };
video.addEventListener('play', () => play.textContent = 'Pause');
video.addEventListener('pause', () => play.textContent = 'Play');
if (MANIFEST.episodes.length) pick(MANIFEST.episodes[0].index);
</script></body></html>
)HTML";

}  // namespace

fs::path browse(const BrowseOptions& o, const std::function<void(const BrowseProgress&)>& on_episode,
                const std::function<bool()>& stop) {
  const robot::RobotModel& model = robot::required(o.model, "lookat browse");
  const fs::path file = find_dataset(o.source);
  if (o.out.empty()) throw std::invalid_argument("--out names the page's folder");
  if (fs::exists(o.out / "index.html")) {
    if (!o.force) throw std::runtime_error((o.out / "index.html").string() + " already exists; pass --force to write it again");
    fs::remove_all(o.out / "episodes");
    fs::remove_all(o.out / "videos");
    fs::remove(o.out / "index.html");
  }
  const data::DatasetReader reader(file);
  const data::DatasetInfo& info = reader.info();
  if (o.episodes < 0) throw std::invalid_argument("--episodes must not be negative");
  const int n = o.episodes == 0 ? info.num_demos : std::min(o.episodes, info.num_demos);
  std::string space_name = o.space;
  if (space_name.empty()) {
    space_name = "L_E";
    if (info.num_demos > 0) {
      const data::Episode first = reader.episode(0, /*images=*/false);
      if (!first.chunks.empty()) space_name = first.chunks.space;
    }
  }
  const spaces::Space& space = spaces::by_name(space_name);
  fs::create_directories(o.out / "episodes");
  fs::create_directories(o.out / "videos");
  nlohmann::json episodes = nlohmann::json::array();
  BrowseProgress progress{0, n, 0};
  for (int i = 0; i < n; ++i) {
    if (stop()) return {};
    const data::Episode e = reader.episode(i, /*images=*/false);
    episodes.push_back({{"index", i}, {"seed", e.seed}, {"success", e.success}, {"steps", e.length()}, {"source", e.source}});
    // The script is written after the video: an episode with its script is complete.
    const bool done = fs::exists(o.out / "episodes" / ("ep_" + std::to_string(i) + ".js")) &&
                      fs::exists(o.out / "videos" / ("ep_" + std::to_string(i) + ".mp4"));
    if (done) {
      ++progress.reused;
    } else {
      write_episode(reader, i, space, model, o.out);
    }
    ++progress.done;
    on_episode(progress);
  }
  const nlohmann::json manifest = {{"title", "lookat browse: " + file.filename().string() + " (" + info.task + ")"},
                                   {"task", info.task},
                                   {"episodes", episodes}};
  std::string page = kPage;
  const std::string marker = "__MANIFEST__";
  // In a script element: "</" must not end it early.
  std::string json = manifest.dump();
  for (size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 2)) json.replace(at, 2, "<\\/");
  page.replace(page.find(marker), marker.size(), json);
  base::write_file_atomically(o.out / "index.html", page, /*force=*/true);
  return o.out / "index.html";
}

}  // namespace lookat::view
