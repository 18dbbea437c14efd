// Thumbnail descriptors -> {budget, parts: [{id, color, origin, rotation, rings, caps}], dropped};
// caps = [depth at the first ring, at the last] (0 = flat; .skt version 2, JSON "caps").
// .skt layout: docs/formats.md "thumb_<B>.skt" and native/include/skelform/thumbnail/
// thumbnail_binary.h (the reader here applies the same checks as the native one);
// JSON: native/include/skelform/io/descriptor_io.h (format "skelform.thumbnail", version 1).

export class FormatError extends Error {}

const HEADER = 38;
const QSCALE = 32767;

// Rotation matrix (rows) of the unit quaternion x, y, z, w (thumbnail_binary.cpp matrix_of).
function matrixOf(x, y, z, w) {
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
  ];
}

export function decodeSkt(bytes) {
  const u8 = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  const dv = new DataView(u8.buffer, u8.byteOffset, u8.byteLength);
  let pos = 0;
  const need = (n, what) => {
    if (pos + n > u8.length) throw new FormatError(`truncated .skt (${what})`);
  };
  need(HEADER, "header");
  if (u8[0] !== 0x53 || u8[1] !== 0x4b || u8[2] !== 0x54 || u8[3] !== 0x48)
    throw new FormatError('not a Skelform binary thumbnail (magic "SKTH")');
  // Version 1 has no cap depths (flat ends); version 2 stores 2 x u16 after the ring count.
  const version = u8[4];
  if (version !== 1 && version !== 2) throw new FormatError(`unsupported .skt version ${version}`);
  const partHead = version >= 2 ? 23 : 19;
  const e = dv.getInt8(5);
  const unit = Math.pow(2, e);
  const budget = dv.getUint32(6, true);
  const nParts = dv.getUint16(10, true), nDropped = dv.getUint16(12, true);
  const offset = [dv.getFloat64(14, true), dv.getFloat64(22, true), dv.getFloat64(30, true)];
  if (!offset.every(Number.isFinite)) throw new FormatError("non-finite offset");
  pos = HEADER;
  need(2 * nDropped, "dropped ids");
  const dropped = [];
  for (let i = 0; i < nDropped; i++, pos += 2) dropped.push(dv.getUint16(pos, true));
  const parts = [];
  for (let p = 0; p < nParts; p++) {
    need(partHead, "part");
    const id = dv.getUint16(pos, true);
    const color = [u8[pos + 2], u8[pos + 3], u8[pos + 4]];
    const origin = [0, 1, 2].map((c) => offset[c] + dv.getInt16(pos + 5 + 2 * c, true) * unit);
    const q = [0, 1, 2].map((c) => dv.getInt16(pos + 11 + 2 * c, true) / QSCALE);
    const sq = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
    if (sq > 1 + 1e-3) throw new FormatError(`part ${id}: rotation is not a unit quaternion`);
    const w = Math.sqrt(Math.max(0, 1 - sq));
    const n = Math.sqrt(sq + w * w);
    const rotation = matrixOf(q[0] / n, q[1] / n, q[2] / n, w / n);
    const nRings = dv.getUint16(pos + 17, true);
    const caps = version >= 2 ? [dv.getUint16(pos + 19, true) * unit, dv.getUint16(pos + 21, true) * unit] : [0, 0];
    pos += partHead;
    if (nRings < 2) throw new FormatError(`part ${id}: fewer than 2 rings`);
    need(10 * nRings, "rings");
    const rings = [];
    for (let k = 0; k < nRings; k++, pos += 10) {
      const ring = {
        x: dv.getInt16(pos, true) * unit,
        cy: dv.getInt16(pos + 2, true) * unit,
        cz: dv.getInt16(pos + 4, true) * unit,
        ry: dv.getUint16(pos + 6, true) * unit,
        rz: dv.getUint16(pos + 8, true) * unit,
      };
      if (k > 0 && ring.x < rings[k - 1].x) throw new FormatError(`part ${id}: rings must be in ascending x`);
      rings.push(ring);
    }
    parts.push({ id, color, origin, rotation, rings, caps });
  }
  if (pos !== u8.length) throw new FormatError(`${u8.length - pos} trailing bytes after the last part`);
  return { budget, parts, dropped };
}

const num = (v, what) => {
  if (typeof v !== "number" || !Number.isFinite(v)) throw new FormatError(`${what} is not a finite number`);
  return v;
};

export function decodeThumbnailJson(doc) {
  if (!doc || doc.format !== "skelform.thumbnail") throw new FormatError('not a "skelform.thumbnail" document');
  if (doc.version !== 1) throw new FormatError(`unsupported thumbnail version ${doc.version}`);
  const parts = (doc.parts || []).map((p) => {
    const rings = (p.rings || []).map((r) => ({
      x: num(r.x, "ring x"), cy: num(r.center[0], "ring center"), cz: num(r.center[1], "ring center"),
      ry: num(r.radii[0], "ring radius"), rz: num(r.radii[1], "ring radius"),
    }));
    if (rings.length < 2) throw new FormatError(`part ${p.id}: fewer than 2 rings`);
    const caps = p.caps === undefined ? [0, 0] : p.caps;
    if (!Array.isArray(caps) || caps.length !== 2) throw new FormatError(`part ${p.id}: caps must be [d_lo, d_hi]`);
    for (const c of caps) if (num(c, "cap depth") < 0) throw new FormatError(`part ${p.id}: cap depths must be >= 0`);
    return {
      id: p.id | 0, color: p.color.map((c) => Math.max(0, Math.min(255, c | 0))),
      origin: p.frame.origin.map((v) => num(v, "origin")),
      rotation: p.frame.rotation.map((row) => row.map((v) => num(v, "rotation"))),
      rings, caps: caps.slice(),
    };
  });
  return { budget: doc.budget | 0, parts, dropped: doc.dropped_parts || [] };
}

export function base64Bytes(text) {
  const bin = atob(text);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}
