// The replay page's style and script (io/replay_page.h). The script reads the embedded JSON,
// draws with three.js when the page inlines it and with a 2D canvas otherwise, and loads
// nothing: the page must work from a file on a machine without a network.
namespace bodyspace::io::detail {

extern const char* const kReplayStyle;
extern const char* const kReplayScript;

const char* const kReplayStyle = R"css(
body { margin: 0; font: 13px sans-serif; background: #f4f4f4; color: #222; }
#head { padding: 6px 10px; }
#head h1 { font-size: 15px; margin: 0 0 2px 0; }
.notice { background: #fff3cd; margin: 0; padding: 6px 10px; }
#view { position: relative; height: 62vh; min-height: 300px; background: #fff; }
#view canvas { display: block; width: 100%; height: 100%; }
#overlay { position: absolute; left: 10px; top: 8px; background: rgba(255,255,255,0.85);
  padding: 4px 8px; border-radius: 4px; pointer-events: none; }
#controls { padding: 6px 10px; display: flex; gap: 8px; align-items: center; }
#slider { flex: 1; }
#marks { position: relative; margin: 0 10px; }
.row { position: relative; height: 16px; border-bottom: 1px solid #ddd; }
.row span.name { position: absolute; left: 0; width: 70px; font-size: 11px; }
.row div.lane { position: absolute; left: 74px; right: 0; top: 0; bottom: 0; }
.mark { position: absolute; top: 2px; height: 12px; min-width: 3px; opacity: 0.85; }
.mark.grasp { background: #2ca02c; } .mark.release { background: #9467bd; }
.mark.wait { background: #bbbbbb; } .mark.min { background: #d62728; width: 2px; }
.mark.violation { background: #ff0000; min-width: 3px; } .violation-line { color: #b00000; }
.cursor { position: absolute; top: 0; bottom: 0; width: 1px; background: #000; }
#legend { padding: 4px 10px; font-size: 11px; }
#legend i { display: inline-block; width: 10px; height: 10px; margin: 0 3px 0 10px; }
)css";

const char* const kReplayScript = R"js(
// Uncaught errors and console.error calls land in the pre element #errors, so that a headless
// browser's DOM dump shows them (tests/hw/replay_test.cc).
(function () {
  const box = document.createElement('pre');
  box.id = 'errors';
  document.body.appendChild(box);
  function note(text) { box.textContent += text + '\n'; }
  window.addEventListener('error', function (e) { note('error: ' + e.message); });
  const original = console.error;
  console.error = function () {
    note('console.error: ' + Array.from(arguments).join(' '));
    original.apply(console, arguments);
  };
})();
(function () {
'use strict';
const D = JSON.parse(document.getElementById('bodyspace-replay').textContent);
const frames = D.frames, arms = D.arms;
// What the view last drew, for the page's hook (window.bodyspaceReplay).
const drawn = {tcp: []};
const body = document.body;
function el(tag, attrs, parent) {
  const e = document.createElement(tag);
  for (const k in attrs) { if (k === 'text') e.textContent = attrs[k]; else e.setAttribute(k, attrs[k]); }
  (parent || body).appendChild(e);
  return e;
}
const head = el('div', {id: 'head'});
el('h1', {text: D.title || 'bodyspace replay'}, head);
for (const n of D.notes) el('div', {text: n}, head);
if (D.min_approach) {
  const m = D.min_approach;
  el('div', {text: 'closest approach between arms: ' + (m.d * 1000).toFixed(1) + ' mm at t = ' +
    m.t.toFixed(2) + ' s (' + arms[m.arms[0]].name + ' ' + m.links[0] + ', ' +
    arms[m.arms[1]].name + ' ' + m.links[1] + ')'}, head);
}
const violations = D.violations || [];
for (const v of violations) el('div', {class: 'violation-line', text: 'violation at t = ' + v.t0.toFixed(2) + ' s: ' + v.message}, head);
// A violation is shown this long around its own interval (s), so that a single sample is seen.
function violationVisible(v, t) { return t >= v.t0 - 0.25 && t <= v.t1 + 0.25; }
const view = el('div', {id: 'view'});
const overlay = el('div', {id: 'overlay'}, view);
const controls = el('div', {id: 'controls'});
const play = el('button', {id: 'play', text: 'play'}, controls);
const speed = el('select', {id: 'speed'}, controls);
for (const s of [0.25, 0.5, 1, 2, 4]) {
  const o = el('option', {value: String(s), text: s + 'x'}, speed);
  if (s === 1) o.selected = true;
}
const slider = el('input', {id: 'slider', type: 'range', min: '0', max: String(D.makespan),
  step: '0.01', value: '0'}, controls);
const clock = el('span', {id: 'clock'}, controls);
const marks = el('div', {id: 'marks'});
const legend = el('div', {id: 'legend'});
for (const a of arms) { el('i', {style: 'background:' + a.colour}, legend); legend.appendChild(document.createTextNode(a.name)); }
for (const [c, n] of [['#2ca02c', 'grasp'], ['#9467bd', 'release'], ['#bbbbbb', 'wait'], ['#d62728', 'closest approach']]) {
  el('i', {style: 'background:' + c}, legend); legend.appendChild(document.createTextNode(n));
}
const span = Math.max(D.makespan, 1e-6);
const lanes = arms.map(function (a) {
  const row = el('div', {class: 'row'}, marks);
  el('span', {class: 'name', text: a.name}, row);
  return el('div', {class: 'lane'}, row);
});
for (const e of D.events) {
  const m = el('div', {class: 'mark ' + e.type, title: e.type + ' ' + e.label + ' (' + e.start.toFixed(2) + ' s)'}, lanes[e.arm]);
  m.style.left = (100 * e.start / span) + '%';
  m.style.width = (100 * Math.max(0, e.end - e.start) / span) + '%';
}
if (D.min_approach) for (const i of D.min_approach.arms) {
  const m = el('div', {class: 'mark min', title: 'closest approach'}, lanes[i]);
  m.style.left = (100 * D.min_approach.t / span) + '%';
}
if (violations.length) {
  const row = el('div', {class: 'row'}, marks);
  el('span', {class: 'name', text: 'violations'}, row);
  const lane = el('div', {class: 'lane'}, row);
  for (const v of violations) {
    const m = el('div', {class: 'mark violation', title: v.message}, lane);
    m.style.left = (100 * v.t0 / span) + '%';
    m.style.width = (100 * Math.max(0, v.t1 - v.t0) / span) + '%';
  }
  lanes.push(lane);
}
const cursors = lanes.map(function (l) { return el('div', {class: 'cursor'}, l); });
for (const l of lanes) l.addEventListener('click', function (ev) {
  const r = l.getBoundingClientRect();
  setTime(span * (ev.clientX - r.left) / r.width);
});

// Frame at time t (frames are evenly spaced but the last one sits at the makespan).
function frameAt(t) {
  let lo = 0, hi = frames.length - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (frames[mid].t <= t + 1e-9) lo = mid; else hi = mid - 1; }
  return frames[lo];
}
function solidVisible(s, t) { return t >= s.from - 1e-9 && (s.to === undefined || t < s.to); }

// Orbit around the tray's centre: drag turns, wheel zooms.
let target = [0.15, 0.1, 0.1];
for (const s of D.solids) if (s.role === 'tray') target = [s.position[0], s.position[1], 0.1];
const orbit = {az: -0.6, el: 0.55, dist: 2.6};
let dragging = null;
view.addEventListener('mousedown', function (e) { dragging = [e.clientX, e.clientY]; });
window.addEventListener('mouseup', function () { dragging = null; });
window.addEventListener('mousemove', function (e) {
  if (!dragging) return;
  orbit.az -= (e.clientX - dragging[0]) * 0.01;
  orbit.el = Math.max(-0.1, Math.min(1.5, orbit.el + (e.clientY - dragging[1]) * 0.01));
  dragging = [e.clientX, e.clientY];
  draw();
});
view.addEventListener('wheel', function (e) {
  orbit.dist = Math.max(0.5, Math.min(10, orbit.dist * (e.deltaY > 0 ? 1.1 : 0.9)));
  e.preventDefault(); draw();
}, {passive: false});
function eye() {
  return [target[0] + orbit.dist * Math.cos(orbit.el) * Math.cos(orbit.az),
          target[1] + orbit.dist * Math.cos(orbit.el) * Math.sin(orbit.az),
          target[2] + orbit.dist * Math.sin(orbit.el)];
}

function make3D() {
  const renderer = new THREE.WebGLRenderer({antialias: true});
  renderer.setClearColor(0xffffff);
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 50);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(1, -1, 3);
  scene.add(sun);
  const grid = new THREE.GridHelper(2, 20, 0xcccccc, 0xe5e5e5);
  grid.rotation.x = Math.PI / 2;
  scene.add(grid);
  const unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 20);
  const unitSphere = new THREE.SphereGeometry(1, 16, 12);
  const unitBox = new THREE.BoxGeometry(1, 1, 1);
  const roleColour = {tray: 0xd8c8a8, stand: 0x8c6d46, 'keep-out': 0xff9999, part: 0xe0b000};
  const solids = D.solids.map(function (s) {
    const mat = new THREE.MeshStandardMaterial({color: roleColour[s.role] || 0x999999,
      transparent: s.role === 'keep-out', opacity: s.role === 'keep-out' ? 0.25 : 1});
    let m;
    if (s.shape === 'cylinder') {
      m = new THREE.Mesh(unitCylinder, mat);
      m.scale.set(s.size[0] / 2, s.size[2], s.size[0] / 2);
      m.rotation.x = Math.PI / 2;
      m.position.set(s.position[0], s.position[1], s.position[2] + s.size[2] / 2);
    } else {
      m = new THREE.Mesh(unitBox, mat);
      m.scale.set(s.size[0], s.size[1], s.size[2]);
      m.rotation.z = s.yaw;
      m.position.set(s.position[0], s.position[1], s.position[2]);
    }
    scene.add(m);
    return [s, m];
  });
  const camMarker = new THREE.Mesh(new THREE.ConeGeometry(0.04, 0.1, 12),
    new THREE.MeshStandardMaterial({color: 0x333333}));
  const c = D.camera;
  camMarker.position.set(c.position[0], c.position[1], c.position[2]);
  camMarker.quaternion.setFromUnitVectors(new THREE.Vector3(0, -1, 0),
    new THREE.Vector3(c.forward[0], c.forward[1], c.forward[2]).normalize());
  scene.add(camMarker);
  // A capsule: a cylinder and two spheres, placed on a segment every frame.
  function capsule(colour) {
    const mat = new THREE.MeshStandardMaterial({color: colour, roughness: 0.6});
    const g = new THREE.Group();
    const cyl = new THREE.Mesh(unitCylinder, mat), s1 = new THREE.Mesh(unitSphere, mat), s2 = new THREE.Mesh(unitSphere, mat);
    g.add(cyl); g.add(s1); g.add(s2);
    scene.add(g);
    const up = new THREE.Vector3(0, 1, 0), dir = new THREE.Vector3();
    return function (p, o, r) {
      if (!p) { g.visible = false; return; }
      g.visible = true;
      const ax = p[o], ay = p[o + 1], az = p[o + 2], bx = p[o + 3], by = p[o + 4], bz = p[o + 5];
      dir.set(bx - ax, by - ay, bz - az);
      const len = dir.length();
      cyl.position.set((ax + bx) / 2, (ay + by) / 2, (az + bz) / 2);
      if (len > 1e-9) cyl.quaternion.setFromUnitVectors(up, dir.divideScalar(len));
      cyl.scale.set(r, Math.max(len, 1e-6), r);
      s1.position.set(ax, ay, az); s2.position.set(bx, by, bz);
      s1.scale.setScalar(r); s2.scale.setScalar(r);
    };
  }
  const armCaps = arms.map(function (a) { return a.radii.map(function () { return capsule(a.colour); }); });
  const heldCaps = arms.map(function () { return capsule(0xe0b000); });
  const lineGeom = new THREE.BufferGeometry();
  lineGeom.setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3));
  const line = new THREE.Line(lineGeom, new THREE.LineBasicMaterial({color: 0xd62728}));
  scene.add(line);
  const tcpMarks = arms.map(function (a) {
    const m = new THREE.Mesh(new THREE.SphereGeometry(0.01, 12, 8), new THREE.MeshStandardMaterial({color: 0x111111}));
    scene.add(m);
    return m;
  });
  const violationMarks = violations.map(function (v) {
    const m = new THREE.Mesh(new THREE.SphereGeometry(0.03, 16, 12),
      new THREE.MeshStandardMaterial({color: 0xff0000, transparent: true, opacity: 0.7}));
    m.position.set(v.p[0], v.p[1], v.p[2]);
    scene.add(m);
    return m;
  });
  return function (f, t) {
    for (const [s, m] of solids) m.visible = solidVisible(s, t);
    violations.forEach(function (v, i) { violationMarks[i].visible = violationVisible(v, t); });
    tcpMarks.forEach(function (m, i) {
      const p = (f.tcp || [])[i];
      m.visible = !!p;
      if (p) m.position.set(p[0], p[1], p[2]);
    });
    drawn.tcp = tcpMarks.map(function (m) { return m.visible ? [m.position.x, m.position.y, m.position.z] : null; });
    arms.forEach(function (a, i) {
      a.radii.forEach(function (r, k) { armCaps[i][k](f.arms[i], 6 * k, r); });
      const h = f.held[i];
      heldCaps[i](h, 0, h ? h[6] : 0);
    });
    line.visible = !!f.approach;
    if (f.approach) { lineGeom.attributes.position.array.set(f.approach.p); lineGeom.attributes.position.needsUpdate = true; }
    const w = view.clientWidth, h = view.clientHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
    const e = eye();
    camera.position.set(e[0], e[1], e[2]);
    camera.lookAt(target[0], target[1], target[2]);
    renderer.render(scene, camera);
  };
}
// Without three.js or WebGL: an orthographic view of the same orbit, capsules as thick round
// lines drawn back to front.
function make2D() {
  const canvas = el('canvas', {}, view);
  const g = canvas.getContext('2d');
  return function (f, t) {
    const w = canvas.width = view.clientWidth, h = canvas.height = view.clientHeight;
    const scale = Math.min(w, h) / (0.55 * orbit.dist);
    const ca = Math.cos(orbit.az), sa = Math.sin(orbit.az), ce = Math.cos(orbit.el), se = Math.sin(orbit.el);
    function project(x, y, z) {
      x -= target[0]; y -= target[1]; z -= target[2];
      const right = -sa * x + ca * y, depth = ce * (ca * x + sa * y) + se * z;
      const up = -se * (ca * x + sa * y) + ce * z;
      return [w / 2 + scale * right, h / 2 - scale * up, depth];
    }
    const items = [];
    function seg(a, b, r, colour) {
      const p = project(a[0], a[1], a[2]), q = project(b[0], b[1], b[2]);
      items.push([(p[2] + q[2]) / 2, function () {
        g.strokeStyle = colour; g.lineWidth = Math.max(1, 2 * r * scale); g.lineCap = 'round';
        g.beginPath(); g.moveTo(p[0], p[1]); g.lineTo(q[0], q[1]); g.stroke();
      }]);
    }
    for (const s of D.solids) {
      if (!solidVisible(s, t)) continue;
      const x = s.position[0], y = s.position[1], z = s.position[2];
      if (s.shape === 'cylinder') { seg([x, y, z], [x, y, z + s.size[2]], s.size[0] / 2, '#e0b000'); continue; }
      const c = Math.cos(s.yaw), sn = Math.sin(s.yaw), hx = s.size[0] / 2, hy = s.size[1] / 2;
      const top = z + s.size[2] / 2;
      const pts = [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]].map(function (v) {
        return project(x + c * v[0] - sn * v[1], y + sn * v[0] + c * v[1], top);
      });
      items.push([-1e9, function () {
        g.fillStyle = s.role === 'tray' ? '#e8dcc4' : s.role === 'stand' ? '#8c6d46' : 'rgba(255,120,120,0.3)';
        g.beginPath(); g.moveTo(pts[0][0], pts[0][1]);
        for (const p of pts) g.lineTo(p[0], p[1]);
        g.closePath(); g.fill();
      }]);
    }
    arms.forEach(function (a, i) {
      const p = f.arms[i];
      a.radii.forEach(function (r, k) { seg(p.slice(6 * k, 6 * k + 3), p.slice(6 * k + 3, 6 * k + 6), r, a.colour); });
      const hp = f.held[i];
      if (hp) seg(hp.slice(0, 3), hp.slice(3, 6), hp[6], '#e0b000');
    });
    const cp = D.camera.position;
    seg(cp, cp, 0.03, '#333');
    items.sort(function (x, y) { return x[0] - y[0]; });
    for (const it of items) it[1]();
    if (f.approach) {
      const p = f.approach.p, a = project(p[0], p[1], p[2]), b = project(p[3], p[4], p[5]);
      g.strokeStyle = '#d62728'; g.lineWidth = 2; g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke();
    }
    drawn.tcp = arms.map(function (a, i) {
      const p = (f.tcp || [])[i];
      if (!p) return null;
      const q = project(p[0], p[1], p[2]);
      g.fillStyle = '#111'; g.beginPath(); g.arc(q[0], q[1], 3, 0, 2 * Math.PI); g.fill();
      return p.slice();
    });
    for (const v of violations) {
      if (!violationVisible(v, t)) continue;
      const p = project(v.p[0], v.p[1], v.p[2]);
      g.fillStyle = 'rgba(255,0,0,0.7)'; g.beginPath(); g.arc(p[0], p[1], Math.max(4, 0.03 * scale), 0, 2 * Math.PI); g.fill();
    }
  };
}
let render = null, mode = '2d';
if (typeof THREE !== 'undefined') {
  try { render = make3D(); mode = '3d'; } catch (err) {
    el('p', {class: 'notice', text: 'WebGL is not available (' + err.message + '): drawn with a 2D canvas.'}, head);
    view.innerHTML = '';
    view.appendChild(overlay);
  }
}
if (!render) render = make2D();

let now = 0, playing = false, last = null;
function draw() {
  const f = frameAt(now);
  render(f, now);
  clock.textContent = now.toFixed(2) + ' / ' + D.makespan.toFixed(2) + ' s';
  overlay.textContent = f.approach
    ? 'closest approach ' + (f.approach.d * 1000).toFixed(1) + ' mm: ' + arms[f.approach.arms[0]].name + ' ' +
      f.approach.links[0] + ' / ' + arms[f.approach.arms[1]].name + ' ' + f.approach.links[1]
    : 'one arm: no arm-arm distance';
  for (const c of cursors) c.style.left = (100 * now / span) + '%';
}
function setTime(t) { now = Math.max(0, Math.min(D.makespan, t)); slider.value = String(now); draw(); }
slider.addEventListener('input', function () { setTime(parseFloat(slider.value)); });
play.addEventListener('click', function () {
  playing = !playing;
  play.textContent = playing ? 'pause' : 'play';
  if (playing && now >= D.makespan) setTime(0);
  last = null;
  if (playing) requestAnimationFrame(tick);
});
function tick(ts) {
  if (!playing) return;
  if (last !== null) setTime(now + (ts - last) / 1000 * parseFloat(speed.value));
  last = ts;
  if (now >= D.makespan) { playing = false; play.textContent = 'play'; return; }
  requestAnimationFrame(tick);
}
window.addEventListener('resize', draw);
// The page's hook: a test (or a user's console) sets a time and reads back what the view drew.
window.bodyspaceReplay = {
  setTime: setTime,
  frames: frames.length,
  mode: mode,
  drawnTcp: function () { return drawn.tcp.map(function (p) { return p ? p.slice() : null; }); },
};
document.body.setAttribute('data-replay-mode', mode);
// #probe=t1,t2,... draws each time and writes what was drawn, [{t, tcp}], into pre #probe.
const probe = /probe=([0-9.,]+)/.exec(location.hash);
if (probe) {
  const out = [];
  for (const t of probe[1].split(',').map(Number)) {
    setTime(t);
    out.push({t: now, tcp: window.bodyspaceReplay.drawnTcp()});
  }
  el('pre', {id: 'probe', text: JSON.stringify(out)});
}
// #t=<seconds> opens the page at that time (a link to a moment of the program).
const start = /[#&]t=([0-9.]+)/.exec(location.hash);
setTime(start ? parseFloat(start[1]) : 0);
})();
)js";

}  // namespace bodyspace::io::detail
