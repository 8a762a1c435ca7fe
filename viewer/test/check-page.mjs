// Opens a page of `lspbd view` in headless chromium (WebGL on SwiftShader) and checks it: no console
// errors or page errors, no request beyond the file itself (the page is self-contained), the arm's joint
// angles the page reports at a time equal sim.csv's there (linear between its rows, computed here from the
// file), and a screenshot that is not blank. Exit 0 when every check holds, 1 otherwise (the reasons on
// stderr). Usage: node check-page.mjs PAGE.html SIM.csv TIME SCREENSHOT.png
import fs from 'node:fs';
import { withPage, checkScreenshot } from './browser.mjs';

// OBSTACLES (optional): a JSON file of where each obstacle's centre must be at TIME (moving ones moved).
const [page_file, sim_file, time_arg, shot_file, obstacles_file] = process.argv.slice(2);
if (!shot_file) { console.error('usage: node check-page.mjs PAGE.html SIM.csv TIME SCREENSHOT.png'); process.exit(2); }
const T = Number(time_arg);
const failures = [];
const fail = (why) => { failures.push(why); console.error('FAIL: ' + why); };

// sim.csv's joint angles at T (or the columns matching `re`), interpolated linearly between the rows around it.
function expectedAngles(file, t, re = /^q\d+$/) {
  const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
  const head = lines[0].split(',');
  const ti = head.indexOf('t');
  const qi = head.map((h, i) => [h, i]).filter(([h]) => re.test(h)).map(([, i]) => i);
  if (!qi.length) return null;
  const rows = lines.slice(1).map((l) => l.split(',').map(Number));
  let k = rows.findIndex((r) => r[ti] > t);
  if (k <= 0) throw new Error(`time ${t} s is not inside sim.csv's ${rows[0][ti]} .. ${rows[rows.length - 1][ti]} s`);
  const a = rows[k - 1], b = rows[k], w = (t - a[ti]) / (b[ti] - a[ti]);
  return qi.map((i) => a[i] + w * (b[i] - a[i]));
}

await withPage(page_file, fail, async (page) => {
  const names = await page.evaluate(() => window.lspbdViewer.jointNames());
  const got = await page.evaluate((t) => window.lspbdViewer.jointAngles(t), T);
  const want = expectedAngles(sim_file, T);
  if (!got || names.length !== want.length) {
    fail(`the page reports ${names.length} joints, sim.csv has ${want.length}`);
  } else {
    let worst = 0;
    names.forEach((n, j) => { worst = Math.max(worst, Math.abs(got[n] - want[j])); });
    console.log(`joint angles at t = ${T} s: page ${names.map((n) => got[n].toFixed(6)).join(' ')}`);
    console.log(`                     sim.csv ${want.map((v) => v.toFixed(6)).join(' ')}  (worst |diff| ${worst.toExponential(2)} rad)`);
    if (!(worst <= 1e-9)) fail(`joint angles differ from sim.csv by ${worst} rad at t = ${T} s`);
  }
  // With an intruder (sim.csv's intruder_x/y/z): the page draws its body where the log says it was.
  const wantIntruder = expectedAngles(sim_file, T, /^intruder_[xyz]$/);
  if (wantIntruder) {
    const got = await page.evaluate((t) => window.lspbdViewer.intruderCentre(t), T);
    const worst = got ? Math.max(...wantIntruder.map((v, i) => Math.abs(v - got[i]))) : Infinity;
    console.log(`intruder at t = ${T} s: page ${JSON.stringify(got)}, sim.csv ${JSON.stringify(wantIntruder)}`);
    if (!(worst <= 1e-9)) fail(`intruder drawn at ${JSON.stringify(got)}, not at sim.csv's ${JSON.stringify(wantIntruder)}`);
  }
  if (obstacles_file) {
    const want = JSON.parse(fs.readFileSync(obstacles_file, 'utf8'));
    const got = await page.evaluate((t) => window.lspbdViewer.obstacleCentres(t), T);
    const worst = Math.max(...want.map((c, k) => Math.max(...c.map((v, i) => Math.abs(v - got[k][i])))));
    console.log(`obstacle centres at t = ${T} s: page ${JSON.stringify(got)}, expected ${JSON.stringify(want)}`);
    if (got.length !== want.length || !(worst <= 1e-9)) fail(`obstacles drawn at ${JSON.stringify(got)}, not ${JSON.stringify(want)}`);
  }
  await checkScreenshot(page, T, shot_file, fail);
});
if (failures.length) { console.error(`${failures.length} check(s) failed`); process.exit(1); }
console.log('page ok');
