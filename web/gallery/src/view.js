// One WebGL context for the whole page (docs/gallery.md): a fixed canvas behind the grid; every
// visible model is drawn into its card's rectangle with gl.viewport + gl.scissor. Browsers allow
// only about 16 live contexts, so a context per model would fail long before 500 models.

const VS = `
attribute vec3 aPos; attribute vec3 aNrm; attribute vec4 aCol;
uniform mat4 uMvp; uniform mat3 uNrm;
varying vec3 vCol; varying vec3 vN;
void main() { gl_Position = uMvp * vec4(aPos, 1.0); vN = uNrm * aNrm; vCol = aCol.rgb; }`;
const FS = `
precision mediump float;
varying vec3 vCol; varying vec3 vN;
void main() {
  vec3 n = normalize(vN);
  float key = abs(dot(n, normalize(vec3(0.35, 0.45, 0.82))));
  float fill = abs(dot(n, normalize(vec3(-0.6, -0.2, 0.3))));
  gl_FragColor = vec4(vCol * (0.38 + 0.55 * key + 0.17 * fill), 1.0);
}`;

export const BACKGROUND = [0.925, 0.933, 0.945]; // the viewports' clear colour (#eceef1)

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

export class Renderer {
  constructor(canvas) {
    const opts = { antialias: false, alpha: true, premultipliedAlpha: true, preserveDrawingBuffer: true,
      depth: true, powerPreference: "low-power" };
    const gl = canvas.getContext("webgl", opts) || canvas.getContext("experimental-webgl", opts);
    if (!gl) throw new Error("WebGL is not available");
    this.gl = gl;
    this.canvas = canvas;
    this.uint32 = !!gl.getExtension("OES_element_index_uint");
    const prog = gl.createProgram();
    gl.attachShader(prog, compile(gl, gl.VERTEX_SHADER, VS));
    gl.attachShader(prog, compile(gl, gl.FRAGMENT_SHADER, FS));
    gl.linkProgram(prog);
    if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(prog));
    gl.useProgram(prog);
    this.loc = { pos: gl.getAttribLocation(prog, "aPos"), nrm: gl.getAttribLocation(prog, "aNrm"),
      col: gl.getAttribLocation(prog, "aCol"), mvp: gl.getUniformLocation(prog, "uMvp"),
      nmat: gl.getUniformLocation(prog, "uNrm") };
    gl.enableVertexAttribArray(this.loc.pos);
    gl.enableVertexAttribArray(this.loc.nrm);
    gl.enableVertexAttribArray(this.loc.col);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.SCISSOR_TEST);
  }

  upload(mesh) {
    const gl = this.gl;
    if (mesh.indices instanceof Uint32Array && !this.uint32) throw new Error("mesh too large without OES_element_index_uint");
    const mk = (target, data) => { const b = gl.createBuffer(); gl.bindBuffer(target, b); gl.bufferData(target, data, gl.STATIC_DRAW); return b; };
    return { pos: mk(gl.ARRAY_BUFFER, mesh.positions), nrm: mk(gl.ARRAY_BUFFER, mesh.normals),
      col: mk(gl.ARRAY_BUFFER, mesh.colors), idx: mk(gl.ELEMENT_ARRAY_BUFFER, mesh.indices),
      count: mesh.indices.length, type: mesh.indices instanceof Uint32Array ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT };
  }

  release(buf) {
    const gl = this.gl;
    for (const k of ["pos", "nrm", "col", "idx"]) gl.deleteBuffer(buf[k]);
  }

  resize() {
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const w = Math.round(window.innerWidth * dpr), h = Math.round(window.innerHeight * dpr);
    if (this.canvas.width !== w || this.canvas.height !== h) { this.canvas.width = w; this.canvas.height = h; }
    this.dpr = dpr;
  }

  clearAll() {
    const gl = this.gl;
    gl.scissor(0, 0, this.canvas.width, this.canvas.height);
    gl.clearColor(0, 0, 0, 0);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  }

  // rect: the viewport in CSS pixels relative to the window; view: {azimuth, elevation, zoom}.
  draw(rect, buf, mesh, view) {
    const gl = this.gl, d = this.dpr, H = this.canvas.height, W = this.canvas.width;
    const x = Math.round(rect.left * d), w = Math.round(rect.width * d);
    const h = Math.round(rect.height * d), y = H - Math.round(rect.top * d) - h;
    const sx = Math.max(0, x), sy = Math.max(0, y);
    const sw = Math.min(W, x + w) - sx, sh = Math.min(H, y + h) - sy;
    if (sw <= 0 || sh <= 0) return false;
    gl.viewport(x, y, w, h);
    gl.scissor(sx, sy, sw, sh);
    gl.clearColor(BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!buf) return true;
    const aspect = w / h;
    // Fit the sphere vertically and horizontally, like the square stills.
    const fovy = 2 * CAMERA.halfFov;
    const dist = (mesh.radius * CAMERA.margin) / Math.sin(CAMERA.halfFov * Math.min(1, aspect)) / view.zoom;
    const az = view.azimuth, el = view.elevation, c = mesh.centre;
    const eye = [c[0] + dist * Math.sin(az) * Math.cos(el), c[1] - dist * Math.cos(az) * Math.cos(el), c[2] + dist * Math.sin(el)];
    const V = lookAt(eye, c, [0, 0, 1]);
    const P = perspective(fovy, aspect, Math.max(dist - mesh.radius * 2, dist * 0.01), dist + mesh.radius * 2);
    gl.uniformMatrix4fv(this.loc.mvp, false, mul(P, V));
    gl.uniformMatrix3fv(this.loc.nmat, false, [V[0], V[1], V[2], V[4], V[5], V[6], V[8], V[9], V[10]]);
    gl.bindBuffer(gl.ARRAY_BUFFER, buf.pos);
    gl.vertexAttribPointer(this.loc.pos, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, buf.nrm);
    gl.vertexAttribPointer(this.loc.nrm, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, buf.col);
    gl.vertexAttribPointer(this.loc.col, 4, gl.UNSIGNED_BYTE, true, 0, 0);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, buf.idx);
    gl.drawElements(gl.TRIANGLES, buf.count, buf.type, 0);
    return true;
  }
}
