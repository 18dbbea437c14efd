// node tests/web/measure.mjs DIR/index.html [...]: first-frame time and frames per second of
// galleries in headless Chromium (scripts/bench_gallery.py prints them). One JSON line each.
import fs from "node:fs";
import { launch, openGallery } from "./lib.mjs";

const browser = await launch();
try {
  for (const index of process.argv.slice(2)) {
    const { page, problems, loaded } = await openGallery(browser, index);
    const out = await page.evaluate(async () => {
      const g = window.__gallery;
      const r = { models: g.state.models.length, firstFrameMs: g.firstFrameMs, initMs: g.state.initMs,
        contextMs: g.state.contextMs };
      r.orbit = await g.measure("orbit", 60);
      r.all = await g.measure("all", 30);
      r.scroll = await g.measure("scroll", 60, 9);
      return r;
    });
    out.index = index;
    out.problems = problems;
    // Page weight: the bytes of every file the page loaded (with WebGL the stills stay unloaded).
    out.files = loaded.length;
    out.pageBytes = loaded.reduce((s, f) => s + fs.statSync(f).size, 0);
    console.log(JSON.stringify(out));
    await page.close();
  }
} finally {
  await browser.close();
}
