// Drives sg web's page in Debian's headless Chromium (puppeteer-core), for
// tests/web/test_web.cpp:
//   node page_test.mjs URL OUT_DIR
// Opens URL, prints "ready" once the page drew its first graph, then
// records until OUT_DIR/stop exists: every graph the page drew (the page's
// window.sgShown), a screenshot of each new graph (OUT_DIR/state_N.png),
// the watches' truth and explanation as the page showed them, the banner
// when sgd went away, and at the end the timeline's rows, the bytes the page
// loaded and the time to its first graph. Prints one JSON line with all of
// it. Exits 1 on a browser error, or a page error in the console.
import fs from "node:fs";
import path from "node:path";
import puppeteer from "puppeteer-core";

const [url, outDir] = process.argv.slice(2);
if (!url || !outDir) {
  console.error("usage: node page_test.mjs URL OUT_DIR");
  process.exit(2);
}
const chromium = process.env.SG_CHROMIUM || "/usr/bin/chromium";
const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run"],
});
const errors = [];
let bytes = 0;
const requests = [];
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 900 });
  page.on("pageerror", (e) => errors.push(`page error: ${e.message}`));
  page.on("console", (m) => { if (m.type() === "error") errors.push(`console: ${m.text()}`); });
  page.on("response", async (r) => {
    // The page's own files (the stream never ends: not counted).
    if (r.url().endsWith("/api/stream")) return;
    try {
      const body = await r.buffer();
      bytes += body.length;
      requests.push({ url: r.url(), status: r.status(), bytes: body.length });
    } catch { /* a redirect has no body */ }
  });
  await page.goto(url, { waitUntil: "load" });
  await page.waitForFunction(() => window.sgFirstGraphAt !== null, { timeout: 20000 });
  const firstGraphMs = await page.evaluate(() => window.sgFirstGraphAt);
  const loadMs = await page.evaluate(() => performance.getEntriesByType("navigation")[0].loadEventEnd);
  console.log("ready");

  const conditions = [];  // every change of what the conditions panel says
  const banners = [];     // every change of the banner: {shown, text}
  const drawings = [];     // for each screenshot: the picture's boxes, stacks and highlighted objects
  let screenshots = 0, seenGraphs = 0, lastFacts = "", lastConditions = "", lastBanner = "";
  const stopFile = path.join(outDir, "stop");
  while (!fs.existsSync(stopFile)) {
    const s = await page.evaluate(() => ({
      n: window.sgShown.length,
      last: window.sgShown.length ? window.sgShown[window.sgShown.length - 1] : null,
      watches: [...document.querySelectorAll("#conditions li[data-name]")].map((li) => ({
        name: li.dataset.name, holds: li.dataset.holds === "true", explanation: li.querySelector("pre")?.textContent ?? "",
      })),
      banner: { shown: !document.getElementById("banner").hidden, text: document.getElementById("banner").textContent,
                badge: document.getElementById("connection").textContent },
    }));
    if (s.n > seenGraphs && s.last) {
      seenGraphs = s.n;
      const facts = s.last.facts.join("\n");
      if (facts !== lastFacts) {
        lastFacts = facts;
        await page.screenshot({ path: path.join(outDir, `state_${++screenshots}.png`) });
        drawings.push(await page.evaluate(() => ({
          event: Number(document.getElementById("graph").dataset.event),
          nodes: document.querySelectorAll("#graph svg g.node").length,
          stacks: document.querySelectorAll("#graph svg g.cluster").length,
          highlighted: document.querySelectorAll('#graph svg g.node polygon[fill="#ffb347"]').length,
        })));
      }
    }
    const c = JSON.stringify(s.watches);
    if (c !== lastConditions) {
      lastConditions = c;
      conditions.push(...s.watches.map((w) => ({ ...w, at: Date.now() })));
    }
    const b = JSON.stringify(s.banner);
    if (b !== lastBanner) {
      lastBanner = b;
      banners.push(s.banner);
    }
    await new Promise((r) => setTimeout(r, 40));
  }
  await page.screenshot({ path: path.join(outDir, "final.png") });
  const result = await page.evaluate(() => ({
    shown: window.sgShown,
    timeline: [...document.querySelectorAll("#timeline tbody tr")].map((tr) => Number(tr.dataset.event)),
  }));
  // The filter: the rows that change cone_1 only.
  await page.type("#filter-object", "cone_1");
  const filtered = await page.evaluate(() =>
    [...document.querySelectorAll("#timeline tbody tr")].filter((tr) => !tr.hidden).map((tr) => Number(tr.dataset.event)));
  console.log(JSON.stringify({ ...result, drawings, filtered, conditions, banners, screenshots, firstGraphMs, loadMs, bytes, requests, errors }));
} finally {
  await browser.close();
}
process.exit(errors.length ? 1 : 0);
