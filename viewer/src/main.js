// The lspbd run viewer: reads the run's data from <script id="lspbd-data"> (written by `lspbd view`) and draws
// it with three.js -- the arm from its URDF animated by the logged joint angles, obstacles (moving ones
// moving; those the controller was not told about fainter), what the depth cameras perceived
// (perception.js), demonstrations, reproductions, goal, contact events and the workspace box. 2-D data get a
// top-down orthographic view. window.lspbdViewer exposes the state the browser tests check.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { STLLoader } from 'three/addons/loaders/STLLoader.js';
import URDFLoader from 'urdf-loader';
import { interpolate, timeRange } from './series.js';
import { v3, quaternionOfRows } from './geom.js';
import { Perception } from './perception.js';

const COLORS = [0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd, 0x8c564b, 0xe377c2, 0x17becf, 0xbcbd22];
const DEMO_COLOR = 0x7f7f7f;

function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function polyline(points, color, opacity = 1) {
  const g = new THREE.BufferGeometry().setFromPoints(points.map(v3));
  return new THREE.Line(g, new THREE.LineBasicMaterial({ color, transparent: opacity < 1, opacity }));
}

const OBSTACLE_COLOR = 0xb03030;

function obstacleMesh(o) {
  // An unknown obstacle (the controller could only see it through the camera): a faint body under a
  // wireframe, so that it differs from the known ones and from the perceived boxes (orange edges).
  const known = o.known !== false;
  const mat = new THREE.MeshStandardMaterial({ color: OBSTACLE_COLOR, transparent: true, opacity: known ? 0.45 : 0.15,
                                               depthWrite: known });
  let mesh;
  if (o.type === 'sphere') {
    mesh = new THREE.Mesh(new THREE.SphereGeometry(o.radius, 32, 16), mat);
  } else if (o.type === 'cylinder') {
    mesh = new THREE.Mesh(new THREE.CylinderGeometry(o.radius, o.radius, o.height, 32), mat);
    // three's cylinder runs along y; turn it onto the obstacle's axis.
    mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), v3(o.axis).normalize());
  } else if (o.type === 'cuboid') {
    mesh = new THREE.Mesh(new THREE.BoxGeometry(o.size[0], o.size[1], o.size[2]), mat);
    mesh.quaternion.copy(quaternionOfRows(o.rotation));
  } else {
    throw new Error(`obstacle '${o.name}': unknown type '${o.type}'`);
  }
  if (!known) mesh.add(new THREE.Mesh(mesh.geometry, new THREE.MeshBasicMaterial(
    { color: OBSTACLE_COLOR, wireframe: true, transparent: true, opacity: 0.5 })));
  mesh.name = o.name;
  return mesh;
}

// Meshes of the URDF come inlined by `lspbd view` (base64 by file name): the page needs no network.
function meshLoader(meshes) {
  return (path, manager, done) => {
    const key = Object.keys(meshes).find((k) => path.endsWith(k));
    if (!key) { done(null, new Error(`mesh '${path}' is not inlined in the page`)); return; }
    const bytes = Uint8Array.from(atob(meshes[key]), (c) => c.charCodeAt(0));
    if (!/\.stl$/i.test(key)) { done(null, new Error(`mesh '${key}': only STL meshes are supported`)); return; }
    const geom = new STLLoader().parse(bytes.buffer);
    done(new THREE.Mesh(geom, new THREE.MeshStandardMaterial({ color: 0xcccccc })));
  };
}

// Links without a visual (the bundled iiwa14.urdf has only kinematics) are drawn as rods from each link's
// frame to its child joints' frames, with a ball at every joint, so that the arm's pose is seen.
function addSkeleton(robot) {
  let reach = 0;
  robot.traverse((o) => { if (o.isURDFJoint) reach += o.position.length(); });
  const r = Math.max(reach / 40, 1e-3);
  const rod = new THREE.MeshStandardMaterial({ color: 0xf08c00 });
  const ball = new THREE.MeshStandardMaterial({ color: 0x555555 });
  robot.traverse((link) => {
    if (!link.isURDFLink) return;
    const hasVisual = link.children.some((c) => c.isURDFVisual || c.isURDFCollider);
    for (const joint of link.children.filter((c) => c.isURDFJoint)) {
      const off = joint.position.clone(), len = off.length();
      if (!hasVisual && len > 1e-9) {
        const m = new THREE.Mesh(new THREE.CylinderGeometry(r, r, len, 20), rod);
        m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), off.clone().normalize());
        m.position.copy(off).multiplyScalar(0.5);
        m.name = `rod ${link.name} -> ${joint.name}`;
        link.add(m);
      }
      if (joint.jointType !== 'fixed') {
        const b = new THREE.Mesh(new THREE.SphereGeometry(1.3 * r, 20, 10), ball);
        b.position.copy(off);
        link.add(b);
      }
    }
  });
}

class SceneView {
  constructor(data, root) {
    this.data = data;
    this.dim = data.dim;
    this.group = new THREE.Group();
    this.movers = [];      // objects with update(t)
    this.legend = [];      // [label, css color]
    this.obstacles = [];   // their meshes, in the data's order
    const range = timeRange(data);
    this.t0 = range[0];
    this.t1 = range[1];
    this.build();
    root.add(this.group);
  }

  build() {
    const d = this.data;
    const g = this.group;
    if (d.workspace) {
      const box = new THREE.Box3(v3(d.workspace.min), v3(d.workspace.max));
      g.add(new THREE.Box3Helper(box, 0x888888));
      this.legend.push(['workspace box', '#888888']);
    }
    (d.demonstrations || []).forEach((demo, i) => {
      g.add(polyline(demo.p, DEMO_COLOR, 0.7));
      if (i === 0) this.legend.push(['demonstrations', '#7f7f7f']);
    });
    const groups = [];
    (d.reproductions || []).forEach((r) => {
      const name = r.group || r.name;
      let k = groups.indexOf(name);
      if (k < 0) { groups.push(name); k = groups.length - 1; this.legend.push([name, '#' + COLORS[k % COLORS.length].toString(16).padStart(6, '0')]); }
      const color = COLORS[k % COLORS.length];
      g.add(polyline(r.p, color));
      if (r.t && r.t.length) {  // a marker that moves along the reproduction with the time
        const size = this.markerSize();
        const m = new THREE.Mesh(new THREE.SphereGeometry(size, 16, 8), new THREE.MeshStandardMaterial({ color }));
        m.update = (t) => { m.position.copy(v3(interpolate(r.t, r.p, t))); };
        g.add(m);
        this.movers.push(m);
      }
    });
    if (d.goal) {
      const s = this.markerSize() * 1.6;
      const goal = new THREE.Mesh(new THREE.OctahedronGeometry(s), new THREE.MeshStandardMaterial({ color: 0x00a000 }));
      goal.position.copy(v3(d.goal));
      g.add(goal);
      this.legend.push(['goal', '#00a000']);
    }
    (d.starts || []).forEach((p, i) => {
      const m = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1).scale(...Array(3).fill(this.markerSize())),
                               new THREE.MeshStandardMaterial({ color: 0x333333 }));
      m.position.copy(v3(p));
      g.add(m);
      if (i === 0) this.legend.push(['starts', '#333333']);
    });
    const obstacleLegend = new Set();
    (d.obstacles || []).forEach((o) => {
      const mesh = obstacleMesh(o);
      const c = v3(o.center), vel = v3(o.velocity || [0, 0, 0]);
      mesh.update = (t) => { mesh.position.copy(c).addScaledVector(vel, Math.max(t, 0)); };
      g.add(mesh);
      this.movers.push(mesh);
      this.obstacles.push(mesh);
      const entry = o.known === false ? ['unknown obstacles (true)', 'rgba(176,48,48,0.35)'] : ['obstacles', '#b03030'];
      if (!obstacleLegend.has(entry[0])) { obstacleLegend.add(entry[0]); this.legend.push(entry); }
    });
    if (d.perception) {
      this.perception = new Perception(d.perception, 12 * this.markerSize());
      g.add(this.perception.group);
      this.movers.push(this.perception);
      this.legend.push(...this.perception.legend);
    }
    (d.contacts || []).forEach((c, i) => {
      // Drawn over everything (the contact is at the tool, inside its own shape), about the tool's size.
      const r = Math.max(this.markerSize() * 1.3, 1.15 * (d.tool_radius || 0));
      const m = new THREE.Mesh(new THREE.SphereGeometry(r, 16, 8), new THREE.MeshBasicMaterial(
        { color: 0xff0000, transparent: true, opacity: 0.35, depthTest: false }));
      m.renderOrder = 10;
      m.position.copy(v3(c.p));
      m.update = (t) => { m.visible = t >= c.t; };
      g.add(m);
      this.movers.push(m);
      if (i === 0) this.legend.push(['contact events', '#ff0000']);
    });
    if (d.intruder && d.intruder.t && d.intruder.t.length) {
      // Where the intruder's body was (sim.csv's intruder_x/y/z): a body region yields to the arm, so this is
      // not its planned path. Its track, and the sphere moved along it with the time.
      const it = d.intruder;
      g.add(polyline(it.p, 0x3380e6, 0.6));
      const m = new THREE.Mesh(new THREE.SphereGeometry(it.radius, 32, 16), new THREE.MeshStandardMaterial(
        { color: 0x3380e6, transparent: true, opacity: 0.6 }));
      m.name = 'intruder';
      m.update = (t) => { m.position.copy(v3(interpolate(it.t, it.p, t))); };
      g.add(m);
      this.movers.push(m);
      this.intruder = m;
      this.legend.push(['intruder (as it went)', '#3380e6']);
    }
    if (d.arm) this.buildArm(d.arm);
  }

  buildArm(arm) {
    const loader = new URDFLoader();
    loader.loadMeshCb = meshLoader(arm.meshes || {});
    loader.parseCollision = true;  // collision shapes (the tool) are drawn too
    const robot = loader.parse(arm.urdf);
    addSkeleton(robot);
    const holder = new THREE.Group();
    holder.matrixAutoUpdate = false;
    // The base's pose in the task frame (task units) times the unit: the URDF is in metres.
    holder.matrix.fromArray(arm.base).multiply(new THREE.Matrix4().makeScale(arm.scale, arm.scale, arm.scale));
    holder.add(robot);
    this.group.add(holder);
    this.robot = robot;
    for (const name of arm.joints)
      if (!robot.joints[name]) throw new Error(`joint '${name}' of the log is not in the URDF`);
    const mover = {
      update: (t) => {
        const q = interpolate(arm.t, arm.q, t);
        arm.joints.forEach((name, j) => robot.setJointValue(name, q[j]));
      },
    };
    this.movers.push(mover);
    this.legend.push(['arm (URDF; rods where it has no visuals)', '#f08c00']);
  }

  markerSize() {
    const d = this.data;
    if (d.workspace) {
      const span = Math.max(...d.workspace.max.map((v, i) => v - d.workspace.min[i]).slice(0, this.dim));
      return span / 120;
    }
    const b = this.bounds();
    return Math.max(b.getSize(new THREE.Vector3()).length() / 150, 1e-6);
  }

  bounds() {
    const b = new THREE.Box3();
    const d = this.data;
    const add = (p) => b.expandByPoint(v3(p));
    (d.demonstrations || []).forEach((x) => x.p.forEach(add));
    (d.reproductions || []).forEach((x) => x.p.forEach(add));
    if (d.goal) add(d.goal);
    if (d.workspace) { add(d.workspace.min); add(d.workspace.max); }
    if (b.isEmpty()) b.expandByPoint(new THREE.Vector3());
    return b;
  }

  setTime(t) { for (const m of this.movers) m.update(t); }

  jointAngles(t) {
    if (!this.robot) return null;
    this.setTime(t);
    const out = {};
    for (const name of this.data.arm.joints) out[name] = this.robot.joints[name].angle;
    return out;
  }
}

function main() {
  const dataEl = document.getElementById('lspbd-data');
  if (!dataEl) throw new Error('no <script id="lspbd-data"> in the page');
  const doc = JSON.parse(dataEl.textContent);
  if (doc.format !== 'lspbd-view') throw new Error(`data format '${doc.format}' is not lspbd-view`);

  const ui = document.getElementById('lspbd-ui') || document.body.appendChild(el('div', { id: 'lspbd-ui' }));
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setClearColor(0xffffff);
  document.body.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.2);
  sun.position.set(1, -1, 2);
  scene.add(sun);

  const select = el('select', { id: 'scene' });
  doc.scenes.forEach((s, i) => select.appendChild(el('option', { value: String(i) }, s.title)));
  const play = el('button', { id: 'play' }, 'play');
  const slider = el('input', { id: 'time', type: 'range', min: '0', max: '1000', value: '0' });
  const speed = el('select', { id: 'speed' });
  for (const s of [0.25, 0.5, 1, 2, 5, 10]) speed.appendChild(el('option', s === 1 ? { value: String(s), selected: '' } : { value: String(s) }, `${s}x`));
  const label = el('span', { id: 'clock' });
  const legend = el('div', { id: 'legend' });
  const info = el('div', { id: 'info' });
  if (doc.scenes.length > 1) ui.append(select);
  ui.append(play, slider, speed, label, legend, info);

  let view = null, camera = null, controls = null, t = 0, playing = false, last = null;

  function resize() {
    const w = window.innerWidth, h = window.innerHeight;
    renderer.setSize(w, h);
    if (camera && camera.isPerspectiveCamera) camera.aspect = w / h;
    if (camera && camera.isOrthographicCamera) {
      const half = camera.userData.half, a = w / h;
      Object.assign(camera, { left: -half * a, right: half * a, top: half, bottom: -half });
    }
    if (camera) camera.updateProjectionMatrix();
  }

  function show(index) {
    if (view) scene.remove(view.group);
    view = new SceneView(doc.scenes[index], scene);
    const b = view.bounds();
    if (view.robot) b.expandByObject(view.group);
    if (view.perception) b.union(view.perception.bounds());  // the cameras stand outside the workspace
    const centre = b.getCenter(new THREE.Vector3()), size = b.getSize(new THREE.Vector3()).length() || 1;
    if (view.dim === 2) {
      camera = new THREE.OrthographicCamera(-1, 1, 1, -1, -10 * size, 10 * size);
      camera.userData.half = 0.6 * Math.max(size, 1e-9);
      camera.position.set(centre.x, centre.y, size);
    } else {
      camera = new THREE.PerspectiveCamera(45, 1, size / 1000, size * 100);
      // Up is the robot base's z (gravity's opposite) when there is an arm, else the data's z.
      const b = doc.scenes[index].arm ? doc.scenes[index].arm.base : null;
      if (b) camera.up.set(b[8], b[9], b[10]).normalize(); else camera.up.set(0, 0, 1);
      camera.position.copy(centre).add(new THREE.Vector3(1.2, -1.6, 0.9).normalize().multiplyScalar(1.3 * size));
    }
    if (controls) controls.dispose();
    controls = new OrbitControls(camera, renderer.domElement);
    controls.target.copy(centre);
    controls.enableRotate = view.dim !== 2;
    controls.update();
    resize();
    legend.replaceChildren(...view.legend.map(([name, color]) => {
      const row = el('div');
      row.append(el('span', { class: 'swatch', style: `background:${color}` }), document.createTextNode(name));
      return row;
    }));
    const d = doc.scenes[index];
    info.textContent = `${d.axes ? d.axes.join(', ') : ''} in ${d.unit || 'task units'}${d.note ? ' - ' + d.note : ''}`;
    setTime(view.t0);
  }

  function setTime(tt) {
    t = Math.min(Math.max(tt, view.t0), view.t1);
    view.setTime(t);
    const span = view.t1 - view.t0;
    slider.value = String(span > 0 ? Math.round(1000 * (t - view.t0) / span) : 0);
    label.textContent = `t = ${t.toFixed(2)} s / ${view.t1.toFixed(2)} s`;
  }

  slider.addEventListener('input', () => { setTime(view.t0 + (view.t1 - view.t0) * Number(slider.value) / 1000); });
  play.addEventListener('click', () => { playing = !playing; play.textContent = playing ? 'pause' : 'play'; last = null; if (playing && t >= view.t1) setTime(view.t0); });
  select.addEventListener('change', () => show(Number(select.value)));
  window.addEventListener('resize', resize);

  function frame(now) {
    if (playing && last !== null) {
      setTime(t + (now - last) / 1000 * Number(speed.value));
      if (t >= view.t1) { playing = false; play.textContent = 'play'; }
    }
    last = now;
    controls.update();
    renderer.render(scene, camera);
    requestAnimationFrame(frame);
  }

  show(0);
  renderer.render(scene, camera);
  requestAnimationFrame(frame);

  window.lspbdViewer = {
    ready: true,
    scenes: doc.scenes.length,
    show: (i) => { select.value = String(i); show(i); renderer.render(scene, camera); },
    time: () => t,
    range: () => [view.t0, view.t1],
    setTime: (tt) => { setTime(tt); renderer.render(scene, camera); },
    // The arm's joint angles (rad) at time tt, read back from the URDF model the page draws.
    jointAngles: (tt) => { const q = view.jointAngles(tt); setTime(tt); renderer.render(scene, camera); return q; },
    jointNames: () => (view.data.arm ? view.data.arm.joints.slice() : []),
    // Where the page draws each obstacle's centre at time tt (task frame): moving ones move.
    obstacleCentres: (tt) => { setTime(tt); return view.obstacles.map((m) => m.position.toArray()); },
    // What the page draws of the depth cameras' frames at time tt: the frame shown per camera (index into
    // perception.frames, -1 before its first arrives), the perceived boxes [cx, cy, cz, sx, sy, sz] and the
    // number of voxel cubes.
    perceivedAt: (tt) => {
      setTime(tt);
      return view.perception ? view.perception.state() : { frames: [], boxes: [], voxels: 0 };
    },
    // Where the page draws the intruder's centre at time tt (task frame), null without one.
    intruderCentre: (tt) => { setTime(tt); return view.intruder ? view.intruder.position.toArray() : null; },
    // The arm's box in the task frame ([min, max], task units) and its mesh count, for checks and debugging.
    armBox: () => {
      if (!view.robot) return null;
      const b = new THREE.Box3().setFromObject(view.robot);
      let meshes = 0;
      view.robot.traverse((o) => { if (o.isMesh) meshes++; });
      return { min: b.min.toArray(), max: b.max.toArray(), meshes };
    },
  };
}

main();
