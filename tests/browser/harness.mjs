// What the browser tests share: a real `hdrcast serve` on a free port, headless Debian
// Chromium, and polling for a condition (a loaded CI machine is slow, not wrong).
import { spawn } from "node:child_process";
import { chromium } from "playwright-core";

// Starts `exe args...` and resolves to { server, url } once it prints its "listening on" line.
export async function startServer(exe, args) {
  const server = spawn(exe, args, { stdio: ["ignore", "pipe", "inherit"] });
  const url = await new Promise((resolve, reject) => {
    let out = "";
    const timer = setTimeout(() => reject(new Error("no 'listening on' line")), 20000);
    server.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/listening on (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    server.on("exit", (code) => reject(new Error("serve exited with " + code)));
  });
  return { server, url };
}

// `extra`: more Chromium switches (e.g. --force-color-profile=hdr10 for a screen that
// matches (dynamic-range: high)).
export function launchBrowser(extra = []) {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", ...extra],
  });
}

// Reports a failed check; the test goes on and exits non-zero.
export function fail(msg) {
  console.error("FAIL: " + msg);
  process.exitCode = 1;
}

// Waits (15 s at most) until the page's stream <img> shows a decoded frame.
export function waitForStream(page) {
  return page.waitForFunction(() => document.getElementById("stream").naturalWidth > 0, null, { timeout: 15000 });
}

// A new page of `browser` (newPage's `options`) at `url`, once its stream shows a frame.
export async function openStream(browser, url, options = { viewport: { width: 1280, height: 720 } }) {
  const page = await browser.newPage(options);
  await page.goto(url);
  await waitForStream(page);
  return page;
}

// Polls `probe` until it returns true or `seconds` pass.
export async function within(seconds, probe) {
  const end = Date.now() + seconds * 1000;
  while (Date.now() < end) {
    if (await probe()) return true;
    await new Promise((r) => setTimeout(r, 250));
  }
  return false;
}
