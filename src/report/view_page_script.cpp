// The viewer page's style, body and script (view_page.hpp). The script loads the embedded three.js from
// blob URLs, decodes the motions and poses one three.js Bone hierarchy per motion every frame.
#include "report/view_page_script.hpp"

namespace vtmotion {

std::string_view view_page_style() {
  return R"CSS(
html, body { margin: 0; height: 100%; overflow: hidden; background: #f4f4f2; font: 13px/1.35 system-ui, sans-serif; color: #222; }
#view { position: absolute; inset: 0 0 44px 0; }
#view canvas { display: block; }
#bar { position: absolute; left: 0; right: 0; bottom: 0; height: 44px; display: flex; align-items: center; gap: 10px;
       padding: 0 10px; background: #fff; border-top: 1px solid #ccc; box-sizing: border-box; }
#bar button { width: 36px; height: 28px; font-size: 15px; }
#scrub { flex: 1; }
#clock { font-variant-numeric: tabular-nums; min-width: 190px; }
#fps { color: #777; font-variant-numeric: tabular-nums; min-width: 70px; }
.label { position: absolute; transform: translate(-50%, -100%); padding: 1px 6px; background: rgba(255,255,255,0.85);
         border: 1px solid #bbb; border-radius: 3px; white-space: nowrap; pointer-events: none; font-weight: 600; }
#tip { position: absolute; pointer-events: none; background: rgba(20,20,20,0.85); color: #fff; padding: 3px 7px;
       border-radius: 3px; white-space: nowrap; }
#panel { position: absolute; top: 10px; right: 10px; width: 210px; background: rgba(255,255,255,0.94);
         border: 1px solid #bbb; border-radius: 4px; padding: 8px; }
#panel h3 { margin: 0 0 4px 0; font-size: 14px; }
#panel canvas { border: 1px solid #ccc; margin-top: 6px; width: 180px; height: 180px; }
#panel .small { color: #666; font-size: 11px; }
#legend { position: absolute; top: 10px; left: 10px; background: rgba(255,255,255,0.85); border: 1px solid #ccc;
          border-radius: 4px; padding: 5px 8px; }
#legend span { display: inline-block; width: 10px; height: 10px; margin: 0 4px 0 8px; border: 1px solid #888; }
#about { position: absolute; bottom: 50px; left: 10px; max-width: 70%; max-height: 40%; overflow: auto;
         background: rgba(255,255,255,0.9); border-radius: 4px; padding: 2px 8px; }
#about pre { font-size: 10px; white-space: pre-wrap; }
#error { position: absolute; top: 40%; left: 10%; right: 10%; color: #a00; background: #fff; padding: 12px; border: 1px solid #a00; }
)CSS";
}

std::string_view view_page_body() {
  return R"HTML(<div id="view"></div>
<div id="legend"><b>bones</b><span style="background:#3a9d4a"></span>inside<span style="background:#e8a317"></span>near border<span style="background:#d7261e"></span>outside<span style="background:#9a9a9a"></span>no region
<span style="background:#2b6fd6;border-radius:50%"></span>foot planted</div>
<div id="bar">
<button id="play" title="play / pause (space)">&#9654;</button>
<input id="scrub" type="range" min="0" max="0" step="1" value="0" title="frame (left/right arrows; shift: 10 frames)">
<span id="clock"></span>
<label title="speed (- and +)">speed <select id="speed"><option>0.1</option><option>0.25</option><option>0.5</option><option selected>1</option><option>2</option><option>4</option></select></label>
<label title="loop (l)"><input type="checkbox" id="loop" checked> loop</label>
<label title="follow the roots (f)"><input type="checkbox" id="follow"> follow</label>
<span id="fps"></span>
<span title="space play/pause, arrows step (shift: 10), home/end, - + speed, l loop, f follow, c reset camera, esc deselect">keys ?</span>
</div>
<div id="tip" hidden></div>
<div id="panel" hidden></div>
)HTML";
}

std::string_view view_page_script() {
  return R"JS(
const view = window.vtmotionView = { ready: false, error: null };
const t0 = performance.now();
function fail(e) {
  view.error = String(e && e.stack || e);
  console.error('vtmotion view: ' + view.error);
  const d = document.createElement('div');
  d.id = 'error';
  d.textContent = 'This page could not start: ' + view.error;
  document.body.appendChild(d);
}
function text(id) { const e = document.getElementById(id); return e ? e.textContent : null; }
function blobUrl(s) { return URL.createObjectURL(new Blob([s], { type: 'text/javascript' })); }
function bytes(b64) {
  const bin = atob(b64), u = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
  return u;
}
class Varints {
  constructor(u, at) { this.u = u; this.p = at || 0; }
  next() {
    let r = 0, m = 1, b;
    do { b = this.u[this.p++]; r += (b & 127) * m; m *= 128; } while (b & 128);
    return (r % 2 === 1) ? -(r + 1) / 2 : r / 2;
  }
}
function runLength(u, n) {
  const out = new Uint8Array(n), r = new Varints(u, 0);
  let f = 0;
  while (r.p < u.length && f < n) {
    const v = u[r.p++], len = r.next();
    out.fill(v, f, Math.min(n, f + len));
    f += len;
  }
  return out;
}
const STATES = ['undefined', 'inside', 'near border', 'outside'];

// The embedded three.js sources: deflated, base64.
async function inflated(id) {
  const b64 = text(id);
  if (b64 === null) return null;
  const stream = new Blob([bytes(b64.trim())]).stream().pipeThrough(new DecompressionStream('deflate-raw'));
  return await new Response(stream).text();
}
async function main() {
  const [coreText, moduleText, orbitText] = await Promise.all([inflated('three-core'), inflated('three-module'), inflated('three-orbit')]);
  const tInflated = performance.now();
  const coreUrl = blobUrl(coreText);
  const modUrl = blobUrl(moduleText.split('__VTMOTION_THREE_CORE__').join(coreUrl));
  const THREE = await import(modUrl);
  let OrbitControls = null;
  if (orbitText) OrbitControls = (await import(blobUrl(orbitText.split('__VTMOTION_THREE__').join(modUrl)))).OrbitControls;
  const tThree = performance.now();
  const data = JSON.parse(text('view-data'));
  const tDecode0 = performance.now();

  // ---- Decoding
  const motions = data.motions.map((m) => {
    const F = m.frames;
    const stream = bytes(m.stream);
    const channels = m.channels.map((c) => {
      if ('c' in c) return { constant: c.c };
      const v = new Float64Array(F), u = stream, s = c.s;
      let q = 0, p = c.o;
      for (let f = 0; f < F; f++) {
        let b = u[p++], r = b & 127;
        if (b & 128) { let m = 128; do { b = u[p++]; r += (b & 127) * m; m *= 128; } while (b & 128); }
        q += (r & 1) ? -(r + 1) / 2 : r / 2;
        v[f] = q * s;
      }
      return { values: v };
    });
    const checked = new Map();  // joint index -> { name, state, zeta, omega, dist }
    if (m.model) {
      const step = m.model.step;
      for (const j of m.model.joints) {
        const state = runLength(bytes(j.state), F);
        const c = { name: j.name, refs: j.refs, state, data: null };
        // The angles are decoded when first read (the read-out and the heat map), not at start-up.
        const decode = () => {
          if (c.data) return c.data;
          const zeta = new Float32Array(F).fill(NaN), omega = new Float32Array(F).fill(NaN), dist = new Float32Array(F).fill(NaN);
          const r = new Varints(bytes(j.angles), 0);
          let qz = 0, qw = 0, qd = 0;
          const turn = Math.round(360 / step);
          for (let f = 0; f < F; f++) {
            if (state[f] === 0) continue;
            qz += r.next(); qw = (((qw + r.next()) % turn) + turn) % turn;
            if (state[f] === 3) qd += r.next();
            zeta[f] = qz * step; omega[f] = qw * step; dist[f] = state[f] === 3 ? qd * step : 0;
          }
          return (c.data = { zeta, omega, dist });
        };
        Object.defineProperty(c, 'zeta', { get: () => decode().zeta });
        Object.defineProperty(c, 'omega', { get: () => decode().omega });
        Object.defineProperty(c, 'dist', { get: () => decode().dist });
        checked.set(j.joint, c);
      }
    }
    return { meta: m, F, channels, checked };
  });
  const heatmaps = new Map();
  for (const h of (data.heatmaps || [])) heatmaps.set(h.name, h);
  const decodeMs = performance.now() - tDecode0;

  // ---- Scene
  const host = document.getElementById('view');
  const tContext0 = performance.now();
  const renderer = new THREE.WebGLRenderer({ antialias: false });
  const contextMs = performance.now() - tContext0;
  renderer.setPixelRatio(1);
  host.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f2);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.4);
  sun.position.set(3, 6, 4);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.02, 500);
  const controls = OrbitControls ? new OrbitControls(camera, renderer.domElement) : null;

  const COLOURS = {
    0: new THREE.Color(0x7d4fb3), 1: new THREE.Color(0x3a9d4a), 2: new THREE.Color(0xe8a317), 3: new THREE.Color(0xd7261e),
    none: new THREE.Color(0x9a9a9a),
  };
  const contactMat = new THREE.MeshBasicMaterial({ color: 0x2b6fd6, transparent: true, opacity: 0.75, depthWrite: false });
  const plantMat = new THREE.MeshBasicMaterial({ color: 0x2b6fd6, transparent: true, opacity: 0.25, depthWrite: false });
  const cylGeo = new THREE.CylinderGeometry(1, 1, 1, 7, 1);
  const sphGeo = new THREE.SphereGeometry(1, 10, 6);
  const discGeo = new THREE.CircleGeometry(1, 20).rotateX(-Math.PI / 2);
  const ringGeo = new THREE.RingGeometry(0.6, 1, 20).rotateX(-Math.PI / 2);
  const AXES = [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 1, 0), new THREE.Vector3(0, 0, 1)];
  const UP = new THREE.Vector3(0, 1, 0);
  const tq = new THREE.Quaternion(), tv = new THREE.Vector3(), tw = new THREE.Vector3();
  let segCount = 0, jointCount = 0;
  const segOwner = [], jointOwner = [];

  // One figure per motion: place (side by side, display scale) > orient (file up axis to +Y) > file (floor at 0) > bones.
  let cursorX = 0;
  motions.forEach((M, mi) => {
    const m = M.meta;
    M.place = new THREE.Group();
    M.orient = new THREE.Group();
    M.file = new THREE.Group();
    if (m.up === 2) M.orient.rotation.x = -Math.PI / 2;
    else if (m.up === 0) M.orient.rotation.z = Math.PI / 2;
    const fl = [0, 0, 0]; fl[m.up] = -m.floor;
    M.file.position.set(fl[0], fl[1], fl[2]);
    M.place.scale.setScalar(m.scale);
    M.place.add(M.orient); M.orient.add(M.file); scene.add(M.place);
    M.bones = m.joints.map((j) => { const b = new THREE.Bone(); b.name = j.name; return b; });
    M.ends = [];
    m.joints.forEach((j, i) => {
      (j.parent >= 0 ? M.bones[j.parent] : M.file).add(M.bones[i]);
      j.ends.forEach((e) => { const b = new THREE.Bone(); b.name = j.name + '_EndSite'; b.position.set(e[0], e[1], e[2]); M.bones[i].add(b); M.ends.push({ joint: i, bone: b }); });
    });
    M.segments = [];
    // A root above the hips (Bandai Namco's joint_Root, CC_Base's RL_BoneRoot: a point on the floor at the
    // origin) gets no bones to its children: they would cross the floor to wherever the body is.
    const hasHips = m.joints.some((j) => j.canonical === 'Hips');
    const bareRoot = (p) => p >= 0 && m.joints[p].parent < 0 && hasHips && m.joints[p].canonical !== 'Hips';
    m.joints.forEach((j, i) => {
      if (j.parent >= 0 && !bareRoot(j.parent)) M.segments.push({ a: M.bones[j.parent], b: M.bones[i], joint: i, pick: i });
    });
    M.ends.forEach((e) => M.segments.push({ a: M.bones[e.joint], b: e.bone, joint: -1, pick: e.joint }));
    M.segments.forEach((sg) => { sg.index = segCount++; segOwner.push({ motion: mi, joint: sg.pick }); });
    M.jointBase = jointCount;
    m.joints.forEach((j, i) => { jointCount++; jointOwner.push({ motion: mi, joint: i }); });
    M.radius = 0.018;
    M.contacts = m.contacts.map((c) => {
      const disc = new THREE.Mesh(discGeo, contactMat);
      disc.visible = false; disc.renderOrder = 2; scene.add(disc);
      const inRun = new Uint8Array(M.F);
      for (const [b, e] of c.runs) inRun.fill(1, b, e);
      return { joint: c.joint, name: c.name, runs: c.runs, inRun, disc, plants: [] };
    });
    const label = document.createElement('div');
    label.className = 'label'; label.textContent = m.name; document.body.appendChild(label);
    M.label = label;
    M.frame = -1;
    M.mi = mi;
    const hips = m.joints.findIndex((j) => j.canonical === 'Hips');
    M.centre = M.bones[hips >= 0 ? hips : 0];
  });

  // Every bone of every figure is one instance of one cylinder mesh, every joint one of a sphere mesh:
  // two draw calls, whatever the figures (software rendering stays fast).
  const bonesMesh = new THREE.InstancedMesh(cylGeo, new THREE.MeshLambertMaterial({ color: 0xffffff }), Math.max(1, segCount));
  const jointsMesh = new THREE.InstancedMesh(sphGeo, new THREE.MeshLambertMaterial({ color: 0x444444 }), Math.max(1, jointCount));
  bonesMesh.frustumCulled = false; jointsMesh.frustumCulled = false;
  bonesMesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage); jointsMesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  for (let k = 0; k < segCount; k++) bonesMesh.setColorAt(k, COLOURS.none);
  scene.add(bonesMesh, jointsMesh);
  const tm = new THREE.Matrix4(), ts = new THREE.Vector3(), tr = new THREE.Quaternion(), td = new THREE.Vector3();
  const segColour = new Array(segCount).fill(null);
  function pose(M, f) {
    f = Math.max(0, Math.min(M.F - 1, f));
    const js = M.meta.joints, ch = M.channels;
    const val = (c) => { const x = ch[c]; return x.values ? x.values[f] : x.constant; };
    for (let i = 0; i < js.length; i++) {
      const j = js[i], b = M.bones[i];
      b.position.set(j.pch[0] >= 0 ? val(j.pch[0]) : j.offset[0], j.pch[1] >= 0 ? val(j.pch[1]) : j.offset[1],
                     j.pch[2] >= 0 ? val(j.pch[2]) : j.offset[2]);
      b.quaternion.identity();
      for (let k = 0; k < j.rot.length; k++) b.quaternion.multiply(tq.setFromAxisAngle(AXES[j.rot[k]], val(j.rch[k]) * Math.PI / 180));
    }
    M.frame = f;
    M.place.updateMatrixWorld(true);
  }
  function worldOf(bone, out) { return out.setFromMatrixPosition(bone.matrixWorld); }
  function stateOf(M, joint, f) { const c = M.checked.get(joint); return c ? c.state[f] : -1; }
  let selected = null;  // { motion, joint }
  function drawFigure(M) {
    const f = M.frame;
    const r = M.radius;
    for (const sg of M.segments) {
      worldOf(sg.a, tv); worldOf(sg.b, tw);
      td.copy(tw).sub(tv);
      const len = td.length();
      const isSel = selected && selected.motion === M.mi && selected.joint === sg.pick && sg.joint >= 0;
      if (len > 1e-9) {
        const rr = isSel ? 2 * r : r;  // the selected joint's bone drawn thicker, in its state's colour
        ts.set(rr, len, rr);
        tr.setFromUnitVectors(UP, td.divideScalar(len));
        tv.addScaledVector(td, 0.5 * len);
      } else ts.set(0, 0, 0);
      tm.compose(tv, tr, ts);
      bonesMesh.setMatrixAt(sg.index, tm);
      const st = sg.joint >= 0 ? stateOf(M, sg.joint, f) : -1;
      const c = st >= 0 ? COLOURS[st] : COLOURS.none;
      if (segColour[sg.index] !== c) { segColour[sg.index] = c; bonesMesh.setColorAt(sg.index, c); bonesMesh.instanceColor.needsUpdate = true; }
    }
    bonesMesh.instanceMatrix.needsUpdate = true;
    tr.identity(); ts.setScalar(r * 1.35);
    M.bones.forEach((b, i) => { worldOf(b, tv); tm.compose(tv, tr, ts); jointsMesh.setMatrixAt(M.jointBase + i, tm); });
    jointsMesh.instanceMatrix.needsUpdate = true;
    for (const c of M.contacts) {
      const on = c.inRun[f] === 1;
      c.disc.visible = on;
      if (on) { worldOf(M.bones[c.joint], tv); c.disc.position.set(tv.x, 0.002, tv.z); c.disc.scale.setScalar(0.06); }
    }
  }
  // Plant marks: where each contact run starts, a faint ring on the floor.
  for (const M of motions) {
    for (const c of M.contacts) for (const [b] of c.runs) {
      pose(M, b);
      worldOf(M.bones[c.joint], tv);
      const ring = new THREE.Mesh(ringGeo, plantMat);
      ring.position.set(tv.x, 0.001, tv.z); ring.scale.setScalar(0.05); ring.renderOrder = 1;
      scene.add(ring); c.plants.push(ring);
    }
  }
  // Side by side: each figure's root path starts at its own place on the x axis.
  let zLo = 0, zHi = 0;  // the range of the hips' paths along z, after placing
  for (const M of motions) {
    const xs = [];
    const step = Math.max(1, Math.floor(M.F / 200));
    for (let f = 0; f < M.F; f += step) { pose(M, f); worldOf(M.centre, tv); xs.push(tv.x, tv.z); }
    pose(M, 0); worldOf(M.centre, tv);
    let lo = Infinity, hi = -Infinity;
    for (let k = 0; k < xs.length; k += 2) {
      lo = Math.min(lo, xs[k] - tv.x); hi = Math.max(hi, xs[k] - tv.x);
      zLo = Math.min(zLo, xs[k + 1] - tv.z); zHi = Math.max(zHi, xs[k + 1] - tv.z);
    }
    const half = 0.5;
    const shift = cursorX + half - lo - tv.x;
    M.place.position.x += shift;
    M.place.position.z += -tv.z;
    for (const c of M.contacts) for (const r of c.plants) { r.position.x += shift; r.position.z += -tv.z; }
    cursorX += (hi - lo) + 2 * half + 0.3;
    M.place.updateMatrixWorld(true);
  }
  const centreX = (cursorX - 0.3) / 2;
  for (const M of motions) { M.place.position.x -= centreX; for (const c of M.contacts) for (const r of c.plants) r.position.x -= centreX; }
  const width = Math.max(4, cursorX + 2);
  const gridSize = Math.ceil(Math.max(width, zHi - zLo + 4) / 2) * 2 + 4;
  const grid = new THREE.GridHelper(gridSize, gridSize, 0x999999, 0xcccccc);
  grid.position.z = (zLo + zHi) / 2;
  scene.add(grid);

  // The camera in front of the paths (+z side), far enough to see every figure side by side whole: the row's
  // width across the horizontal field of view (from the view's aspect), and 2.4 m of height up and down.
  function resetCamera() {
    const zc = (zLo + zHi) / 2;
    const tanV = Math.tan(camera.fov * Math.PI / 360), tanH = tanV * camera.aspect;
    const d = 1.05 * Math.max(width / 2 / tanH, 1.2 / tanV);
    camera.position.set(0, 1.5, zHi + d);
    if (controls) { controls.target.set(0, 0.9, zc); controls.update(); } else camera.lookAt(0, 0.9, zc);
  }

  // ---- Time
  const master = motions[0];
  const frameTime = master.meta.frame_time;
  const duration = Math.max(...motions.map((M) => M.F * M.meta.frame_time));
  // Page frames: the first motion's frame time over the longest motion's duration, so the clock, the scrub
  // bar, End and the arrows reach the end of every motion (the first may be the shortest).
  const pageFrames = Math.max(1, Math.round(duration / frameTime));
  const pageFrame = () => Math.min(pageFrames - 1, Math.floor(time / frameTime + 1e-6));
  let time = 0, playing = true, speed = 1, loop = true, follow = false;
  const scrub = document.getElementById('scrub'), clock = document.getElementById('clock');
  const playBtn = document.getElementById('play'), fpsEl = document.getElementById('fps');
  scrub.max = String(pageFrames - 1);
  const lastRoot = new THREE.Vector3(), rootNow = new THREE.Vector3();
  function rootCentre(out) {
    out.set(0, 0, 0);
    for (const M of motions) { worldOf(M.centre, tv); out.add(tv); }
    return out.divideScalar(motions.length);
  }
  let shownFrame = -1, shownPlaying = null;
  function poseAll() {
    for (const M of motions) {
      const f = Math.min(M.F - 1, Math.floor(time / M.meta.frame_time + 1e-6));
      pose(M, f);
      drawFigure(M);
    }
    if (follow) {
      rootCentre(rootNow);
      const d = rootNow.clone().sub(lastRoot); d.y = 0;
      camera.position.add(d);
      if (controls) controls.target.add(d);
      lastRoot.copy(rootNow);
    }
    const f = pageFrame();
    // The page's own elements change only when what they show does (each change costs a repaint).
    if (f !== shownFrame) {
      shownFrame = f;
      scrub.value = String(f);
      clock.textContent = 'frame ' + f + ' / ' + (pageFrames - 1) + '  ' + (f * frameTime).toFixed(3) + ' s';
    }
    if (playing !== shownPlaying) { shownPlaying = playing; playBtn.innerHTML = playing ? '&#10074;&#10074;' : '&#9654;'; }
    updatePanel();
  }
  function setFrame(f) { time = Math.max(0, Math.min(pageFrames - 1, f)) * frameTime; }

  // ---- Picking and the joint panel
  const raycaster = new THREE.Raycaster(), ndc = new THREE.Vector2();
  const tip = document.getElementById('tip'), panel = document.getElementById('panel');
  let hover = null;
  function pick(ev) {
    const r = renderer.domElement.getBoundingClientRect();
    ndc.set(((ev.clientX - r.left) / r.width) * 2 - 1, -((ev.clientY - r.top) / r.height) * 2 + 1);
    raycaster.setFromCamera(ndc, camera);
    bonesMesh.computeBoundingSphere(); jointsMesh.computeBoundingSphere();
    const hit = raycaster.intersectObjects([jointsMesh, bonesMesh], false)[0];
    if (!hit || hit.instanceId === undefined) return null;
    return (hit.object === bonesMesh ? segOwner : jointOwner)[hit.instanceId];
  }
  function describe(mi, j) {
    const M = motions[mi], jm = M.meta.joints[j], c = M.checked.get(j), f = M.frame;
    let s = M.meta.name + ': ' + jm.name + (jm.canonical && jm.canonical !== jm.name ? ' (' + jm.canonical + ')' : '');
    if (c) {
      const st = c.state[f];
      s += st === 0 ? '  angles undefined' : '  \u03b6 ' + c.zeta[f].toFixed(1) + '\u00b0  \u03c9 ' + c.omega[f].toFixed(1) + '\u00b0  ' +
        STATES[st] + (st === 3 ? ' by ' + c.dist[f].toFixed(1) + '\u00b0' : '');
    }
    return s;
  }
  renderer.domElement.addEventListener('pointermove', (ev) => {
    const was = hover;
    hover = pick(ev);
    // Nothing pinned: the joint under the pointer fills the panel (read-out and heat map) while hovered.
    if (!pinned && (hover ? !was || was.motion !== hover.motion || was.joint !== hover.joint : was))
      select(hover ? hover.motion : -1, hover ? hover.joint : -1, false);
    if (!hover) { tip.hidden = true; return; }
    tip.hidden = false; tip.textContent = describe(hover.motion, hover.joint);
    tip.style.left = (ev.clientX + 14) + 'px'; tip.style.top = (ev.clientY + 10) + 'px';
  });
  let downAt = null;
  renderer.domElement.addEventListener('pointerdown', (ev) => { downAt = [ev.clientX, ev.clientY]; });
  renderer.domElement.addEventListener('pointerup', (ev) => {
    if (!downAt || Math.hypot(ev.clientX - downAt[0], ev.clientY - downAt[1]) > 4) return;  // a drag orbits
    const p = pick(ev);
    select(p ? p.motion : -1, p ? p.joint : -1, true);
  });
  const heatCache = new Map();
  function heatBase(h) {
    if (heatCache.has(h.name)) return heatCache.get(h.name);
    const zb = h.zb, ob = h.ob, n = zb * ob;
    const levels = runLength(bytes(h.levels), n), inside = runLength(bytes(h.inside), n);
    const cv = document.createElement('canvas'); cv.width = 180; cv.height = 180;
    const g = cv.getContext('2d');
    const img = g.createImageData(180, 180);
    for (let y = 0; y < 180; y++) for (let x = 0; x < 180; x++) {
      const z = Math.min(zb - 1, Math.floor(x / h.bin)), w = Math.min(ob - 1, Math.floor((179 - y) * 2 / h.bin));
      const lv = levels[z * ob + w], k = (y * 180 + x) * 4;
      const c = lv === 255 ? [255, 255, 255] : data.palette[lv];
      img.data[k] = c[0]; img.data[k + 1] = c[1]; img.data[k + 2] = c[2]; img.data[k + 3] = 255;
    }
    g.putImageData(img, 0, 0);
    g.strokeStyle = '#000'; g.lineWidth = 1; g.beginPath();
    const px = (z) => z * h.bin, py = (w) => 180 - w * h.bin / 2;
    for (let z = 0; z < zb; z++) for (let w = 0; w < ob; w++) {
      const a = inside[z * ob + w];
      if (!a) continue;
      if (z === 0 || !inside[(z - 1) * ob + w]) { g.moveTo(px(z), py(w)); g.lineTo(px(z), py(w + 1)); }
      if (z === zb - 1 || !inside[(z + 1) * ob + w]) { g.moveTo(px(z + 1), py(w)); g.lineTo(px(z + 1), py(w + 1)); }
      if (!inside[z * ob + (w + ob - 1) % ob]) { g.moveTo(px(z), py(w)); g.lineTo(px(z + 1), py(w)); }
      if (!inside[z * ob + (w + 1) % ob]) { g.moveTo(px(z), py(w + 1)); g.lineTo(px(z + 1), py(w + 1)); }
    }
    g.stroke();
    heatCache.set(h.name, cv);
    return cv;
  }
  let pinned = false;  // a clicked joint stays in the panel; a hovered one only while hovered
  function select(mi, j, pin) {
    selected = mi >= 0 ? { motion: mi, joint: j } : null;
    pinned = !!(selected && pin);
    panel.hidden = !selected;
    if (selected) {
      panel.innerHTML = '<h3></h3><div class="info"></div><canvas width="180" height="180"></canvas>' +
        '<div class="small">\u03b6 0\u2192180 (x), \u03c9 0\u2192360 (y); the outline is the feasible region, the dot this frame, the line the last 2 s.</div>';
    }
    for (const M of motions) drawFigure(M);
    updatePanel();
  }
  function updatePanel() {
    if (!selected) return;
    const M = motions[selected.motion], jm = M.meta.joints[selected.joint], c = M.checked.get(selected.joint), f = M.frame;
    panel.querySelector('h3').textContent = jm.name;
    const info = panel.querySelector('.info'), cv = panel.querySelector('canvas');
    if (!c) {
      info.textContent = M.meta.name + (M.meta.model ? ': not checked against the model' : ': no model') +
        (M.meta.not_coloured ? ' (' + M.meta.not_coloured + ')' : '');
      cv.hidden = true;
      return;
    }
    const st = c.state[f];
    info.innerHTML = '';
    const line = (t) => { const d = document.createElement('div'); d.textContent = t; info.appendChild(d); };
    line(M.meta.name + ', model joint ' + c.name + ' (refs ' + c.refs.join(', ') + ')');
    line(st === 0 ? 'angles undefined in this frame' : '\u03b6 ' + c.zeta[f].toFixed(1) + '\u00b0   \u03c9 ' + c.omega[f].toFixed(1) + '\u00b0');
    line(STATES[st] + (st === 3 ? ', ' + c.dist[f].toFixed(1) + '\u00b0 outside' : ''));
    const h = heatmaps.get(c.name);
    cv.hidden = !h;
    if (!h) return;
    const g = cv.getContext('2d');
    g.drawImage(heatBase(h), 0, 0);
    const n = Math.round(2 / M.meta.frame_time);
    g.strokeStyle = '#111'; g.lineWidth = 1.2; g.beginPath();
    let prev = null;
    for (let k = Math.max(0, f - n); k <= f; k++) {
      if (c.state[k] === 0) { prev = null; continue; }
      const x = c.zeta[k], y = 180 - c.omega[k] / 2;
      if (prev && Math.abs(c.omega[k] - prev) < 180) g.lineTo(x, y); else g.moveTo(x, y);
      prev = c.omega[k];
    }
    g.stroke();
    if (st !== 0) {
      g.fillStyle = st === 3 ? '#d7261e' : '#fff'; g.strokeStyle = '#000';
      g.beginPath(); g.arc(c.zeta[f], 180 - c.omega[f] / 2, 4, 0, 2 * Math.PI); g.fill(); g.stroke();
    }
  }

  // ---- Controls
  playBtn.onclick = () => { playing = !playing; if (playing && time >= duration - 1e-9) time = 0; };
  scrub.oninput = () => { playing = false; setFrame(Number(scrub.value)); };
  document.getElementById('speed').onchange = (e) => { speed = Number(e.target.value); };
  const loopEl = document.getElementById('loop'), followEl = document.getElementById('follow');
  loopEl.onchange = () => { loop = loopEl.checked; };
  followEl.onchange = () => { follow = followEl.checked; rootCentre(lastRoot); };
  const speeds = [0.1, 0.25, 0.5, 1, 2, 4];
  window.addEventListener('keydown', (ev) => {
    if (ev.target && (ev.target.tagName === 'SELECT' || (ev.target.tagName === 'INPUT' && ev.target.type !== 'range' && ev.target.type !== 'checkbox'))) return;
    const step = ev.shiftKey ? 10 : 1;
    if (ev.key === ' ') { playBtn.onclick(); ev.preventDefault(); }
    else if (ev.key === 'ArrowRight') { playing = false; setFrame(pageFrame() + step); ev.preventDefault(); }
    else if (ev.key === 'ArrowLeft') { playing = false; setFrame(pageFrame() - step); ev.preventDefault(); }
    else if (ev.key === 'Home') { setFrame(0); }
    else if (ev.key === 'End') { playing = false; setFrame(pageFrames - 1); }
    else if (ev.key === '+' || ev.key === '=' || ev.key === '-') {
      const sel = document.getElementById('speed');
      const k = Math.max(0, Math.min(speeds.length - 1, speeds.indexOf(speed) + (ev.key === '-' ? -1 : 1)));
      speed = speeds[k]; sel.value = String(speed);
    }
    else if (ev.key === 'l') { loopEl.checked = !loopEl.checked; loop = loopEl.checked; }
    else if (ev.key === 'f') { followEl.checked = !followEl.checked; followEl.onchange(); }
    else if (ev.key === 'c') { resetCamera(); }
    else if (ev.key === 'Escape') { select(-1, -1, false); }
  });

  function resize() {
    const w = host.clientWidth, h = host.clientHeight;
    renderer.setSize(w, h);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
  }
  window.addEventListener('resize', resize);
  resize();
  resetCamera();  // after the first resize: the distance depends on the view's aspect

  // ---- Frame timer: the page's own, over requestAnimationFrame.
  const dts = [], work = [];
  let last = null, firstPlayMs = null, rendered = 0;
  // Each figure's name above its head; names that would overlap a neighbour's go up a row (left to right,
  // the lowest free row), so that many figures side by side keep every name readable.
  function placeLabels() {
    const w = host.clientWidth, h = host.clientHeight;
    const placed = [];
    for (const M of motions) {
      let top = -Infinity;
      for (const b of M.bones) { worldOf(b, tv); if (tv.y > top) { top = tv.y; tw.copy(tv); } }
      tw.y += 0.2;
      tw.project(camera);
      if (M.labelW === undefined) { M.labelW = M.label.offsetWidth; M.labelH = M.label.offsetHeight; }
      placed.push({ M, x: Math.round((tw.x + 1) / 2 * w), y: Math.round((1 - tw.y) / 2 * h), hide: tw.z > 1 });
    }
    placed.sort((a, b) => a.x - b.x);
    const rowEnds = [];  // per row, the right edge of its last name
    for (const p of placed) {
      const left = p.x - p.M.labelW / 2;
      let row = 0;
      while (row < rowEnds.length && rowEnds[row] + 4 > left) ++row;
      rowEnds[row] = p.x + p.M.labelW / 2;
      const M = p.M, y = p.y - row * (M.labelH + 2);
      if (p.x !== M.labelX) { M.labelX = p.x; M.label.style.left = p.x + 'px'; }
      if (y !== M.labelY) { M.labelY = y; M.label.style.top = y + 'px'; }
      if (p.hide !== M.label.hidden) M.label.hidden = p.hide;
    }
  }
  function tick(now) {
    if (last !== null) {
      const dt = now - last;
      dts.push(dt); if (dts.length > 600) dts.shift();
      if (playing) {
        time += dt / 1000 * speed;
        if (time >= duration) { if (loop) time = time % duration; else { time = duration; playing = false; } }
      }
    }
    last = now;
    const a = performance.now();
    poseAll();
    if (controls) controls.update();
    const b = performance.now();
    renderer.render(scene, camera);
    const c = performance.now();
    placeLabels();
    work.push([b - a, c - b]); if (work.length > 240) work.shift();
    rendered++;
    if (playing && firstPlayMs === null) firstPlayMs = performance.now();
    if (rendered % 30 === 0 && dts.length) fpsEl.textContent = (1000 / (dts.reduce((a, b) => a + b, 0) / dts.length)).toFixed(0) + ' fps';
    requestAnimationFrame(tick);
  }

  // ---- The page's interface, for tests and scripts.
  function jointIndex(M, name) {
    const i = M.meta.joints.findIndex((j) => j.name === name || j.canonical === name);
    return i;
  }
  Object.assign(view, {
    threeRevision: THREE.REVISION,
    motions: motions.map((M) => ({ name: M.meta.name, frames: M.F, frameTime: M.meta.frame_time, joints: M.meta.joints.length,
                                   checked: M.checked.size, contacts: M.contacts.length })),
    loadMs: null,
    play() { playing = true; },
    pause() { playing = false; },
    // Poses every figure at page frame f now (the first motion's frame time) (and pauses).
    setFrame(f) { playing = false; setFrame(f); poseAll(); renderer.render(scene, camera); placeLabels(); return pageFrame(); },
    frameOf(mi) { return motions[mi].frame; },
    // World positions three.js computed for motion mi's joints (then End Sites), in the file's own axes and units.
    positions(mi) {
      const M = motions[mi], inv = M.file.matrixWorld.clone().invert(), out = [];
      M.bones.forEach((b) => { worldOf(b, tv).applyMatrix4(inv); out.push([b.name, tv.x, tv.y, tv.z]); });
      M.ends.forEach((e) => { worldOf(e.bone, tv).applyMatrix4(inv); out.push([e.bone.name, tv.x, tv.y, tv.z]); });
      return out;
    },
    state(mi, name) { const M = motions[mi], j = jointIndex(M, name), s = stateOf(M, j, M.frame); return s < 0 ? null : STATES[s]; },
    boneColour(mi, name) {
      const M = motions[mi], j = jointIndex(M, name), s = M.segments.find((x) => x.joint === j);
      return s && segColour[s.index] ? '#' + segColour[s.index].getHexString() : null;
    },
    angles(mi, name) {
      const M = motions[mi], c = M.checked.get(jointIndex(M, name)), f = M.frame;
      return c ? { zeta: c.zeta[f], omega: c.omega[f], distance: c.dist[f], state: STATES[c.state[f]] } : null;
    },
    // Where a joint is on the screen (client pixels), for pointer events.
    screenOf(mi, name) {
      const M = motions[mi], j = jointIndex(M, name);
      worldOf(M.bones[j], tv).project(camera);
      const r = renderer.domElement.getBoundingClientRect();
      return { x: r.left + (tv.x + 1) / 2 * r.width, y: r.top + (1 - tv.y) / 2 * r.height };
    },
    tip() { return tip.hidden ? null : tip.textContent; },
    panel() { return panel.hidden ? null : panel.innerText; },
    contactsAt(mi) { const M = motions[mi]; return M.contacts.filter((c) => c.inRun[M.frame]).map((c) => c.name); },
    select(mi, name) { select(mi, jointIndex(motions[mi], name), true); return panel.innerText; },
    stats() {
      const s = dts.slice(-240).sort((a, b) => a - b), mean = s.reduce((a, b) => a + b, 0) / Math.max(1, s.length);
      return { samples: s.length, meanMs: mean, fps: mean > 0 ? 1000 / mean : 0, p95Ms: s.length ? s[Math.floor(0.95 * (s.length - 1))] : 0,
               firstPlayMs, decodeMs, setupMs: readyMs, rendered,
               poseMs: work.reduce((x, w) => x + w[0], 0) / Math.max(1, work.length),
               renderMs: work.reduce((x, w) => x + w[1], 0) / Math.max(1, work.length) };
    },
  });
  const readyMs = performance.now() - t0;
  // Start-up phases, ms: script start (from navigation), inflating three.js, importing it, JSON, decoding,
  // the scene (of which the WebGL context: most of it under software rendering).
  view.timings = { scriptStart: t0, inflate: tInflated - t0, importThree: tThree - tInflated, json: tDecode0 - tThree,
                   decode: decodeMs, scene: performance.now() - tDecode0 - decodeMs, webglContext: contextMs };
  view.ready = true;
  requestAnimationFrame(tick);
}
main().catch(fail);
)JS";
}

}  // namespace vtmotion
