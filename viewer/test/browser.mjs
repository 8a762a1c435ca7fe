// What the viewer's browser checks share: a page of the viewer opened in headless chromium (WebGL on
// SwiftShader) with every console error, page error and request beyond the file itself reported as a failure,
// and the check that a screenshot of its canvas is not blank.
import path from 'node:path';
import puppeteer from 'puppeteer-core';
import { PNG } from 'pngjs';

export const chromiumPath = () => process.env.CHROMIUM || '/usr/bin/chromium';

// Opens `file`, waits for window.lspbdViewer.ready and runs body(page); `fail(why)` gets every failure.
export async function withPage(file, fail, body) {
  const browser = await puppeteer.launch({
    executablePath: chromiumPath(),
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--window-size=1000,700'],
    defaultViewport: { width: 1000, height: 700 },
  });
  try {
    const page = await browser.newPage();
    const url = 'file://' + path.resolve(file);
    page.on('console', (m) => { if (m.type() === 'error') fail(`console error: ${m.text()}`); });
    let crashed;
    const crash = new Promise((resolve) => { crashed = resolve; });
    page.on('pageerror', (e) => { fail(`page error: ${e.message}`); crashed(false); });
    page.on('request', (r) => {
      const u = r.url();
      if (u !== url && !u.startsWith('data:') && !u.startsWith('blob:')) fail(`the page asked for ${u} (it must need nothing else)`);
    });
    await page.goto(url, { waitUntil: 'load' });
    // Ready, or a script error first (then waiting longer would only delay the failure).
    const ready = await Promise.race([
      page.waitForFunction(() => window.lspbdViewer && window.lspbdViewer.ready, { timeout: 30000 }).then(() => true, () => false),
      crash]);
    if (!ready) fail('window.lspbdViewer never became ready');
    else await body(page);
  } finally {
    await browser.close();
  }
}

// The canvas at time t saved to `file` (the HTML controls and legend hidden: only the WebGL canvas counts);
// a failure when it is blank. Returns the decoded PNG.
export async function checkScreenshot(page, t, file, fail) {
  await page.evaluate((tt) => window.lspbdViewer.setTime(tt), t);
  await page.evaluate(() => { document.getElementById('lspbd-ui').style.display = 'none'; });
  await new Promise((r) => setTimeout(r, 300));
  const png = PNG.sync.read(await page.screenshot({ path: file }));
  let drawn = 0;
  const colours = new Set();
  for (let i = 0; i < png.data.length; i += 4) {
    const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
    if (r < 245 || g < 245 || b < 245) drawn++;
    colours.add((r >> 3) << 10 | (g >> 3) << 5 | (b >> 3));
  }
  const share = drawn / (png.width * png.height);
  console.log(`screenshot ${file}: ${png.width}x${png.height}, ${(100 * share).toFixed(1)}% drawn, ${colours.size} colours`);
  if (share < 0.01 || colours.size < 16) fail(`the screenshot is blank (${(100 * share).toFixed(2)}% drawn, ${colours.size} colours)`);
  await page.evaluate(() => { document.getElementById('lspbd-ui').style.display = ''; });
  return png;
}
