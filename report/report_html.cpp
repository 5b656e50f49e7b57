#include "report/report_html.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "render/core/error.h"
#include "render/io/image_io.h"
#include "report/svg_plot.h"

namespace kiln::cli {

namespace {

std::string base64(const void* data, size_t n) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* b = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    const uint32_t v = uint32_t(b[i]) << 16 | (i + 1 < n ? uint32_t(b[i + 1]) << 8 : 0) |
                       (i + 2 < n ? uint32_t(b[i + 2]) : 0);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < n ? t[(v >> 6) & 63] : '=';
    out += i + 2 < n ? t[v & 63] : '=';
  }
  return out;
}

std::string jsString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      o += std::string("\\") + c;
    else if (c == '<')
      o += "\\u003c";
    else if (c >= 0 && c < 0x20)
      o += ' ';
    else
      o += c;
  }
  return o + "\"";
}

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// The page's behaviour: decoding, tone mapping, error maps, zoom/pan, flip,
// crops. Reads `KILN` (dimensions, images, crop) defined before it.
const char* kScript = R"JS(
"use strict";
function decode(b64) {
  const bin = atob(b64), bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new Float32Array(bytes.buffer);
}
const W = KILN.width, H = KILN.height, ref = decode(KILN.reference);
const imgs = KILN.images.map(m => Object.assign({}, m, {px: decode(m.data)}));
const all = [{name: "reference", px: ref, isRef: true}].concat(imgs);
const fit = Math.min(320 / W, 320 / H);
// Panes take the image's aspect ratio, so a wide image fills its pane.
function sizeBox(box, k) {
  box.style.width = Math.round(k * W * fit) + "px";
  box.style.height = Math.round(k * H * fit) + "px";
}
const view = {s: fit, tx: 0, ty: 0};
let exposure = 0, errScale = -2, picks = [0, 1], turn = 0, flipShow = 0;
function srgb(v) {
  v = v <= 0 ? 0 : v < 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055;
  return Math.max(0, Math.min(255, Math.round(v * 255)));
}
// A perceptual ramp (dark blue, purple, orange, yellow) for log10 error.
const ramp = [[0, 0, 4], [60, 15, 112], [140, 41, 129], [222, 73, 104], [252, 166, 54], [252, 253, 191]];
function rampColor(t) {
  t = Math.max(0, Math.min(1, t)) * (ramp.length - 1);
  const i = Math.min(ramp.length - 2, Math.floor(t)), f = t - i;
  return ramp[i].map((c, k) => c + f * (ramp[i + 1][k] - c));
}
function drawImage(canvas, px) {
  const ctx = canvas.getContext("2d"), id = ctx.createImageData(W, H), k = Math.pow(2, exposure);
  for (let i = 0; i < W * H; ++i) {
    for (let c = 0; c < 3; ++c) id.data[4 * i + c] = srgb(px[3 * i + c] * k);
    id.data[4 * i + 3] = 255;
  }
  ctx.putImageData(id, 0, 0);
}
function drawError(canvas, px) {
  const ctx = canvas.getContext("2d"), id = ctx.createImageData(W, H);
  for (let i = 0; i < W * H; ++i) {
    let e = 0;
    for (let c = 0; c < 3; ++c) {
      const r = ref[3 * i + c], d = px[3 * i + c] - r;
      e += d * d / (r * r + 0.01) / 3;
    }
    // log10 relative squared error over [errScale - 4, errScale + 2].
    const col = rampColor((Math.log10(Math.max(e, 1e-12)) - errScale + 4) / 6);
    for (let c = 0; c < 3; ++c) id.data[4 * i + c] = col[c];
    id.data[4 * i + 3] = 255;
  }
  ctx.putImageData(id, 0, 0);
}
function makeCanvas() {
  const c = document.createElement("canvas");
  c.width = W;
  c.height = H;
  c.className = "view";
  return c;
}
const panels = [];
const grid = document.getElementById("grid");
all.forEach((m, i) => {
  const div = document.createElement("div");
  div.className = "panel";
  const title = document.createElement("div");
  title.className = "title";
  title.textContent = m.isRef ? "reference (whole image)" :
      m.name + " \u2014 " + (m.seconds == null ? "?" : m.seconds.toFixed(2)) + " s, " +
      (m.spp == null ? "?" : m.spp) + " spp, whole-image relMSE " + (m.relmse == null ? "?" : m.relmse.toPrecision(3));
  div.appendChild(title);
  const box = document.createElement("div");
  box.className = "box";
  sizeBox(box, 1);
  const c = makeCanvas();
  box.appendChild(c);
  div.appendChild(box);
  let e = null;
  if (!m.isRef) {
    const ebox = document.createElement("div");
    ebox.className = "box";
    e = makeCanvas();
    ebox.appendChild(e);
    div.appendChild(ebox);
  }
  grid.appendChild(div);
  panels.push({m, c, e, div});
  attachView(box, i);
});
const flipCanvas = makeCanvas();
const flipBox = document.getElementById("flipbox");
flipBox.appendChild(flipCanvas);
sizeBox(flipBox, 2);
attachView(flipBox, -1, 2);
// The flip pane is twice the size of the others and shows the same view.
function applyView() {
  const t = k => "translate(" + k * view.tx + "px," + k * view.ty + "px) scale(" + k * view.s + ")";
  document.querySelectorAll("canvas.view").forEach(c => c.style.transform = t(c === flipCanvas ? 2 : 1));
}
// k: the pane's scale against the others (its mouse moves count 1/k).
function attachView(box, index, k = 1) {
  let drag = null, moved = false;
  box.addEventListener("wheel", ev => {
    ev.preventDefault();
    const r = box.getBoundingClientRect(), mx = (ev.clientX - r.left) / k, my = (ev.clientY - r.top) / k;
    const f = Math.exp(-ev.deltaY * 0.0015), s = Math.max(0.25, Math.min(64, view.s * f));
    view.tx = mx - (mx - view.tx) * s / view.s;
    view.ty = my - (my - view.ty) * s / view.s;
    view.s = s;
    applyView();
  }, {passive: false});
  box.addEventListener("mousedown", ev => { drag = [ev.clientX, ev.clientY]; moved = false; });
  window.addEventListener("mousemove", ev => {
    if (!drag) return;
    view.tx += (ev.clientX - drag[0]) / k;
    view.ty += (ev.clientY - drag[1]) / k;
    moved = moved || Math.abs(ev.clientX - drag[0]) + Math.abs(ev.clientY - drag[1]) > 0;
    drag = [ev.clientX, ev.clientY];
    applyView();
  });
  window.addEventListener("mouseup", () => {
    if (drag && !moved && index >= 0) pick(index);
    drag = null;
  });
}
function pick(i) {
  picks[turn] = i;
  turn ^= 1;
  refreshFlip();
}
function refreshFlip() {
  panels.forEach((p, i) => p.div.classList.toggle("picked", picks.includes(i)));
  const shown = panels[picks[flipShow]];
  drawImage(flipCanvas, shown.m.px);
  document.getElementById("fliplabel").textContent =
      "showing " + (flipShow ? "B" : "A") + ": " + shown.m.name + "  (A: " + panels[picks[0]].m.name +
      ", B: " + panels[picks[1]].m.name + "; press F or space to flip)";
}
function flip() { flipShow ^= 1; refreshFlip(); }
document.addEventListener("keydown", ev => {
  if (ev.key === "f" || ev.key === "F" || ev.key === " ") { ev.preventDefault(); flip(); }
});
document.getElementById("flipbutton").addEventListener("click", flip);
let timer = null;
document.getElementById("autoflip").addEventListener("change", ev => {
  if (timer) clearInterval(timer);
  timer = ev.target.checked ? setInterval(flip, 700) : null;
});
// Each crop enlarged, one row per crop; a crop's labels give its own relMSE.
function drawCrops() {
  const crops = document.getElementById("crops");
  crops.innerHTML = "";
  KILN.crops.forEach(cr => {
    const row = document.createElement("div");
    const head = document.createElement("div");
    head.className = "crophead";
    head.textContent = cr.label + ": pixels " + cr.x + "," + cr.y + ", " + cr.w + "\u00d7" + cr.h;
    row.appendChild(head);
    const z = Math.max(1, Math.floor(192 / Math.max(cr.w, cr.h)));
    panels.forEach((p, i) => {
      const d = document.createElement("div");
      d.className = "crop";
      const c = document.createElement("canvas");
      c.width = cr.w * z;
      c.height = cr.h * z;
      const ctx = c.getContext("2d");
      ctx.imageSmoothingEnabled = false;
      ctx.drawImage(p.c, cr.x, cr.y, cr.w, cr.h, 0, 0, cr.w * z, cr.h * z);
      const t = document.createElement("div");
      t.textContent = p.m.isRef ? "reference (crop)" :
          p.m.name + ": crop relMSE " + (cr.relmse[i - 1] == null ? "?" : cr.relmse[i - 1].toPrecision(3));
      d.appendChild(t);
      d.appendChild(c);
      row.appendChild(d);
    });
    crops.appendChild(row);
  });
}
function drawAll() {
  panels.forEach(p => {
    drawImage(p.c, p.m.px);
    if (p.e) drawError(p.e, p.m.px);
  });
  refreshFlip();
  drawCrops();
}
document.getElementById("exposure").addEventListener("input", ev => {
  exposure = parseFloat(ev.target.value);
  document.getElementById("ev").textContent = exposure.toFixed(2);
  drawAll();
});
document.getElementById("errscale").addEventListener("input", ev => {
  errScale = parseFloat(ev.target.value);
  document.getElementById("errlabel").textContent = "1e" + errScale;
  drawAll();
});
document.getElementById("reset").addEventListener("click", () => {
  view.s = fit; view.tx = 0; view.ty = 0; applyView();
});
drawAll();
applyView();
document.getElementById("status").textContent = "loaded " + panels.length + " images";
window.kilnLoaded = panels.length;
)JS";

const char* kStyle = R"CSS(
body { font-family: sans-serif; margin: 16px; background: #fafafa; color: #222; }
#controls { margin: 8px 0; } #status { color: #666; font-size: 12px; }
#grid { display: flex; flex-wrap: wrap; gap: 12px; }
.panel { border: 2px solid transparent; padding: 4px; background: #fff; }
.panel.picked { border-color: #1f77b4; }
.title { font-size: 12px; margin-bottom: 4px; max-width: 400px; }
.box { overflow: hidden; position: relative; cursor: grab;
       background: #333; margin-bottom: 4px; }
canvas.view { transform-origin: 0 0; image-rendering: pixelated; position: absolute; left: 0; top: 0; }
.crophead { font-size: 13px; margin: 8px 0 2px; }
.crop { display: inline-block; margin: 4px; font-size: 12px; }
.crop canvas { image-rendering: pixelated; display: block; }
table { border-collapse: collapse; font-size: 13px; } td, th { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
td:first-child, th:first-child { text-align: left; }
)CSS";

}  // namespace

namespace {

struct ShownCrop {
  CropWindow at;
  std::string label;
  std::vector<double> relmse;  // per image, on the crop
};

// The user's crop, then the windows where the images differ most.
std::vector<ShownCrop> shownCrops(const ReportData& d) {
  std::vector<CropWindow> windows;
  std::vector<std::string> labels;
  if (d.userCrop.w > 0) windows.push_back(d.userCrop), labels.push_back("--crop");
  std::vector<const RGBImage*> images;
  for (const ReportImage& im : d.images) images.push_back(&im.image);
  const int side = defaultCropSide(d.reference.width, d.reference.height);
  int k = 0;
  for (const CropWindow& c : largestDifferences(d.reference, images, d.differenceCrops, side))
    windows.push_back(c), labels.push_back("largest difference " + std::to_string(++k));
  std::vector<ShownCrop> out;
  for (size_t i = 0; i < windows.size(); ++i) {
    const CropWindow& c = windows[i];
    ShownCrop s{c, labels[i], {}};
    const RGBImage r = crop(d.reference, c.x, c.y, c.w, c.h);
    for (const ReportImage& im : d.images)
      s.relmse.push_back(relMSE(crop(im.image, c.x, c.y, c.w, c.h), r));
    out.push_back(std::move(s));
  }
  return out;
}

std::string cropsJson(const std::vector<ShownCrop>& crops) {
  std::ostringstream o;
  o << "[";
  for (size_t i = 0; i < crops.size(); ++i) {
    const ShownCrop& c = crops[i];
    o << (i ? ",\n" : "") << "{x: " << c.at.x << ", y: " << c.at.y << ", w: " << c.at.w
      << ", h: " << c.at.h << ", label: " << jsString(c.label) << ", relmse: [";
    for (size_t k = 0; k < c.relmse.size(); ++k) o << (k ? ", " : "") << number(c.relmse[k]);
    o << "]}";
  }
  return o.str() + "]";
}

std::string pageHead(const ReportData& d) {
  std::ostringstream o;
  o << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>" << escapeXml(d.title)
    << "</title><style>" << kStyle << "</style></head><body>\n<h1>" << escapeXml(d.title)
    << "</h1>\n<div id=\"controls\">exposure <input type=\"range\" id=\"exposure\" min=\"-8\" "
       "max=\"8\" step=\"0.25\" value=\"0\"> <span id=\"ev\">0.00</span> EV &middot; error maps "
       "centred on <input type=\"range\" id=\"errscale\" min=\"-6\" max=\"1\" step=\"0.5\" "
       "value=\"-2\"> <span id=\"errlabel\">1e-2</span> (relative squared error, log scale) "
       "&middot; wheel: zoom, drag: pan (all views together), click: pick A/B &middot; <button "
       "id=\"reset\">reset view</button></div>\n<div id=\"status\">loading</div>\n<div "
       "id=\"grid\"></div>\n<h2>Flip</h2><div><button id=\"flipbutton\">flip A/B</button> "
       "<label><input type=\"checkbox\" id=\"autoflip\"> flip every 0.7 s</label> <span "
       "id=\"fliplabel\"></span></div><div class=\"box\" id=\"flipbox\"></div>\n"
       "<h2>Crops</h2><div>Enlarged; each label's relMSE is the crop's own.</div>"
       "<div id=\"crops\"></div>\n";
  return o.str();
}

void metricsTable(std::ostringstream& o, const ReportData& d) {
  o << "<h2>Metrics, ";
  if (d.metricsOnCrop)
    o << "on the crop " << d.userCrop.x << "," << d.userCrop.y << " " << d.userCrop.w << "&times;"
      << d.userCrop.h << " only";
  else
    o << "whole image";
  o << "</h2>\n<table><tr><th>image</th><th>seconds</th><th>spp</th>";
  for (const auto& m : d.metricNames) o << "<th>" << escapeXml(m) << "</th>";
  o << "</tr>\n";
  for (const ReportImage& im : d.images) {
    o << "<tr><td>" << escapeXml(im.name) << "</td><td>" << number(im.seconds) << "</td><td>"
      << number(im.spp) << "</td>";
    for (double v : im.metrics) o << "<td>" << number(v) << "</td>";
    o << "</tr>\n";
  }
  o << "</table>\n" << d.extraHtml << "\n";
}

// The plot people look at first: each image's whole-image error against its time.
void timePlot(std::ostringstream& o, const ReportData& d, const std::vector<double>& whole) {
  std::vector<std::string> labels;
  std::vector<double> xs, ys;
  for (size_t i = 0; i < d.images.size(); ++i)
    if (std::isfinite(d.images[i].seconds) && d.images[i].seconds > 0 && whole[i] > 0) {
      labels.push_back(d.images[i].name);
      xs.push_back(d.images[i].seconds);
      ys.push_back(whole[i]);
    }
  if (!xs.empty())
    o << "<h2>Whole-image relMSE against seconds</h2>\n"
      << logLogScatterSVG(labels, xs, ys, "seconds", "relMSE") << "\n";
}

}  // namespace

std::string sceneNameOf(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string stem = p.stem().string();
  const std::string folder = p.parent_path().filename().string();
  for (const char* generic : {"scene", "reference", "ref", "TungstenRender"})
    if (stem == generic && !folder.empty()) return folder;
  return stem;
}

void writeReport(const std::string& dir, const ReportData& d) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir))
    throw Error(dir, 0, "cannot create the report folder: " + ec.message());
  const int w = d.reference.width, h = d.reference.height;
  for (const ReportImage& im : d.images)
    if (im.image.width != w || im.image.height != h)
      throw Error(im.name, 0, "does not match the reference's size in the report");
  std::vector<double> whole;
  for (const ReportImage& im : d.images) whole.push_back(relMSE(im.image, d.reference));

  std::ostringstream o;
  o << pageHead(d);
  metricsTable(o, d);
  timePlot(o, d, whole);
  o << "<script>\nconst KILN = {width: " << w << ", height: " << h
    << ", crops: " << cropsJson(shownCrops(d)) << ",\nreference: \""
    << base64(d.reference.rgb.data(), d.reference.rgb.size() * 4) << "\",\nimages: [\n";
  for (size_t i = 0; i < d.images.size(); ++i) {
    const ReportImage& im = d.images[i];
    o << "{name: " << jsString(im.name) << ", seconds: " << number(im.seconds)
      << ", spp: " << number(im.spp) << ", relmse: " << number(whole[i]) << ", data: \""
      << base64(im.image.rgb.data(), im.image.rgb.size() * 4) << "\"}"
      << (i + 1 < d.images.size() ? ",\n" : "\n");
  }
  o << "]};\n" << kScript << "</script>\n</body></html>\n";
  writeTextFile((std::filesystem::path(dir) / "index.html").string(), o.str());
}

}  // namespace kiln::cli
