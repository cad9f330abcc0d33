// The Arm view: the URDF arm on its table (three.js), a target placed by clicking the table
// top, POST /api/try with the chosen run's latest checkpoint, and the playback of the
// trajectory the server simulated. The browser simulates nothing: it sets the joint values of
// the server's frames at their rate and draws the end-effector path they carry.
//
// For tests: window.reachArm = {ready, playing, framesRendered, lastTry, lastPlayback,
// playbacks, quality, jointValues(), projectToScreen(x, y, z), glInfo(), pixelStats()}.

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import URDFLoader from 'urdf-loader';
import { api, clearError, showError } from './api.js';
import { $ } from './dom.js';
import { store } from './store.js';
import { fmtInt, fmtMm, fmtPoint, fmtThreshold } from './format.js';

const URDF_URL = '/robots/hollie/hollie.urdf';
const COLOURS = {
  background: 0xeef1f5, table: 0xa27a52, tableSide: 0x6f5136, tableEdge: 0x4a3320, target: 0x1d4ed8, path: 0xf97316,
  achieved: 0xf97316, hover: 0x1d4ed8, hoverBad: 0xdc2626, exclusion: 0xdc2626,
};

let spec = null;
let renderer, scene, camera, controls, robot;
let targetMesh, hoverRing, pathLine, pathGeom, achievedMarker;
let surfaceZ = 0;
let rafId = 0;
let playback = null; // {frames, rate, start, index, framesAtStart, res}
let busy = false;
let lastTry = null;

const arm = {
  ready: false,
  framesRendered: 0,
  lastTry: null,
  lastPlayback: null, // {frames, rendered, ms, fps, speed, resolutionScale} of the last one
  playbacks: 0,
  get playing() { return playback !== null; },
  jointValues() {
    const out = {};
    if (!robot) return out;
    for (const j of spec.joints) out[j.name] = robot.joints[j.name]?.angle ?? null;
    return out;
  },
  /** WebGL in use: {version, renderer} (the unmasked renderer string where allowed). */
  glInfo() {
    const gl = renderer.getContext();
    const ext = gl.getExtension('WEBGL_debug_renderer_info');
    return {
      webgl2: typeof WebGL2RenderingContext !== 'undefined' && gl instanceof WebGL2RenderingContext,
      version: gl.getParameter(gl.VERSION),
      renderer: gl.getParameter(ext ? ext.UNMASKED_RENDERER_WEBGL : gl.RENDERER),
    };
  },
  /** Renders and reads the picture back: the share of pixels that are not the background. */
  pixelStats() {
    renderer.render(scene, camera);
    const gl = renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const bg = scene.background.clone().convertLinearToSRGB();
    const [br, bgG, bb] = [bg.r * 255, bg.g * 255, bg.b * 255];
    let other = 0;
    for (let i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - br) + Math.abs(px[i + 1] - bgG) + Math.abs(px[i + 2] - bb) > 24) other++;
    }
    return { width: w, height: h, nonBackground: other / (w * h) };
  },
  projectToScreen(x, y, z) {
    const v = new THREE.Vector3(x, y, z).project(camera);
    const r = renderer.domElement.getBoundingClientRect();
    return { x: r.left + ((v.x + 1) / 2) * r.width, y: r.top + ((1 - v.y) / 2) * r.height };
  },
};
window.reachArm = arm;

/** Builds the scene once; resolves when the URDF is loaded (a second call retries that). */
export async function initArm(theSpec) {
  spec = theSpec;
  surfaceZ = spec.table.surface_z;
  if (!renderer) buildScene();
  status('loading the arm…');
  try {
    robot ??= await loadRobot();
  } catch (e) {
    status(`could not load ${URDF_URL}: ${e.message}`, true);
    throw e;
  }
  if (!robot.parent) scene.add(robot);
  const missing = spec.joints.map((j) => j.name).filter((n) => !robot.joints[n]);
  if (missing.length) showError(`the URDF has no joint ${missing.join(', ')} (names from /api/spec)`);

  wireInputs();
  status('');
  calibrate();
  arm.ready = true;
  requestRender();
}

function buildScene() {
  const canvas = $('arm-canvas');
  const q = quality();
  renderer = new THREE.WebGLRenderer({ canvas, antialias: q.antialias });
  renderer.setPixelRatio(q.pixelRatio);
  arm.quality = q;
  scene = new THREE.Scene();
  scene.background = new THREE.Color(COLOURS.background);

  camera = new THREE.PerspectiveCamera(40, 1, 0.02, 50);
  camera.up.set(0, 0, 1); // the world is z-up, like the URDF and the simulator
  controls = new OrbitControls(camera, canvas);
  controls.enableDamping = true;
  controls.dampingFactor = 0.15;
  controls.addEventListener('change', requestRender);
  resetView();

  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a7a66, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(1.5, -2.0, 4.0);
  scene.add(sun);
  const fill = new THREE.DirectionalLight(0xffffff, 0.6);
  fill.position.set(-2, 2, 1.5);
  scene.add(fill);

  buildTable(spec.table);
  buildMarkers(spec.table);

  new ResizeObserver(resize).observe(canvas.parentElement);
  resize();
}

/**
 * Software WebGL (SwiftShader, llvmpipe: no GPU) renders on the CPU: without multisampling
 * and at one pixel per CSS pixel it keeps the playback fluid. ?aa=0|1 and ?pr=N override.
 */
function quality() {
  let info = '';
  try {
    const gl = document.createElement('canvas').getContext('webgl2') ?? document.createElement('canvas').getContext('webgl');
    const ext = gl?.getExtension('WEBGL_debug_renderer_info');
    info = gl ? String(gl.getParameter(ext ? ext.UNMASKED_RENDERER_WEBGL : gl.RENDERER)) : '';
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
  } catch { /* no WebGL: the renderer below says so */ }
  const software = /swiftshader|llvmpipe|softpipe|software/i.test(info);
  const params = new URLSearchParams(location.search);
  const aa = params.get('aa');
  const pr = Number(params.get('pr'));
  return {
    software,
    antialias: aa != null ? aa !== '0' : !software,
    pixelRatio: pr > 0 ? pr : software ? 1 : Math.min(window.devicePixelRatio || 1, 2),
  };
}

async function loadRobot() {
  const loader = new URDFLoader();
  loader.parseCollision = false;
  const model = await loader.loadAsync(URDF_URL);
  for (const j of Object.values(model.joints)) j.ignoreLimits = true; // show the server's q as it is
  const { xyz = [0, 0, 0], rpy = [0, 0, 0] } = spec.robot_base ?? {};
  model.position.set(xyz[0], xyz[1], xyz[2]);
  model.rotation.set(rpy[0], rpy[1], rpy[2], 'ZYX'); // URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll)
  for (const j of spec.joints) model.setJointValue(j.name, 0);
  return model;
}

function buildTable(t) {
  const [x0, y0, z0] = t.min_corner, [x1, y1, z1] = t.max_corner;
  const geom = new THREE.BoxGeometry(x1 - x0, y1 - y0, z1 - z0);
  // Lambert, not a PBR material: the table covers much of the picture, and software WebGL
  // pays for every pixel. Faces: +x, -x, +y, -y, +z (the top), -z.
  const side = new THREE.MeshLambertMaterial({ color: COLOURS.tableSide });
  const top = new THREE.MeshLambertMaterial({ color: COLOURS.table });
  const table = new THREE.Mesh(geom, [side, side, side, side, top, side]);
  table.position.set((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2);
  table.name = 'table';
  scene.add(table);
  const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geom), new THREE.LineBasicMaterial({ color: COLOURS.tableEdge }));
  edges.position.copy(table.position);
  scene.add(edges);

  // Where targets may not go: the circle around the arm's base.
  if (t.base_exclusion_centre && t.base_exclusion_radius > 0) {
    const [bx, by] = t.base_exclusion_centre;
    const r = t.base_exclusion_radius;
    const disc = new THREE.Mesh(new THREE.CircleGeometry(r, 64),
      new THREE.MeshBasicMaterial({ color: COLOURS.exclusion, transparent: true, opacity: 0.12, depthWrite: false }));
    disc.position.set(bx, by, z1 + 0.0008);
    scene.add(disc);
    const ringPts = Array.from({ length: 97 }, (_, i) => {
      const a = (i / 96) * Math.PI * 2;
      return new THREE.Vector3(bx + r * Math.cos(a), by + r * Math.sin(a), z1 + 0.001);
    });
    scene.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(ringPts),
      new THREE.LineBasicMaterial({ color: COLOURS.exclusion, transparent: true, opacity: 0.6 })));
  }

  // World x (red) and y (green) at the origin, on the table top.
  const o = new THREE.Vector3(0, 0, z1 + 0.002);
  scene.add(new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), o, 0.15, 0xdc2626, 0.03, 0.018));
  scene.add(new THREE.ArrowHelper(new THREE.Vector3(0, 1, 0), o, 0.15, 0x16a34a, 0.03, 0.018));

  // The floor.
  const grid = new THREE.GridHelper(4, 20, 0xc5ccd6, 0xd9dee5);
  grid.rotation.x = Math.PI / 2;
  scene.add(grid);
}

function buildMarkers(t) {
  const cyl = new THREE.CylinderGeometry(t.cylinder_radius, t.cylinder_radius, t.cylinder_length, 32);
  cyl.rotateX(Math.PI / 2); // three's cylinders stand on y; the world's up is z
  targetMesh = new THREE.Mesh(cyl, new THREE.MeshStandardMaterial({ color: COLOURS.target, roughness: 0.5 }));
  targetMesh.visible = false;
  scene.add(targetMesh);

  const ring = new THREE.RingGeometry(t.cylinder_radius * 0.8, t.cylinder_radius * 1.15, 40);
  hoverRing = new THREE.Mesh(ring, new THREE.MeshBasicMaterial({ color: COLOURS.hover, transparent: true, opacity: 0.7, depthWrite: false }));
  hoverRing.visible = false;
  scene.add(hoverRing);

  pathGeom = new THREE.BufferGeometry();
  pathGeom.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3), 3));
  pathLine = new THREE.Line(pathGeom, new THREE.LineBasicMaterial({ color: COLOURS.path }));
  pathLine.visible = false;
  pathLine.frustumCulled = false;
  scene.add(pathLine);

  achievedMarker = new THREE.Mesh(new THREE.SphereGeometry(0.008, 16, 12), new THREE.MeshBasicMaterial({ color: COLOURS.achieved }));
  achievedMarker.visible = false;
  scene.add(achievedMarker);
}

// ---------------- view ----------------

export function resetView() {
  const t = spec.table;
  const cx = (t.min_corner[0] + t.max_corner[0]) / 2, cy = (t.min_corner[1] + t.max_corner[1]) / 2;
  camera.fov = 40;
  camera.position.set(cx + 0.7, cy - 1.85, surfaceZ + 1.95);
  controls.target.set(cx, cy + 0.05, surfaceZ + 0.3);
  camera.updateProjectionMatrix();
  controls.update();
  requestRender();
}

/**
 * The server's camera (spec.camera): the view that camera_png shows, in 3D. The eye moves a
 * hair against the camera's up vector so that the z-up orbit keeps that up at the top.
 */
export function serverCameraView() {
  const c = spec.camera;
  if (!c) return;
  camera.fov = THREE.MathUtils.radToDeg(c.fov_y_rad);
  const up = new THREE.Vector3().fromArray(c.up).normalize();
  camera.position.fromArray(c.eye).addScaledVector(up, -1e-3);
  controls.target.fromArray(c.look_at);
  camera.updateProjectionMatrix();
  controls.update();
  requestRender();
}

function resize() {
  const wrap = renderer.domElement.parentElement;
  const w = wrap.clientWidth, h = wrap.clientHeight;
  if (!w || !h) return;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  requestRender();
}

function requestRender() {
  if (!rafId) rafId = requestAnimationFrame(frame);
}

function frame(now) {
  rafId = 0;
  const animating = playback !== null;
  if (playback) advance(now);
  const moving = controls.update();
  adaptResolution(now, animating || moving);
  renderer.render(scene, camera);
  arm.framesRendered++;
  if (playback || moving) requestRender();
  else if (resolution.scale < 1) restoreResolution(); // the still picture at full resolution
}

// Dynamic resolution: while it animates, a renderer that cannot keep up (software WebGL on a
// busy CPU) draws fewer pixels rather than fewer frames; the still picture is full size.
// `animScale` starts from a measurement of the loaded scene and follows the frame times.
const TARGET_FRAME_MS = 1000 / 40; // slower than this: fewer pixels
const FAST_FRAME_MS = 1000 / 55; // faster than this: more pixels
const BUDGET_RENDER_MS = 12;
const MIN_SCALE = 0.35;
const resolution = { scale: 1, animScale: 1, last: 0, skip: 2, intervals: [] };

function setScale(scale) {
  if (Math.abs(scale - resolution.scale) < 1e-3) return;
  resolution.scale = scale;
  renderer.setPixelRatio(arm.quality.pixelRatio * scale);
}

/** Times a few synchronous renders of the scene and picks the animation's starting scale. */
function calibrate() {
  const gl = renderer.getContext();
  const px = new Uint8Array(4);
  const once = () => {
    renderer.render(scene, camera);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px); // waits for the frame
  };
  once();
  const t0 = performance.now();
  for (let i = 0; i < 3; i++) once();
  const ms = (performance.now() - t0) / 3;
  resolution.animScale = ms > BUDGET_RENDER_MS ? Math.max(MIN_SCALE, Math.sqrt(BUDGET_RENDER_MS / ms)) : 1;
  arm.quality.renderMs = Math.round(ms * 10) / 10;
  arm.quality.animationScale = Math.round(resolution.animScale * 100) / 100;
}

function adaptResolution(now, animating) {
  if (!animating) {
    resolution.last = 0;
    resolution.intervals.length = 0;
    resolution.skip = 2;
    return;
  }
  if (!resolution.last) setScale(resolution.animScale);
  else if (resolution.skip > 0) resolution.skip--; // the first frames carry the start's work
  else resolution.intervals.push(now - resolution.last);
  resolution.last = now;
  if (resolution.intervals.length < 4) return;
  const mean = resolution.intervals.reduce((a, b) => a + b, 0) / resolution.intervals.length;
  resolution.intervals.length = 0;
  let next = resolution.scale;
  if (mean > TARGET_FRAME_MS) next = Math.max(MIN_SCALE, resolution.scale * Math.sqrt(TARGET_FRAME_MS / mean) * 0.9);
  else if (mean < FAST_FRAME_MS) next = Math.min(1, resolution.scale * 1.15); // room to spare
  resolution.animScale = next;
  setScale(next);
}

function restoreResolution() {
  setScale(1);
  requestRender();
}

function status(text, isError = false) {
  const el = $('arm-status');
  el.hidden = !text;
  el.textContent = text;
  el.classList.toggle('error-text', isError);
}

// ---------------- picking on the table ----------------

const raycaster = new THREE.Raycaster();
const tablePlane = new THREE.Plane();

/** The (x, y) on the table top under a client point, or null off the table. */
function tablePoint(clientX, clientY) {
  const r = renderer.domElement.getBoundingClientRect();
  const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  tablePlane.set(new THREE.Vector3(0, 0, 1), -surfaceZ);
  const p = raycaster.ray.intersectPlane(tablePlane, new THREE.Vector3());
  if (!p) return null;
  const t = spec.table;
  if (p.x < t.min_corner[0] || p.x > t.max_corner[0] || p.y < t.min_corner[1] || p.y > t.max_corner[1]) return null;
  return { x: p.x, y: p.y };
}

function inExclusion(x, y) {
  const t = spec.table;
  if (!t.base_exclusion_centre) return false;
  return Math.hypot(x - t.base_exclusion_centre[0], y - t.base_exclusion_centre[1]) < t.base_exclusion_radius;
}

let wired = false;

function wireInputs() {
  if (wired) return;
  wired = true;
  const canvas = renderer.domElement;
  let down = null;
  canvas.addEventListener('pointerdown', (e) => {
    down = e.button === 0 ? { x: e.clientX, y: e.clientY } : null;
  });
  canvas.addEventListener('pointerup', (e) => {
    if (!down || e.button !== 0) return;
    const moved = Math.hypot(e.clientX - down.x, e.clientY - down.y);
    down = null;
    if (moved > 4) return; // that was an orbit drag
    const p = tablePoint(e.clientX, e.clientY);
    if (!p) return;
    setTarget(round3(p.x), round3(p.y)); // a click is good to a few mm: whole mm
    if ($('try-on-click').checked) tryTarget();
  });
  canvas.addEventListener('pointermove', (e) => {
    if (e.buttons) return;
    const p = tablePoint(e.clientX, e.clientY);
    hoverRing.visible = Boolean(p);
    if (p) {
      hoverRing.position.set(p.x, p.y, surfaceZ + 0.0015);
      hoverRing.material.color.set(inExclusion(p.x, p.y) ? COLOURS.hoverBad : COLOURS.hover);
    }
    canvas.style.cursor = p ? 'crosshair' : 'grab';
    requestRender();
  });
  canvas.addEventListener('pointerleave', () => {
    hoverRing.visible = false;
    requestRender();
  });

  for (const id of ['target-x', 'target-y']) {
    $(id).addEventListener('change', () => placeFromInputs());
    $(id).addEventListener('keydown', (e) => e.key === 'Enter' && tryTarget());
  }
  $('try-button').addEventListener('click', () => tryTarget());
  $('replay-button').addEventListener('click', () => lastTry && startPlayback(lastTry));
  $('view-reset').addEventListener('click', resetView);
  $('view-server').addEventListener('click', serverCameraView);
  placeFromInputs();
}

const round3 = (v) => Math.round(v * 1000) / 1000;

function placeFromInputs() {
  const x = Number($('target-x').value), y = Number($('target-y').value);
  if (!Number.isFinite(x) || !Number.isFinite(y) || $('target-x').value === '' || $('target-y').value === '') return;
  showTarget(x, y);
}

function showTarget(x, y) {
  targetMesh.position.set(x, y, spec.table.target_z);
  targetMesh.quaternion.identity();
  targetMesh.visible = true;
  requestRender();
}

// A target set from numbers (an evaluation target) is tried exactly, though the inputs show mm.
let exactTarget = null;

export function setTarget(x, y) {
  $('target-x').value = x.toFixed(3);
  $('target-y').value = y.toFixed(3);
  exactTarget = { x, y, shown: [$('target-x').value, $('target-y').value] };
  showTarget(x, y);
}

function targetFromInputs() {
  const xs = $('target-x').value, ys = $('target-y').value;
  if (exactTarget && exactTarget.shown[0] === xs && exactTarget.shown[1] === ys) return exactTarget;
  return { x: xs === '' ? NaN : Number(xs), y: ys === '' ? NaN : Number(ys) };
}

// ---------------- trying the agent ----------------

export async function tryTarget() {
  if (!arm.ready || busy) return;
  const run = $('try-run').value;
  const { x, y } = targetFromInputs();
  if (!run) return showError('choose a run with a checkpoint in "Agent" first');
  if (!Number.isFinite(x) || !Number.isFinite(y)) {
    return showError('the target needs numbers for x and y (m)');
  }
  clearError();
  busy = true;
  const button = $('try-button');
  button.disabled = true;
  button.textContent = 'Simulating…';
  showTarget(x, y);
  setResultPending('simulating on the server…');
  const body = { run, x, y };
  if (!$('try-refine').checked) body.refine = false;
  try {
    const res = await api.tryTarget(body);
    checkTry(res);
    lastTry = res;
    arm.lastTry = res;
    $('replay-button').disabled = false;
    if (Array.isArray(res.target)) showTarget(res.target[0], res.target[1]);
    startPlayback(res);
  } catch (e) {
    showError(e);
    setResultPending('');
  } finally {
    busy = false;
    button.disabled = false;
    button.textContent = 'Try';
  }
}

function checkTry(res) {
  const frames = res?.trajectory?.frames;
  if (!Array.isArray(frames) || !frames.length) throw new Error('/api/try answered without trajectory.frames');
  const n = spec.joints.length;
  const bad = frames.findIndex((f) => !Array.isArray(f.q) || f.q.length !== n);
  if (bad >= 0) throw new Error(`/api/try: frame ${bad} has ${frames[bad].q?.length ?? 'no'} joint values, the spec ${n} joints`);
}

function setResultPending(text) {
  const d = $('try-distance');
  d.textContent = text ? '…' : '–';
  delete d.dataset.distance;
  $('try-success').hidden = true;
  $('try-details').textContent = text;
}

function startPlayback(res) {
  const frames = res.trajectory.frames;
  const rate = res.trajectory.rate_hz > 0 ? res.trajectory.rate_hz : 60;
  const times = frames.map((f, i) => (typeof f.t === 'number' ? f.t - (frames[0].t ?? 0) : i / rate));
  const pts = new Float32Array(frames.length * 3);
  frames.forEach((f, i) => pts.set(Array.isArray(f.ee) ? f.ee : [NaN, NaN, NaN], i * 3));
  pathGeom.setAttribute('position', new THREE.BufferAttribute(pts, 3));
  pathGeom.setDrawRange(0, 1);
  pathLine.visible = frames.every((f) => Array.isArray(f.ee));
  achievedMarker.visible = false;
  setResultPending('playing back the server\'s trajectory…');
  const speed = Number($('playback-speed').value) || 1;
  playback = { frames, times, rate, speed, index: -1, start: null, framesAtStart: arm.framesRendered, res };
  showFrame(frames[0]);
  requestRender();
}

function advance(now) {
  const p = playback;
  if (p.start === null) {
    p.start = now;
    p.framesAtStart = arm.framesRendered;
  }
  const elapsed = ((now - p.start) / 1000) * p.speed; // in the trajectory's time
  let i = p.index < 0 ? 0 : p.index;
  while (i + 1 < p.frames.length && p.times[i + 1] <= elapsed) i++;
  if (i !== p.index) {
    p.index = i;
    showFrame(p.frames[i]);
    pathGeom.setDrawRange(0, i + 1);
  }
  const end = p.times[p.times.length - 1] + 1 / p.rate;
  if (elapsed >= end) finishPlayback(now);
}

function finishPlayback(now) {
  const p = playback;
  showFrame(p.frames[p.frames.length - 1]);
  pathGeom.setDrawRange(0, p.frames.length);
  const ms = now - p.start;
  const rendered = arm.framesRendered - p.framesAtStart + 1; // this frame is being rendered
  arm.lastPlayback = { frames: p.frames.length, rendered, ms, fps: (rendered / ms) * 1000, speed: p.speed, resolutionScale: resolution.scale };
  arm.playbacks++;
  playback = null;
  showResult(p.res);
}

const Z = new THREE.Vector3(0, 0, 1);
const axis = new THREE.Vector3();

/** One frame of the server: the joints, and the cylinder where the frame puts it (if it says). */
function showFrame(f) {
  spec.joints.forEach((j, k) => robot.setJointValue(j.name, f.q[k]));
  if (Array.isArray(f.cylinder)) targetMesh.position.fromArray(f.cylinder);
  if (Array.isArray(f.cylinder_axis)) {
    axis.fromArray(f.cylinder_axis);
    if (axis.lengthSq() > 0) targetMesh.quaternion.setFromUnitVectors(Z, axis.normalize());
  }
}

function showResult(res) {
  const d = $('try-distance');
  d.textContent = fmtMm(res.distance);
  d.dataset.distance = String(res.distance);
  const s = $('try-success');
  s.hidden = false;
  const thr = res.threshold != null ? fmtThreshold(res.threshold) : '?';
  s.className = `badge ${res.success ? 'state-finished' : 'state-failed'}`;
  s.textContent = res.success ? `success < ${thr}` : `miss ≥ ${thr}`;
  s.dataset.success = String(Boolean(res.success));
  if (Array.isArray(res.achieved)) {
    achievedMarker.position.fromArray(res.achieved);
    achievedMarker.visible = true;
  }
  const run = store.run($('try-run').value);
  const n = res.trajectory.frames.length;
  $('try-details').textContent = [
    `target ${fmtPoint(res.target)}`,
    `achieved ${fmtPoint(res.achieved)}`,
    `${res.steps} step${res.steps === 1 ? '' : 's'}, ${n} frames at ${res.trajectory.rate_hz} Hz`,
    run?.checkpoint_episodes != null ? `agent: ${run.name} at ${fmtInt(run.checkpoint_episodes)} episodes` : null,
  ].filter(Boolean).join(' · ');
  const caption = document.querySelector('.camera figcaption');
  $('camera-frame').hidden = !res.camera_png;
  $('camera-empty').hidden = Boolean(res.camera_png);
  if (res.camera_png) {
    $('camera-frame').src = `data:image/png;base64,${res.camera_png}`;
    caption.textContent = 'The server\'s top-view camera after the movement';
  } else {
    $('camera-empty').textContent = 'no camera frame';
    caption.textContent = 'The server sent no camera frame for this try';
  }
  caption.classList.toggle('error-text', !res.camera_png);
  requestRender();
}

// ---------------- the run picker ----------------

export function renderTryRuns() {
  const sel = $('try-run');
  const prev = sel.value;
  const runs = store.runs.filter((r) => r.checkpoint_episodes != null);
  sel.replaceChildren(...(runs.length
    ? runs.map((r) => new Option(`${r.name} — ${fmtInt(r.checkpoint_episodes)} episodes`, r.name))
    : [new Option('no run has a checkpoint yet', '')]));
  const want = [prev, store.selected].find((n) => n && runs.some((r) => r.name === n));
  if (want) sel.value = want;
}

export function chooseTryRun(name) {
  const sel = $('try-run');
  if ([...sel.options].some((o) => o.value === name)) sel.value = name;
}
