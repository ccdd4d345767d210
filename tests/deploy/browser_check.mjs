// Chromium through the proxy (tests/deploy/deploy_test.py): `page URL` loads hdrcast's page over
// TLS and waits for stream frames; `hls URL` loads deploy/hls/player.html and waits for the
// video's currentTime to advance. Prints one JSON line of what it saw; exit 1 if it did not.
import { launchBrowser, within } from "../browser/harness.mjs";

const [mode, url] = process.argv.slice(2);
const browser = await launchBrowser();
const context = await browser.newContext({ ignoreHTTPSErrors: true });  // self-signed
const page = await context.newPage();
let result = { mode, ok: false };
try {
  await page.goto(url, { waitUntil: "domcontentloaded", timeout: 30000 });
  if (mode === "page") {
    const shown = await within(30, () =>
      page.evaluate(() => {
        const img = document.getElementById("stream");
        return img && img.complete && img.naturalWidth > 0;
      }));
    const size = await page.evaluate(() => {
      const img = document.getElementById("stream");
      return img ? [img.naturalWidth, img.naturalHeight] : [0, 0];
    });
    const state = await page.evaluate(async () => (await fetch("api/state")).json());
    result = { mode, ok: shown && size[0] > 0, size, frames_out: state.frames_out };
  } else {
    const first = await within(40, () => page.evaluate(() => document.getElementById("video").currentTime > 0.5));
    const t0 = await page.evaluate(() => document.getElementById("video").currentTime);
    const advanced = first && await within(20, () =>
      page.evaluate((t) => document.getElementById("video").currentTime > t + 1.5, t0));
    // How far behind the wall clock the picture is: hls.js maps the playing position to the
    // segment's EXT-X-PROGRAM-DATE-TIME (when ffmpeg took the frame).
    const lags = [];
    for (let i = 0; i < 10 && advanced; ++i) {
      const lag = await page.evaluate(() => {
        const d = window.hdrcastHls && window.hdrcastHls.playingDate;
        return d ? Date.now() - d.getTime() : null;
      });
      if (lag !== null) lags.push(lag / 1000);
      await new Promise((r) => setTimeout(r, 300));
    }
    const v = await page.evaluate(() => {
      const el = document.getElementById("video");
      return { currentTime: el.currentTime, width: el.videoWidth, height: el.videoHeight };
    });
    lags.sort((a, b) => a - b);
    result = { mode, ok: advanced && v.width > 0, ...v, t0,
               lag_p50: lags.length ? lags[Math.floor(lags.length / 2)] : null };
  }
} catch (e) {
  result.error = String(e);
}
console.log(JSON.stringify(result));
await browser.close();
process.exit(result.ok ? 0 : 1);
