// The viewer's drawing of what the depth cameras perceived, in headless chromium: a page is made here from
// a viewer document (DOC.json, the hand-made perception-scene.json) and the bundle the way view_html
// (src/task/view.cpp) makes one, then checked: no console or page errors, no request beyond the file, at
// several times the frame shown per camera (the last arrived), the perceived boxes (centre + velocity *
// (t - taken)) and the voxel count as computed here from DOC.json, the true obstacles where they are, the
// legend's entries, magenta boxes in the picture only once a frame has arrived, and a screenshot that is not
// blank. Exit 0 when every check holds, 1 otherwise (the reasons on stderr), 77 when chromium or the bundle
// is missing. Usage: node check-perception.mjs BUNDLE DOC.json PAGE.html SCREENSHOT.png
import fs from 'node:fs';
import { withPage, checkScreenshot, chromiumPath } from './browser.mjs';

const [bundle_file, doc_file, page_file, shot_file] = process.argv.slice(2);
if (!shot_file) { console.error('usage: node check-perception.mjs BUNDLE DOC.json PAGE.html SCREENSHOT.png'); process.exit(2); }
for (const f of [chromiumPath(), bundle_file])
  if (!fs.existsSync(f)) { console.log(`SKIP: ${f} is missing (scripts/install-deps, and build lspbd_viewer)`); process.exit(77); }
const failures = [];
const fail = (why) => { failures.push(why); console.error('FAIL: ' + why); };

// The page as view_html writes it: "</" and "<!--" escaped in the JSON, "</script" in the script.
const docText = fs.readFileSync(doc_file, 'utf8');
const doc = JSON.parse(docText);
const data = JSON.stringify(doc).replaceAll('</', '<\\/').replaceAll('<!--', '<\\u0021--');
const script = fs.readFileSync(bundle_file, 'utf8').replace(/<\/(?=script)/gi, '<\\/');
fs.writeFileSync(page_file, '<!doctype html>\n<html lang="en"><head><meta charset="utf-8"><title>check-perception</title>\n' +
  '<style>html,body{margin:0;height:100%;overflow:hidden}canvas{display:block}' +
  '#lspbd-ui{position:absolute;top:8px;left:8px}</style></head>\n<body>\n<div id="lspbd-ui"></div>\n' +
  `<script id="lspbd-data" type="application/json">${data}</script>\n<script>\n${script}\n</script>\n</body></html>\n`);

const scene = doc.scenes[0];
const P = scene.perception;

// What must be drawn at t, from the document alone: per camera the last frame (in the document's order) that
// arrived at or before t, its boxes moved on from when it was taken, its voxels.
function expected(t) {
  const frames = P.cameras.map((_, k) => {
    let last = -1;
    P.frames.forEach((f, i) => { if (f.camera === k && f.arrived <= t) last = i; });
    return last;
  });
  const boxes = [];
  let voxels = 0;
  for (const i of frames) {
    if (i < 0) continue;
    const f = P.frames[i];
    for (const o of f.obstacles) boxes.push([...o.center.map((c, j) => c + o.velocity[j] * (t - f.taken)), ...o.size]);
    voxels += f.voxels.length;
  }
  return { frames, boxes, voxels };
}

// Pixels of the perceived boxes' magenta (0xd62ad6, allowing for antialiasing).
function boxPixels(png) {
  let n = 0;
  for (let i = 0; i < png.data.length; i += 4) {
    const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
    if (r > 170 && g < 110 && b > 170) n++;
  }
  return n;
}

// Before any frame, at arrivals (inclusive), between them with both cameras shown, and held after the last.
const TIMES = [0.2, 0.5, 0.75, 0.9999, 1.0, 1.2, 1.4999, 1.5, 2.0, 2.5, 2.9];
await withPage(page_file, fail, async (page) => {
  const range = await page.evaluate(() => window.lspbdViewer.range());
  if (!(range[0] <= TIMES[0] && range[1] >= TIMES[TIMES.length - 1])) fail(`the time range ${range} does not cover the checked times`);
  for (const t of TIMES) {
    const got = await page.evaluate((tt) => window.lspbdViewer.perceivedAt(tt), t);
    const want = expected(t);
    let worst = got.boxes.length === want.boxes.length ? 0 : Infinity;
    if (worst === 0) want.boxes.forEach((b, k) => b.forEach((v, j) => { worst = Math.max(worst, Math.abs(v - got.boxes[k][j])); }));
    console.log(`t = ${t} s: frames ${JSON.stringify(got.frames)} (want ${JSON.stringify(want.frames)}), ` +
                `${got.boxes.length} boxes (want ${want.boxes.length}, worst |diff| ${worst}), ${got.voxels} voxels (want ${want.voxels})`);
    if (JSON.stringify(got.frames) !== JSON.stringify(want.frames))
      fail(`t = ${t} s: frames ${JSON.stringify(got.frames)}, not ${JSON.stringify(want.frames)}`);
    if (!(worst <= 1e-9)) fail(`t = ${t} s: boxes drawn ${JSON.stringify(got.boxes)}, not ${JSON.stringify(want.boxes)}`);
    if (got.voxels !== want.voxels) fail(`t = ${t} s: ${got.voxels} voxels drawn, not ${want.voxels}`);
    // The true obstacles, known and unknown, still move as the task says.
    const centres = await page.evaluate((tt) => window.lspbdViewer.obstacleCentres(tt), t);
    const wantCentres = scene.obstacles.map((o) => o.center.map((c, j) => c + (o.velocity || [0, 0, 0])[j] * t));
    const off = Math.max(...wantCentres.map((c, k) => Math.max(...c.map((v, j) => Math.abs(v - centres[k][j])))));
    if (centres.length !== wantCentres.length || !(off <= 1e-9))
      fail(`t = ${t} s: obstacles at ${JSON.stringify(centres)}, not ${JSON.stringify(wantCentres)}`);
  }
  const legend = await page.evaluate(() => [...document.querySelectorAll('#legend > div')].map((d) => d.textContent));
  console.log(`legend: ${legend.join(' | ')}`);
  for (const want of ['obstacles', 'unknown obstacles (true)', 'perceived obstacles', 'occupied voxels (depth camera)', 'depth camera'])
    if (!legend.includes(want)) fail(`the legend has no '${want}'`);
  const before = boxPixels(await checkScreenshot(page, 0.2, shot_file.replace(/(\.png)?$/, '-before.png'), fail));
  const after = boxPixels(await checkScreenshot(page, 2.0, shot_file, fail));
  console.log(`box pixels: ${before} before the first frame, ${after} at t = 2 s`);
  if (before > 20 || after < 200)
    fail(`the perceived boxes are not drawn (${before} box pixels before the first frame, ${after} with boxes)`);
});
if (failures.length) { console.error(`${failures.length} check(s) failed`); process.exit(1); }
console.log('perception page ok');
