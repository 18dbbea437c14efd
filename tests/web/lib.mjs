// Shared by tests/web/*.test.mjs and scripts/bench_gallery.py (via tests/web/measure.mjs):
// Debian's /usr/bin/chromium driven by npm playwright-core (web/gallery/node_modules).
// No GPU here: WebGL runs on SwiftShader through ANGLE, which Chromium only allows for WebGL
// with --enable-unsafe-swiftshader; --disable-gpu-compositing keeps the page's compositing on
// the CPU instead of a second trip through SwiftShader (5 -> 20 fps here; docs/gallery.md).
import { createRequire } from "node:module";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
export const ROOT = path.resolve(here, "..", "..");
const require = createRequire(path.join(ROOT, "web", "gallery", "package.json"));
export const { chromium } = require("playwright-core");

export const CHROMIUM = process.env.SKELFORM_CHROMIUM || "/usr/bin/chromium";
export const GL_ARGS = ["--use-angle=swiftshader-webgl", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
  "--disable-gpu-compositing"];

export async function launch({ webgl = true } = {}) {
  return chromium.launch({ executablePath: CHROMIUM, args: webgl ? GL_ARGS : ["--disable-webgl", "--disable-3d-apis"] });
}

export function fileUrl(p) {
  return "file://" + path.resolve(p).split(path.sep).map(encodeURIComponent).join("/");
}

// Opens the page, records page errors and dialogs (an XSS would alert()), waits for the first frame.
export async function openGallery(browser, indexPath, viewport = { width: 1200, height: 800 }) {
  const page = await browser.newPage({ viewport });
  const problems = [], loaded = [];
  page.on("requestfinished", (r) => { if (r.url().startsWith("file:")) loaded.push(fileURLToPath(r.url())); });
  page.on("pageerror", (e) => problems.push("pageerror: " + e.message));
  page.on("dialog", (d) => { problems.push("dialog: " + d.message()); d.dismiss().catch(() => {}); });
  page.on("requestfailed", (r) => problems.push("requestfailed: " + r.url()));
  await page.goto(fileUrl(indexPath));
  await page.waitForFunction(() => document.documentElement.dataset.firstFrame === "1", null, { timeout: 60000 });
  return { page, problems, loaded };
}

// Per visible model: how many pixels of its viewport (read back from the one WebGL canvas)
// differ from the viewport background, and a hash of them.
export async function viewportPixels(page) {
  return page.evaluate(() => {
    const canvas = document.getElementById("gl");
    const gl = canvas.getContext("webgl");
    const dpr = canvas.width / window.innerWidth;
    const bg = [236, 238, 241];
    return window.__gallery.state.models.filter((m) => !m.card.hidden).map((m) => {
      const r = m.view.getBoundingClientRect();
      const x = Math.max(0, Math.round(r.left * dpr)), w = Math.min(canvas.width, Math.round(r.right * dpr)) - x;
      const top = Math.max(0, Math.round(r.top * dpr)), bottom = Math.min(canvas.height, Math.round(r.bottom * dpr));
      const h = bottom - top;
      if (w <= 0 || h <= 0) return { name: m.info.name, visible: false };
      const px = new Uint8Array(w * h * 4);
      gl.readPixels(x, canvas.height - bottom, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
      let fg = 0, bgCount = 0, hash = 0;
      for (let i = 0; i < px.length; i += 4) {
        const d = Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]);
        if (px[i + 3] === 255 && d <= 3) bgCount++; else if (px[i + 3] === 255) fg++;
        hash = (hash * 31 + px[i] + 7 * px[i + 1] + 13 * px[i + 2]) >>> 0;
      }
      return { name: m.info.name, visible: true, pixels: w * h, foreground: fg, background: bgCount, hash, budget: m.budget };
    });
  });
}
