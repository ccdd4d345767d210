// hdrcast page: the stream's connection and its watchdog, so a kiosk never stays frozen.
// Chromium fires neither `error` nor `load` on an <img> whose multipart stream's connection
// closes, so the page watches for itself, once a second: the server (api/state) and the picture
// (sampled small). It reconnects when the server restarted (its `started` changed), when
// api/state answers again after failing, or when the picture has not changed for a few frame
// periods while the server's frame counter moves and the channel is not paused; again and again
// with backoff (1 s doubling to 30 s) while that does not bring frames back.
"use strict";

const streamWatch = (() => {
  const img = document.getElementById("stream");
  const badge = document.getElementById("offline");
  const sampler = document.createElement("canvas");
  sampler.width = 32;
  sampler.height = 16;
  const sampling = sampler.getContext("2d", { willReadFrequently: true });
  let url = () => "stream.mjpg";
  let started = null;          // the server's `started` as last seen
  let failed = false;          // the last api/state did not answer
  let picture = null;          // the last sample's hash, and when and at which frame it changed
  let pictureAt = Date.now(), frameAtPicture = null;
  let connectedAt = 0, backoff = 1000;
  let reconnects = 0;

  function offline(on) { badge.hidden = !on; }
  // A hash of the picture as shown, 32x16; null before the first frame.
  function sample() {
    if (!img.naturalWidth) return null;
    try {
      sampling.drawImage(img, 0, 0, sampler.width, sampler.height);
      const d = sampling.getImageData(0, 0, sampler.width, sampler.height).data;
      let h = 2166136261;
      for (let i = 0; i < d.length; i++) h = Math.imul(h ^ d[i], 16777619);
      return h >>> 0;
    } catch (e) { return null; }
  }
  function connect() {
    connectedAt = Date.now();
    pictureAt = connectedAt;
    frameAtPicture = null;
    img.src = url() + (url().includes("?") ? "&" : "?") + "t=" + connectedAt;
  }
  function reconnect(why, now) {
    if (!now && Date.now() - connectedAt < backoff) return;
    backoff = Math.min(30000, backoff * 2);
    reconnects++;
    document.body.dataset.reconnects = String(reconnects);
    console.log("hdrcast: reconnecting the stream: " + why);
    connect();
  }
  async function check() {
    let s;
    try {
      const r = await fetch("api/state", { cache: "no-store" });
      if (!r.ok) throw new Error("HTTP " + r.status);
      s = await r.json();
    } catch (e) {
      failed = true;
      offline(true);
      return;
    }
    const restarted = started !== null && s.started !== started;
    started = s.started;
    if (failed || restarted) {
      failed = false;
      backoff = 1000;
      return reconnect(restarted ? "the server restarted" : "the server answers again", true);
    }
    const now = sample();
    if (now !== null && now !== picture) {
      picture = now;
      pictureAt = Date.now();
      frameAtPicture = s.frame;
      backoff = 1000;
      offline(false);
      return;
    }
    if (frameAtPicture === null) frameAtPicture = s.frame;
    const period = 1000 / Math.max(s.fps_out || 0, 1);
    const still = Date.now() - pictureAt;
    if (still > Math.max(3000, 4 * period) && s.frame !== frameAtPicture && !s.paused) {
      offline(true);
      reconnect("no new picture for " + still + " ms while the server made frames");
    }
  }
  img.addEventListener("load", () => offline(false));
  img.addEventListener("error", () => {
    offline(true);
    setTimeout(() => reconnect("the stream failed", true), 1000);
  });
  return {
    // `make` gives the stream's URL (it may change: the HDR choice); connects and starts
    // watching.
    start(make) {
      url = make;
      connect();
      setInterval(check, 1000);
    },
    connect,
  };
})();
