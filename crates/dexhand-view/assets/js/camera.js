"use strict";
// The orbit camera (mouse orbit, pan, zoom about a target) and its perspective projection,
// shared by the three.js camera (applyCamera), the page's screen-space statistics
// (makeProjector) and the axes drawn in a corner of the 2D overlay (drawAxes).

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
  // `yaw` (rad, default 0.6) turns the eye from straight opposite `view` towards up x view.
  frame(center, radius, up, view, yaw = 0.6) {
    this.up = V3.normalize(up);
    let v = V3.sub(view, V3.scale(this.up, V3.dot(view, this.up)));
    if (V3.norm(v) < 1e-9) v = V3.orthogonal(this.up);
    // the eye sits opposite to the viewing direction
    this.a = V3.normalize(V3.scale(v, -1));
    this.b = V3.cross(this.up, this.a);
    this.target = center.slice();
    this.yaw = yaw;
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

// Points the three.js camera `cam` like `camera` (same eye, up, field of view).
function applyCamera(camera, cam, width, height) {
  const { eye, up } = camera.basis();
  cam.position.set(eye[0], eye[1], eye[2]);
  cam.up.set(up[0], up[1], up[2]);
  cam.lookAt(camera.target[0], camera.target[1], camera.target[2]);
  cam.fov = (camera.fov * 180) / Math.PI;
  cam.aspect = width / Math.max(1, height);
  cam.near = camera.distance / 200;
  cam.far = camera.distance * 200;
  cam.updateProjectionMatrix();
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
