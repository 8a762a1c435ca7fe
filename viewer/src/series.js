// Time series of the page's data: linear interpolation at a time, and the time span of a scene.

// The sample of `values` (one array per time of `ts`, ascending) at time t: linear between neighbours,
// held at the ends.
export function interpolate(ts, values, t) {
  const n = ts.length;
  if (n === 0) throw new Error('empty time series');
  if (t <= ts[0]) return values[0];
  if (t >= ts[n - 1]) return values[n - 1];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ts[mid] <= t) lo = mid; else hi = mid;
  }
  const w = (t - ts[lo]) / (ts[hi] - ts[lo]);
  return values[lo].map((a, i) => a + w * (values[hi][i] - a));
}

// [first, last] time over the arm's log, the timed reproductions and the depth cameras' frame arrivals ([0, 0]
// when nothing is timed).
export function timeRange(scene) {
  let a = Infinity, b = -Infinity;
  const take = (ts) => { if (ts && ts.length) { a = Math.min(a, ts[0]); b = Math.max(b, ts[ts.length - 1]); } };
  if (scene.arm) take(scene.arm.t);
  (scene.reproductions || []).forEach((r) => take(r.t));
  if (scene.perception) take((scene.perception.frames || []).map((f) => f.arrived).sort((x, y) => x - y));
  return Number.isFinite(a) ? [a, b] : [0, 0];
}
