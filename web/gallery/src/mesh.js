// D-cylinder meshes rebuilt in the browser, as native/src/thumbnail/dcylinder.cpp builds the
// proxy (dissertation §3.2.3.2, Fig. 3.5; §3.2.4 reverse PCA transform): ring k of a part has
// N_SEG vertices at phi_j = 2 pi j / N_SEG, (x_k, cy_k + ry_k cos phi_j, cz_k + rz_k sin phi_j)
// in the part frame, world = origin + rotation · local; consecutive rings are joined by N_SEG
// quads (one tube per part, merge_part_rings as the proxy uses it) and the tube is closed by a
// triangle fan around the first ring's centre (facing -X) and one around the last's (+X).
// Here flat ends get their own vertices so they shade flat; the surface is the same. A capped
// end (part.caps[e] > 0: docs/formats.md, docs/thumbnails.md "Rounded free ends") is a
// half-ellipsoid dome of that depth on the end ring, as dcylinder.cpp draws it: domeLatitudes
// steps in the polar angle theta_i = i pi / (2 L), ring i at x +- depth sin(theta_i) with the
// radii scaled by cos(theta_i), then a fan round the apex; its normals are the ellipsoid's.

export const N_SEG = 36; // as the proxy (addon/skelform/core/pipeline.py N_SEG)

// Latitude steps of a dome for n segments round a ring (dcylinder.cpp dome_latitudes).
export function domeLatitudes(n) {
  return Math.max(2, Math.min(16, Math.ceil(n / 4)));
}

// upAxis "y": the input's Y is shown up, (x, y, z) -> (x, -z, y) as the stills' display_matrix.
function displayTransform(upAxis) {
  if (upAxis === "y") return (p) => [p[0], -p[2], p[1]];
  if (upAxis === "x") return (p) => [-p[2], p[1], p[0]];
  return (p) => p;
}

// Segments a ring needs on screen: the chord of an n-gon inscribed in a circle of r pixels
// departs from the circle by r (1 - cos(pi / n)); n is the smallest multiple of 4 keeping that
// under `tol` pixels, between 8 and maxSeg.
export function segmentsFor(rPx, maxSeg = N_SEG, tol = 0.25) {
  if (!(rPx > tol)) return Math.min(8, maxSeg);
  const n = Math.ceil(Math.PI / Math.acos(1 - tol / rPx) / 4) * 4;
  return Math.max(Math.min(8, maxSeg), Math.min(maxSeg, n));
}

// A bounding sphere of the thumbnail from its rings' centres and largest semi-axes (the mesh's
// own sphere is only known once it is built).
function roughSphere(parts) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of parts)
    for (const r of p.rings) {
      // A dome adds at most its depth beyond the ring.
      const R = p.rotation, O = p.origin, e = Math.max(0, r.ry, r.rz) + Math.max(0, ...(p.caps || [0, 0]));
      for (let c = 0; c < 3; c++) {
        const w = O[c] + R[c][0] * r.x + R[c][1] * r.cy + R[c][2] * r.cz;
        lo[c] = Math.min(lo[c], w - e); hi[c] = Math.max(hi[c], w + e);
      }
    }
  return Math.max(1e-9, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
}

// nSeg: segments per ring (the proxy's 36). With pxRadius (the model's bounding radius in
// screen pixels) each part gets only the segments its thickest ring needs on screen
// (segmentsFor, at most nSeg): thin legs of a small thumbnail need 8-12, not 36, and drawing on
// a CPU rasteriser costs per triangle (docs/gallery.md "Measured").
export function buildMesh(thumb, upAxis, nSeg = N_SEG, pxRadius = undefined) {
  const show = displayTransform(upAxis);
  const pxPerUnit = pxRadius > 0 ? pxRadius / roughSphere(thumb.parts) : Infinity;
  const segs = thumb.parts.map((p) => (pxPerUnit === Infinity ? nSeg
    : segmentsFor(pxPerUnit * p.rings.reduce((m, r) => Math.max(m, r.ry, r.rz), 0), nSeg)));
  let nv = 0, nt = 0;
  const capOf = (p, e) => (p.caps && p.caps[e] > 0 ? p.caps[e] : 0);
  thumb.parts.forEach((p, i) => {
    nv += p.rings.length * segs[i];
    nt += (p.rings.length - 1) * segs[i] * 2;
    for (const e of [0, 1]) {
      // Flat: the ring again and its centre. Dome: the ring again, L - 1 latitude rings, the apex.
      const L = capOf(p, e) > 0 ? domeLatitudes(segs[i]) : 1;
      nv += L * segs[i] + 1;
      nt += (2 * L - 1) * segs[i];
    }
  });
  const pos = new Float32Array(nv * 3), nrm = new Float32Array(nv * 3), col = new Uint8Array(nv * 4);
  const idx = nv > 65535 ? new Uint32Array(nt * 3) : new Uint16Array(nt * 3);
  let v = 0, t = 0;
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  thumb.parts.forEach((p, pi) => {
    const nSeg = segs[pi];
    const cosT = new Float64Array(nSeg), sinT = new Float64Array(nSeg);
    for (let j = 0; j < nSeg; j++) {
      cosT[j] = Math.cos((2 * Math.PI * j) / nSeg);
      sinT[j] = Math.sin((2 * Math.PI * j) / nSeg);
    }
    const R = p.rotation, O = p.origin;
    const toWorld = (x, y, z) => show([
      O[0] + R[0][0] * x + R[0][1] * y + R[0][2] * z,
      O[1] + R[1][0] * x + R[1][1] * y + R[1][2] * z,
      O[2] + R[2][0] * x + R[2][1] * y + R[2][2] * z]);
    const dirWorld = (x, y, z) => show([
      R[0][0] * x + R[0][1] * y + R[0][2] * z,
      R[1][0] * x + R[1][1] * y + R[1][2] * z,
      R[2][0] * x + R[2][1] * y + R[2][2] * z]);
    const put = (w, n) => {
      pos.set(w, 3 * v);
      const l = Math.hypot(n[0], n[1], n[2]) || 1;
      nrm[3 * v] = n[0] / l; nrm[3 * v + 1] = n[1] / l; nrm[3 * v + 2] = n[2] / l;
      col[4 * v] = p.color[0]; col[4 * v + 1] = p.color[1]; col[4 * v + 2] = p.color[2]; col[4 * v + 3] = 255;
      for (let c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], w[c]); hi[c] = Math.max(hi[c], w[c]); }
      return v++;
    };
    const rings = p.rings, K = rings.length;
    const base = v;
    for (let k = 0; k < K; k++) {
      const r = rings[k];
      const ry = Math.max(0, r.ry), rz = Math.max(0, r.rz);
      // Body normal: the ellipse's normal tilted by the taper towards the neighbouring rings.
      const a = rings[Math.max(0, k - 1)], b = rings[Math.min(K - 1, k + 1)];
      const dx = b.x - a.x || 1e-12;
      for (let j = 0; j < nSeg; j++) {
        const ny = cosT[j] * rz, nz = sinT[j] * ry; // gradient of the ellipse (x ry rz scale)
        const dr = ((b.ry - a.ry) * cosT[j] * cosT[j] + (b.rz - a.rz) * sinT[j] * sinT[j]) / dx;
        const s = Math.hypot(ny, nz) || 1;
        put(toWorld(r.x, r.cy + ry * cosT[j], r.cz + rz * sinT[j]), dirWorld(-dr, ny / s, nz / s));
      }
    }
    for (let k = 0; k + 1 < K; k++) {
      const a0 = base + k * nSeg, b0 = a0 + nSeg;
      for (let j = 0; j < nSeg; j++) {
        const jn = (j + 1) % nSeg;
        idx[t++] = a0 + j; idx[t++] = a0 + jn; idx[t++] = b0 + jn;
        idx[t++] = a0 + j; idx[t++] = b0 + jn; idx[t++] = b0 + j;
      }
    }
    for (const [k, sign, e] of [[0, -1, 0], [K - 1, 1, 1]]) {
      const r = rings[k];
      const ry = Math.max(0, r.ry), rz = Math.max(0, r.rz), depth = capOf(p, e);
      if (depth > 0) {
        // Dome: rings i = 0 (the end ring) .. L - 1, then the apex; normal of the ellipsoid
        // ((x - x_end) / depth^2, (y - cy) / ry^2, (z - cz) / rz^2), scaled by ry rz depth.
        const L = domeLatitudes(nSeg);
        const s = v;
        for (let i = 0; i < L; i++) {
          const th = (0.5 * Math.PI * i) / L, sn = Math.sin(th), cs = Math.cos(th);
          for (let j = 0; j < nSeg; j++)
            put(toWorld(r.x + sign * depth * sn, r.cy + ry * cs * cosT[j], r.cz + rz * cs * sinT[j]),
              dirWorld(sign * sn * ry * rz, cs * cosT[j] * rz * depth, cs * sinT[j] * ry * depth));
        }
        const apex = put(toWorld(r.x + sign * depth, r.cy, r.cz), dirWorld(sign, 0, 0));
        for (let i = 0; i + 1 < L; i++) {
          const a0 = s + i * nSeg, b0 = a0 + nSeg;
          for (let j = 0; j < nSeg; j++) {
            const jn = (j + 1) % nSeg;
            // Outward: towards +X the band runs like the body's; towards -X reversed.
            if (sign > 0) { idx[t++] = a0 + j; idx[t++] = a0 + jn; idx[t++] = b0 + jn; idx[t++] = a0 + j; idx[t++] = b0 + jn; idx[t++] = b0 + j; }
            else { idx[t++] = a0 + j; idx[t++] = b0 + jn; idx[t++] = a0 + jn; idx[t++] = a0 + j; idx[t++] = b0 + j; idx[t++] = b0 + jn; }
          }
        }
        const last = s + (L - 1) * nSeg;
        for (let j = 0; j < nSeg; j++) {
          const jn = (j + 1) % nSeg;
          if (sign < 0) { idx[t++] = apex; idx[t++] = last + jn; idx[t++] = last + j; }
          else { idx[t++] = apex; idx[t++] = last + j; idx[t++] = last + jn; }
        }
        continue;
      }
      const n = dirWorld(sign, 0, 0);
      const c = put(toWorld(r.x, r.cy, r.cz), n);
      const s = v;
      for (let j = 0; j < nSeg; j++)
        put(toWorld(r.x, r.cy + ry * cosT[j], r.cz + rz * sinT[j]), n);
      for (let j = 0; j < nSeg; j++) {
        const jn = (j + 1) % nSeg;
        if (sign < 0) { idx[t++] = c; idx[t++] = s + jn; idx[t++] = s + j; }
        else { idx[t++] = c; idx[t++] = s + j; idx[t++] = s + jn; }
      }
    }
  });
  const centre = [0, 1, 2].map((c) => (v ? (lo[c] + hi[c]) / 2 : 0));
  let radius = 1e-9;
  for (let i = 0; i < v; i++)
    radius = Math.max(radius, Math.hypot(pos[3 * i] - centre[0], pos[3 * i + 1] - centre[1], pos[3 * i + 2] - centre[2]));
  return { positions: pos, normals: nrm, colors: col, indices: idx.subarray(0, t), vertexCount: v, centre, radius,
    size: [0, 1, 2].map((c) => (v ? hi[c] - lo[c] : 0)) };
}
