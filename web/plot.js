// hdrcast page: the trace plot of the last minute, with its scales: the key and the adapted
// luminance on a log10 axis (left), the output's mean on 0-255 (right), seconds before now below.
"use strict";

function drawTracePlot(canvas, rows) {
  // Drawn at the screen's pixel density, at the size the page lays the canvas out.
  const ratio = window.devicePixelRatio || 1;
  const cssW = canvas.clientWidth || 320, cssH = canvas.clientHeight || 160;
  if (canvas.width !== Math.round(cssW * ratio) || canvas.height !== Math.round(cssH * ratio)) {
    canvas.width = Math.round(cssW * ratio);
    canvas.height = Math.round(cssH * ratio);
  }
  const g = canvas.getContext("2d");
  g.setTransform(ratio, 0, 0, ratio, 0, 0);
  g.clearRect(0, 0, cssW, cssH);
  const left = 34, right = 26, top = 6, bottom = 16;
  const w = cssW - left - right, h = cssH - top - bottom;
  g.font = "10px system-ui, sans-serif";
  g.fillStyle = "#888";
  g.strokeStyle = "#333";
  g.strokeRect(left + 0.5, top + 0.5, w, h);
  if (rows.length < 2) {
    g.fillText("waiting for frames…", left + 6, top + 14);
    return;
  }
  const t1 = rows[rows.length - 1].t, t0 = Math.max(rows[0].t, t1 - 60);
  rows = rows.filter((r) => r.t >= t0);
  const logs = rows.flatMap((r) => [r.key, r.adapted]).filter((v) => v > 0).map(Math.log10);
  let lo = logs.length ? Math.min(...logs) : -1, hi = logs.length ? Math.max(...logs) : 1;
  const pad = Math.max(0.1, (hi - lo) * 0.1);
  lo -= pad;
  hi += pad;
  const x = (t) => left + (t - t0) / Math.max(1e-6, t1 - t0) * w;
  const ly = (v) => top + h - (Math.log10(Math.max(v, 1e-30)) - lo) / (hi - lo) * h;
  const my = (m) => top + h - m / 255 * h;
  // The log10 scale: a tick at each decade, or each tenth of one when the range is narrow.
  const step = hi - lo > 3 ? 1 : hi - lo > 1 ? 0.5 : 0.1;
  g.textAlign = "right";
  g.textBaseline = "middle";
  for (let v = Math.ceil(lo / step) * step; v <= hi; v += step) {
    const y = top + h - (v - lo) / (hi - lo) * h;
    g.beginPath(); g.moveTo(left, y); g.lineTo(left + w, y); g.stroke();
    g.fillText(step < 1 ? v.toFixed(1) : String(Math.round(v)), left - 3, y);
  }
  g.save();
  g.translate(9, top + h / 2);
  g.rotate(-Math.PI / 2);
  g.textAlign = "center";
  g.fillText("log10 luminance", 0, 0);
  g.restore();
  // The output mean's scale, right.
  g.textAlign = "left";
  for (const m of [0, 128, 255]) g.fillText(String(m), left + w + 3, my(m));
  // Seconds before now.
  g.textAlign = "center";
  g.textBaseline = "top";
  const span = t1 - t0;
  for (const s of [60, 45, 30, 15, 0]) {
    if (s > span + 0.5) continue;
    g.fillText(s ? "-" + s + " s" : "now", x(t1 - s), top + h + 3);
  }
  const line = (color, f) => {
    g.strokeStyle = color;
    g.beginPath();
    rows.forEach((r, i) => { const y = f(r); i ? g.lineTo(x(r.t), y) : g.moveTo(x(r.t), y); });
    g.stroke();
  };
  line("#aaa", (r) => my(r.out_mean));
  line("#fc6", (r) => ly(r.key));
  line("#6cf", (r) => ly(r.adapted));
}
