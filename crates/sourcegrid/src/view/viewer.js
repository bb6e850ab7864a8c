// sourcegrid view: draws the scene the page holds (WebGL 2, no libraries). The scene is
// computed by sourcegrid when the page is written; this code only inflates its arrays, draws,
// picks and reads back. Contract for tests: `document.body.dataset.ready = "true"` once drawn,
// and `window.sourcegrid` (sources, faces, triangles, cut, picked, screenOf, pick).
"use strict";

(async function main() {
  const scene = JSON.parse(document.getElementById("scene").textContent);
  const $ = (id) => document.getElementById(id);
  const AXES = ["x", "y", "z"];
  const VIRIDIS = [[68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
    [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37]];
  // Saturated, apart from the tags' pastel colours.
  const KIND_COLOR = { point: [214, 0, 110], line: [110, 0, 200], sphere: [0, 110, 200],
    cylinder: [225, 80, 0], cone: [0, 140, 60], surface: [190, 0, 190] };

  // ---- data ---------------------------------------------------------------------------------
  async function inflate(blob) {
    const raw = atob(blob.data);
    const bytes = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    const buf = await new Response(stream).arrayBuffer();
    const Type = { f32: Float32Array, u32: Uint32Array, u16: Uint16Array }[blob.kind];
    return new Type(buf, 0, blob.len);
  }

  function colormap(t) {
    const x = Math.min(Math.max(t, 0), 1) * 8, i = Math.min(Math.floor(x), 7), f = x - i;
    return VIRIDIS[i].map((a, k) => Math.round(a + (VIRIDIS[i + 1][k] - a) * f));
  }

  const range = scene.cuts.range;
  const spacingOf = (q) => range[0] * Math.pow(range[1] / range[0], q / 65535);

  // Each stack's codes, Sub filter undone: Uint16 per pixel, plane after plane.
  const stacks = [];
  for (const s of scene.cuts.stacks) {
    const q = await inflate(s.codes);
    for (let r = 0; r < q.length; r += s.width)
      for (let i = 1; i < s.width; i++) q[r + i] = (q[r + i] + q[r + i - 1]) & 0xffff;
    stacks.push({ ...s, q });
  }

  const faces = {
    positions: await inflate(scene.faces.positions),
    triangles: await inflate(scene.faces.triangles),
    tags: await inflate(scene.faces.tags),
  };
  let grid = null;
  if (scene.grid) {
    const g = scene.grid;
    grid = { points: faces.positions, tets: await inflate(g.tets), prisms: await inflate(g.prisms),
      pyramids: await inflate(g.pyramids) };
  }

  // ---- matrices (column-major) ----------------------------------------------------------------
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => Math.hypot(a[0], a[1], a[2]);
  const unit = (a) => scale(a, 1 / (norm(a) || 1));

  function multiply(a, b) {
    const o = new Float32Array(16);
    for (let c = 0; c < 4; c++)
      for (let r = 0; r < 4; r++) {
        let s = 0;
        for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
        o[c * 4 + r] = s;
      }
    return o;
  }

  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), o = new Float32Array(16);
    o[0] = f / aspect; o[5] = f; o[10] = (far + near) / (near - far); o[11] = -1;
    o[14] = (2 * far * near) / (near - far);
    return o;
  }

  function lookAt(eye, target, up) {
    const z = unit(sub(eye, target)), x = unit(cross(up, z)), y = cross(z, x);
    return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
      -dot(x, eye), -dot(y, eye), -dot(z, eye), 1]);
  }

  // ---- camera ---------------------------------------------------------------------------------
  // It frames what the page opens with: the tags shown and the sources (their reaches left out).
  const [bmin, bmax] = scene.bounds;
  const diag = norm(sub(bmax, bmin)) || 1;
  const focus = scene.focus;
  const focusCentre = scale(add(focus[0], focus[1]), 0.5);
  const focusSize = Math.max(norm(sub(focus[1], focus[0])), 1e-3 * diag);
  const cam = { target: focusCentre, distance: 1.7 * focusSize, yaw: -2.2, pitch: 0.5 };
  const FOV = 0.6;

  function eyeBasis() {
    const c = Math.cos(cam.pitch);
    const back = [c * Math.cos(cam.yaw), c * Math.sin(cam.yaw), Math.sin(cam.pitch)];
    const eye = add(cam.target, scale(back, cam.distance));
    const up = Math.abs(Math.sin(cam.pitch)) > 0.999 ? [Math.cos(cam.yaw + Math.PI), Math.sin(cam.yaw + Math.PI), 0] : [0, 0, 1];
    return { eye, up };
  }

  function setView(name) {
    const views = { x: [Math.PI, 0], "-x": [0, 0], y: [-Math.PI / 2, 0], "-y": [Math.PI / 2, 0],
      z: [-Math.PI / 2, -Math.PI / 2], "-z": [-Math.PI / 2, Math.PI / 2], iso: [-2.2, 0.5] };
    [cam.yaw, cam.pitch] = views[name];
    cam.target = focusCentre;
    cam.distance = 1.7 * focusSize;
    draw();
  }

  // ---- GL -------------------------------------------------------------------------------------
  const canvas = $("gl");
  const gl = canvas.getContext("webgl2", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) {
    $("error").textContent = "This browser gives no WebGL 2 context: the page cannot draw.";
    throw new Error("no WebGL 2");
  }

  function program(vs, fs) {
    const p = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type);
      gl.shaderSource(s, "#version 300 es\nprecision highp float;\nprecision highp int;\n" + src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      gl.attachShader(p, s);
    }
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    const u = {};
    for (let i = 0; i < gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS); i++) {
      const name = gl.getActiveUniform(p, i).name.replace(/\[0\]$/, "");
      u[name] = gl.getUniformLocation(p, name);
    }
    return { p, u };
  }

  // Shaded surfaces: flat normals from the derivatives of the view-space position, a headlight.
  const shaded = program(`
    in vec3 position; in float tag;
    uniform mat4 mvp, mv; uniform vec4 tagColor[64]; uniform vec4 color; uniform int byTag;
    out vec3 vpos; out vec4 vcolor;
    void main() {
      vpos = (mv * vec4(position, 1.0)).xyz;
      vcolor = byTag == 1 ? tagColor[int(tag + 0.5)] : color;
      gl_Position = mvp * vec4(position, 1.0);
    }`, `
    in vec3 vpos; in vec4 vcolor; out vec4 frag;
    void main() {
      if (vcolor.a <= 0.0) discard;
      vec3 n = normalize(cross(dFdx(vpos), dFdy(vpos)));
      float light = 0.35 + 0.65 * abs(n.z);
      frag = vec4(vcolor.rgb * light, vcolor.a);
    }`);

  const flat = program(`
    in vec3 position; uniform mat4 mvp;
    void main() { gl_Position = mvp * vec4(position, 1.0); }`, `
    uniform vec4 color; out vec4 frag;
    void main() { frag = color; }`);

  // The cut: a quad in the plane, coloured from the 16-bit codes by the colour map.
  const cutProgram = program(`
    in vec2 corner; uniform mat4 mvp; uniform vec2 lo, hi; uniform int axis; uniform float value;
    out vec2 uv;
    void main() {
      uv = corner;
      vec2 p = mix(lo, hi, corner);
      vec3 x = axis == 0 ? vec3(value, p) : axis == 1 ? vec3(p.x, value, p.y) : vec3(p, value);
      gl_Position = mvp * vec4(x, 1.0);
    }`, `
    in vec2 uv; uniform highp usampler2D codes; uniform sampler2D lut; uniform float alpha;
    out vec4 frag;
    void main() {
      ivec2 size = textureSize(codes, 0);
      ivec2 at = clamp(ivec2(uv * vec2(size)), ivec2(0), size - 1);
      float t = float(texelFetch(codes, at, 0).r) / 65535.0;
      frag = vec4(texture(lut, vec2(t, 0.5)).rgb, alpha);
    }`);

  function buffer(data, target = gl.ARRAY_BUFFER) {
    const b = gl.createBuffer();
    gl.bindBuffer(target, b);
    gl.bufferData(target, data, gl.STATIC_DRAW);
    return b;
  }

  function vao(prog, attributes, indices) {
    const v = gl.createVertexArray();
    gl.bindVertexArray(v);
    for (const [name, data, size] of attributes) {
      const loc = gl.getAttribLocation(prog.p, name);
      if (loc < 0) continue;
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer(data));
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, size, gl.FLOAT, false, 0, 0);
    }
    if (indices) gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, buffer(indices, gl.ELEMENT_ARRAY_BUFFER));
    gl.bindVertexArray(null);
    return v;
  }

  // The faces, unindexed so that each triangle carries its tag.
  const nt = scene.faces.count;
  const facePos = new Float32Array(nt * 9), faceTag = new Float32Array(nt * 3);
  for (let t = 0; t < nt; t++)
    for (let k = 0; k < 3; k++) {
      const v = faces.triangles[3 * t + k];
      facePos.set(faces.positions.subarray(3 * v, 3 * v + 3), 9 * t + 3 * k);
      faceTag[3 * t + k] = faces.tags[t];
    }
  const faceVao = vao(shaded, [["position", facePos, 3], ["tag", faceTag, 1]]);

  // The sources' meshes and lines.
  const sources = scene.sources.map((s, index) => {
    const meshes = s.drawing.meshes.map((m) => ({
      role: m.role, count: m.triangles.length, positions: new Float32Array(m.positions),
      triangles: new Uint32Array(m.triangles),
    }));
    for (const m of meshes) m.vao = vao(shaded, [["position", m.positions, 3]], m.triangles);
    const lines = (a) => ({ count: a.length / 3, vao: vao(flat, [["position", new Float32Array(a), 3]]) });
    return { index, view: s, meshes, outline: lines(s.drawing.outline), arrows: lines(s.drawing.arrows),
      color: KIND_COLOR[s.kind] || [90, 90, 90] };
  });

  // Each tag's edges, each once.
  function edgesOf(tag) {
    const T = faces.triangles, n = faces.positions.length / 3, seen = new Set(), out = [];
    for (let t = 0; t < nt; t++) {
      if (faces.tags[t] !== tag) continue;
      for (let k = 0; k < 3; k++) {
        const a = T[3 * t + k], b = T[3 * t + ((k + 1) % 3)], key = Math.min(a, b) * n + Math.max(a, b);
        if (!seen.has(key)) { seen.add(key); out.push(a, b); }
      }
    }
    const index = new Uint32Array(out);
    return { vao: vao(flat, [["position", faces.positions, 3]], index), count: index.length };
  }
  const faceEdges = scene.tags.map((_, k) => edgesOf(k));
  let cutCells = { vao: null, count: 0, cells: 0 };

  const quad = vao(cutProgram, [["corner", new Float32Array([0, 0, 1, 0, 1, 1, 0, 0, 1, 1, 0, 1]), 2]]);
  const codesTex = gl.createTexture();
  const lutTex = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, lutTex);
  const lut = new Uint8Array(256 * 4);
  for (let i = 0; i < 256; i++) lut.set([...colormap(i / 255), 255], 4 * i);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, 256, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, lut);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);

  // ---- state and the side panel ----------------------------------------------------------------
  const show = { faces: true, sources: true, cores: true, reaches: false, arrows: true, cut: true,
    edges: !!grid, cells: !!grid };
  const faceSource = grid ? "the grid's" : "the case's surface grid";
  const tagShown = scene.tags.map((t) => t.shown);
  // The cut opens on the z plane nearest the centre of what is framed.
  const zs = scene.cuts.stacks[2].values;
  const cut = { axis: 2, index: zs.reduce((best, z, k) => (Math.abs(z - focusCentre[2]) < Math.abs(zs[best] - focusCentre[2]) ? k : best), 0) };
  let picked = null;

  const TOGGLES = [["faces", "model faces"], ["sources", "sources (regions)"], ["cores", "point and line sources' cores"],
    ["reaches", "point and line sources' reach"], ["arrows", "stretching directions"], ["cut", "cut plane"]];
  TOGGLES.push(["edges", `surface edges (${faceSource})`]);
  if (grid) TOGGLES.push(["cells", "cells cut by the plane"]);
  for (const [key, text] of TOGGLES) {
    const l = document.createElement("label");
    l.innerHTML = `<input type="checkbox" data-show="${key}" ${show[key] ? "checked" : ""}> ${text}`;
    l.firstChild.addEventListener("change", (e) => { show[key] = e.target.checked; draw(); });
    $("toggles").appendChild(l);
  }

  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
  const rgb = (c) => `rgb(${c[0]},${c[1]},${c[2]})`;
  $("title").textContent = scene.title;
  scene.tags.forEach((t, k) => {
    const l = document.createElement("label");
    l.innerHTML = `<input type="checkbox" ${t.shown ? "checked" : ""}><span class="swatch" style="background:${rgb(t.color)}"></span>` +
      `${esc(t.name)} <span class="note">bc ${t.bc}, ${t.triangles} triangles</span>`;
    l.firstChild.addEventListener("change", (e) => { tagShown[k] = e.target.checked; draw(); });
    $("tags").appendChild(l);
  });
  scene.sources.forEach((s, k) => {
    const d = document.createElement("div");
    d.className = "source";
    d.dataset.index = k;
    d.innerHTML = `<span class="swatch" style="background:${rgb(sources[k].color)}"></span>${k + 1}. ${s.kind}` +
      `${s.name ? " “" + esc(s.name) + "”" : ""} <span class="note">line ${s.line}</span>`;
    d.addEventListener("click", () => select(k));
    $("sources").appendChild(d);
  });
  if (!scene.sources.length) $("sources").innerHTML = '<span class="note">The case has no [[source]] table.</span>';

  const fmt = (x) => (x === 0 ? "0" : Math.abs(x) >= 1e4 || Math.abs(x) < 1e-3 ? x.toExponential(3) : x.toPrecision(4));

  function select(k) {
    picked = k;
    document.querySelectorAll(".source").forEach((d) => d.classList.toggle("picked", +d.dataset.index === k));
    if (k === null) {
      $("panel").innerHTML = "Nothing picked.";
    } else {
      const s = scene.sources[k];
      const radii = s.drawing.radii;
      const rows = [["kind", s.kind], ["name", s.name || "—"], ["case file", `line ${s.line}`],
        ["least Δs₀", fmt(s.spacing)], ["strength a", fmt(s.strength)],
        ["stretch ratio", s.ratio ? fmt(s.ratio) : "— (isotropic)"]];
      if (radii) rows.push(["core radius (h ≤ 2Δs₀)", radii[0].map(fmt).join(" … ")],
        ["reach (h < Δs_max)", radii[1].map(fmt).join(" … ")]);
      $("panel").innerHTML = `<table>${rows.map(([a, b]) => `<tr><td>${a}</td><td>${esc(b)}</td></tr>`).join("")}</table>` +
        `<pre id="block">${esc(s.text)}</pre>`;
    }
    api.picked = k;
    draw();
  }

  const slider = $("slider");
  slider.max = scene.cuts.stacks[0].values.length - 1;
  document.querySelectorAll('input[name="axis"]').forEach((r) => r.addEventListener("change", (e) => {
    cut.axis = +e.target.value;
    setCut();
  }));
  slider.addEventListener("input", () => { cut.index = +slider.value; setCut(); });

  // ---- the cut ----------------------------------------------------------------------------------
  function setCut() {
    const s = stacks[cut.axis];
    cut.index = Math.min(cut.index, s.values.length - 1);
    slider.value = cut.index;
    const plane = s.q.subarray(cut.index * s.width * s.height, (cut.index + 1) * s.width * s.height);
    gl.bindTexture(gl.TEXTURE_2D, codesTex);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.R16UI, s.width, s.height, 0, gl.RED_INTEGER, gl.UNSIGNED_SHORT, plane);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    const value = s.values[cut.index];
    api.cut = { axis: AXES[cut.axis], index: cut.index, value, min_spacing: s.min_spacing[cut.index],
      max_spacing: s.max_spacing[cut.index] };
    $("cutinfo").textContent = `${AXES[cut.axis]} = ${fmt(value)}: h from ${fmt(api.cut.min_spacing)} to ${fmt(api.cut.max_spacing)}`;
    if (grid) cutGrid(cut.axis, value);
    draw();
  }

  // The cells crossing the plane, each cut into a convex polygon drawn by its edges.
  const CELL_EDGES = {
    tets: [4, [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]],
    pyramids: [5, [[0, 1], [1, 2], [2, 3], [3, 0], [0, 4], [1, 4], [2, 4], [3, 4]]],
    prisms: [6, [[0, 1], [1, 2], [2, 0], [3, 4], [4, 5], [5, 3], [0, 3], [1, 4], [2, 5]]],
  };
  function cutGrid(axis, value) {
    const p = grid.points, [a, b] = scene.cuts.stacks[axis].plane_axes, out = [];
    let cells = 0;
    for (const [name, [n, edges]] of Object.entries(CELL_EDGES)) {
      const c = grid[name];
      for (let i = 0; i < c.length; i += n) {
        let lo = Infinity, hi = -Infinity;
        for (let k = 0; k < n; k++) { const x = p[3 * c[i + k] + axis]; lo = Math.min(lo, x); hi = Math.max(hi, x); }
        if (!(lo < value && value < hi)) continue;
        const pts = [];
        for (const [e0, e1] of edges) {
          const u = 3 * c[i + e0], v = 3 * c[i + e1], du = p[u + axis] - value, dv = p[v + axis] - value;
          if ((du < 0) === (dv < 0)) continue;
          const t = du / (du - dv);
          pts.push([p[u + a] + t * (p[v + a] - p[u + a]), p[u + b] + t * (p[v + b] - p[u + b])]);
        }
        if (pts.length < 3) continue;
        cells++;
        const cx = pts.reduce((s, q) => s + q[0], 0) / pts.length, cy = pts.reduce((s, q) => s + q[1], 0) / pts.length;
        pts.sort((q, r) => Math.atan2(q[1] - cy, q[0] - cx) - Math.atan2(r[1] - cy, r[0] - cx));
        for (let k = 0; k < pts.length; k++) {
          for (const q of [pts[k], pts[(k + 1) % pts.length]]) {
            const x = [0, 0, 0];
            x[axis] = value; x[a] = q[0]; x[b] = q[1];
            out.push(...x);
          }
        }
      }
    }
    cutCells = { vao: vao(flat, [["position", new Float32Array(out), 3]]), count: out.length / 3, cells };
    api.grid.cut_cells = cells;
  }

  // ---- the legend -----------------------------------------------------------------------------
  function legend() {
    const c = $("legend"), g = c.getContext("2d"), w = c.width;
    g.clearRect(0, 0, w, c.height);
    for (let i = 0; i < w - 20; i++) {
      g.fillStyle = rgb(colormap(i / (w - 21)));
      g.fillRect(10 + i, 2, 1, 18);
    }
    g.fillStyle = "#222";
    g.font = "11px system-ui, sans-serif";
    const l0 = Math.log10(range[0]), l1 = Math.log10(range[1]);
    const ticks = [];
    for (let e = Math.ceil(l0 - 1e-9); e <= l1 + 1e-9; e++) ticks.push(e);
    if (ticks.length < 2) ticks.splice(0, ticks.length, l0, l1);
    for (const e of ticks) {
      const x = 10 + ((e - l0) / (l1 - l0 || 1)) * (w - 21);
      g.fillRect(x, 20, 1, 4);
      g.textAlign = x < 30 ? "left" : x > w - 30 ? "right" : "center";
      g.fillText(fmt(Math.pow(10, e)), x, 36);
    }
    g.textAlign = "left";
    g.fillText("spacing h (model units, log scale)", 10, 47);
  }

  // ---- drawing --------------------------------------------------------------------------------
  let matrices = null;
  function resize() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  }

  function draw() {
    resize();
    const { eye, up } = eyeBasis();
    const mv = lookAt(eye, cam.target, up);
    const proj = perspective(FOV, canvas.width / canvas.height, cam.distance / 500, cam.distance + 4 * diag);
    const mvp = multiply(proj, mv);
    matrices = { mv, proj, mvp, eye, up };
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(0.957, 0.961, 0.969, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.BLEND);
    gl.depthMask(true);

    gl.enable(gl.POLYGON_OFFSET_FILL);
    gl.polygonOffset(1, 1);
    if (show.faces) {
      gl.useProgram(shaded.p);
      gl.uniformMatrix4fv(shaded.u.mvp, false, mvp);
      gl.uniformMatrix4fv(shaded.u.mv, false, mv);
      const colors = new Float32Array(64 * 4);
      scene.tags.forEach((t, k) => { if (k < 64) colors.set([t.color[0] / 255, t.color[1] / 255, t.color[2] / 255, tagShown[k] ? 1 : 0], 4 * k); });
      gl.uniform4fv(shaded.u.tagColor, colors);
      gl.uniform1i(shaded.u.byTag, 1);
      gl.bindVertexArray(faceVao);
      gl.drawArrays(gl.TRIANGLES, 0, nt * 3);
    }
    gl.disable(gl.POLYGON_OFFSET_FILL);

    gl.useProgram(flat.p);
    gl.uniformMatrix4fv(flat.u.mvp, false, mvp);
    const lines = (v, count, color, indexed) => {
      if (!v || !count) return;
      gl.uniform4fv(flat.u.color, color);
      gl.bindVertexArray(v);
      if (indexed) gl.drawElements(gl.LINES, count, gl.UNSIGNED_INT, 0);
      else gl.drawArrays(gl.LINES, 0, count);
    };
    if (show.edges) faceEdges.forEach((e, k) => tagShown[k] && lines(e.vao, e.count, [0.15, 0.15, 0.15, 1], true));
    if (grid && show.cells && show.cut) lines(cutCells.vao, cutCells.count, [0.05, 0.05, 0.05, 1], false);
    for (const s of sources) {
      const c = s.color.map((x) => x / 255), hi = s.index === picked;
      if (show.sources || hi) lines(s.outline.vao, s.outline.count, hi ? [0, 0, 0, 1] : [...c, 1], false);
      if (show.arrows) lines(s.arrows.vao, s.arrows.count, [0.1, 0.1, 0.1, 1], false);
    }

    // Translucent things last: the cut (writing depth, behind the lines on it), then the
    // sources' shapes without writing depth.
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    gl.enable(gl.POLYGON_OFFSET_FILL);
    gl.polygonOffset(1, 1);
    if (show.cut) {
      const s = stacks[cut.axis];
      gl.useProgram(cutProgram.p);
      gl.uniformMatrix4fv(cutProgram.u.mvp, false, mvp);
      gl.uniform2f(cutProgram.u.lo, s.extent[0][0], s.extent[1][0]);
      gl.uniform2f(cutProgram.u.hi, s.extent[0][1], s.extent[1][1]);
      gl.uniform1i(cutProgram.u.axis, cut.axis);
      gl.uniform1f(cutProgram.u.value, s.values[cut.index]);
      gl.uniform1f(cutProgram.u.alpha, 0.82);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, codesTex);
      gl.uniform1i(cutProgram.u.codes, 0);
      gl.activeTexture(gl.TEXTURE1);
      gl.bindTexture(gl.TEXTURE_2D, lutTex);
      gl.uniform1i(cutProgram.u.lut, 1);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindVertexArray(quad);
      gl.drawArrays(gl.TRIANGLES, 0, 6);
    }
    gl.disable(gl.POLYGON_OFFSET_FILL);
    gl.depthMask(false);
    gl.useProgram(shaded.p);
    gl.uniformMatrix4fv(shaded.u.mvp, false, mvp);
    gl.uniformMatrix4fv(shaded.u.mv, false, mv);
    gl.uniform1i(shaded.u.byTag, 0);
    for (const s of sources) {
      const hi = s.index === picked;
      for (const m of s.meshes) {
        const on = m.role === "reach" ? show.reaches : m.role === "core" ? show.cores : show.sources;
        if (!(on || hi) || !m.count) continue;
        // A surface source lies on its face: a light tint, its outline drawn.
        const alpha = (m.role === "reach" ? 0.08 : s.view.kind === "surface" ? 0.12 : 0.3) * (hi ? 1.8 : 1);
        gl.uniform4f(shaded.u.color, s.color[0] / 255, s.color[1] / 255, s.color[2] / 255, alpha);
        gl.bindVertexArray(m.vao);
        gl.drawElements(gl.TRIANGLES, m.count, gl.UNSIGNED_INT, 0);
      }
    }
    gl.depthMask(true);
    gl.bindVertexArray(null);
  }

  // ---- picking and the readout ------------------------------------------------------------------
  // The ray through canvas pixel (x, y) (CSS pixels).
  function ray(x, y) {
    const { eye, up } = matrices;
    const f = unit(sub(cam.target, eye)), r = unit(cross(f, up)), u = cross(r, f);
    const t = Math.tan(FOV / 2), aspect = canvas.clientWidth / canvas.clientHeight;
    const nx = (2 * x) / canvas.clientWidth - 1, ny = 1 - (2 * y) / canvas.clientHeight;
    return { o: eye, d: unit(add(f, add(scale(r, nx * t * aspect), scale(u, ny * t)))) };
  }

  // Möller–Trumbore: the ray parameter of the hit of triangle (a, b, c), or Infinity.
  function hit(o, d, a, b, c) {
    const e1 = sub(b, a), e2 = sub(c, a), p = cross(d, e2), det = dot(e1, p);
    if (Math.abs(det) < 1e-30) return Infinity;
    const s = sub(o, a), u = dot(s, p) / det;
    if (u < 0 || u > 1) return Infinity;
    const q = cross(s, e1), v = dot(d, q) / det;
    if (v < 0 || u + v > 1) return Infinity;
    const t = dot(e2, q) / det;
    return t > 0 ? t : Infinity;
  }

  // The sources a ray meets, nearest first: regions and cores before reaches (a reach holds its
  // source, so it is picked only where nothing else is met).
  function hits(x, y) {
    const { o, d } = ray(x, y), found = [];
    for (const s of sources) {
      let best = Infinity, reach = Infinity;
      for (const m of s.meshes) {
        const P = m.positions, T = m.triangles;
        for (let i = 0; i < T.length; i += 3) {
          const v = (k) => [P[3 * T[i + k]], P[3 * T[i + k] + 1], P[3 * T[i + k] + 2]];
          const t = hit(o, d, v(0), v(1), v(2));
          if (m.role === "reach") reach = Math.min(reach, t); else best = Math.min(best, t);
        }
      }
      if (best < Infinity) found.push([0, best, s.index]);
      else if (reach < Infinity && show.reaches) found.push([1, reach, s.index]);
    }
    return found.sort((p, q) => p[0] - q[0] || p[1] - q[1]).map((h) => h[2]);
  }

  let lastClick = null;
  function pickAt(x, y) {
    const list = hits(x, y);
    if (!list.length) { lastClick = null; select(null); return null; }
    const again = lastClick && Math.hypot(lastClick.x - x, lastClick.y - y) < 3;
    const k = again ? (lastClick.k + 1) % list.length : 0;
    lastClick = { x, y, k };
    select(list[k]);
    return list[k];
  }

  // A canvas point (CSS pixels) where source k is the first source picked, if there is one.
  function screenOf(k) {
    const s = sources[k];
    const pts = [];
    for (const m of s.meshes) {
      if (m.role === "reach") continue;
      const n = m.positions.length / 3, step = Math.max(1, Math.floor(n / 150));
      for (let i = 0; i < n; i += step) pts.push([m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]]);
    }
    const c = pts.reduce((a, p) => add(a, p), [0, 0, 0]);
    if (pts.length) pts.unshift(scale(c, 1 / pts.length));
    for (const p of pts) {
      const v = matrices.mvp, w = v[3] * p[0] + v[7] * p[1] + v[11] * p[2] + v[15];
      const nx = (v[0] * p[0] + v[4] * p[1] + v[8] * p[2] + v[12]) / w;
      const ny = (v[1] * p[0] + v[5] * p[1] + v[9] * p[2] + v[13]) / w;
      if (w <= 0 || Math.abs(nx) > 0.98 || Math.abs(ny) > 0.98) continue;
      const x = ((nx + 1) / 2) * canvas.clientWidth, y = ((1 - ny) / 2) * canvas.clientHeight;
      for (const [dx, dy] of [[0, 0], [2, 0], [-2, 0], [0, 2], [0, -2]])
        if (hits(x + dx, y + dy)[0] === k) return { x: x + dx, y: y + dy };
    }
    return null;
  }

  // The spacing under the cursor: where its ray meets the cut plane.
  function readout(x, y) {
    if (!show.cut) return;
    const s = stacks[cut.axis], value = s.values[cut.index], { o, d } = ray(x, y);
    if (Math.abs(d[cut.axis]) < 1e-12) return;
    const t = (value - o[cut.axis]) / d[cut.axis];
    if (t <= 0) return;
    const p = add(o, scale(d, t)), [a, b] = s.plane_axes;
    const fi = (p[a] - s.extent[0][0]) / (s.extent[0][1] - s.extent[0][0]);
    const fj = (p[b] - s.extent[1][0]) / (s.extent[1][1] - s.extent[1][0]);
    if (fi < 0 || fi >= 1 || fj < 0 || fj >= 1) { $("readout").textContent = "outside the cut"; return; }
    const i = Math.floor(fi * s.width), j = Math.floor(fj * s.height);
    const h = spacingOf(s.q[(cut.index * s.height + j) * s.width + i]);
    $("readout").textContent = `h = ${fmt(h)} at (${p.map(fmt).join(", ")})`;
    api.cursor = { point: p, spacing: h };
  }

  // ---- input ----------------------------------------------------------------------------------
  let drag = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, x0: e.clientX, y0: e.clientY, pan: e.button === 2 || e.shiftKey };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointermove", (e) => {
    const r = canvas.getBoundingClientRect();
    if (!drag) { readout(e.clientX - r.left, e.clientY - r.top); return; }
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      const { eye, up } = matrices, f = unit(sub(cam.target, eye)), rt = unit(cross(f, up)), u = cross(rt, f);
      const k = (2 * cam.distance * Math.tan(FOV / 2)) / canvas.clientHeight;
      cam.target = add(cam.target, add(scale(rt, -dx * k), scale(u, dy * k)));
    } else {
      cam.yaw -= dx * 0.008;
      cam.pitch = Math.max(-1.5707, Math.min(1.5707, cam.pitch + dy * 0.008));
    }
    draw();
  });
  canvas.addEventListener("pointerup", (e) => {
    const r = canvas.getBoundingClientRect();
    if (drag && Math.hypot(e.clientX - drag.x0, e.clientY - drag.y0) < 4) pickAt(e.clientX - r.left, e.clientY - r.top);
    drag = null;
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    cam.distance = Math.min(20 * diag, Math.max(1e-4 * diag, cam.distance * Math.exp(e.deltaY * 0.001)));
    draw();
  }, { passive: false });
  document.querySelectorAll("[data-view]").forEach((b) => b.addEventListener("click", () => setView(b.dataset.view)));
  $("shot").addEventListener("click", () => {
    draw();
    const a = document.createElement("a");
    a.href = canvas.toDataURL("image/png");
    a.download = scene.title.replace(/\.toml$/, "") + "-view.png";
    a.click();
  });
  window.addEventListener("resize", draw);

  // ---- the contract ---------------------------------------------------------------------------
  const api = {
    sources: scene.sources.map((s) => ({ kind: s.kind, line: s.line, name: s.name })),
    faces: scene.model_faces,
    tags: scene.tags.map((t) => ({ name: t.name, bc: t.bc, color: t.color, shown: t.shown })),
    triangles: nt,
    planes: scene.cuts.stacks.map((s) => s.values),
    grid: scene.grid ? { name: scene.grid.name, cells: scene.grid.cells, cells_held: scene.grid.cells_held, cut_cells: 0 } : null,
    cut: null,
    picked: null,
    cursor: null,
    screenOf,
    pick: pickAt,
    setView,
    // For scripted pictures: the cut plane `index` normal to axis 0, 1, 2; a camera turned by
    // `yaw` and `pitch` (radians), `zoom` times closer, about `target`; a toggle.
    setCut(axis, index) {
      cut.axis = axis;
      cut.index = index;
      document.querySelector(`input[name="axis"][value="${axis}"]`).checked = true;
      setCut();
      return api.cut;
    },
    setCamera({ yaw = cam.yaw, pitch = cam.pitch, zoom = 1, target = focusCentre }) {
      Object.assign(cam, { yaw, pitch, target, distance: (1.7 * focusSize) / zoom });
      draw();
    },
    show(key, on) {
      show[key] = on;
      const box = document.querySelector(`input[data-show="${key}"]`);
      if (box) box.checked = on;
      draw();
    },
  };
  window.sourcegrid = api;
  if (grid) {
    $("gridinfo").textContent = `${scene.grid.name}: ${scene.grid.cells} cells; ` + (scene.grid.cells_held
      ? `${scene.grid.cells_held} cross a cut plane and are held for the cuts.`
      : "too many cross the cut planes to hold: the boundary is shown, not the cut cells.");
  }
  document.querySelector(`input[name="axis"][value="${cut.axis}"]`).checked = true;
  legend();
  setCut();
  document.body.dataset.ready = "true";
})().catch((e) => {
  document.getElementById("error").textContent = "The page failed: " + e.message;
  console.error(e);
});
