// What the depth cameras perceived (a scene's "perception"), drawn beside the true obstacles: each camera as
// a pyramid at its pose, and at time t each camera's last frame that had arrived by then -- its obstacle
// boxes where the controller used them (moved on by their velocity since the frame was taken) and the
// occupied voxels of the map.
import * as THREE from 'three';
import { v3, quaternionOfRows } from './geom.js';

const BOX_COLOR = 0xd62ad6;     // magenta: apart from the measured tool path's and the arm's oranges
const VOXEL_COLOR = 0x6a3d9a;
const CAMERA_COLOR = 0x1b4f72;
const css = (c) => '#' + c.toString(16).padStart(6, '0');

// The index of the last of the ascending `times` at or before t, -1 before the first.
export function lastAtOrBefore(times, t) {
  let lo = -1, hi = times.length;  // times[lo] <= t < times[hi]
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}

// The camera's viewing pyramid, `depth` long: apex at the camera, base the image's rectangle (square pixels:
// the vertical field of view follows from the horizontal one and the image's shape), a tick on the image's
// top edge so that its up is seen.
function frustum(c, depth) {
  const pos = v3(c.position), fwd = v3(c.look_at).sub(pos).normalize();
  let right = fwd.clone().cross(v3(c.up || [0, 0, 1]));
  if (right.lengthSq() < 1e-12) right = fwd.clone().cross(new THREE.Vector3(1, 0, 0));  // up along the view
  if (right.lengthSq() < 1e-12) right = fwd.clone().cross(new THREE.Vector3(0, 1, 0));
  right.normalize();
  const up = right.clone().cross(fwd);
  const tx = Math.tan((c.fov_x_deg || 60) * Math.PI / 360), ty = tx * (c.height || 3) / (c.width || 4);
  const at = (x, y, z = 1) => pos.clone().addScaledVector(fwd, z * depth).addScaledVector(right, x * tx * depth)
    .addScaledVector(up, y * ty * depth);
  const corners = [at(-1, -1), at(1, -1), at(1, 1), at(-1, 1)];
  const tick = at(0, 1.4);
  const lines = [];
  corners.forEach((p, i) => lines.push(pos, p, p, corners[(i + 1) % 4]));
  lines.push(corners[2], tick, tick, corners[3]);
  const g = new THREE.Group();
  g.add(new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(lines),
                               new THREE.LineBasicMaterial({ color: CAMERA_COLOR })));
  const faces = [];
  corners.forEach((p, i) => faces.push(pos, p, corners[(i + 1) % 4]));
  g.add(new THREE.Mesh(new THREE.BufferGeometry().setFromPoints(faces), new THREE.MeshBasicMaterial(
    { color: CAMERA_COLOR, transparent: true, opacity: 0.15, side: THREE.DoubleSide, depthWrite: false })));
  g.name = 'depth camera';
  return g;
}

export class Perception {
  // p: the scene's "perception"; size: the length of the cameras' pyramids (task units).
  constructor(p, size) {
    const cameras = p.cameras || [], frames = p.frames || [];
    this.frames = frames;
    this.group = new THREE.Group();
    this.legend = [];
    // Per camera: its frames (indices into `frames`) in the order of arrival, and what is drawn of it.
    this.cams = cameras.map(() => ({ frames: [], arrived: [], shown: null, boxes: [], voxels: null }));
    frames.forEach((f, i) => {
      const c = this.cams[f.camera];
      if (!c) throw new Error(`perception frame ${i}: camera ${f.camera} is not one of the ${cameras.length} cameras`);
      for (const o of f.obstacles || [])
        if (o.type !== 'cuboid') throw new Error(`perception frame ${i}: obstacle '${o.name}' is a '${o.type}', not a cuboid`);
      c.frames.push(i);
    });
    // Stable: frames arriving together keep their order, the later one is shown.
    for (const c of this.cams) {
      c.frames.sort((a, b) => frames[a].arrived - frames[b].arrived);
      c.arrived = c.frames.map((i) => frames[i].arrived);
    }
    cameras.forEach((c) => this.group.add(frustum(c, size)));
    if (cameras.length) this.legend.push(['depth camera', css(CAMERA_COLOR)]);

    // A pool of unit boxes per camera, as many as its fullest frame has obstacles: scaled and placed per t.
    const unit = new THREE.EdgesGeometry(new THREE.BoxGeometry(1, 1, 1));
    const boxMat = new THREE.LineBasicMaterial({ color: BOX_COLOR });
    let anyBox = false, anyVoxel = false;
    this.cams.forEach((c, k) => {
      const most = Math.max(0, ...c.frames.map((i) => (frames[i].obstacles || []).length));
      for (let j = 0; j < most; j++) {
        const box = new THREE.LineSegments(unit, boxMat);
        box.name = `perceived by camera ${k}`;
        box.visible = false;
        this.group.add(box);
        c.boxes.push(box);
      }
      anyBox ||= most > 0;
      const voxels = Math.max(0, ...c.frames.map((i) => (frames[i].voxels || []).length));
      if (voxels > 0) {
        if (!(p.voxel > 0)) throw new Error(`perception: the voxels need a positive "voxel" edge (got ${p.voxel})`);
        const e = p.voxel;
        c.voxels = new THREE.InstancedMesh(new THREE.BoxGeometry(e, e, e), new THREE.MeshStandardMaterial(
          { color: VOXEL_COLOR, transparent: true, opacity: 0.5, depthWrite: false }), voxels);
        c.voxels.count = 0;
        // Its bounding sphere would be computed once, for the first frame's voxels: never cull it instead.
        c.voxels.frustumCulled = false;
        c.voxels.name = `voxels of camera ${k}`;
        this.group.add(c.voxels);
        anyVoxel = true;
      }
    });
    if (anyBox) this.legend.push(['perceived obstacles', css(BOX_COLOR)]);
    if (anyVoxel) this.legend.push(['occupied voxels (depth camera)', css(VOXEL_COLOR)]);
  }

  update(t) {
    for (const c of this.cams) {
      const k = lastAtOrBefore(c.arrived, t);
      const index = k < 0 ? -1 : c.frames[k];
      const f = index < 0 ? null : this.frames[index];
      const obstacles = f ? f.obstacles || [] : [];
      // The boxes move with t (the controller extrapolates them from when the frame was taken).
      c.boxes.forEach((box, j) => {
        const o = obstacles[j];
        box.visible = !!o;
        if (!o) return;
        box.position.copy(v3(o.center)).addScaledVector(v3(o.velocity || [0, 0, 0]), t - f.taken);
        box.scale.copy(v3(o.size));
        box.quaternion.copy(o.rotation ? quaternionOfRows(o.rotation) : new THREE.Quaternion());
      });
      // The voxels only change with the frame.
      if (c.voxels && c.shown !== index) {
        const vs = f ? f.voxels || [] : [];
        const m = new THREE.Matrix4();
        vs.forEach((p, j) => c.voxels.setMatrixAt(j, m.makeTranslation(v3(p))));
        c.voxels.count = vs.length;
        c.voxels.instanceMatrix.needsUpdate = true;
      }
      c.shown = index;
    }
  }

  // What update(t) drew, read back from the objects: the frame (index into "frames") shown per camera or -1,
  // the boxes [cx, cy, cz, sx, sy, sz] camera by camera, and the voxel cubes drawn.
  state() {
    const boxes = [];
    for (const c of this.cams)
      for (const b of c.boxes) if (b.visible) boxes.push([...b.position.toArray(), ...b.scale.toArray()]);
    return {
      frames: this.cams.map((c) => (c.shown === null ? -1 : c.shown)),
      boxes,
      voxels: this.cams.reduce((n, c) => n + (c.voxels ? c.voxels.count : 0), 0),
    };
  }

  // The cameras' pyramids, for framing the view.
  bounds() {
    const b = new THREE.Box3();
    this.group.children.filter((g) => g.name === 'depth camera').forEach((g) => b.expandByObject(g));
    return b;
  }
}
