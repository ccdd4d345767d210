// Browser test: the page in headless Debian Chromium (driven by playwright-core) against a real
// `hdrcast serve`. Frames must arrive in the <img>, a control must change what the stream
// shows, the figures must fill in, kiosk mode must hide the panel; a screenshot is saved.
// Usage: node stream_test.mjs HDRCAST_EXE SCENE SCREENSHOT.png
import { fail, launchBrowser, openStream, startServer, within } from "./harness.mjs";

const [, , exe, scene, screenshot] = process.argv;

const { server, url } = await startServer(exe, ["serve", scene, "--port", "0"]);
const browser = await launchBrowser();
try {
  const page = await openStream(browser, url);
  // The stream's current picture, averaged, as the browser has decoded it.
  const brightness = () => page.evaluate(() => {
    const img = document.getElementById("stream");
    const c = document.createElement("canvas");
    c.width = 64; c.height = 32;
    const g = c.getContext("2d");
    g.drawImage(img, 0, 0, 64, 32);
    const d = g.getImageData(0, 0, 64, 32).data;
    let s = 0;
    for (let i = 0; i < d.length; i += 4) s += d[i] + d[i + 1] + d[i + 2];
    return s / (d.length / 4 * 3);
  });
  // Frames keep arriving: the server counts this page as a client and encodes for it.
  const s0 = await (await fetch(url + "api/state")).json();
  let s1 = s0;
  const arriving = await within(10, async () => {
    s1 = await (await fetch(url + "api/state")).json();
    return s1.clients >= 1 && s1.encoded > s0.encoded + 10;
  });
  if (s1.clients < 1) fail("the page is not counted as a client");
  if (!arriving) fail(`frames are not arriving (${s0.encoded} then ${s1.encoded} encoded in 10 s)`);
  // A control changes the stream: exposure bias down by 4 stops through the page's slider. The
  // sequence is paused and adaptation turned off first, so the held frame's picture stops
  // moving and changes only through the control (the sky's own brightness moves over the
  // loop, and adaptation on a held frame keeps drifting for seconds on a loaded machine).
  await page.waitForFunction(() => document.getElementById("exposure_bias").value !== "", null, { timeout: 5000 });
  const post = (path, body) => fetch(url + path, {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
  await post("api/control", { action: "pause" });
  await post("api/params", { adapt: "none" });
  let last = -1;
  const settled = await within(10, async () => {
    const st = await (await fetch(url + "api/state")).json();
    const steady = st.paused && st.out_mean === last;
    last = st.out_mean;
    return steady;
  });
  if (!settled) fail("the paused frame's brightness did not settle");
  const before = await brightness();
  await page.$eval("#exposure_bias", (el) => { el.value = "-4"; el.dispatchEvent(new Event("input")); el.dispatchEvent(new Event("change")); });
  let after = before;
  const darker = (v) => v < 0.6 * before;  // 4 stops: far more than that, whatever the frame
  await within(10, async () => { after = await brightness(); return darker(after); });
  const params = await (await fetch(url + "api/params")).json();
  if (params.exposure_bias !== -4) fail("the slider did not reach /api/params: " + JSON.stringify(params));
  if (!darker(after)) fail(`the stream did not darken: mean ${before.toFixed(1)} then ${after.toFixed(1)}`);
  await post("api/control", { action: "play" });
  await page.waitForFunction(() => document.getElementById("figures").children.length >= 20, null, { timeout: 5000 });
  // The live temporal incoherence: the page asks for it, the server measures windows of 11
  // frames, the figure shows a number in [0, 1].
  await page.waitForFunction(() => /^\d\.\d{4} \(local/.test(document.getElementById("incoherence").textContent), null, { timeout: 30000 });
  const shown = parseFloat(await page.textContent("#incoherence"));
  if (!(shown >= 0 && shown <= 1)) fail("temporal incoherence out of range: " + shown);
  await page.waitForTimeout(1200);  // one plot refresh
  await page.screenshot({ path: screenshot });
  // Kiosk: the stream alone.
  const kiosk = await openStream(browser, url + "?kiosk=1", { viewport: { width: 800, height: 450 } });
  if (await kiosk.isVisible("#panel")) fail("kiosk mode shows the panel");
  console.log(`ok: frames arrive (${s1.encoded - s0.encoded} in the first poll), brightness ${before.toFixed(1)} -> ${after.toFixed(1)}, incoherence ${shown}, screenshot ${screenshot}`);
} catch (e) {
  fail(e.message);
} finally {
  await browser.close();
  server.kill("SIGTERM");
}
