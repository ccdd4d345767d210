// Browser test of --control-auth: a viewer without credentials watches with the controls
// read-only and cannot steer (sign-in fails, a control's POST is refused); a viewer whose
// browser has the operator's credentials signs in, the controls unlock, and a slider steers.
// Usage: node signin_test.mjs HDRCAST_EXE SCENE
import { fail, launchBrowser, startServer, waitForStream, within } from "./harness.mjs";

const [, , exe, scene] = process.argv;

const { server, url } = await startServer(exe, ["serve", scene, "--port", "0", "--control-auth", "op:secret"]);
const browser = await launchBrowser();
const readOnly = (page) => page.evaluate(() =>
  document.getElementById("exposure_bias").disabled && !document.getElementById("signin").hidden);
const params = async () => (await fetch(url + "api/params")).json();
try {
  for (const [who, credentials] of [["a viewer", undefined],
                                    ["a wrong password", { username: "op", password: "guess" }]]) {
    const context = await browser.newContext(credentials ? { httpCredentials: credentials } : {});
    const page = await context.newPage();
    await page.goto(url);
    await waitForStream(page);
    if (!(await within(10, () => readOnly(page)))) fail(`${who}: the controls are not read-only`);
    if (credentials) {
      // (Without any, a browser asks its user for them: headless, nobody answers.)
      await page.click("#signin");
      const refused = await within(10, async () =>
        /operator's credentials/.test(await page.textContent("#message")));
      if (!refused) fail(`${who}: sign-in did not say it needs the operator's credentials`);
    }
    const post = await fetch(url + "api/params", { method: "POST", body: '{"exposure_bias": 3}',
      headers: credentials ? { Authorization: "Basic " + btoa(credentials.username + ":" + credentials.password) } : {} });
    if (post.status !== 401) fail(`${who}: a POST of the parameters got ${post.status}, not 401`);
    if (!(await readOnly(page))) fail(`${who}: the controls unlocked without the credentials`);
    // Watching stays open: the stream still arrives.
    const n0 = (await (await fetch(url + "api/state")).json()).encoded;
    if (!(await within(10, async () => (await (await fetch(url + "api/state")).json()).encoded > n0 + 5)))
      fail(`${who}: the stream stopped`);
    await context.close();
  }
  const before = (await params()).exposure_bias;
  const context = await browser.newContext({ httpCredentials: { username: "op", password: "secret" } });
  const page = await context.newPage();
  await page.goto(url);
  await waitForStream(page);
  if (!(await within(10, () => readOnly(page)))) fail("the operator's page starts read-only until sign-in");
  await page.click("#signin");
  const unlocked = await within(10, () => page.evaluate(() =>
    !document.getElementById("exposure_bias").disabled && document.getElementById("signin").hidden));
  if (!unlocked) fail("signing in with the operator's credentials did not unlock the controls");
  await page.$eval("#exposure_bias", (el) => { el.value = "-2"; el.dispatchEvent(new Event("input")); el.dispatchEvent(new Event("change")); });
  const steered = await within(10, async () => (await params()).exposure_bias === -2);
  if (!steered) fail(`the operator's slider did not steer (exposure_bias ${before} -> ${(await params()).exposure_bias})`);
  // The refresh of the state keeps the operator's controls unlocked.
  await page.waitForTimeout(1500);
  if (await readOnly(page)) fail("the operator's controls locked again");
  if (!process.exitCode) console.log("ok: read-only without credentials and with a wrong password; the operator signs in and steers");
} catch (e) {
  fail(e.message);
} finally {
  await browser.close();
  server.kill("SIGTERM");
}
