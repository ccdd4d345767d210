// Browser test: the channel page on a phone (412x915) and a laptop (1280x800). On the phone the
// stream is on top at the screen's width and the controls below it; on the laptop the stream
// takes most of the width and the plot, with its scales, shows without scrolling. A screenshot
// of each is saved.
// Usage: node layout_test.mjs HDRCAST_EXE SCENE PHONE.png LAPTOP.png
import { fail, launchBrowser, openStream, startServer } from "./harness.mjs";

const [, , exe, scene, phoneShot, laptopShot] = process.argv;
const { server, url } = await startServer(exe, ["serve", scene, "--port", "0"]);
const browser = await launchBrowser();
const box = (page, sel) => page.$eval(sel, (el) => { const r = el.getBoundingClientRect(); return { x: r.x, y: r.y, w: r.width, h: r.height }; });
// The box of the picture inside the <img> (object-fit: contain), as the screen shows it.
const picture = (page) => page.$eval("#stream", (img) => {
  const r = img.getBoundingClientRect();
  const scale = Math.min(r.width / img.naturalWidth, r.height / img.naturalHeight);
  return { w: img.naturalWidth * scale, h: img.naturalHeight * scale, top: r.y, bottom: r.y + r.height };
});
try {
  const phone = await openStream(browser, url,
    { viewport: { width: 412, height: 915 }, deviceScaleFactor: 2, isMobile: true, hasTouch: true });
  await phone.waitForFunction(() => document.getElementById("figures").children.length >= 20, null, { timeout: 10000 });
  const p = await picture(phone), panel = await box(phone, "#panel");
  const pageWidth = await phone.evaluate(() => document.documentElement.scrollWidth);
  if (p.w < 0.95 * 412) fail(`phone: the stream is ${p.w.toFixed(0)} px wide of 412`);
  if (p.h < 100) fail(`phone: the stream is ${p.h.toFixed(0)} px tall`);
  if (panel.y < p.bottom - 1) fail(`phone: the controls (top ${panel.y}) are not below the stream (bottom ${p.bottom})`);
  if (pageWidth > 412 + 1) fail(`phone: the page is ${pageWidth} px wide: it scrolls sideways`);
  await phone.screenshot({ path: phoneShot, fullPage: true });

  const laptop = await openStream(browser, url, { viewport: { width: 1280, height: 800 } });
  await laptop.waitForTimeout(2500);  // two plot refreshes
  const q = await picture(laptop), plot = await box(laptop, "#plot");
  if (q.w < 800) fail(`laptop: the stream is ${q.w.toFixed(0)} px wide`);
  if (plot.y + plot.h > 800) fail(`laptop: the plot ends at ${plot.y + plot.h} px, below the 800 px window`);
  if (plot.h < 100) fail(`laptop: the plot is ${plot.h} px tall`);
  // The plot has drawn its scales: text pixels in the left margin, where no line goes.
  const inked = await laptop.$eval("#plot", (c) => {
    const g = c.getContext("2d"), d = g.getImageData(0, 0, Math.round(30 * devicePixelRatio), c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] > 80) n++;
    return n;
  });
  if (inked < 20) fail(`laptop: the plot's scale is not drawn (${inked} lit pixels in its margin)`);
  await laptop.screenshot({ path: laptopShot });
  console.log(`ok: phone stream ${p.w.toFixed(0)}x${p.h.toFixed(0)}, controls from ${panel.y.toFixed(0)} px; laptop stream ${q.w.toFixed(0)} px wide, plot to ${(plot.y + plot.h).toFixed(0)} px`);
} catch (e) {
  fail(e.message);
} finally {
  await browser.close();
  server.kill("SIGTERM");
}
