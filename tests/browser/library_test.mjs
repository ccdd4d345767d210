// Browser test: the library page of `hdrcast serve LIBRARY` in headless Chromium. Every channel
// has a card whose thumbnail loads; a click opens the channel's page at /c/NAME/, whose stream
// plays that channel and whose link leads back to the library.
// Usage: node library_test.mjs HDRCAST_EXE LIBRARY_FOLDER [SCREENSHOT.png]
import { fail, launchBrowser, startServer, waitForStream, within } from "./harness.mjs";

const [, , exe, library, screenshot] = process.argv;

const { server, url } = await startServer(exe, ["serve", library, "--port", "0"]);
const browser = await launchBrowser();
try {
  const list = await (await fetch(url + "api/channels")).json();
  if (list.channels.length < 2) throw new Error("the library holds " + list.channels.length + " channels");
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  await page.goto(url);
  await page.waitForFunction((n) => document.querySelectorAll("a.channel").length === n, list.channels.length, { timeout: 15000 });
  const thumbnailsLoaded = await within(30, () => page.evaluate(() =>
    [...document.querySelectorAll("a.channel img")].every((img) => img.complete && img.naturalWidth > 0)));
  if (!thumbnailsLoaded) fail("not every card's thumbnail loaded");
  if (screenshot) await page.screenshot({ path: screenshot });
  const target = list.channels.find((c) => c.name !== list.default) || list.channels[0];
  await page.click(`a.channel[data-name="${target.name}"]`);
  await page.waitForURL(url + "c/" + target.name + "/", { timeout: 10000 });
  await waitForStream(page);
  const size = await page.evaluate(() => [document.getElementById("stream").naturalWidth, document.getElementById("stream").naturalHeight]);
  if (target.width && (size[0] !== target.width || size[1] !== target.height))
    fail(`the channel page shows ${size[0]}x${size[1]}, not ${target.name}'s ${target.width}x${target.height}`);
  const watched = await within(10, async () => {
    const s = await (await fetch(url + "c/" + target.name + "/api/state")).json();
    return s.running && s.clients >= 1;
  });
  if (!watched) fail(target.name + " is not running with the page as its viewer");
  await page.waitForFunction((name) => document.getElementById("scene").textContent === name, target.name, { timeout: 5000 });
  if (!(await page.isVisible("#back"))) fail("the channel page has no way back to the library");
  await page.click("#back");
  await page.waitForURL(url, { timeout: 10000 });
  await page.waitForSelector("a.channel", { timeout: 10000 });
  console.log(`ok: ${list.channels.length} cards with thumbnails; ${target.name} opened at ${size[0]}x${size[1]} and back`);
} catch (e) {
  fail(e.message);
} finally {
  await browser.close();
  server.kill("SIGTERM");
}
