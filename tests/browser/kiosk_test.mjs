// Browser test: a kiosk page never stays frozen. Headless Chromium on /?kiosk=1 while the server
// is stopped (SIGTERM or SIGKILL, in turn) and started again on the same port many times, after
// a random time down (0 to 2.5 s, against the page's one-second watch): each time the picture
// must move again within a few seconds of the server listening. Also: SIGTERM with a kiosk
// attached ends the server quickly, and ?kiosk=1 shows the stream alone on a library server.
// Usage: node kiosk_test.mjs HDRCAST_EXE SCENE LIBRARY_FOLDER
import { fail, launchBrowser, startServer, waitForStream, within } from "./harness.mjs";

const [, , exe, scene, library] = process.argv;
const restarts = 8;
const recoverSeconds = 8;  // from the server listening to the picture moving

// A hash of the picture the page shows now (null before its first frame).
const pictureOf = (page) => page.evaluate(() => {
  const img = document.getElementById("stream");
  if (!img.naturalWidth) return null;
  const c = document.createElement("canvas");
  c.width = 32; c.height = 16;
  const g = c.getContext("2d");
  g.drawImage(img, 0, 0, 32, 16);
  const d = g.getImageData(0, 0, 32, 16).data;
  let h = 2166136261;
  for (let i = 0; i < d.length; i++) h = Math.imul(h ^ d[i], 16777619);
  return h >>> 0;
});
// Whether the picture changes twice within `seconds` (a moving stream, not one late frame).
async function moves(page, seconds) {
  let last = await pictureOf(page), changes = 0;
  return within(seconds, async () => {
    const now = await pictureOf(page);
    if (now !== null && now !== last) { changes++; last = now; }
    return changes >= 2;
  });
}
const stopped = (server) => new Promise((resolve) => {
  if (server.exitCode !== null || server.signalCode !== null) return resolve();
  server.once("exit", resolve);
});

let { server, url } = await startServer(exe, ["serve", scene, "--port", "0"]);
const port = new URL(url).port;
const browser = await launchBrowser();
try {
  const page = await browser.newPage({ viewport: { width: 800, height: 450 } });
  await page.goto(url + "?kiosk=1");
  await waitForStream(page);
  if (!(await moves(page, 10))) fail("the kiosk's picture does not move at the start");
  const recoveries = [], stops = [];
  for (let i = 0; i < restarts; i++) {
    const signal = i % 2 ? "SIGKILL" : "SIGTERM";
    const t0 = Date.now();
    server.kill(signal);
    await stopped(server);
    const stopMs = Date.now() - t0;
    if (signal === "SIGTERM") {
      stops.push(stopMs);
      if (stopMs > 1500) fail(`SIGTERM with a kiosk attached took ${stopMs} ms`);
    }
    await new Promise((r) => setTimeout(r, Math.random() * 2500));
    ({ server } = await startServer(exe, ["serve", scene, "--port", port]));
    const listening = Date.now();
    const ok = await moves(page, recoverSeconds);
    const seconds = (Date.now() - listening) / 1000;
    recoveries.push(seconds);
    if (!ok) fail(`restart ${i + 1} (${signal}): the picture did not move within ${recoverSeconds} s of the server listening`);
  }
  const reconnects = await page.evaluate(() => document.body.dataset.reconnects || "0");
  console.log(`${process.exitCode ? "failed" : "ok"}: ${restarts} restarts, the picture moved again after ${recoveries.map((s) => s.toFixed(1)).join(", ")} s; ${reconnects} reconnects; SIGTERM took ${stops.join(", ")} ms`);
} catch (e) {
  fail(e.message);
} finally {
  server.kill("SIGTERM");
}

// ?kiosk=1 on a library server (no --kiosk): the default channel's stream alone.
try {
  ({ server, url } = await startServer(exe, ["serve", library, "--port", "0"]));
  const page = await browser.newPage({ viewport: { width: 800, height: 450 } });
  await page.goto(url + "?kiosk=1");
  await waitForStream(page);
  if (await page.isVisible("#panel")) fail("?kiosk=1 on a library server shows the panel");
  if (await page.isVisible("#library")) fail("?kiosk=1 on a library server shows the library");
  if (!(await moves(page, 10))) fail("?kiosk=1 on a library server: the picture does not move");
} catch (e) {
  fail(e.message);
} finally {
  await browser.close();
  server.kill("SIGTERM");
}
