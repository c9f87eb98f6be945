"use strict";
// The 3D scene in three.js: the hand's visual parts (meshes and primitives of the model
// file, placed on the recorded frames: X_joint(q) * offset), the stick figure (links as
// cylinders, joints and fingertips as balls; drawn when there are no parts, or with
// transparent and wireframe parts), fingertip targets, contact-force arrows, the object
// (a translucent sphere, or a knob whose stripe turns with its angle), and for a retargeted
// run the human hand's keypoints and bones beside the robot hand.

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
  base: "#8a94a3",
  part: "#a7b0bc",
  human: "#7c3aed",
  humanBone: "#b79cf2",
};

// A pose {R (row-major), p} as a three.js matrix.
function poseMatrix(pose) {
  const R = pose.R;
  const p = pose.p;
  return new THREE.Matrix4().set(
    R[0], R[1], R[2], p[0],
    R[3], R[4], R[5], p[1],
    R[6], R[7], R[8], p[2],
    0, 0, 0, 1,
  );
}

const UNIT_CYLINDER = () => new THREE.CylinderGeometry(1, 1, 1, 20, 1);
const UNIT_SPHERE = () => new THREE.SphereGeometry(1, 24, 16);
const Y_AXIS = new THREE.Vector3(0, 1, 0);

// Places a unit cylinder (along y) between points a and b with radius r.
function placeBetween(object, a, b, r) {
  const va = new THREE.Vector3(a[0], a[1], a[2]);
  const vb = new THREE.Vector3(b[0], b[1], b[2]);
  const d = vb.clone().sub(va);
  const len = d.length();
  object.position.copy(va).add(vb).multiplyScalar(0.5);
  if (len > 1e-12) object.quaternion.setFromUnitVectors(Y_AXIS, d.divideScalar(len));
  object.scale.set(r, Math.max(len, 1e-9), r);
}

// A three.js object for a part's shape (cylinders and capsules along z, as the files have
// them; three's are along y).
function shapeObject(shape, meshes, material) {
  const alongZ = (geometry) => {
    const m = new THREE.Mesh(geometry, material);
    m.rotation.x = Math.PI / 2;
    const g = new THREE.Group();
    g.add(m);
    return g;
  };
  switch (shape.kind) {
    case "box":
      return new THREE.Mesh(new THREE.BoxGeometry(...shape.size), material);
    case "sphere":
      return new THREE.Mesh(new THREE.SphereGeometry(shape.radius, 24, 16), material);
    case "ellipsoid": {
      const m = new THREE.Mesh(UNIT_SPHERE(), material);
      m.scale.set(...shape.radii);
      return m;
    }
    case "cylinder":
      return alongZ(new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length, 24));
    case "capsule":
      return alongZ(new THREE.CapsuleGeometry(shape.radius, shape.length, 8, 16));
    case "mesh": {
      const o = meshes ? meshes.instance(shape.mesh) : null;
      if (!o) return null;
      o.scale.multiply(new THREE.Vector3(...shape.scale));
      o.traverse((c) => {
        if (c.isMesh) c.material = material.userData.fromFile && c.userData.fileColor
          ? Object.assign(material.clone(), { color: new THREE.Color().fromArray(c.userData.fileColor) })
          : material;
      });
      return o;
    }
    default:
      return null;
  }
}

class HandScene {
  constructor(canvas) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(COLORS.background);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.001, 100);
    this.scene.add(this.camera);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x6b7280, 1.8));
    const head = new THREE.DirectionalLight(0xffffff, 1.6);
    head.position.set(0.3, 0.6, 1);
    this.camera.add(head);
    this.camera.add(head.target);
    this.groups = {};
    for (const name of ["parts", "skeleton", "targets", "arrows", "object", "human"]) {
      this.groups[name] = new THREE.Group();
      this.scene.add(this.groups[name]);
    }
    this.materials = {};
    for (const [k, c] of Object.entries(COLORS)) {
      this.materials[k] = new THREE.MeshStandardMaterial({ color: c, roughness: 0.55, metalness: 0.05 });
    }
    this.materials.target.wireframe = true;
    Object.assign(this.materials.object, { transparent: true, opacity: 0.35, depthWrite: false });
    this.unitCylinder = UNIT_CYLINDER();
    this.unitSphere = UNIT_SPHERE();
    this.cone = new THREE.ConeGeometry(1, 1, 16);
    this.parts = [];
    this.partMaterials = [];
    this.display = "solid";
    this.modelKey = null;
  }

  clear(name) {
    const g = this.groups[name];
    while (g.children.length) g.remove(g.children[0]);
  }

  // Builds the parts and the stick figure of `model` (prepared, fk.js) with `visuals`
  // (or null); `meshes` is the MeshLibrary (parts whose mesh has not loaded are left out).
  setModel(model, visuals, meshes) {
    this.clear("parts");
    this.clear("skeleton");
    this.removeTips();
    this.parts = [];
    this.partMaterials = [];
    this.hasMeshParts = false;
    if (!model) return;
    for (const part of (visuals && visuals.parts) || []) {
      const rgba = part.color;
      const material = new THREE.MeshStandardMaterial({
        color: rgba ? new THREE.Color(rgba[0], rgba[1], rgba[2]) : COLORS.part,
        roughness: 0.6,
        metalness: 0.05,
        side: THREE.DoubleSide,
      });
      material.userData.fromFile = !rgba;
      material.userData.alpha = rgba ? rgba[3] : 1;
      const shape = shapeObject(part.shape, meshes, material);
      if (!shape) continue;
      shape.traverse((c) => {
        if (c.isMesh && !this.partMaterials.includes(c.material)) this.partMaterials.push(c.material);
      });
      const holder = new THREE.Group();
      holder.matrixAutoUpdate = false;
      holder.add(shape);
      this.groups.parts.add(holder);
      this.parts.push({ holder, joint: part.joint, offset: Pose.fromPlacement(part.offset) });
      if (part.shape.kind === "mesh") this.hasMeshParts = true;
    }
    // the stick figure: one cylinder per link, a ball per joint and fingertip
    const desc = model.desc;
    const link = (kind) => {
      const m = new THREE.Mesh(kind === "ball" ? this.unitSphere : this.unitCylinder, this.materials.link);
      this.groups.skeleton.add(m);
      return m;
    };
    this.sticks = {
      base: link("ball"),
      links: desc.joints.map(() => link("link")),
      joints: desc.joints.map(() => link("ball")),
      tipLinks: desc.tips.map(() => link("link")),
      tips: desc.tips.map(() => new THREE.Mesh(this.unitSphere, this.materials.tip)),
    };
    this.sticks.base.material = this.materials.base;
    this.sticks.joints.forEach((m) => (m.material = this.materials.joint));
    // fingertips are drawn in every display mode
    this.sticks.tips.forEach((m) => this.scene.add(m));
    this.setDisplay(this.display);
  }

  // The human hand's balls (one per keypoint) and bones (`bones`: keypoint index pairs);
  // none when `bones` is null.
  setHuman(bones, count) {
    this.clear("human");
    this.human = null;
    if (!bones) return;
    const ball = () => new THREE.Mesh(this.unitSphere, this.materials.human);
    const bone = () => new THREE.Mesh(this.unitCylinder, this.materials.humanBone);
    this.human = {
      bones,
      balls: Array.from({ length: count }, ball),
      sticks: bones.map(bone),
    };
    this.groups.human.add(...this.human.balls, ...this.human.sticks);
  }

  updateHuman(points, radius) {
    if (!this.human) return;
    this.groups.human.visible = !!points;
    if (!points) return;
    this.human.balls.forEach((m, k) => {
      m.position.set(points[k][0], points[k][1], points[k][2]);
      m.scale.setScalar(radius);
    });
    this.human.bones.forEach(([a, b], k) => placeBetween(this.human.sticks[k], points[a], points[b], radius * 0.45));
  }

  removeTips() {
    for (const m of (this.sticks && this.sticks.tips) || []) this.scene.remove(m);
  }

  // "solid", "transparent", "wireframe" or "skeleton" (parts hidden).
  setDisplay(mode) {
    this.display = mode;
    const parts = this.parts.length > 0;
    this.groups.parts.visible = parts && mode !== "skeleton";
    this.groups.skeleton.visible = !parts || mode !== "solid";
    for (const m of this.partMaterials) {
      const alpha = m.userData.alpha === undefined ? 1 : m.userData.alpha;
      m.wireframe = mode === "wireframe";
      m.transparent = mode === "transparent" || alpha < 1;
      m.opacity = mode === "transparent" ? 0.3 * alpha : alpha;
      m.depthWrite = !m.transparent;
      m.needsUpdate = true;
    }
  }

  // Moves everything to one frame: `s` = {model, fk, tipRadius, linkRadius, targets,
  // contacts, forceScale, object, objectPosition, objectAngle}.
  update(s) {
    if (s.fk) {
      const base = s.model.base;
      for (const p of this.parts) {
        const frame = p.joint === null ? base : s.fk.jointPoses[p.joint];
        p.holder.matrix.copy(poseMatrix(Pose.compose(frame, p.offset)));
        p.holder.matrixWorldNeedsUpdate = true;
      }
      const desc = s.model.desc;
      const origins = s.fk.jointOrigins;
      const r = s.linkRadius;
      const ball = (m, c, radius) => {
        m.position.set(c[0], c[1], c[2]);
        m.scale.setScalar(radius);
      };
      ball(this.sticks.base, base.p, r * 1.3);
      desc.joints.forEach((j, i) => {
        const from = j.parent === null ? base.p : origins[j.parent];
        placeBetween(this.sticks.links[i], from, origins[i], r);
        ball(this.sticks.joints[i], origins[i], r * 1.1);
      });
      desc.tips.forEach((t, k) => {
        const from = t.parent === null ? base.p : origins[t.parent];
        placeBetween(this.sticks.tipLinks[k], from, s.fk.tipPositions[k], r);
        ball(this.sticks.tips[k], s.fk.tipPositions[k], this.hasMeshParts ? s.tipRadius * 0.6 : s.tipRadius);
      });
    }
    this.updateTargets(s);
    this.updateArrows(s);
    this.updateObject(s);
    this.updateHuman(s.human, s.linkRadius);
  }

  updateTargets(s) {
    this.clear("targets");
    for (const t of s.targets || []) {
      if (!t) continue;
      const m = new THREE.Mesh(this.unitSphere, this.materials.target);
      m.position.set(t[0], t[1], t[2]);
      m.scale.setScalar(s.tipRadius * 1.25);
      this.groups.targets.add(m);
    }
  }

  updateArrows(s) {
    this.clear("arrows");
    for (const c of s.contacts || []) {
      const end = V3.add(c.point, V3.scale(c.force, s.forceScale));
      const len = V3.norm(V3.sub(end, c.point));
      if (!(len > 1e-6)) continue;
      const head = Math.min(0.008, len * 0.4);
      const dir = V3.scale(V3.sub(end, c.point), 1 / len);
      const neck = V3.sub(end, V3.scale(dir, head));
      const shaft = new THREE.Mesh(this.unitCylinder, this.materials.force);
      placeBetween(shaft, c.point, neck, 0.0012);
      const tip = new THREE.Mesh(this.cone, this.materials.force);
      placeBetween(tip, neck, end, 0.003);
      this.groups.arrows.add(shaft, tip);
    }
  }

  updateObject(s) {
    this.clear("object");
    const o = s.object;
    if (!o) return;
    const c = s.objectPosition || o.center;
    if (o.kind === "sphere") {
      const m = new THREE.Mesh(this.unitSphere, this.materials.object);
      m.position.set(c[0], c[1], c[2]);
      m.scale.setScalar(o.radius);
      this.groups.object.add(m);
    } else if (o.kind === "knob") {
      const axis = V3.normalize(o.axis);
      const a = V3.sub(c, V3.scale(axis, o.half_length));
      const b = V3.add(c, V3.scale(axis, o.half_length));
      const body = new THREE.Mesh(this.unitCylinder, this.materials.knob);
      placeBetween(body, a, b, o.radius);
      // the stripe: a thin bar on the rim at the knob's angle
      const e1 = V3.orthogonal(axis);
      const e2 = V3.cross(axis, e1);
      const angle = s.objectAngle || 0;
      const radial = V3.add(V3.scale(e1, Math.cos(angle)), V3.scale(e2, Math.sin(angle)));
      const rim = V3.scale(radial, o.radius);
      const stripe = new THREE.Mesh(this.unitCylinder, this.materials.knobMark);
      placeBetween(stripe, V3.add(a, rim), V3.add(b, rim), Math.max(o.radius * 0.08, 0.0008));
      const spoke = new THREE.Mesh(this.unitCylinder, this.materials.knobMark);
      placeBetween(spoke, V3.add(b, V3.scale(axis, 1e-4)), V3.add(b, V3.add(rim, V3.scale(axis, 1e-4))), Math.max(o.radius * 0.06, 0.0006));
      this.groups.object.add(body, stripe, spoke);
    }
  }

  render(orbit, width, height) {
    // (resizing clears the drawing buffer: only when the size changes)
    if (this.size !== `${width}x${height}`) {
      this.renderer.setSize(width, height, false);
      this.size = `${width}x${height}`;
    }
    applyCamera(orbit, this.camera, width, height);
    this.renderer.render(this.scene, this.camera);
  }
}

// What a frame shows, in screen coordinates (for the tests and the console): fingertips,
// targets, arrows, the object, visual parts, the human keypoints in view.
function sceneStats(orbit, width, height, s, parts) {
  const project = makeProjector(orbit, width, height);
  const stats = { tips: [], targets: 0, arrows: 0, object: s.object ? s.object.kind : null, parts, human: [] };
  for (const k of s.human || []) {
    const p = project(k);
    if (p && p.x >= 0 && p.x <= width && p.y >= 0 && p.y <= height) stats.human.push({ x: p.x, y: p.y });
  }
  if (s.fk) {
    s.model.desc.tips.forEach((t, k) => {
      const p = project(s.fk.tipPositions[k]);
      if (p) stats.tips.push({ name: t.name, x: p.x, y: p.y, r: s.tipRadius * p.scale });
    });
  }
  for (const t of s.targets || []) if (t && project(t)) stats.targets++;
  for (const c of s.contacts || []) if (project(c.point)) stats.arrows++;
  return stats;
}
