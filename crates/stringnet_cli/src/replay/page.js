// stringnet replay: draws a run folder's data (embedded as JSON in #run-data) with three.js.
// Every text from the run is set with textContent or setAttribute, never parsed as HTML.
// URL hash "#t=40" (seconds, or "end") shows that moment, paused; without a hash the run plays.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("run-data").textContent);
  var RES_M = 0.1;
  var TRAIL_S = 30;
  var SPEEDS = [0.25, 0.5, 1, 2, 5, 10, 20, 50];
  var COLOR = {
    bg: 0x0f1318, attacker: 0xff4d4d, open: 0xffb000, closed: 0x40e080, P: 0xff7040, S: 0x3a8cff
  };
  var TEAM_COLORS = [0xdce6ff, 0xc080ff, 0x40e0e0, 0xffe060, 0xff80c0, 0x9cff70];

  var times = D.times_s;
  var nFrames = times.length;
  var t0 = times[0];
  var tEnd = times[nFrames - 1];
  var nA = D.n_attackers;
  var nD = D.n_defenders;
  var nTeams = 1;
  D.defender_team.forEach(function (k) { nTeams = Math.max(nTeams, k + 1); });
  function teamColor(k) { return TEAM_COLORS[k % TEAM_COLORS.length]; }

  // ---- time → frame ---------------------------------------------------------------------
  function frameAt(t) {
    var lo = 0, hi = nFrames - 1;
    if (t <= times[0]) return { i: 0, a: 0 };
    if (t >= times[hi]) return { i: hi, a: 0 };
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (times[mid] <= t) lo = mid; else hi = mid;
    }
    return { i: lo, a: (t - times[lo]) / (times[lo + 1] - times[lo]) };
  }
  function position(arr, n, f, j, out, o) {
    var b = 3 * (n * f.i + j);
    var next = f.a > 0 ? 3 * (n * (f.i + 1) + j) : b;
    for (var k = 0; k < 3; k++) {
      out[o + k] = RES_M * (arr[b + k] * (1 - f.a) + arr[next + k] * f.a);
    }
  }

  // ---- scene ----------------------------------------------------------------------------
  var view = document.getElementById("view");
  var renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  view.appendChild(renderer.domElement);
  var scene = new THREE.Scene();
  scene.background = new THREE.Color(COLOR.bg);
  var camera = new THREE.PerspectiveCamera(45, 1, 1, 1e7);
  camera.up.set(0, 0, 1);
  var controls = new THREE.OrbitControls(camera, renderer.domElement);

  var box = new THREE.Box3();
  function grow(arr) {
    var v = new THREE.Vector3();
    for (var b = 0; b + 2 < arr.length; b += 3) box.expandByPoint(v.set(arr[b], arr[b + 1], arr[b + 2]).multiplyScalar(RES_M));
  }
  grow(D.attackers_dm);
  grow(D.defenders_dm);
  [D.protected, D.safe].forEach(function (s) {
    var c = new THREE.Vector3().fromArray(s.centre_m);
    box.expandByPoint(c.clone().addScalar(s.radius_m));
    box.expandByPoint(c.clone().addScalar(-s.radius_m));
  });
  var centre = box.getCenter(new THREE.Vector3());
  var radius = Math.max(1, box.getSize(new THREE.Vector3()).length() / 2);
  controls.target.copy(centre);
  camera.position.copy(centre).add(new THREE.Vector3(-0.55, -1.0, 0.6).normalize().multiplyScalar(1.7 * radius));
  camera.near = radius / 1000;
  camera.far = radius * 100;
  controls.update();

  function areaSphere(s, color) {
    var g = new THREE.SphereGeometry(s.radius_m, 48, 24);
    var mesh = new THREE.Mesh(g, new THREE.MeshBasicMaterial({
      color: color, transparent: true, opacity: 0.10, depthWrite: false, side: THREE.DoubleSide
    }));
    var wire = new THREE.LineSegments(new THREE.WireframeGeometry(new THREE.SphereGeometry(s.radius_m, 12, 6)),
      new THREE.LineBasicMaterial({ color: color, transparent: true, opacity: 0.18 }));
    var group = new THREE.Group();
    group.add(mesh);
    group.add(wire);
    group.position.fromArray(s.centre_m);
    scene.add(group);
  }
  areaSphere(D.protected, COLOR.P);
  areaSphere(D.safe, COLOR.S);

  // Round point sprites for the agents.
  var dot = (function () {
    var c = document.createElement("canvas");
    c.width = c.height = 64;
    var g = c.getContext("2d");
    g.fillStyle = "#ffffff";
    g.beginPath();
    g.arc(32, 32, 28, 0, 2 * Math.PI);
    g.fill();
    return new THREE.CanvasTexture(c);
  })();
  function agentPoints(n, colorOf) {
    var geom = new THREE.BufferGeometry();
    geom.setAttribute("position", new THREE.BufferAttribute(new Float32Array(3 * n), 3));
    var colors = new Float32Array(3 * n);
    var c = new THREE.Color();
    for (var j = 0; j < n; j++) c.setHex(colorOf(j)).toArray(colors, 3 * j);
    geom.setAttribute("color", new THREE.BufferAttribute(colors, 3));
    var pts = new THREE.Points(geom, new THREE.PointsMaterial({
      size: 7, sizeAttenuation: false, vertexColors: true, map: dot, alphaTest: 0.5
    }));
    pts.frustumCulled = false;
    scene.add(pts);
    return pts;
  }
  var attackerColor = function () { return COLOR.attacker; };
  var defenderColor = function (j) { return teamColor(D.defender_team[j]); };
  var attackers = agentPoints(nA, attackerColor);
  var defenders = agentPoints(nD, defenderColor);

  // Fading trails: one segment per display frame over the last TRAIL_S seconds.
  var maxTrailFrames = 1;
  for (var i = 0, s = 0; i < nFrames; i++) {
    while (times[i] - times[s] > TRAIL_S) s++;
    maxTrailFrames = Math.max(maxTrailFrames, i - s + 2);
  }
  function trail(n) {
    var geom = new THREE.BufferGeometry();
    geom.setAttribute("position", new THREE.BufferAttribute(new Float32Array(6 * n * maxTrailFrames), 3));
    geom.setAttribute("color", new THREE.BufferAttribute(new Float32Array(6 * n * maxTrailFrames), 3));
    var line = new THREE.LineSegments(geom, new THREE.LineBasicMaterial({ vertexColors: true }));
    line.frustumCulled = false;
    scene.add(line);
    return line;
  }
  var attackerTrail = trail(nA);
  var defenderTrail = trail(nD);
  var bg = new THREE.Color(COLOR.bg);
  function updateTrail(line, arr, n, colorOf, f, t) {
    var pos = line.geometry.attributes.position.array;
    var col = line.geometry.attributes.color.array;
    var first = frameAt(t - TRAIL_S).i;
    var c = new THREE.Color(), mixed = new THREE.Color();
    var v = 0;
    var a = new Float32Array(3), b = new Float32Array(3);
    for (var j = 0; j < n; j++) {
      c.setHex(colorOf(j));
      for (var k = first; k <= f.i; k++) {
        position(arr, n, { i: k, a: 0 }, j, a, 0);
        if (k < f.i) position(arr, n, { i: k + 1, a: 0 }, j, b, 0); else position(arr, n, f, j, b, 0);
        var tk = [times[k], k < f.i ? times[k + 1] : t];
        for (var e = 0; e < 2; e++) {
          var p = e === 0 ? a : b;
          pos[3 * v] = p[0]; pos[3 * v + 1] = p[1]; pos[3 * v + 2] = p[2];
          var w = Math.max(0, 1 - (t - tk[e]) / TRAIL_S);
          mixed.copy(bg).lerp(c, 0.15 + 0.85 * w).toArray(col, 3 * v);
          v++;
        }
      }
    }
    line.geometry.setDrawRange(0, v);
    line.geometry.attributes.position.needsUpdate = true;
    line.geometry.attributes.color.needsUpdate = true;
  }

  // Nets: per team, the interval attached at time t, as translucent faces and opaque edges.
  var nets = [];
  for (var k = 0; k < nTeams; k++) {
    var spans = D.nets.filter(function (n) { return n.team === k; });
    var maxFaces = 1, maxEdges = 1;
    spans.forEach(function (n) { maxFaces = Math.max(maxFaces, n.faces.length); maxEdges = Math.max(maxEdges, n.edges.length); });
    var fg = new THREE.BufferGeometry();
    fg.setAttribute("position", new THREE.BufferAttribute(new Float32Array(9 * maxFaces), 3));
    var faceMat = new THREE.MeshBasicMaterial({ transparent: true, opacity: 0.2, depthWrite: false, side: THREE.DoubleSide });
    var faces = new THREE.Mesh(fg, faceMat);
    var eg = new THREE.BufferGeometry();
    eg.setAttribute("position", new THREE.BufferAttribute(new Float32Array(6 * maxEdges), 3));
    var edges = new THREE.LineSegments(eg, new THREE.LineBasicMaterial());
    faces.frustumCulled = edges.frustumCulled = false;
    scene.add(faces);
    scene.add(edges);
    nets.push({ spans: spans, faces: faces, edges: edges });
  }
  function activeSpan(spans, t) {
    for (var i = 0; i < spans.length; i++) {
      var n = spans[i];
      var last = i === spans.length - 1;
      if (n.t_from <= t && (t < n.t_to || (last && t <= n.t_to))) return n;
    }
    return null;
  }
  var defenderNow = new Float32Array(3 * nD);
  function updateNets(t) {
    nets.forEach(function (net) {
      var span = activeSpan(net.spans, t);
      var on = span !== null && span.state !== "none" && span.edges.length > 0;
      net.faces.visible = net.edges.visible = on;
      if (!on) return;
      var color = span.state === "closed" ? COLOR.closed : COLOR.open;
      net.faces.material.color.setHex(color);
      net.faces.material.opacity = span.state === "closed" ? 0.24 : 0.16;
      net.edges.material.color.setHex(color);
      var fp = net.faces.geometry.attributes.position.array;
      span.faces.forEach(function (face, i) {
        for (var c = 0; c < 3; c++) for (var x = 0; x < 3; x++) fp[9 * i + 3 * c + x] = defenderNow[3 * face[c] + x];
      });
      net.faces.geometry.setDrawRange(0, 3 * span.faces.length);
      net.faces.geometry.attributes.position.needsUpdate = true;
      var ep = net.edges.geometry.attributes.position.array;
      span.edges.forEach(function (edge, i) {
        for (var c = 0; c < 2; c++) for (var x = 0; x < 3; x++) ep[6 * i + 3 * c + x] = defenderNow[3 * edge[c] + x];
      });
      net.edges.geometry.setDrawRange(0, 2 * span.edges.length);
      net.edges.geometry.attributes.position.needsUpdate = true;
    });
  }

  // ---- HUD and controls -------------------------------------------------------------------
  function el(tag, text, cls) {
    var e = document.createElement(tag);
    if (text !== undefined) e.textContent = text;
    if (cls) e.className = cls;
    return e;
  }
  function swatchLine(hex, text) {
    var d = el("div");
    var s = el("span", "", "swatch");
    s.style.background = "#" + ("000000" + hex.toString(16)).slice(-6);
    d.appendChild(s);
    d.appendChild(document.createTextNode(text));
    return d;
  }
  document.getElementById("title").textContent = D.name + " · " + D.outcome + " · seed " + D.seed;
  var legend = document.getElementById("legend");
  legend.appendChild(swatchLine(COLOR.attacker, "attackers (" + nA + ")"));
  for (var k2 = 0; k2 < nTeams; k2++) {
    var count = D.defender_team.filter(function (x) { return x === k2; }).length;
    legend.appendChild(swatchLine(teamColor(k2), (nTeams > 1 ? "team " + k2 + " defenders (" : "defenders (") + count + ")"));
  }
  legend.appendChild(swatchLine(COLOR.open, "open net"));
  legend.appendChild(swatchLine(COLOR.closed, "closed net"));
  legend.appendChild(swatchLine(COLOR.P, "P (protected)"));
  legend.appendChild(swatchLine(COLOR.S, "S (safe)"));

  var fates = document.getElementById("fates");
  fates.appendChild(el("div", D.fates_recorded ? "fates at the end (" + D.outcome + ")"
    : "where each attacker ends (the summary records no fates)"));
  D.fates.forEach(function (f) {
    fates.appendChild(el("div", "attacker " + f.id + ": " + f.fate + (f.t_s === null ? "" : " at " + f.t_s.toFixed(1) + " s")));
  });

  var clock = document.getElementById("clock");
  var phases = document.getElementById("phases");
  var phaseLines = [];
  for (var k3 = 0; k3 < nTeams; k3++) {
    var line = swatchLine(teamColor(k3), "");
    phases.appendChild(line);
    phaseLines.push(line.lastChild);
  }

  var scrub = document.getElementById("scrub");
  var SCRUB_MAX = 10000;
  scrub.max = String(SCRUB_MAX);
  var span = Math.max(tEnd - t0, 1e-9);
  var marks = document.getElementById("marks");
  D.marks.forEach(function (m) {
    var d = el("div", undefined, "mark " + m.kind);
    d.style.left = (100 * (m.t_s - t0) / span) + "%";
    d.setAttribute("title", m.label);
    d.addEventListener("click", function () { seek(m.t_s); });
    marks.appendChild(d);
  });

  var speedSel = document.getElementById("speed");
  SPEEDS.forEach(function (s, i) {
    var o = el("option", s + "×");
    o.value = String(i);
    speedSel.appendChild(o);
  });
  var speedIndex = SPEEDS.indexOf(10);
  speedSel.value = String(speedIndex);
  speedSel.addEventListener("change", function () { speedIndex = Number(speedSel.value); });

  var t = t0;
  var playing = false;
  var playBtn = document.getElementById("play");
  function setPlaying(p) {
    playing = p && t < tEnd;
    playBtn.textContent = playing ? "pause" : "play";
  }
  function seek(to) {
    t = Math.min(tEnd, Math.max(t0, to));
    draw();
  }
  playBtn.addEventListener("click", function () {
    if (!playing && t >= tEnd) t = t0;
    setPlaying(!playing);
  });
  scrub.addEventListener("input", function () { seek(t0 + span * Number(scrub.value) / SCRUB_MAX); });
  document.addEventListener("keydown", function (e) {
    var step = e.shiftKey ? 10 : 1;
    if (e.key === " ") { e.preventDefault(); if (!playing && t >= tEnd) t = t0; setPlaying(!playing); }
    else if (e.key === "ArrowLeft") { e.preventDefault(); seek(t - step); }
    else if (e.key === "ArrowRight") { e.preventDefault(); seek(t + step); }
    else if (e.key === "ArrowUp") { e.preventDefault(); speedIndex = Math.min(SPEEDS.length - 1, speedIndex + 1); speedSel.value = String(speedIndex); }
    else if (e.key === "ArrowDown") { e.preventDefault(); speedIndex = Math.max(0, speedIndex - 1); speedSel.value = String(speedIndex); }
    else if (e.key === "Home") { seek(t0); }
    else if (e.key === "End") { seek(tEnd); }
  });

  function resize() {
    var w = Math.max(1, view.clientWidth), h = Math.max(1, view.clientHeight);
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  }
  window.addEventListener("resize", function () { resize(); draw(); });

  function draw() {
    var f = frameAt(t);
    var ap = attackers.geometry.attributes.position.array;
    for (var j = 0; j < nA; j++) position(D.attackers_dm, nA, f, j, ap, 3 * j);
    for (var j2 = 0; j2 < nD; j2++) position(D.defenders_dm, nD, f, j2, defenderNow, 3 * j2);
    defenders.geometry.attributes.position.array.set(defenderNow);
    attackers.geometry.attributes.position.needsUpdate = true;
    defenders.geometry.attributes.position.needsUpdate = true;
    updateTrail(attackerTrail, D.attackers_dm, nA, attackerColor, f, t);
    updateTrail(defenderTrail, D.defenders_dm, nD, defenderColor, f, t);
    updateNets(t);
    clock.textContent = "t = " + t.toFixed(1) + " s / " + tEnd.toFixed(1) + " s";
    var p = D.team_phase[f.i] || [];
    for (var k = 0; k < nTeams; k++) {
      var name = p[k] === undefined ? "?" : D.phase_names[p[k]];
      phaseLines[k].textContent = (nTeams > 1 ? "team " + k + ": " : "phase: ") + name;
    }
    fates.hidden = t < tEnd;
    scrub.value = String(Math.round(SCRUB_MAX * (t - t0) / span));
    controls.update();
    renderer.render(scene, camera);
    if (!document.body.hasAttribute("data-load-ms")) {
      document.body.setAttribute("data-load-ms", performance.now().toFixed(0));
    }
    document.body.setAttribute("data-ready", t.toFixed(2));
  }

  function fromHash() {
    var m = /(?:^#|&)t=([^&]+)/.exec(window.location.hash);
    if (!m) return false;
    setPlaying(false);
    seek(m[1] === "end" ? tEnd : Number(m[1]) || t0);
    return true;
  }
  window.addEventListener("hashchange", fromHash);

  var last = null;
  function tick(now) {
    if (playing && last !== null) {
      t = Math.min(tEnd, t + SPEEDS[speedIndex] * (now - last) / 1000);
      if (t >= tEnd) setPlaying(false);
    }
    last = now;
    draw();
    window.requestAnimationFrame(tick);
  }
  resize();
  if (!fromHash()) { draw(); setPlaying(true); }
  window.requestAnimationFrame(tick);
})();
