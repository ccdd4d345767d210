// hdrcast page: the stream, live parameters, control, figures and the trace plot.
"use strict";
const $ = (id) => document.getElementById(id);
const kiosk = new URLSearchParams(location.search).get("kiosk") === "1";

// The HDR picture (?hdr=1: Ultra HDR parts) where the browser reports an HDR screen, the SDR
// one elsewhere; the checkbox, or ?hdr=1 / ?hdr=0 on the page's URL, chooses otherwise. A
// window moved to another screen follows that screen unless the viewer chose.
const hdrScreen = matchMedia("(dynamic-range: high)");
const hdrAsked = new URLSearchParams(location.search).get("hdr");
let hdrChosen = hdrAsked === "1" || hdrAsked === "0";
let hdrOn = hdrChosen ? hdrAsked === "1" : hdrScreen.matches;
function showHdr() {
  $("hdr").checked = hdrOn;
  $("screen").textContent = "(this screen: " + (hdrScreen.matches ? "HDR" : "SDR") + ")";
}
function setHdr(on) {
  if (on === hdrOn) return;
  hdrOn = on;
  showHdr();
  streamWatch.connect();
}
$("hdr").addEventListener("change", () => { hdrChosen = true; setHdr($("hdr").checked); });
hdrScreen.addEventListener("change", () => { showHdr(); if (!hdrChosen) setHdr(hdrScreen.matches); });
showHdr();

async function getJson(url) {
  const r = await fetch(url, { cache: "no-store" });
  if (!r.ok) throw new Error(url + ": " + r.status);
  return r.json();
}
async function post(url, body) {
  const r = await fetch(url, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
  const j = await r.json().catch(() => ({}));
  $("message").textContent = r.ok ? "" : (j.error || ("HTTP " + r.status));
  return j;
}

// The sliders' ranges and help come from the server's table of parameters (api/schema).
const numeric = ["middle_grey", "white", "exposure_bias", "speed_up", "speed_down", "quality", "hdr_max_stops"];
function showValue(input) { input.nextElementSibling.textContent = input.value; }
async function loadParams() {
  for (const e of await getJson("api/schema")) {
    const el = $(e.name);
    if (!el) continue;
    el.closest("label").title = e.doc + (e.unit ? " (" + e.unit + ")" : "") + (e.range ? "; " + e.range : "");
    if (e.slider) { el.min = e.slider.min; el.max = e.slider.max; el.step = e.slider.step; }
  }
  const p = await getJson("api/params");
  for (const k of numeric) { $(k).value = p[k]; showValue($(k)); }
  $("adapt").value = p.adapt;
}
for (const k of numeric) {
  $(k).addEventListener("input", () => showValue($(k)));
  $(k).addEventListener("change", () => post("api/params", { [k]: k === "quality" ? parseInt($(k).value) : parseFloat($(k).value) }));
}
$("adapt").addEventListener("change", () => post("api/params", { adapt: $("adapt").value }));
$("play").addEventListener("click", () => post("api/control", { action: "play" }));
$("pause").addEventListener("click", () => post("api/control", { action: "pause" }));
$("seek").addEventListener("change", () => post("api/control", { action: "seek", frame: parseInt($("seek").value) }));

// --control-auth: watching is open, steering needs the operator's credentials. The controls
// stay read-only until "sign in" succeeds: an empty update of the parameters, which the
// browser sends with the credentials it asks for on the 401.
let steering = true, signedIn = false;
function setSteering(on) {
  steering = on;
  for (const el of $("controls").querySelectorAll("input, select, #play, #pause")) el.disabled = !on;
  $("signin").hidden = on;
}
$("signin").addEventListener("click", async () => {
  const r = await fetch("api/params", { method: "POST", headers: { "Content-Type": "application/json" }, body: "{}" });
  signedIn = r.ok;
  setSteering(r.ok);
  $("message").textContent = r.ok ? "" : "steering needs the operator's credentials";
});

function fmt(x, d = 3) { return typeof x === "number" ? (Math.abs(x) >= 1e4 || (x !== 0 && Math.abs(x) < 1e-3) ? x.toExponential(2) : x.toFixed(d)) : x; }
async function refreshState() {
  try {
    const s = await getJson("api/state");
    if (s.kiosk && !kiosk) document.body.classList.add("kiosk");
    if (s.control === "credentials" && !signedIn && steering) setSteering(false);
    $("scene").textContent = s.channel || s.scene;
    document.title = (s.channel || s.scene) + " · hdrcast";
    $("pipeline").textContent = s.pipeline;
    $("seek").max = Math.max(0, s.source_frames - 1);
    if (document.activeElement !== $("seek")) $("seek").value = s.src_frame;
    const st = s.stage_ms, ms = (n) => st[n] && st[n].count ? fmt(st[n].p50, 2) + " / " + fmt(st[n].p99, 2) : "–";
    const rows = [
      ["frame", s.frame + " (source " + s.src_frame + ")"], ["fps out / in", fmt(s.fps_out, 1) + " / " + fmt(s.fps_in, 1)],
      ["key", fmt(s.key)], ["adapted", fmt(s.adapted)], ["exposure", fmt(s.exposure)], ["out mean", fmt(s.out_mean, 1)],
      ["decode ms p50/p99", ms("decode")], ["key ms", ms("key")], ["tone map ms", ms("tonemap")],
      ["render ms", ms("render")], ["encode ms", ms("encode")], ["clients", s.clients],
      ["dropped", s.dropped], ["failed", s.failed.total], ["paused", s.paused]];
    $("figures").replaceChildren(...rows.flatMap(([k, v]) => { const a = document.createElement("span"), b = document.createElement("span"); a.textContent = k; b.textContent = v; return [a, b]; }));
  } catch (e) { /* the server is restarting */ }
}

// The mean global and local temporal incoherence of the last 5 s of trace rows (11-frame
// windows; null until the server has measured a window).
function showIncoherence(rows) {
  const t1 = rows.length ? rows[rows.length - 1].t : 0;
  const recent = rows.filter((r) => r.t >= t1 - 5);
  const mean = (k) => { const v = recent.map((r) => r[k]).filter((x) => typeof x === "number"); return v.length ? v.reduce((a, b) => a + b, 0) / v.length : null; };
  const g = mean("incoherence"), l = mean("local_incoherence");
  $("incoherence").textContent = g === null ? "measuring…" : g.toFixed(4) + " (local " + (l === null ? "–" : l.toFixed(4)) + ")";
}

async function refreshPlot() {
  let rows;
  // stability=1: the server measures the temporal incoherence while this page asks for it.
  try { rows = await getJson("api/trace?last=" + 1800 + "&stability=1"); } catch (e) { return; }
  showIncoherence(rows);
  drawTracePlot($("plot"), rows);
}

if (kiosk) document.body.classList.add("kiosk");
// A channel's page (/c/NAME/) links back to the library, which lists more than one channel.
if (location.pathname.startsWith("/c/")) {
  $("back").hidden = false;
  $("back").href = new URL("../../", location.href).pathname;
}
streamWatch.start(() => "stream.mjpg" + (hdrOn ? "?hdr=1" : ""));
if (!kiosk) {
  loadParams().catch(() => {});
  setInterval(refreshState, 500);
  setInterval(refreshPlot, 1000);
  refreshState();
}
