// One WebGL context for the whole page (docs/gallery.md "Viewer"): a fixed canvas behind the
// grid. Browsers allow only about 16 live contexts, so a context per model would fail long before
// 500 models. The cards to draw go into ONE draw call: their models' triangles are concatenated
// into one batch with a per-vertex card slot; per slot a uniform block holds the card's
// view-projection, normal matrix and its rectangle of the target, and the vertex shader moves
// each card's clip-space picture into that rectangle (the fragment shader discards what falls
// outside it, as a per-card scissor would); a card's background is a scissored clear. Each
// card's picture is kept in a tile of a texture (the card cache below), so a frame draws only
// the cards that changed: on SwiftShader (no GPU) a frame costs per triangle drawn
// (docs/gallery.md "Measured").

const VS = `
attribute vec3 aPos; attribute vec3 aNrm; attribute vec4 aCol; attribute float aSlot;
uniform vec4 uCard[SLOTS * 8];
varying vec3 vCol; varying vec3 vN; varying vec3 vLocal;
void main() {
  int i = int(aSlot + 0.5) * 8;
  vec4 c = mat4(uCard[i], uCard[i + 1], uCard[i + 2], uCard[i + 3]) * vec4(aPos, 1.0);
  vN = mat3(uCard[i + 4].xyz, uCard[i + 5].xyz, uCard[i + 6].xyz) * aNrm;
  vLocal = vec3(c.xy, c.w); // the card's own clip space: inside its square while |xy| <= w
  vec4 r = uCard[i + 7];    // the card's square in canvas NDC: scale (x, y), centre (z, w)
  gl_Position = vec4(c.xy * r.xy + r.zw * c.w, c.zw);
  vCol = aCol.rgb;
}`;
const FS = `
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
varying vec3 vCol; varying vec3 vN; varying vec3 vLocal;
void main() {
  if (abs(vLocal.x) > vLocal.z || abs(vLocal.y) > vLocal.z) discard; // outside the card
  vec3 n = normalize(vN);
  float key = abs(dot(n, normalize(vec3(0.35, 0.45, 0.82))));
  float fill = abs(dot(n, normalize(vec3(-0.6, -0.2, 0.3))));
  gl_FragColor = vec4(vCol * (0.38 + 0.55 * key + 0.17 * fill), 1.0);
}`;

export const BACKGROUND = [0.925, 0.933, 0.945]; // the viewports' background (#eceef1)
const PER_SLOT = 8; // vec4s per card: mat4 view-projection, 3 normal-matrix columns, rectangle

function compile(gl, type, src) {
  const s = gl.createShader(type);
  gl.shaderSource(s, src);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
  return s;
}

// Column-major 4x4 helpers (just what a perspective orbit camera needs).
function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
  return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
}
function lookAt(eye, c, up) {
  let zx = eye[0] - c[0], zy = eye[1] - c[1], zz = eye[2] - c[2];
  let l = Math.hypot(zx, zy, zz); zx /= l; zy /= l; zz /= l;
  let xx = up[1] * zz - up[2] * zy, xy = up[2] * zx - up[0] * zz, xz = up[0] * zy - up[1] * zx;
  l = Math.hypot(xx, xy, xz) || 1; xx /= l; xy /= l; xz /= l;
  const yx = zy * xz - zz * xy, yy = zz * xx - zx * xz, yz = zx * xy - zy * xx;
  return [xx, yx, zx, 0, xy, yy, zy, 0, xz, yz, zz, 0,
    -(xx * eye[0] + xy * eye[1] + xz * eye[2]), -(yx * eye[0] + yy * eye[1] + yz * eye[2]),
    -(zx * eye[0] + zy * eye[1] + zz * eye[2]), 1];
}
function mul(a, b) {
  const o = new Array(16);
  for (let c = 0; c < 4; c++)
    for (let r = 0; r < 4; r++)
      o[c * 4 + r] = a[r] * b[c * 4] + a[4 + r] * b[c * 4 + 1] + a[8 + r] * b[c * 4 + 2] + a[12 + r] * b[c * 4 + 3];
  return o;
}

// The stills' camera rule (docs/formats.md parts.png): 50 mm lens on a 36 mm sensor, azimuth
// 35 deg (front towards +X), elevation 20 deg, bounding sphere * 1.04 fills half the frame.
export const CAMERA = { azimuth: (35 * Math.PI) / 180, elevation: (20 * Math.PI) / 180,
  halfFov: Math.atan(18 / 50), margin: 1.04 };

// The card cache: each card's picture is a tile of one texture (an "atlas"), drawn by the
// batch above only when its model, LOD, view or size changed; every frame then copies the visible
// tiles to the canvas with one draw call of textured squares. Scrolling, filtering and reordering
// therefore draw no model at all unless a card appears that is not cached.
const BLIT_VS = `
attribute vec4 aQuad; varying vec2 vUV;
void main() { gl_Position = vec4(aQuad.xy, 0.0, 1.0); vUV = aQuad.zw; }`;
const BLIT_FS = `
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform sampler2D uTex; varying vec2 vUV;
void main() { gl_FragColor = texture2D(uTex, vUV); }`;

function program(gl, vs, fs) {
  const prog = gl.createProgram();
  gl.attachShader(prog, compile(gl, gl.VERTEX_SHADER, vs));
  gl.attachShader(prog, compile(gl, gl.FRAGMENT_SHADER, fs));
  gl.linkProgram(prog);
  if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(prog));
  return prog;
}

export class Renderer {
  constructor(canvas) {
    const opts = { antialias: false, alpha: true, premultipliedAlpha: true, preserveDrawingBuffer: true,
      depth: true, powerPreference: "low-power" };
    const gl = canvas.getContext("webgl", opts) || canvas.getContext("experimental-webgl", opts);
    if (!gl) throw new Error("WebGL is not available");
    this.gl = gl;
    this.canvas = canvas;
    this.uint32 = !!gl.getExtension("OES_element_index_uint");
    // As many card slots as the vertex uniforms allow (WebGL guarantees 128 vec4s: 15 slots);
    // more cards than that take one more draw call per full set of slots.
    const vecs = gl.getParameter(gl.MAX_VERTEX_UNIFORM_VECTORS) || 128;
    this.slots = Math.max(1, Math.min(64, Math.floor((vecs - 4) / PER_SLOT)));
    this.prog = program(gl, VS.replace("SLOTS", String(this.slots)), FS);
    this.blitProg = program(gl, BLIT_VS, BLIT_FS);
    const P = this.prog;
    this.loc = { pos: gl.getAttribLocation(P, "aPos"), nrm: gl.getAttribLocation(P, "aNrm"),
      col: gl.getAttribLocation(P, "aCol"), slot: gl.getAttribLocation(P, "aSlot"),
      card: gl.getUniformLocation(P, "uCard"), quad: gl.getAttribLocation(this.blitProg, "aQuad") };
    gl.useProgram(this.blitProg);
    gl.uniform1i(gl.getUniformLocation(this.blitProg, "uTex"), 0);
    this.buffers = { pos: gl.createBuffer(), nrm: gl.createBuffer(), col: gl.createBuffer(),
      slot: gl.createBuffer(), idx: gl.createBuffer(), quad: gl.createBuffer(), quadIdx: gl.createBuffer() };
    this.uniforms = new Float32Array(this.slots * PER_SLOT * 4);
    this.batch = null; // the uploaded batch: {meshes, ranges, groups}
    this.atlas = null; // {tex, fbo, width, height, cell, cols, tiles: [{x, y, key, sig, used}]}
    this.maxTex = gl.getParameter(gl.MAX_TEXTURE_SIZE) || 2048;
    this.useCache = true;
    this.stats = { builds: 0, rendered: 0, blits: 0 };
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.SCISSOR_TEST);
  }

  // A mesh is drawn from the shared batch, so there is nothing to upload per model; this only
  // checks that the mesh can be indexed (the per-model hook of main.js).
  upload(mesh) {
    if (mesh.vertexCount > 65535 && !this.uint32) throw new Error("mesh too large without OES_element_index_uint");
    return { mesh };
  }

  resize() {
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const w = Math.round(window.innerWidth * dpr), h = Math.round(window.innerHeight * dpr);
    if (this.canvas.width !== w || this.canvas.height !== h) { this.canvas.width = w; this.canvas.height = h; }
    this.dpr = dpr;
  }

  // Builds and uploads the batch of `meshes` (non-null) unless it is the current one. Cards are
  // grouped by this.slots and, without 32-bit indices, by 65535 vertices; one draw call a group.
  _ensureBatch(meshes) {
    const b = this.batch;
    if (b && b.meshes.length === meshes.length && b.meshes.every((m, i) => m === meshes[i])) return b;
    const gl = this.gl;
    const maxV = this.uint32 ? Infinity : 65535;
    const groups = [];
    let nv = 0, ni = 0;
    for (let k = 0; k < meshes.length; k++) {
      const m = meshes[k];
      let g = groups[groups.length - 1];
      if (!g || g.cards.length === this.slots || g.vertices + m.vertexCount > maxV) {
        g = { cards: [], vertices: 0, base: nv };
        groups.push(g);
      }
      g.cards.push(k);
      g.vertices += m.vertexCount;
      nv += m.vertexCount;
      ni += m.indices.length;
    }
    const pos = new Float32Array(nv * 3), nrm = new Float32Array(nv * 3), col = new Uint8Array(nv * 4);
    const slot = new Uint8Array(nv);
    const idx = this.uint32 && nv > 65535 ? new Uint32Array(ni) : new Uint16Array(ni);
    const ranges = new Array(meshes.length);
    let v = 0, t = 0;
    groups.forEach((g, gi) => {
      g.first = t;
      g.cards.forEach((k, s) => {
        const m = meshes[k], o = v - g.base, first = t;
        pos.set(m.positions, 3 * v);
        nrm.set(m.normals, 3 * v);
        col.set(m.colors, 4 * v);
        slot.fill(s, v, v + m.vertexCount);
        const mi = m.indices;
        for (let j = 0; j < mi.length; j++) idx[t++] = mi[j] + o;
        v += m.vertexCount;
        ranges[k] = { group: gi, slot: s, first, count: t - first };
      });
      g.count = t - g.first;
    });
    const up = (target, buf, data) => { gl.bindBuffer(target, buf); gl.bufferData(target, data, gl.STATIC_DRAW); };
    up(gl.ARRAY_BUFFER, this.buffers.pos, pos);
    up(gl.ARRAY_BUFFER, this.buffers.nrm, nrm);
    up(gl.ARRAY_BUFFER, this.buffers.col, col);
    up(gl.ARRAY_BUFFER, this.buffers.slot, slot);
    up(gl.ELEMENT_ARRAY_BUFFER, this.buffers.idx, idx);
    this.batch = { meshes: meshes.slice(), ranges, groups, type: idx instanceof Uint32Array ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT,
      isize: idx.BYTES_PER_ELEMENT };
    this.stats.builds++;
    return this.batch;
  }

  // Writes slot s's uniforms for a card drawn at pixel rectangle [x, y, w, h] (GL's bottom-left
  // origin) of a W x H target, viewed with view = {azimuth, elevation, zoom}.
  _slot(s, [x, y, w, h], W, H, mesh, view) {
    const u = this.uniforms, o = s * PER_SLOT * 4;
    u[o + 28] = w / W; u[o + 29] = h / H; u[o + 30] = (2 * x + w) / W - 1; u[o + 31] = (2 * y + h) / H - 1;
    const aspect = w / h;
    // Fit the sphere vertically and horizontally, like the square stills.
    const fovy = 2 * CAMERA.halfFov;
    const dist = (mesh.radius * CAMERA.margin) / Math.sin(CAMERA.halfFov * Math.min(1, aspect)) / view.zoom;
    const az = view.azimuth, el = view.elevation, c = mesh.centre;
    const eye = [c[0] + dist * Math.sin(az) * Math.cos(el), c[1] - dist * Math.cos(az) * Math.cos(el), c[2] + dist * Math.sin(el)];
    const V = lookAt(eye, c, [0, 0, 1]);
    const P = perspective(fovy, aspect, Math.max(dist - mesh.radius * 2, dist * 0.01), dist + mesh.radius * 2);
    u.set(mul(P, V), o);
    for (let k = 0; k < 3; k++) { u[o + 16 + 4 * k] = V[4 * k]; u[o + 17 + 4 * k] = V[4 * k + 1]; u[o + 18 + 4 * k] = V[4 * k + 2]; }
  }

  // The card's rectangle in canvas pixels (rect: CSS pixels relative to the window).
  _pixels(rect) {
    const d = this.dpr, H = this.canvas.height;
    const x = Math.round(rect.left * d), w = Math.round(rect.width * d);
    const h = Math.round(rect.height * d), y = H - Math.round(rect.top * d) - h;
    return [x, y, w, h];
  }

  _bind(group) {
    const gl = this.gl, L = this.loc, B = this.buffers;
    const v = this.batch.groups[group].base;
    gl.useProgram(this.prog);
    gl.enableVertexAttribArray(L.pos); gl.enableVertexAttribArray(L.nrm);
    gl.enableVertexAttribArray(L.col); gl.enableVertexAttribArray(L.slot);
    gl.bindBuffer(gl.ARRAY_BUFFER, B.pos);
    gl.vertexAttribPointer(L.pos, 3, gl.FLOAT, false, 0, 12 * v);
    gl.bindBuffer(gl.ARRAY_BUFFER, B.nrm);
    gl.vertexAttribPointer(L.nrm, 3, gl.FLOAT, false, 0, 12 * v);
    gl.bindBuffer(gl.ARRAY_BUFFER, B.col);
    gl.vertexAttribPointer(L.col, 4, gl.UNSIGNED_BYTE, true, 0, 4 * v);
    gl.bindBuffer(gl.ARRAY_BUFFER, B.slot);
    gl.vertexAttribPointer(L.slot, 1, gl.UNSIGNED_BYTE, false, 0, v);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, B.idx);
  }

  _unbind() {
    const gl = this.gl, L = this.loc;
    for (const k of ["pos", "nrm", "col", "slot"]) gl.disableVertexAttribArray(L[k]);
  }

  // Draws `items` ([{box: [x, y, w, h] in the W x H target, mesh, view}]): each box cleared to
  // the background, then all models with one draw call per group of slots.
  _render(items, W, H) {
    const gl = this.gl;
    gl.clearColor(BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 1);
    for (const it of items) {
      const [x, y, w, h] = it.box;
      const sx = Math.max(0, x), sy = Math.max(0, y), sw = Math.min(W, x + w) - sx, sh = Math.min(H, y + h) - sy;
      if (sw > 0 && sh > 0) { gl.scissor(sx, sy, sw, sh); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT); }
    }
    const withMesh = items.filter((it) => it.mesh);
    if (!withMesh.length) return;
    gl.viewport(0, 0, W, H);
    gl.scissor(0, 0, W, H);
    const b = this._ensureBatch(withMesh.map((it) => it.mesh));
    b.groups.forEach((g, gi) => {
      for (const k of g.cards) this._slot(b.ranges[k].slot, withMesh[k].box, W, H, withMesh[k].mesh, withMesh[k].view);
      this._bind(gi);
      gl.uniform4fv(this.loc.card, this.uniforms);
      gl.drawElements(gl.TRIANGLES, g.count, b.type, g.first * b.isize);
    });
    this._unbind();
    this.stats.rendered += withMesh.length;
  }

  // (Re)allocates the atlas when the cell size changes or it has fewer tiles than `need`.
  // Returns false when no texture this GPU allows would hold them (then cards draw directly).
  _ensureAtlas(cell, need) {
    const gl = this.gl, A = this.atlas;
    if (A && A.cell >= cell && A.tiles.length >= need) return true;
    if (A) { gl.deleteTexture(A.tex); gl.deleteFramebuffer(A.fbo); gl.deleteRenderbuffer(A.depth); this.atlas = null; }
    const want = 2 * need + 8; // slack: cards scrolled away stay cached a while
    const cols = Math.max(1, Math.min(Math.floor(this.maxTex / cell), Math.ceil(Math.sqrt(want))));
    const rows = Math.min(Math.floor(this.maxTex / cell), Math.ceil(want / cols));
    if (cols * rows < need || cell > this.maxTex) return false;
    const width = cols * cell, height = rows * cell;
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, width, height, 0, gl.RGBA, gl.UNSIGNED_BYTE, null);
    // NEAREST + tiles of exactly the card's pixel size: the copy is pixel-exact.
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    const depth = gl.createRenderbuffer();
    gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT16, width, height);
    const fbo = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, tex, 0);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
    const ok = gl.checkFramebufferStatus(gl.FRAMEBUFFER) === gl.FRAMEBUFFER_COMPLETE;
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    if (!ok) { gl.deleteTexture(tex); gl.deleteFramebuffer(fbo); gl.deleteRenderbuffer(depth); return false; }
    const tiles = [];
    for (let r = 0; r < rows; r++) for (let c = 0; c < cols; c++) tiles.push({ x: c * cell, y: r * cell, key: null, sig: "", used: 0 });
    this.atlas = { tex, fbo, depth, width, height, cell, tiles, byKey: new Map(), clock: 0 };
    return true;
  }

  // Draws `cards` ([{key, rect, mesh, view}]; mesh null = the background only) into the canvas.
  // full: the canvas is cleared first (scroll, resize, filter); otherwise only these cards'
  // squares change and the rest keeps its pixels (preserveDrawingBuffer). direct: bypass the
  // card cache (the page's first frame: one shader and no atlas to set up before it shows).
  draw(cards, full, direct = false) {
    const gl = this.gl, W = this.canvas.width, H = this.canvas.height;
    const boxes = cards.map((c) => this._pixels(c.rect));
    let cell = 0;
    for (const [, , w, h] of boxes) cell = Math.max(cell, w, h);
    const cached = this.useCache && !direct && cards.length > 0 && this._ensureAtlas(cell, cards.length);
    if (!cached) {
      if (full) { gl.scissor(0, 0, W, H); gl.clearColor(0, 0, 0, 0); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT); }
      this._render(cards.map((c, i) => ({ box: boxes[i], mesh: c.mesh, view: c.view })), W, H);
      return;
    }
    const A = this.atlas, stale = [], tiles = [];
    A.clock++;
    const keep = new Set(cards.map((c) => c.key));
    cards.forEach((c, i) => {
      const [, , w, h] = boxes[i];
      const v = c.view;
      const sig = c.mesh ? `${w}x${h} ${v.azimuth} ${v.elevation} ${v.zoom}` : `${w}x${h}`;
      let t = A.byKey.get(c.key);
      if (!t) { // the least recently used tile of a card not drawn now
        t = A.tiles.filter((x) => !keep.has(x.key)).reduce((a, x) => (!a || x.used < a.used ? x : a), null);
        if (t.key !== null) A.byKey.delete(t.key);
        t.key = c.key; t.sig = ""; t.mesh = null;
        A.byKey.set(c.key, t);
      }
      t.used = A.clock;
      if (t.sig !== sig || t.mesh !== c.mesh) { t.sig = sig; t.mesh = c.mesh; stale.push({ box: [t.x, t.y, w, h], mesh: c.mesh, view: v }); }
      tiles.push(t);
    });
    if (stale.length) {
      gl.bindFramebuffer(gl.FRAMEBUFFER, A.fbo);
      this._render(stale, A.width, A.height);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    }
    // One draw call copies the cards' tiles into the canvas.
    gl.viewport(0, 0, W, H);
    gl.scissor(0, 0, W, H);
    if (full) { gl.clearColor(0, 0, 0, 0); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT); }
    const q = new Float32Array(cards.length * 16), qi = new Uint16Array(cards.length * 6);
    cards.forEach((c, i) => {
      const [x, y, w, h] = boxes[i], t = tiles[i];
      const x0 = (2 * x) / W - 1, x1 = (2 * (x + w)) / W - 1, y0 = (2 * y) / H - 1, y1 = (2 * (y + h)) / H - 1;
      const u0 = t.x / A.width, u1 = (t.x + w) / A.width, v0 = t.y / A.height, v1 = (t.y + h) / A.height;
      q.set([x0, y0, u0, v0, x1, y0, u1, v0, x1, y1, u1, v1, x0, y1, u0, v1], 16 * i);
      qi.set([4 * i, 4 * i + 1, 4 * i + 2, 4 * i, 4 * i + 2, 4 * i + 3], 6 * i);
    });
    gl.useProgram(this.blitProg);
    gl.disable(gl.DEPTH_TEST);
    gl.bindTexture(gl.TEXTURE_2D, A.tex);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.buffers.quad);
    gl.bufferData(gl.ARRAY_BUFFER, q, gl.DYNAMIC_DRAW);
    gl.enableVertexAttribArray(this.loc.quad);
    gl.vertexAttribPointer(this.loc.quad, 4, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, this.buffers.quadIdx);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, qi, gl.DYNAMIC_DRAW);
    gl.drawElements(gl.TRIANGLES, qi.length, gl.UNSIGNED_SHORT, 0);
    gl.disableVertexAttribArray(this.loc.quad);
    gl.enable(gl.DEPTH_TEST);
    this.stats.blits++;
  }
}
