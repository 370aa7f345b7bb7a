// The 3D viewer of report.html (issue 22; docs/report.md): plays viewer.bin,
// the pipeline's reduced copy of the animation as verified, with the
// violating garment faces of each frame in red and its worst violation
// marked. Bundled with three.js by esbuild at build time into one script
// that the page carries inline, so the page opens offline from file://.
//
// The page provides: <canvas id="tryon-canvas">, the controls below, and two
// <script> elements: #tryon-viewer-meta (report.json's "viewer") and
// #tryon-viewer-data (viewer.bin, base64). window.tryonViewer is the page's
// handle: plots and tables call showFrame(), the browser tests read frame.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const SKIN = 0xd9ad8f;
const CLOTH = [0x3d5a80, 0x98c1d9, 0x6a994e, 0x8d6a9f, 0xc97b63, 0x5e6472];

function base64Bytes(text) {
  const binary = atob(text.replace(/\s+/g, ''));
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

async function inflate(bytes) {
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate'));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

// viewer.bin after inflation (docs/report.md): every mesh's faces (uint32),
// then per kept frame and mesh the x, y and z arrays of 16-bit differences
// from the previous kept frame, then per kept frame and garment a count and
// that many red faces (uint32). Little-endian throughout.
function decodeTrack(meta, bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let at = 0;
  const u32 = () => { const v = view.getUint32(at, true); at += 4; return v; };
  const faces = meta.meshes.map((m) => {
    const f = new Uint32Array(3 * m.faces);
    for (let i = 0; i < f.length; ++i) f[i] = u32();
    return f;
  });
  const previous = meta.meshes.map((m) => new Uint16Array(3 * m.vertices));
  const positions = [];  // [frame][mesh]: absolute quantised values, x then y then z
  for (let k = 0; k < meta.frames.length; ++k) {
    positions.push(meta.meshes.map((m, i) => {
      const q = new Uint16Array(3 * m.vertices);
      const prev = previous[i];
      for (let axis = 0; axis < 3; ++axis)
        for (let v = 0; v < m.vertices; ++v) {
          const j = 3 * v + axis;
          q[j] = (prev[j] + view.getUint16(at, true)) & 0xffff;
          at += 2;
        }
      previous[i] = q;
      return q;
    }));
  }
  const garments = meta.meshes.length - 1;
  const red = [];
  for (let k = 0; k < meta.frames.length; ++k) {
    const perGarment = [];
    for (let g = 0; g < garments; ++g) {
      const n = u32();
      const f = new Uint32Array(n);
      for (let i = 0; i < n; ++i) f[i] = u32();
      perGarment.push(f);
    }
    red.push(perGarment);
  }
  if (at !== bytes.length) throw new Error(`viewer.bin: ${bytes.length - at} bytes left after decoding`);
  return { faces, positions, red };
}

class Viewer {
  constructor(meta, track) {
    this.meta = meta;
    this.track = track;
    this.index = 0;
    this.playing = false;
    this.canvas = document.getElementById('tryon-canvas');
    this.renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf4f4f4);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a8a, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(1, 2, 3);
    this.scene.add(sun);
    this.meshes = meta.meshes.map((m, i) => this.makeMesh(m, i));
    this.redMeshes = this.meshes.slice(1).map((mesh) => this.makeRedMesh(mesh));
    // The figure's size at the first frame sets the camera's distance; the
    // camera then follows the body's centre from frame to frame.
    this.setPositions(0);
    const first = this.bodyBox();
    this.center = first.getCenter(new THREE.Vector3());
    this.height = Math.max(...first.getSize(new THREE.Vector3()).toArray(), 1e-3);
    this.marker = new THREE.Mesh(new THREE.SphereGeometry(0.006 * this.height, 16, 12),
                                 new THREE.MeshBasicMaterial({ color: 0xff0000, depthTest: false }));
    this.marker.renderOrder = 10;
    this.scene.add(this.marker);
    this.camera = new THREE.PerspectiveCamera(35, 4 / 3, 0.01 * this.height, 50 * this.height);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.addEventListener('change', () => this.render());
    this.resetCamera();
    this.bindControls();
    this.resize();
    window.addEventListener('resize', () => this.resize());
    this.show(0);
  }

  makeMesh(m, i) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * m.vertices), 3));
    geometry.setIndex(new THREE.BufferAttribute(this.track.faces[i], 1));
    const garment = m.role !== 'body';
    const material = new THREE.MeshStandardMaterial({
      color: garment ? CLOTH[(i - 1) % CLOTH.length] : SKIN, roughness: 0.85, metalness: 0,
      side: garment ? THREE.DoubleSide : THREE.FrontSide,
      polygonOffset: garment, polygonOffsetFactor: garment ? -0.5 : 0, polygonOffsetUnits: garment ? -1 : 0,
    });
    const mesh = new THREE.Mesh(geometry, material);
    this.scene.add(mesh);
    return mesh;
  }

  makeRedMesh(garment) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', garment.geometry.getAttribute('position'));
    // Drawn through the body: a violating face is often inside it.
    const material = new THREE.MeshBasicMaterial({ color: 0xe00000, side: THREE.DoubleSide, depthTest: false,
                                                   transparent: true, opacity: 0.85 });
    const mesh = new THREE.Mesh(geometry, material);
    mesh.renderOrder = 5;
    this.scene.add(mesh);
    return mesh;
  }

  bindControls() {
    const scrub = document.getElementById('tryon-scrub');
    scrub.max = String(this.meta.frames.length - 1);
    scrub.addEventListener('input', () => this.show(Number(scrub.value)));
    document.getElementById('tryon-play').addEventListener('click', () => this.setPlaying(!this.playing));
    document.getElementById('tryon-show-body').addEventListener('change', (e) => {
      this.meshes[0].visible = e.target.checked;
      this.render();
    });
    document.getElementById('tryon-show-garments').addEventListener('change', (e) => {
      for (const m of this.meshes.slice(1)) m.visible = e.target.checked;
      for (const m of this.redMeshes) m.visible = e.target.checked;
      this.render();
    });
    document.getElementById('tryon-reset-view').addEventListener('click', () => { this.resetCamera(); this.render(); });
  }

  resetCamera() {
    this.controls.target.copy(this.center);
    this.camera.position.set(this.center.x + 0.35 * this.height, this.center.y + 0.15 * this.height,
                             this.center.z + 2.4 * this.height);
    this.controls.update();
  }

  resize() {
    const width = Math.max(200, this.canvas.parentElement.clientWidth);
    const height = Math.round(Math.min(600, Math.max(260, 0.7 * width)));
    this.renderer.setSize(width, height, true);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  setPositions(index) {
    const q = this.track.positions[index];
    const lo = this.meta.box_min_m, step = this.meta.step_m;
    this.meshes.forEach((mesh, m) => {
      const attribute = mesh.geometry.getAttribute('position');
      const out = attribute.array, src = q[m];
      for (let v = 0, n = out.length / 3; v < n; ++v)
        for (let axis = 0; axis < 3; ++axis) out[3 * v + axis] = lo[axis] + src[3 * v + axis] * step[axis];
      attribute.needsUpdate = true;
      mesh.geometry.computeVertexNormals();
      mesh.geometry.computeBoundingSphere();
    });
  }

  bodyBox() {
    this.meshes[0].geometry.computeBoundingBox();
    return this.meshes[0].geometry.boundingBox.clone();
  }

  // Kept frame i: positions, red faces, the marker, the label, the scrubber;
  // the camera moves with the body's centre.
  show(i) {
    this.index = Math.max(0, Math.min(this.meta.frames.length - 1, i));
    this.setPositions(this.index);
    const center = this.bodyBox().getCenter(new THREE.Vector3());
    const shift = center.clone().sub(this.center);
    this.center.copy(center);
    this.camera.position.add(shift);
    this.controls.target.add(shift);
    this.controls.update();
    this.redMeshes.forEach((mesh, g) => {
      // Red faces are face numbers of garment g: their corners index the positions.
      const red = this.track.red[this.index][g], faces = this.track.faces[g + 1];
      const corners = new Uint32Array(3 * red.length);
      red.forEach((f, i) => corners.set(faces.subarray(3 * f, 3 * f + 3), 3 * i));
      mesh.geometry.setIndex(new THREE.BufferAttribute(corners, 1));
      mesh.geometry.computeBoundingSphere();
    });
    const v = this.meta.violations[this.index];
    this.marker.visible = Array.isArray(v);
    if (Array.isArray(v)) this.marker.position.set(v[0], v[1], v[2]);
    const frame = this.meta.frames[this.index];
    const time = this.meta.times_s[this.index];
    const red = this.track.red[this.index].reduce((n, f) => n + f.length, 0);
    const status = this.meta.statuses ? this.meta.statuses[this.index] : 'verdict not recorded';
    document.getElementById('tryon-frame-label').textContent =
      `frame ${frame} (${time.toFixed(2)} s) · ${status}` + (red > 0 ? `, ${red} violating garment faces in red` : '');
    document.getElementById('tryon-scrub').value = String(this.index);
    this.render();
  }

  // The kept frame nearest to output frame k; with focus, the camera
  // turns to that frame's violation.
  showFrame(k, focus) {
    let best = 0;
    this.meta.frames.forEach((f, i) => { if (Math.abs(f - k) < Math.abs(this.meta.frames[best] - k)) best = i; });
    this.setPlaying(false);
    this.show(best);
    const v = this.meta.violations[best];
    if (focus && Array.isArray(v)) {
      const target = new THREE.Vector3(v[0], v[1], v[2]);
      const direction = this.camera.position.clone().sub(this.controls.target).normalize();
      this.controls.target.copy(target);
      this.camera.position.copy(target).addScaledVector(direction, 0.45 * this.height);
      this.controls.update();
    }
    this.render();
    return this.meta.frames[best];
  }

  setPlaying(on) {
    this.playing = on;
    document.getElementById('tryon-play').textContent = on ? 'Pause' : 'Play';
    if (!on) return;
    const fps = 12;
    let last = performance.now();
    const step = (now) => {
      if (!this.playing) return;
      if (now - last >= 1000 / fps) {
        last = now;
        this.show(this.index + 1 < this.meta.frames.length ? this.index + 1 : 0);
      }
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  }

  render() { this.renderer.render(this.scene, this.camera); }
}

async function start() {
  const metaElement = document.getElementById('tryon-viewer-meta');
  const dataElement = document.getElementById('tryon-viewer-data');
  if (!metaElement || !dataElement) return null;
  const meta = JSON.parse(metaElement.textContent);
  const track = decodeTrack(meta, await inflate(base64Bytes(dataElement.textContent)));
  return new Viewer(meta, track);
}

const ready = start().catch((error) => {
  const status = document.getElementById('tryon-viewer-status');
  if (status) status.textContent = `The 3D view could not start: ${error.message}`;
  console.error(error);
  return null;
});

window.tryonViewer = {
  ready,
  get frame() { return this.viewer ? this.viewer.meta.frames[this.viewer.index] : null; },
  viewer: null,
  showFrame(k, focus) { return this.viewer ? this.viewer.showFrame(k, focus) : null; },
};
ready.then((viewer) => {
  window.tryonViewer.viewer = viewer;
  const status = document.getElementById('tryon-viewer-status');
  if (status && viewer) status.textContent = '';
});

// Plots and tables: a click on a plot (its x axis is the output frame) or on
// a row with data-frame shows that frame in the viewer, turned to its violation.
function frameOfPlotClick(svg, event) {
  const point = svg.createSVGPoint();
  point.x = event.clientX;
  point.y = event.clientY;
  const local = point.matrixTransform(svg.getScreenCTM().inverse());
  const left = Number(svg.dataset.plotLeft), width = Number(svg.dataset.plotWidth);
  const lo = Number(svg.dataset.xLo), hi = Number(svg.dataset.xHi);
  if (local.x < left - 4 || local.x > left + width + 4) return null;
  return Math.round(lo + ((local.x - left) / width) * (hi - lo));
}

document.addEventListener('click', (event) => {
  const viewer = window.tryonViewer.viewer;
  if (!viewer || event.target.closest('a, button, input, label')) return;
  const row = event.target.closest('[data-frame]');
  const svg = row ? null : event.target.closest('svg.plot[data-x-lo]');
  const k = row ? Number(row.dataset.frame) : svg ? frameOfPlotClick(svg, event) : null;
  if (k === null || !Number.isFinite(k)) return;
  viewer.showFrame(k, true);
  document.getElementById('viewer').scrollIntoView({ block: 'start' });
});
