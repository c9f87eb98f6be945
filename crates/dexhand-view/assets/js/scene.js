"use strict";
// The 3D scene on a Canvas 2D: an orbit camera with a perspective projection, and a
// painter's-algorithm renderer of capsules (links), balls (joints, fingertips), a translucent
// sphere or a knob cylinder (the object), and overlays (targets, contact-force arrows).

const COLORS = {
  background: "#fbfbfc",
  link: "#5b6b82",
  joint: "#2d3646",
  tip: "#e8892b",
  target: "#17a34a",
  force: "#d62839",
  object: "#3b82c4",
  knob: "#b8923a",
  knobMark: "#5a4312",
  palm: "rgba(91, 107, 130, 0.22)",
  base: "#8a94a3",
};

// An orbit camera. `up` is the screen's vertical direction in the world; `a`, `b` span the
// horizontal plane; the eye is at `target + distance * (cos(pitch) (cos(yaw) a + sin(yaw) b)
// + sin(pitch) up)`, looking at `target`.
class OrbitCamera {
  constructor() {
    this.up = [0, 0, 1];
    this.a = [1, 0, 0];
    this.b = [0, 1, 0];
    this.target = [0, 0, 0];
    this.yaw = 0;
    this.pitch = 0.25;
    this.distance = 0.5;
    this.fov = (40 * Math.PI) / 180;
    this.home = null;
  }

  // Frames a bounding sphere; `up` points up on screen, the first view looks along `view`.
  frame(center, radius, up, view) {
    this.up = V3.normalize(up);
    let v = V3.sub(view, V3.scale(this.up, V3.dot(view, this.up)));
    if (V3.norm(v) < 1e-9) v = V3.orthogonal(this.up);
    // the eye sits opposite to the viewing direction
    this.a = V3.normalize(V3.scale(v, -1));
    this.b = V3.cross(this.up, this.a);
    this.target = center.slice();
    this.yaw = 0.6;
    this.pitch = 0.35;
    this.distance = Math.max(radius, 1e-3) / Math.sin(this.fov / 2) * 1.15;
    this.home = { target: this.target.slice(), yaw: this.yaw, pitch: this.pitch, distance: this.distance };
  }

  reset() {
    if (!this.home) return;
    this.target = this.home.target.slice();
    this.yaw = this.home.yaw;
    this.pitch = this.home.pitch;
    this.distance = this.home.distance;
  }

  basis() {
    const cp = Math.cos(this.pitch);
    const dir = V3.add(
      V3.add(V3.scale(this.a, cp * Math.cos(this.yaw)), V3.scale(this.b, cp * Math.sin(this.yaw))),
      V3.scale(this.up, Math.sin(this.pitch)),
    );
    const eye = V3.add(this.target, V3.scale(dir, this.distance));
    const forward = V3.scale(dir, -1);
    const right = V3.normalize(V3.cross(forward, this.up));
    const up = V3.cross(right, forward);
    return { eye, forward, right, up };
  }

  orbit(dx, dy) {
    this.yaw -= dx * 0.008;
    this.pitch = Math.max(-1.5, Math.min(1.5, this.pitch + dy * 0.008));
  }

  pan(dx, dy, height) {
    const { right, up } = this.basis();
    const k = (2 * this.distance * Math.tan(this.fov / 2)) / Math.max(height, 1);
    this.target = V3.add(this.target, V3.add(V3.scale(right, -dx * k), V3.scale(up, dy * k)));
  }

  zoom(factor) {
    this.distance = Math.max(1e-3, Math.min(100, this.distance * factor));
  }
}

// A projector for one drawing: world point -> {x, y (px), depth (m), scale (px per m)},
// or null behind the eye.
function makeProjector(camera, width, height) {
  const { eye, forward, right, up } = camera.basis();
  const focal = height / 2 / Math.tan(camera.fov / 2);
  return (p) => {
    const d = V3.sub(p, eye);
    const z = V3.dot(d, forward);
    if (z < 1e-4) return null;
    return {
      x: width / 2 + (focal * V3.dot(d, right)) / z,
      y: height / 2 - (focal * V3.dot(d, up)) / z,
      depth: z,
      scale: focal / z,
    };
  };
}

function shade(hex, f) {
  const n = parseInt(hex.slice(1), 16);
  const c = [(n >> 16) & 255, (n >> 8) & 255, n & 255].map((v) =>
    Math.round(f >= 0 ? v + (255 - v) * f : v * (1 + f)),
  );
  return `rgb(${c[0]}, ${c[1]}, ${c[2]})`;
}

// The knob as polygons: side quads (back faces culled), the near cap, and a stripe that
// turns with `angle` so the rotation is visible.
function knobPolygons(knob, angle, eye) {
  const n = 36;
  const axis = V3.normalize(knob.axis);
  const e1 = V3.orthogonal(axis);
  const e2 = V3.cross(axis, e1);
  const top = V3.add(knob.center, V3.scale(axis, knob.half_length));
  const bottom = V3.sub(knob.center, V3.scale(axis, knob.half_length));
  const dir = (k) => {
    const phi = angle + (2 * Math.PI * k) / n;
    return V3.add(V3.scale(e1, Math.cos(phi)), V3.scale(e2, Math.sin(phi)));
  };
  const polys = [];
  for (let k = 0; k < n; k++) {
    const d0 = dir(k);
    const d1 = dir(k + 1);
    const mid = V3.normalize(V3.add(d0, d1));
    const centre = V3.add(knob.center, V3.scale(mid, knob.radius));
    if (V3.dot(mid, V3.sub(eye, centre)) < 0) continue;
    const lambert = Math.max(0, V3.dot(mid, V3.normalize(V3.sub(eye, centre))));
    polys.push({
      kind: "poly",
      pts: [
        V3.add(bottom, V3.scale(d0, knob.radius)),
        V3.add(bottom, V3.scale(d1, knob.radius)),
        V3.add(top, V3.scale(d1, knob.radius)),
        V3.add(top, V3.scale(d0, knob.radius)),
      ],
      fill: k < 2 ? COLORS.knobMark : shade(COLORS.knob, 0.45 * lambert - 0.25),
      at: centre,
    });
  }
  for (const [c, s] of [[top, 1], [bottom, -1]]) {
    if (V3.dot(V3.scale(axis, s), V3.sub(eye, c)) <= 0) continue;
    const rim = [];
    for (let k = 0; k < n; k++) rim.push(V3.add(c, V3.scale(dir(k), knob.radius)));
    polys.push({ kind: "poly", pts: rim, fill: shade(COLORS.knob, 0.25), at: c, cap: true });
    polys.push({ kind: "line", a: c, b: V3.add(c, V3.scale(dir(0), knob.radius)), color: COLORS.knobMark, width: 3, at: c });
  }
  return polys;
}

// 2D convex hull (monotone chain) of screen points {x, y}.
function convexHull(points) {
  const p = points.slice().sort((u, v) => u.x - v.x || u.y - v.y);
  if (p.length < 3) return p;
  const cross = (o, a, b) => (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  const lower = [];
  for (const q of p) {
    while (lower.length >= 2 && cross(lower[lower.length - 2], lower[lower.length - 1], q) <= 0) lower.pop();
    lower.push(q);
  }
  const upper = [];
  for (let i = p.length - 1; i >= 0; i--) {
    const q = p[i];
    while (upper.length >= 2 && cross(upper[upper.length - 2], upper[upper.length - 1], q) <= 0) upper.pop();
    upper.push(q);
  }
  upper.pop();
  lower.pop();
  return lower.concat(upper);
}

// Draws one frame. `scene` = {model (prepared) | null, fk, tipRadius, linkRadius, targets,
// contacts, forceScale (m per N), object, objectPosition, objectAngle}. Returns what was
// drawn (counts and the fingertips' screen positions).
function drawScene(ctx, width, height, camera, scene) {
  ctx.fillStyle = COLORS.background;
  ctx.fillRect(0, 0, width, height);
  const stats = { capsules: 0, balls: 0, tips: [], targets: 0, arrows: 0, object: null };
  const project = makeProjector(camera, width, height);
  const { eye } = camera.basis();
  const items = [];

  if (scene.fk) {
    const desc = scene.model.desc;
    const origins = scene.fk.jointOrigins;
    const base = scene.model.base.p;
    items.push({ kind: "ball", c: base, r: scene.linkRadius * 1.3, color: COLORS.base });
    // the palm: the joint with the most children and their origins, as a translucent hull
    const children = desc.joints.map(() => []);
    desc.joints.forEach((j, i) => { if (j.parent !== null) children[j.parent].push(i); });
    let palm = -1;
    children.forEach((c, i) => { if (c.length >= 3 && (palm < 0 || c.length > children[palm].length)) palm = i; });
    if (palm >= 0) {
      const pts = [origins[palm]].concat(children[palm].map((i) => origins[i]));
      const centre = V3.scale(pts.reduce((s, p) => V3.add(s, p), [0, 0, 0]), 1 / pts.length);
      items.push({ kind: "hull", pts, fill: COLORS.palm, at: centre });
    }
    desc.joints.forEach((j, i) => {
      const from = j.parent === null ? base : origins[j.parent];
      if (V3.norm(V3.sub(origins[i], from)) > 1e-6) {
        items.push({ kind: "capsule", a: from, b: origins[i], r: scene.linkRadius, color: COLORS.link });
      }
      items.push({ kind: "ball", c: origins[i], r: scene.linkRadius * 1.1, color: COLORS.joint });
    });
    desc.tips.forEach((t, k) => {
      const from = t.parent === null ? base : origins[t.parent];
      const tip = scene.fk.tipPositions[k];
      if (V3.norm(V3.sub(tip, from)) > 1e-6) {
        items.push({ kind: "capsule", a: from, b: tip, r: scene.linkRadius, color: COLORS.link });
      }
      items.push({ kind: "ball", c: tip, r: scene.tipRadius, color: COLORS.tip, tip: t.name });
    });
  }
  if (scene.object) {
    const o = scene.object;
    if (o.kind === "sphere") {
      const c = scene.objectPosition || o.center;
      items.push({ kind: "sphere", c, r: o.radius, color: COLORS.object });
    } else if (o.kind === "knob") {
      const knob = { ...o, center: scene.objectPosition || o.center };
      for (const poly of knobPolygons(knob, scene.objectAngle || 0, eye)) items.push(poly);
    }
    stats.object = o.kind;
  }

  // depth of each item, far ones first
  for (const it of items) {
    const at = it.at || it.c || V3.scale(V3.add(it.a, it.b), 0.5);
    const p = project(at);
    it.depth = p ? p.depth : -1;
  }
  // (the sort is stable: a cap's marker line, pushed after the cap at the same point, stays
  // on top of it)
  const drawn = items.filter((it) => it.depth > 0);
  drawn.sort((u, v) => v.depth - u.depth);
  for (const it of drawn) drawItem(ctx, project, it, stats);

  // overlays: targets, then force arrows
  if (scene.targets) {
    scene.targets.forEach((t) => {
      if (!t) return;
      const p = project(t);
      if (!p) return;
      const r = Math.max(4, scene.tipRadius * p.scale * 1.25);
      ctx.strokeStyle = COLORS.target;
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.arc(p.x, p.y, r, 0, 2 * Math.PI);
      ctx.moveTo(p.x - r * 1.5, p.y);
      ctx.lineTo(p.x + r * 1.5, p.y);
      ctx.moveTo(p.x, p.y - r * 1.5);
      ctx.lineTo(p.x, p.y + r * 1.5);
      ctx.stroke();
      stats.targets++;
    });
  }
  if (scene.contacts) {
    for (const c of scene.contacts) {
      const a = project(c.point);
      const b = project(V3.add(c.point, V3.scale(c.force, scene.forceScale)));
      if (!a || !b) continue;
      drawArrow(ctx, a, b, COLORS.force);
      stats.arrows++;
    }
  }
  if (scene.fk) drawAxes(ctx, camera, height);
  return stats;
}

function drawItem(ctx, project, it, stats) {
  if (it.kind === "capsule") {
    const a = project(it.a);
    const b = project(it.b);
    if (!a || !b) return;
    const w = Math.max(2, it.r * (a.scale + b.scale));
    ctx.lineCap = "round";
    ctx.strokeStyle = it.color;
    ctx.lineWidth = w;
    ctx.beginPath();
    ctx.moveTo(a.x, a.y);
    ctx.lineTo(b.x, b.y);
    ctx.stroke();
    // a highlight along the upper edge gives the segment some roundness
    ctx.strokeStyle = "rgba(255, 255, 255, 0.28)";
    ctx.lineWidth = w * 0.35;
    ctx.beginPath();
    ctx.moveTo(a.x - w * 0.15, a.y - w * 0.15);
    ctx.lineTo(b.x - w * 0.15, b.y - w * 0.15);
    ctx.stroke();
    stats.capsules++;
  } else if (it.kind === "ball") {
    const p = project(it.c);
    if (!p) return;
    const r = Math.max(1.5, it.r * p.scale);
    const g = ctx.createRadialGradient(p.x - r * 0.35, p.y - r * 0.35, r * 0.1, p.x, p.y, r);
    g.addColorStop(0, shade(it.color, 0.55));
    g.addColorStop(1, it.color);
    ctx.fillStyle = g;
    ctx.beginPath();
    ctx.arc(p.x, p.y, r, 0, 2 * Math.PI);
    ctx.fill();
    stats.balls++;
    if (it.tip) stats.tips.push({ name: it.tip, x: p.x, y: p.y, r });
  } else if (it.kind === "sphere") {
    const p = project(it.c);
    if (!p) return;
    const r = it.r * p.scale;
    const g = ctx.createRadialGradient(p.x - r * 0.4, p.y - r * 0.4, r * 0.05, p.x, p.y, r);
    g.addColorStop(0, "rgba(190, 220, 250, 0.55)");
    g.addColorStop(1, "rgba(59, 130, 196, 0.45)");
    ctx.fillStyle = g;
    ctx.strokeStyle = COLORS.object;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.arc(p.x, p.y, r, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
  } else if (it.kind === "poly" || it.kind === "hull") {
    let pts = it.pts.map(project);
    if (pts.some((p) => !p)) return;
    if (it.kind === "hull") pts = convexHull(pts);
    ctx.fillStyle = it.fill;
    ctx.beginPath();
    pts.forEach((p, i) => (i ? ctx.lineTo(p.x, p.y) : ctx.moveTo(p.x, p.y)));
    ctx.closePath();
    ctx.fill();
    if (it.kind === "poly") {
      ctx.strokeStyle = it.fill;
      ctx.lineWidth = 1;
      ctx.stroke();
    }
  } else if (it.kind === "line") {
    const a = project(it.a);
    const b = project(it.b);
    if (!a || !b) return;
    ctx.strokeStyle = it.color;
    ctx.lineWidth = it.width;
    ctx.beginPath();
    ctx.moveTo(a.x, a.y);
    ctx.lineTo(b.x, b.y);
    ctx.stroke();
  }
}

function drawArrow(ctx, a, b, color) {
  const dx = b.x - a.x;
  const dy = b.y - a.y;
  const len = Math.hypot(dx, dy);
  ctx.strokeStyle = color;
  ctx.fillStyle = color;
  ctx.lineWidth = 2.5;
  ctx.lineCap = "round";
  ctx.beginPath();
  ctx.moveTo(a.x, a.y);
  ctx.lineTo(b.x, b.y);
  ctx.stroke();
  if (len < 1) return;
  const ux = dx / len;
  const uy = dy / len;
  const h = Math.min(10, len * 0.5);
  ctx.beginPath();
  ctx.moveTo(b.x + ux * 2, b.y + uy * 2);
  ctx.lineTo(b.x - ux * h - uy * h * 0.5, b.y - uy * h + ux * h * 0.5);
  ctx.lineTo(b.x - ux * h + uy * h * 0.5, b.y - uy * h - ux * h * 0.5);
  ctx.closePath();
  ctx.fill();
}

// The world axes (x red, y green, z blue) in the lower left corner.
function drawAxes(ctx, camera, height) {
  const { right, up } = camera.basis();
  const o = { x: 40, y: height - 62 };
  const names = ["x", "y", "z"];
  const colors = ["#d62839", "#17a34a", "#2563eb"];
  ctx.font = "11px system-ui, sans-serif";
  ctx.lineWidth = 2;
  for (let k = 0; k < 3; k++) {
    const e = [0, 0, 0];
    e[k] = 1;
    const x = o.x + 26 * V3.dot(e, right);
    const y = o.y - 26 * V3.dot(e, up);
    ctx.strokeStyle = colors[k];
    ctx.fillStyle = colors[k];
    ctx.beginPath();
    ctx.moveTo(o.x, o.y);
    ctx.lineTo(x, y);
    ctx.stroke();
    ctx.fillText(names[k], x + 3, y + 3);
  }
}
