// Browser test: Chromium and the HDR stream. The page uses the HDR stream only where it
// reports an HDR screen (matchMedia) or the viewer asks; every part of /stream.mjpg?hdr=1, and
// an HDR snapshot of a smaller width, decodes in Chromium (img.decode() resolves) at the
// frame's size; on a Chromium told its screen is HDR10 the page takes the HDR stream itself.
// Usage: node hdr_test.mjs HDRCAST_EXE SCENE
import { fail, launchBrowser, openStream, startServer, within } from "./harness.mjs";

const [, , exe, scene] = process.argv;
const kParts = 12;

const { server, url } = await startServer(exe, ["serve", scene, "--port", "0"]);
const browser = await launchBrowser();
try {
  const page = await openStream(browser, url);
  const state = await (await fetch(url + "api/state")).json();
  // By default: HDR exactly where the browser reports an HDR screen.
  const view = () => page.evaluate(() => ({
    hdrScreen: matchMedia("(dynamic-range: high)").matches,
    src: document.getElementById("stream").src,
    checked: document.getElementById("hdr").checked,
  }));
  const first = await view();
  if (first.src.includes("hdr=1") !== first.hdrScreen)
    fail(`the page chose ${first.src} on a screen that is ${first.hdrScreen ? "HDR" : "SDR"}`);
  if (first.checked !== first.hdrScreen) fail("the HDR checkbox does not show the choice");

  // Every part of the HDR stream, cut out of the multipart body in the page and decoded.
  const decoded = await page.evaluate(async ([path, want]) => {
    const out = [];
    const response = await fetch(path);
    const reader = response.body.getReader();
    let buffer = new Uint8Array(0);
    const text = new TextDecoder("latin1");
    while (out.length < want) {
      const { value, done } = await reader.read();
      if (done) break;
      const joined = new Uint8Array(buffer.length + value.length);
      joined.set(buffer);
      joined.set(value, buffer.length);
      buffer = joined;
      while (out.length < want) {
        const head = text.decode(buffer.subarray(0, Math.min(buffer.length, 4096)));
        const at = head.indexOf("Content-Length: ");
        const end = head.indexOf("\r\n\r\n", at);
        if (at < 0 || end < 0) break;
        const length = parseInt(head.substring(at + 16));
        const body = end + 4;
        if (buffer.length < body + length) break;
        const jpeg = buffer.slice(body, body + length);
        buffer = buffer.slice(body + length);
        const blobUrl = URL.createObjectURL(new Blob([jpeg], { type: "image/jpeg" }));
        const img = new Image();
        img.src = blobUrl;
        let ok = true;
        try { await img.decode(); } catch (e) { ok = false; }
        const marker = text.decode(jpeg.subarray(0, Math.min(jpeg.length, 8192)));
        out.push({ ok, w: img.naturalWidth, h: img.naturalHeight, bytes: length,
                   hdrgm: marker.includes("hdrgm"), mpf: marker.includes("MPF\0") });
        URL.revokeObjectURL(blobUrl);
      }
    }
    reader.cancel();
    return out;
  }, ["stream.mjpg?hdr=1", kParts]);
  if (decoded.length !== kParts) fail(`${decoded.length} HDR parts read, not ${kParts}`);
  decoded.forEach((p, i) => {
    if (!p.ok) fail(`HDR part ${i} did not decode`);
    if (p.w !== state.width || p.h !== state.height)
      fail(`HDR part ${i} is ${p.w}x${p.h}, not ${state.width}x${state.height}`);
    if (!p.hdrgm || !p.mpf) fail(`HDR part ${i} lacks the hdrgm XMP or the MPF index`);
  });
  // A smaller HDR snapshot decodes at its width.
  const small = await page.evaluate(async () => {
    const img = new Image();
    img.src = "snapshot.jpg?hdr=1&width=64&t=" + Date.now();
    try { await img.decode(); } catch (e) { return { ok: false }; }
    return { ok: true, w: img.naturalWidth, h: img.naturalHeight };
  });
  if (!small.ok || small.w !== 64) fail("the 64-wide HDR snapshot: " + JSON.stringify(small));

  // ?hdr=1 on the page's URL: the HDR stream in the <img>, whatever the screen.
  const asked = await openStream(browser, url + "?hdr=1", { viewport: { width: 800, height: 450 } });
  const askedSrc = await asked.evaluate(() => document.getElementById("stream").src);
  if (!askedSrc.includes("hdr=1")) fail("?hdr=1 did not choose the HDR stream: " + askedSrc);
  const served = await within(10, async () => {
    const s = await (await fetch(url + "api/state")).json();
    return s.rendition_list.some((r) => r.hdr && r.width === null);
  });
  if (!served) fail("the server does not list the page's HDR rendition");

  // An HDR screen (Chromium told its display is HDR10): the page takes the HDR stream by
  // itself, and the checkbox turns it off.
  const hdrBrowser = await launchBrowser(["--force-color-profile=hdr10"]);
  let onHdr = null;
  try {
    const p = await openStream(hdrBrowser, url, { viewport: { width: 800, height: 450 } });
    onHdr = await p.evaluate(() => ({
      hdrScreen: matchMedia("(dynamic-range: high)").matches,
      src: document.getElementById("stream").src,
    }));
    if (!onHdr.hdrScreen) fail("--force-color-profile=hdr10 gave no HDR screen");
    else if (!onHdr.src.includes("hdr=1")) fail("on an HDR screen the page chose " + onHdr.src);
    await p.click("#hdr");
    const off = await within(10, async () => !(await p.evaluate(() => document.getElementById("stream").src)).includes("hdr=1"));
    if (!off) fail("the checkbox did not turn the HDR stream off");
  } finally {
    await hdrBrowser.close();
  }
  const sizes = decoded.map((p) => p.bytes);
  console.log(`ok: ${decoded.length} HDR parts decoded at ${state.width}x${state.height} ` +
              `(${Math.min(...sizes)} to ${Math.max(...sizes)} bytes), 64-wide snapshot ${small.w}x${small.h}, ` +
              `default screen ${first.hdrScreen ? "HDR" : "SDR"}: ${first.src.includes("hdr=1") ? "HDR" : "SDR"} stream, ` +
              `HDR10 screen: ${onHdr && onHdr.src.includes("hdr=1") ? "HDR" : "SDR"} stream`);
} catch (e) {
  fail(e.message);
} finally {
  await browser.close();
  server.kill("SIGTERM");
}
