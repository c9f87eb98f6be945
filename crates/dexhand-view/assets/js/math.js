"use strict";
// Small vector maths for the viewer. A 3-vector is an array [x, y, z]; a rotation is a
// row-major array of 9 numbers; a pose {R, p} maps child coordinates to parent ones:
// x_parent = R x_child + p.

const V3 = {
  add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
  sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
  scale: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
  dot: (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
  cross: (a, b) => [
    a[1] * b[2] - a[2] * b[1],
    a[2] * b[0] - a[0] * b[2],
    a[0] * b[1] - a[1] * b[0],
  ],
  norm: (a) => Math.hypot(a[0], a[1], a[2]),
  normalize(a) {
    const n = V3.norm(a);
    return n > 0 ? V3.scale(a, 1 / n) : [0, 0, 0];
  },
  // any unit vector orthogonal to the unit vector a
  orthogonal(a) {
    const helper = Math.abs(a[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    return V3.normalize(V3.cross(a, helper));
  },
};

const M3 = {
  identity: () => [1, 0, 0, 0, 1, 0, 0, 0, 1],
  fromRows: (rows) => rows[0].concat(rows[1], rows[2]),
  mul(a, b) {
    const out = new Array(9);
    for (let r = 0; r < 3; r++) {
      for (let c = 0; c < 3; c++) {
        out[3 * r + c] = a[3 * r] * b[c] + a[3 * r + 1] * b[3 + c] + a[3 * r + 2] * b[6 + c];
      }
    }
    return out;
  },
  apply: (m, v) => [
    m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
    m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
    m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
  ],
  // rotation by `angle` rad about the unit `axis` (Rodrigues)
  axisAngle(axis, angle) {
    const [x, y, z] = axis;
    const c = Math.cos(angle);
    const s = Math.sin(angle);
    const t = 1 - c;
    return [
      c + t * x * x, t * x * y - s * z, t * x * z + s * y,
      t * x * y + s * z, c + t * y * y, t * y * z - s * x,
      t * x * z - s * y, t * y * z + s * x, c + t * z * z,
    ];
  },
};

const Pose = {
  identity: () => ({ R: M3.identity(), p: [0, 0, 0] }),
  // from a recorded placement {translation, rotation (rows)}
  fromPlacement: (pl) => ({ R: M3.fromRows(pl.rotation), p: pl.translation.slice() }),
  compose: (a, b) => ({ R: M3.mul(a.R, b.R), p: V3.add(M3.apply(a.R, b.p), a.p) }),
};
