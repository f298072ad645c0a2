// The replay page's fixed text: its CSS, error trap, markup and player script.
#include "viz/page.hpp"

namespace wh::viz {

const char* page_style() {
  return R"CSS(
html, body { margin: 0; height: 100%; overflow: hidden; background: #dde6ee; font: 13px/1.4 sans-serif; }
#view { display: block; width: 100vw; height: 100vh; }
#info { position: absolute; top: 8px; left: 8px; background: rgba(255,255,255,0.85); padding: 6px 10px;
        border-radius: 4px; white-space: pre; font-family: monospace; }
#controls { position: absolute; left: 8px; right: 8px; bottom: 8px; display: flex; gap: 8px; align-items: center;
            background: rgba(255,255,255,0.85); padding: 6px 10px; border-radius: 4px; }
#slider { flex: 1; }
#time { font-family: monospace; min-width: 9em; text-align: right; }
.mismatch { color: #b00020; }
)CSS";
}

const char* page_error_trap() {
  return R"JS(
window.addEventListener('error', function (e) {
  var root = document.documentElement, prev = root.getAttribute('data-errors');
  var line = (e.message || 'error') + ' (line ' + (e.lineno || 0) + ')';
  root.setAttribute('data-errors', prev ? prev + ' | ' + line : line);
});
)JS";
}

const char* page_body() {
  return R"HTML(<canvas id="view"></canvas>
<div id="info"></div>
<div id="controls">
  <button id="play" type="button">Play</button>
  <input id="slider" type="range" min="0" max="0" value="0" step="1" aria-label="frame">
  <label>speed <select id="speed">
    <option value="0.25">0.25x</option><option value="0.5">0.5x</option><option value="1" selected>1x</option>
    <option value="2">2x</option><option value="4">4x</option></select></label>
  <span id="time"></span>
</div>
<div id="probe" hidden></div>)HTML";
}

const char* page_script() {
  return R"JS(
(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('replay-data').textContent);
  var F = D.frames, N = F.count;
  document.title = 'Wheely replay: ' + D.title;

  // Little-endian integers from base64, as the C++ side packed them.
  function ints(text, bytes) {
    var bin = atob(text), n = bin.length / bytes, out = new Float64Array(n);
    var buf = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) buf[i] = bin.charCodeAt(i);
    var view = new DataView(buf.buffer);
    for (var k = 0; k < n; k++) out[k] = bytes === 2 ? view.getInt16(2 * k, true) : view.getInt32(4 * k, true);
    return out;
  }
  var origin = ints(F.origin, 4), offsets = ints(F.offsets, 2), quats = ints(F.quats, 2);
  var B = D.bodies.length;

  var canvas = document.getElementById('view');
  var renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  var background = new THREE.Color(0xdde6ee);
  var scene = new THREE.Scene();
  scene.background = background;
  var camera = new THREE.PerspectiveCamera(45, 1, 0.01, 500);
  camera.up.set(0, 0, 1);
  var hemi = new THREE.HemisphereLight(0xffffff, 0x445566, 0.8);
  hemi.position.set(0, 0, 1);
  scene.add(hemi);
  var sun = new THREE.DirectionalLight(0xffffff, 0.4);
  sun.position.set(3, -4, 6);
  scene.add(sun);

  // Ground: boxes (stair treads shaded alternately) and heightfields, coloured by terrain type.
  var typeColor = { flat: 0xa3b592, stairs: 0xc4a57c, slope: 0x8fa9c4, rough: 0xa593bf };
  var world = new THREE.Group();
  scene.add(world);
  D.ground.forEach(function (piece) {
    var base = new THREE.Color(typeColor[piece.type] || 0xbbbbbb);
    piece.boxes.forEach(function (b, i) {
      var c = base.clone().multiplyScalar(i % 2 ? 0.9 : 1.0);
      var m = new THREE.Mesh(new THREE.BoxBufferGeometry(b[3], b[4], b[5]), new THREE.MeshLambertMaterial({ color: c }));
      m.position.set(b[0], b[1], b[2]);
      world.add(m);
    });
    if (piece.field) {
      var f = piece.field, h = ints(f.heights, 4), pos = new Float32Array(f.nx * f.ny * 3), idx = [];
      for (var j = 0; j < f.ny; j++)
        for (var i = 0; i < f.nx; i++) {
          var v = j * f.nx + i;
          pos[3 * v] = f.x0 + i * f.cell; pos[3 * v + 1] = f.y0 + j * f.cell; pos[3 * v + 2] = h[v] * f.unit;
          if (i + 1 < f.nx && j + 1 < f.ny) idx.push(v, v + 1, v + f.nx + 1, v, v + f.nx + 1, v + f.nx);
        }
      var g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
      g.setIndex(idx);
      g.computeVertexNormals();
      world.add(new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: base, side: THREE.DoubleSide })));
    }
  });
  // Without terrain (wheely-sim on its plane): the plane z = 0 around the path.
  if (D.ground.length === 0) {
    var cx = origin[0] * F.unit, cy = origin[1] * F.unit;
    var plane = new THREE.Mesh(new THREE.PlaneBufferGeometry(40, 40), new THREE.MeshLambertMaterial({ color: typeColor.flat }));
    plane.position.set(cx, cy, 0);
    world.add(plane);
  }
  if (D.goal) {
    var gc = D.goal.center;
    var disc = new THREE.Mesh(new THREE.CylinderBufferGeometry(D.goal.radius, D.goal.radius, 0.01, 32),
                              new THREE.MeshLambertMaterial({ color: 0x2e9d4f }));
    disc.rotation.x = Math.PI / 2;
    disc.position.set(gc[0], gc[1], gc[2] + 0.005);
    var pole = new THREE.Mesh(new THREE.CylinderBufferGeometry(0.006, 0.006, 0.5, 8),
                              new THREE.MeshLambertMaterial({ color: 0x2e9d4f }));
    pole.rotation.x = Math.PI / 2;
    pole.position.set(gc[0], gc[1], gc[2] + 0.25);
    world.add(disc, pole);
  }
  // The base's path over the whole episode.
  var path = new Float32Array(N * 3);
  for (var p = 0; p < 3 * N; p++) path[p] = origin[p] * F.unit;
  var pathGeom = new THREE.BufferGeometry();
  pathGeom.setAttribute('position', new THREE.BufferAttribute(path, 3));
  world.add(new THREE.Line(pathGeom, new THREE.LineBasicMaterial({ color: 0x1f4e8c })));

  // The robot: one group per body, its collision shapes placed in its link frame. URDF cylinders run along z.
  function shapeGeometry(s) {
    if (s.type === 'box') return new THREE.BoxBufferGeometry(s.size[0], s.size[1], s.size[2]);
    if (s.type === 'sphere') return new THREE.SphereBufferGeometry(s.radius, 16, 12);
    if (s.type === 'cylinder') return new THREE.CylinderBufferGeometry(s.radius, s.radius, s.length, 24).rotateX(Math.PI / 2);
    var geom = new THREE.BufferGeometry();
    geom.setAttribute('position', new THREE.Float32BufferAttribute(s.vertices, 3));
    geom.setIndex(s.indices);
    geom.computeVertexNormals();
    return geom;
  }
  // A capsule is a cylinder between two spheres (this three.js has no capsule geometry).
  function shapeMesh(s, material) {
    var obj;
    if (s.type === 'capsule') {
      obj = new THREE.Group();
      obj.add(new THREE.Mesh(new THREE.CylinderBufferGeometry(s.radius, s.radius, s.length, 16).rotateX(Math.PI / 2), material));
      [-0.5, 0.5].forEach(function (e) {
        var end = new THREE.Mesh(new THREE.SphereBufferGeometry(s.radius, 16, 12), material);
        end.position.z = e * s.length;
        obj.add(end);
      });
    } else {
      obj = new THREE.Mesh(shapeGeometry(s), material);
    }
    obj.position.set(s.origin.p[0], s.origin.p[1], s.origin.p[2]);
    obj.quaternion.set(s.origin.q[1], s.origin.q[2], s.origin.q[3], s.origin.q[0]);
    return obj;
  }
  var robot = new THREE.Group(), links = [];
  scene.add(robot);
  D.bodies.forEach(function (b) {
    var g = new THREE.Group(), material = new THREE.MeshLambertMaterial({ color: new THREE.Color(b.color) });
    b.shapes.forEach(function (s) { g.add(shapeMesh(s, material)); });
    robot.add(g);
    links.push(g);
  });

  // Camera: follows the base; drag to orbit, wheel to zoom.
  var view = { az: -2.2, el: 0.42, dist: 2.0 };
  var dragging = null;
  canvas.addEventListener('mousedown', function (e) { dragging = { x: e.clientX, y: e.clientY }; });
  window.addEventListener('mouseup', function () { dragging = null; });
  window.addEventListener('mousemove', function (e) {
    if (!dragging) return;
    view.az -= (e.clientX - dragging.x) * 0.01;
    view.el = Math.max(-0.2, Math.min(1.5, view.el + (e.clientY - dragging.y) * 0.01));
    dragging = { x: e.clientX, y: e.clientY };
    draw();
  });
  canvas.addEventListener('wheel', function (e) {
    e.preventDefault();
    view.dist = Math.max(0.3, Math.min(30, view.dist * (e.deltaY > 0 ? 1.1 : 1 / 1.1)));
    draw();
  }, { passive: false });

  var info = document.getElementById('info'), slider = document.getElementById('slider');
  var playButton = document.getElementById('play'), speed = document.getElementById('speed');
  var timeLabel = document.getElementById('time'), probe = document.getElementById('probe');
  slider.max = String(N - 1);
  function label(i) { return i >= 0 ? F.names[i] : '-'; }

  var frame = 0;
  // Puts every link at its pose of frame f (poses were computed by forward kinematics before the page was written).
  function pose(f) {
    var ox = origin[3 * f] * F.unit, oy = origin[3 * f + 1] * F.unit, oz = origin[3 * f + 2] * F.unit;
    for (var b = 0; b < B; b++) {
      var k = 3 * (f * B + b), q = 4 * (f * B + b);
      links[b].position.set(ox + offsets[k] * F.unit, oy + offsets[k + 1] * F.unit, oz + offsets[k + 2] * F.unit);
      links[b].quaternion.set(quats[q + 1], quats[q + 2], quats[q + 3], quats[q]).normalize();
    }
  }
  function gateText(f) {  // the gate's weights at frame f, heaviest first
    var K = F.gate_experts.length, w = [];
    for (var e = 0; e < K; e++) w.push([F.gate[f * K + e], F.gate_experts[e]]);
    w.sort(function (a, b) { return b[0] - a[0]; });
    return w.filter(function (x) { return x[0] > 0; }).map(function (x) { return x[1] + ' ' + (x[0] / 100).toFixed(2); }).join(', ');
  }
  function describe(f) {
    var lines = [D.title, 't = ' + (F.t_ms[f] / 1000).toFixed(2) + ' s   frame ' + f + ' / ' + (N - 1),
                 'terrain: ' + label(F.kind[f]) + (F.level[f] ? ' (level ' + F.level[f] + ')' : '')];
    info.textContent = lines.join('\n');
    if (D.mixture) {
      var line = document.createElement('span'), e = label(F.expert[f]);
      line.textContent = '\nexpert: ' + e + (F.gate ? '   gate: ' + gateText(f) : '   selector: ' + label(F.selected[f]));
      if (e !== label(F.kind[f])) line.className = 'mismatch';
      info.appendChild(line);
    }
    timeLabel.textContent = (F.t_ms[f] / 1000).toFixed(2) + ' / ' + (F.t_ms[N - 1] / 1000).toFixed(2) + ' s';
    slider.value = String(f);
  }
  function resize() {
    var w = Math.max(1, window.innerWidth), h = Math.max(1, window.innerHeight);
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  }
  function draw() {
    var t = links[0].position;
    camera.position.set(t.x + view.dist * Math.cos(view.el) * Math.cos(view.az),
                        t.y + view.dist * Math.cos(view.el) * Math.sin(view.az),
                        t.z + view.dist * Math.sin(view.el));
    camera.lookAt(t);
    renderer.render(scene, camera);
  }
  function show(f) {
    frame = Math.max(0, Math.min(N - 1, f));
    pose(frame);
    describe(frame);
    draw();
  }

  // Pixels of the drawing buffer that differ from the background: the whole scene, then the robot alone.
  function painted() {
    var gl = renderer.getContext(), w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    var px = new Uint8Array(w * h * 4), n = 0;
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    var r = background.r * 255, g = background.g * 255, b = background.b * 255;
    for (var i = 0; i < px.length; i += 4)
      if (Math.abs(px[i] - r) > 6 || Math.abs(px[i + 1] - g) > 6 || Math.abs(px[i + 2] - b) > 6) n++;
    return { pixels: w * h, painted: n };
  }
  // Reports what frame f drew on #probe: the base's drawn world position and how much of the canvas is painted.
  function report(f) {
    var all = painted();
    world.visible = false;
    draw();
    var alone = painted();
    world.visible = true;
    draw();
    var v = new THREE.Vector3();
    links[0].getWorldPosition(v);
    probe.setAttribute('data-frame', String(f));
    probe.setAttribute('data-t', (F.t_ms[f] / 1000).toFixed(3));
    probe.setAttribute('data-base-pos', [v.x, v.y, v.z].map(function (x) { return x.toFixed(5); }).join(' '));
    probe.setAttribute('data-pixels', String(all.pixels));
    probe.setAttribute('data-painted', String(all.painted));
    probe.setAttribute('data-robot-pixels', String(alone.painted));
    document.documentElement.setAttribute('data-ready', '1');
  }

  var playing = false, timer = null, last = null, clockMs = 0;
  function setPlaying(on) {
    playing = on;
    playButton.textContent = on ? 'Pause' : 'Play';
    clearTimeout(timer);
    last = null;
    if (on) tick();
  }
  // Advances the clock by the time since the last tick times the speed. A timer, not animation frames: those
  // never come where nothing is composited (headless checks under a virtual time budget).
  function tick() {
    var now = performance.now();
    if (last !== null) clockMs += (now - last) * Number(speed.value);
    last = now;
    var t0 = F.t_ms[0], f = frame;
    if (clockMs > F.t_ms[N - 1] - t0) { clockMs = 0; f = 0; }
    while (f + 1 < N && F.t_ms[f + 1] - t0 <= clockMs) f++;
    if (f !== frame) show(f);
    timer = setTimeout(tick, 15);
  }
  playButton.addEventListener('click', function () { setPlaying(!playing); });
  slider.addEventListener('input', function () {
    show(Number(slider.value));
    clockMs = F.t_ms[frame] - F.t_ms[0];
  });
  window.addEventListener('keydown', function (e) {
    if (e.key === ' ') { e.preventDefault(); setPlaying(!playing); }
    else if (e.key === 'ArrowRight') { show(frame + 1); clockMs = F.t_ms[frame] - F.t_ms[0]; }
    else if (e.key === 'ArrowLeft') { show(frame - 1); clockMs = F.t_ms[frame] - F.t_ms[0]; }
  });
  window.addEventListener('resize', function () { resize(); draw(); });

  // #frame=N: draw frame N, paused, and report it on #probe; otherwise start playing from the first frame.
  function fromHash() {
    var m = /frame=(\d+)/.exec(location.hash);
    return m ? Number(m[1]) : null;
  }
  window.addEventListener('hashchange', function () {
    var f = fromHash();
    if (f === null) return;
    setPlaying(false);
    show(f);
    clockMs = F.t_ms[frame] - F.t_ms[0];
    report(frame);
  });
  resize();
  var start = fromHash();
  show(start === null ? 0 : start);
  clockMs = F.t_ms[frame] - F.t_ms[0];
  report(frame);
  if (start === null) setPlaying(true);
})();
)JS";
}

}  // namespace wh::viz
