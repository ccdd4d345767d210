// hdrcast library page: a card per channel (thumbnail, name, size, state, viewers), each a
// link to the channel's page; running channels' thumbnails refresh every few seconds.
"use strict";
const grid = document.getElementById("library");
const cards = new Map();  // channel name -> its card's parts

function card(c) {
  const a = document.createElement("a");
  a.className = "channel";
  a.href = c.url;
  a.dataset.name = c.name;
  const img = document.createElement("img");
  img.alt = "thumbnail of " + c.name;
  img.loading = "lazy";
  img.src = c.thumbnail;
  const name = document.createElement("b");
  name.textContent = c.name;
  const about = document.createElement("span");
  const state = document.createElement("span");
  state.className = "state";
  const fault = document.createElement("span");
  fault.className = "fault";
  a.append(img, name, about, state, fault);
  grid.append(a);
  return { a, img, about, state, fault };
}

async function refresh() {
  let list;
  try {
    const r = await fetch("api/channels", { cache: "no-store" });
    if (!r.ok) throw new Error("HTTP " + r.status);
    list = await r.json();
    document.getElementById("message").textContent = "";
  } catch (e) {
    document.getElementById("message").textContent = "the server is not answering (" + e.message + ")";
    return;
  }
  document.getElementById("summary").textContent =
    list.channels.length + " channels, " + list.active + " running (at most " + list.max_active + ")";
  for (const c of list.channels) {
    let k = cards.get(c.name);
    if (!k) { k = card(c); cards.set(c.name, k); }
    const size = c.width ? c.width + "×" + c.height : "size unknown";
    k.about.textContent = size + ", " + c.fps + " fps, " + c.frames + " frames";
    k.state.textContent = c.running ? "running · " + c.viewers + (c.viewers === 1 ? " viewer" : " viewers") : "stopped";
    k.a.classList.toggle("running", c.running);
    // Why the channel cannot show its frames: the reader's line, and since when.
    k.fault.textContent = c.fault
      ? c.fault.message + " (since " + new Date(c.fault.since * 1000).toLocaleTimeString() + ")"
      : "";
    k.a.classList.toggle("faulty", !!c.fault);
    if (c.running && c.viewers > 0) k.img.src = c.thumbnail + "?t=" + Date.now();
  }
}

refresh();
setInterval(refresh, 3000);
