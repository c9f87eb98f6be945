"use strict";
// The application: reads the embedded data (the run folder's recording and traces, and the
// model file's visuals, see dexhand-view's run_folder.rs; for a retargeted run also the
// human hand and each frame's status, retarget_run.rs), loads the meshes, wires the
// controls, draws the scene and the plot, and exposes `window.dexhandViewer` for tests and
// the browser console.

(function main() {
  const data = JSON.parse(document.getElementById("dexhand-data").textContent);
  const embedded = JSON.parse(document.getElementById("dexhand-meshes").textContent);
  const rec = data.recording;
  const models = rec.models.map(prepareModel);
  const visuals = data.visuals || [];
  // a retargeted run: the human keypoints per frame (placed beside the robot hand) and bones
  const human = data.human || null;
  const frameStatus = data.frame_status || [];
  const meshes = new MeshLibrary(data.meshes, embedded);
  const $ = (id) => document.getElementById(id);
  const sceneCanvas = $("scene");
  const overlayCanvas = $("overlay");
  const plotCanvas = $("plot");
  const displaySelect = $("display-select");
  const slider = $("slider");
  const playButton = $("play");
  const speedSelect = $("speed");
  const runSelect = $("run-select");
  const signalSelect = $("signal-select");
  const signalFilter = $("signal-filter");
  const camera = new OrbitCamera();
  let hand = null;
  try {
    hand = new HandScene(sceneCanvas);
  } catch (e) {
    console.error(e);
  }

  const state = {
    run: 0,
    frame: 0,
    playing: false,
    playTime: 0,
    lastTick: null,
    signal: null, // {file, name}
    sceneStats: null,
    plotStats: null,
    forceScale: 0,
    shownModel: undefined,
  };

  const LINK_RADIUS = 0.0045;
  const DEFAULT_TIP_RADIUS = 0.006;

  function run() {
    return rec.runs[state.run];
  }
  function model() {
    const r = run();
    return r.model === null ? null : models[r.model];
  }
  function geometry(i) {
    const m = model();
    if (!m) return null;
    const fk = forwardKinematics(m, run().q[i]);
    return { joints: fk.jointOrigins, tips: fk.tipPositions };
  }
  // time units played per second at 1x: simulated seconds in real time, 10 otherwise
  function unitsPerSecond() {
    return run().time_unit === "s" ? 1 : 10;
  }
  function frameAt(t) {
    const time = run().time;
    let lo = 0;
    let hi = time.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (time[mid] <= t) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  // camera framing: the bounding sphere of the hand over sampled frames, the targets and the
  // object; up = from the base towards the fingertips; view across the thumb-little line
  function frameCamera() {
    const r = run();
    const m = model();
    const pts = [];
    if (m) {
      const n = r.time.length;
      const samples = Math.min(n, 24);
      for (let s = 0; s < samples; s++) {
        const i = Math.round((s * (n - 1)) / Math.max(1, samples - 1));
        const fk = forwardKinematics(m, r.q[i]);
        pts.push(...fk.jointOrigins, ...fk.tipPositions);
      }
      pts.push(m.base.p);
      if (human) {
        const n = human.frames.length;
        for (let s = 0; s < Math.min(n, 24); s++) pts.push(...(human.frames[Math.round((s * (n - 1)) / Math.max(1, Math.min(n, 24) - 1))] || []));
      }
      // the parts on moving frames (fingers the run does not move, too), at the first frame
      const v = visuals[r.model];
      const fk = forwardKinematics(m, r.q[0]);
      for (const p of (v && v.parts) || []) {
        if (p.joint !== null) pts.push(Pose.compose(fk.jointPoses[p.joint], Pose.fromPlacement(p.offset)).p);
      }
    }
    if (r.object) {
      const c = r.object.center;
      const rad = r.object.radius + (r.object.half_length || 0);
      for (let k = 0; k < 3; k++) {
        const e = [0, 0, 0];
        e[k] = rad;
        pts.push(V3.add(c, e), V3.sub(c, e));
      }
    }
    if (pts.length === 0) return;
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (const p of pts) for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
    const centre = V3.scale(V3.add(lo, hi), 0.5);
    const radius = Math.max(...pts.map((p) => V3.norm(V3.sub(p, centre))), 0.02);
    let up = [0, 0, 1];
    let view = [1, 0, 0];
    if (m) {
      const fk = forwardKinematics(m, r.q[0]);
      const tips = fk.tipPositions;
      const mean = V3.scale(tips.reduce((s, p) => V3.add(s, p), [0, 0, 0]), 1 / tips.length);
      const reach = V3.sub(mean, m.base.p);
      if (V3.norm(reach) > 1e-6) up = reach;
      if (tips.length >= 2) {
        const side = V3.sub(tips[tips.length - 1], tips[0]);
        const v = V3.cross(up, side);
        if (V3.norm(v) > 1e-9) view = v;
        else view = V3.orthogonal(V3.normalize(up));
      } else {
        view = V3.orthogonal(V3.normalize(up));
      }
    }
    if (human && m) {
      // a retargeted run: face the robot's palm, the human hand beside it across the view
      // (the placement's y column is the robot's direction towards its thumb)
      const R = human.placement.rotation;
      const towardsThumb = [R[0][1], R[1][1], R[2][1]];
      camera.frame(centre, radius, up, V3.cross(up, towardsThumb), 0);
      return;
    }
    camera.frame(centre, radius, up, view);
  }

  // the force drawn 30 mm long: the 90th percentile of the run's contact forces (so that
  // typical forces are visible and a short impact peak does not shrink every arrow)
  function typicalForce(r) {
    const f = [];
    for (const cs of r.contacts || []) for (const c of cs) f.push(V3.norm(c.force));
    if (!f.length) return 0;
    f.sort((a, b) => a - b);
    return f[Math.min(f.length - 1, Math.floor(0.9 * f.length))];
  }

  function resizeCanvas(canvas) {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
    const ctx = canvas.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    return { ctx, width: canvas.clientWidth, height: canvas.clientHeight };
  }

  // builds the scene's parts and stick figure for the run's model (again once meshes load)
  function showModel(force) {
    const r = run();
    if (!hand || (!force && state.shownModel === r.model)) return;
    state.shownModel = r.model;
    hand.setModel(model(), r.model === null ? null : visuals[r.model], meshes);
    hand.setHuman(human ? human.bones : null, human ? Math.max(0, ...human.bones.flat()) + 1 : 0);
  }

  function drawView() {
    const { ctx, width, height } = resizeCanvas(overlayCanvas);
    ctx.clearRect(0, 0, width, height);
    const r = run();
    const i = state.frame;
    const m = model();
    const scene = {
      model: m,
      fk: m ? forwardKinematics(m, r.q[i]) : null,
      tipRadius: r.tip_radius || DEFAULT_TIP_RADIUS,
      linkRadius: LINK_RADIUS,
      targets: r.targets && r.targets.length ? r.targets[i] : null,
      contacts: r.contacts && r.contacts.length ? r.contacts[i] : null,
      forceScale: state.forceScale,
      object: r.object,
      objectPosition: r.object_position && r.object_position.length ? r.object_position[i] : null,
      objectAngle: r.object_angle && r.object_angle.length ? r.object_angle[i] : 0,
      human: human ? human.frames[i] : null,
    };
    state.sceneStats = sceneStats(camera, width, height, scene, hand ? hand.parts.length : 0);
    if (hand) {
      showModel(false);
      hand.update(scene);
      hand.render(camera, width, height);
      if (m) drawAxes(ctx, camera, height);
    } else {
      ctx.fillStyle = "#4b5563";
      ctx.font = "14px system-ui, sans-serif";
      ctx.textAlign = "center";
      ctx.fillText("This browser cannot draw 3D (WebGL is off or missing); the traces are on the right.", width / 2, height / 2 + 40);
      ctx.textAlign = "left";
    }
    if (!m) {
      ctx.fillStyle = "#4b5563";
      ctx.font = "14px system-ui, sans-serif";
      ctx.textAlign = "center";
      ctx.fillText("This run has no hand motion (a single joint or a numerical study):", width / 2, height / 2 - 10);
      ctx.fillText("its traces are in the panel on the right.", width / 2, height / 2 + 12);
      ctx.textAlign = "left";
    }
  }

  function currentSeries() {
    if (!state.signal) return null;
    const files = data.traces[state.run] || [];
    const f = files.find((x) => x.file === state.signal.file);
    if (!f) return null;
    const s = f.signals.find((x) => x.name === state.signal.name);
    if (!s) return null;
    // a joint's angle: the run's model gives its limits
    const m = model();
    const joint = m ? m.desc.joints.find((j) => j.name === s.name) : null;
    const limits = joint ? [joint.lower, joint.upper] : null;
    return { name: `${s.name}  (${f.file})`, time: f.time, values: s.values, unit: f.time_column, limits };
  }

  function drawTrace() {
    const { ctx, width, height } = resizeCanvas(plotCanvas);
    const series = currentSeries();
    const cursor = run().time[state.frame];
    state.plotStats = drawPlot(ctx, width, height, series, cursor);
    $("readout").textContent = series
      ? `${state.signal.name} = ${formatNumber(state.plotStats.value)} at ${series.unit} = ${formatNumber(cursor)}`
      : "";
  }

  function timeText() {
    const r = run();
    const t = r.time[state.frame];
    const unit = r.time_unit === "s" ? `t = ${t.toFixed(3)} s` : `${r.time_unit} ${formatNumber(t)}`;
    const status = frameStatus[state.frame];
    const note = status && status !== "converged" ? `, ${status}` : "";
    return `${unit}  (frame ${state.frame + 1} / ${r.time.length}${note})`;
  }

  function render() {
    slider.value = String(state.frame);
    $("time").textContent = timeText();
    drawView();
    drawTrace();
  }

  function setFrame(i) {
    const n = run().time.length;
    state.frame = Math.max(0, Math.min(n - 1, Math.round(i)));
    state.playTime = run().time[state.frame];
    render();
  }

  function fillSignals() {
    const files = data.traces[state.run] || [];
    const filter = signalFilter.value.trim().toLowerCase();
    signalSelect.innerHTML = "";
    for (const f of files) {
      const group = document.createElement("optgroup");
      group.label = f.file;
      for (const s of f.signals) {
        if (filter && !s.name.toLowerCase().includes(filter)) continue;
        const o = document.createElement("option");
        o.value = JSON.stringify([f.file, s.name]);
        o.textContent = s.name;
        group.appendChild(o);
      }
      if (group.children.length) signalSelect.appendChild(group);
    }
    if (state.signal) signalSelect.value = JSON.stringify([state.signal.file, state.signal.name]);
  }

  // a first signal worth looking at: errors and forces first
  function defaultSignal() {
    const files = data.traces[state.run] || [];
    const preferred = ["max_error_mm", "fftip_force", "force", "fftip_error_mm", "knob_angle", "theta_joint"];
    for (const name of preferred) {
      for (const f of files) if (f.signals.some((s) => s.name === name)) return { file: f.file, name };
    }
    for (const f of files) if (f.signals.length) return { file: f.file, name: f.signals[0].name };
    return null;
  }

  function selectRun(k) {
    state.run = Math.max(0, Math.min(rec.runs.length - 1, k));
    runSelect.value = String(state.run);
    const r = run();
    slider.max = String(r.time.length - 1);
    const fmax = typicalForce(r);
    state.forceScale = fmax > 0 ? 0.03 / fmax : 0;
    state.signal = defaultSignal();
    signalFilter.value = "";
    fillSignals();
    frameCamera();
    showModel(true);
    legend(fmax);
    pause();
    setFrame(0);
  }

  function legend(fmax) {
    const r = run();
    const parts = [];
    const sw = (color, text) => `<span class="sw" style="background:${color}"></span>${text}`;
    if (r.model !== null) {
      const v = visuals[r.model];
      if (v && v.parts.length) parts.push(`${v.source}`);
      else parts.push(sw(COLORS.link, "links"));
      parts.push(sw(COLORS.tip, "fingertips"));
      if (r.targets && r.targets.length) parts.push(sw(COLORS.target, "targets"));
      if (fmax > 0) parts.push(sw(COLORS.force, `contact force (30 mm = ${formatNumber(fmax)} N)`));
      if (r.object) parts.push(sw(r.object.kind === "knob" ? COLORS.knob : COLORS.object, r.object.kind));
      if (human) parts.push(sw(COLORS.human, `human keypoints (beside, \u00D7${formatNumber(human.placement.scale)})`));
    } else {
      parts.push("traces only");
    }
    $("legend").innerHTML = parts.join(" ");
    const v = r.model === null ? null : visuals[r.model];
    $("display-label").hidden = !(v && v.parts.length);
  }

  function play() {
    const r = run();
    if (state.frame >= r.time.length - 1) setFrame(0);
    state.playing = true;
    state.lastTick = null;
    playButton.textContent = "\u275A\u275A pause";
    requestAnimationFrame(tick);
  }
  function pause() {
    state.playing = false;
    playButton.textContent = "\u25B6 play";
  }
  function tick(now) {
    if (!state.playing) return;
    if (state.lastTick !== null) {
      const dt = Math.min(0.1, (now - state.lastTick) / 1000);
      state.playTime += dt * unitsPerSecond() * Number(speedSelect.value);
    }
    state.lastTick = now;
    const r = run();
    const end = r.time[r.time.length - 1];
    const i = frameAt(Math.min(state.playTime, end));
    if (i !== state.frame) {
      state.frame = i;
      render();
    }
    if (state.playTime >= end) {
      pause();
      return;
    }
    requestAnimationFrame(tick);
  }

  // --- controls
  $("title").textContent = rec.title;
  $("source").textContent = `${data.folder} \u00B7 ${rec.source}`;
  rec.runs.forEach((r, k) => {
    const o = document.createElement("option");
    o.value = String(k);
    o.textContent = r.label;
    runSelect.appendChild(o);
  });
  runSelect.addEventListener("change", () => selectRun(Number(runSelect.value)));
  slider.addEventListener("input", () => {
    pause();
    setFrame(Number(slider.value));
  });
  playButton.addEventListener("click", () => (state.playing ? pause() : play()));
  signalFilter.addEventListener("input", fillSignals);
  displaySelect.addEventListener("change", () => {
    if (hand) hand.setDisplay(displaySelect.value);
    drawView();
  });
  signalSelect.addEventListener("change", () => {
    const [file, name] = JSON.parse(signalSelect.value);
    state.signal = { file, name };
    drawTrace();
  });
  window.addEventListener("keydown", (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== "range") return;
    if (e.target instanceof HTMLSelectElement) return;
    if (e.key === " ") { e.preventDefault(); state.playing ? pause() : play(); }
    else if (e.key === "ArrowRight") { e.preventDefault(); pause(); setFrame(state.frame + 1); }
    else if (e.key === "ArrowLeft") { e.preventDefault(); pause(); setFrame(state.frame - 1); }
  });

  // --- mouse: orbit, pan, zoom
  let drag = null;
  sceneCanvas.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
    sceneCanvas.setPointerCapture(e.pointerId);
    sceneCanvas.classList.add("dragging");
  });
  sceneCanvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) camera.pan(dx, dy, sceneCanvas.clientHeight);
    else camera.orbit(dx, dy);
    drawView();
  });
  const endDrag = () => {
    drag = null;
    sceneCanvas.classList.remove("dragging");
  };
  sceneCanvas.addEventListener("pointerup", endDrag);
  sceneCanvas.addEventListener("pointercancel", endDrag);
  sceneCanvas.addEventListener("contextmenu", (e) => e.preventDefault());
  sceneCanvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    camera.zoom(Math.exp(e.deltaY * 0.0012));
    drawView();
  }, { passive: false });
  sceneCanvas.addEventListener("dblclick", () => {
    camera.reset();
    drawView();
  });
  window.addEventListener("resize", render);

  // --- for tests and the console
  window.dexhandViewer = {
    runs: () => rec.runs.map((r) => r.label),
    selectRun,
    run: () => state.run,
    frameCount: () => run().time.length,
    frame: () => state.frame,
    setFrame,
    time: () => run().time[state.frame],
    // joint origins and fingertip positions (world frame, m) the page computes for frame i
    geometry,
    // the human keypoints drawn for frame i (robot base frame, m), null without them
    human: (i) => (human ? human.frames[i] : null),
    frameStatus: (i) => frameStatus[i] || null,
    signals: () => (data.traces[state.run] || []).flatMap((f) => f.signals.map((s) => s.name)),
    signal: () => (state.signal ? state.signal.name : null),
    selectSignal(name) {
      for (const f of data.traces[state.run] || []) {
        if (f.signals.some((s) => s.name === name)) {
          state.signal = { file: f.file, name };
          fillSignals();
          drawTrace();
          return true;
        }
      }
      return false;
    },
    sceneStats: () => state.sceneStats,
    // {loaded, total, failed}: the mesh files (also in document.body.dataset.meshes)
    meshes: () => ({ loaded: meshes.loaded(), total: meshes.total, failed: meshes.failed, seconds: meshes.seconds, status: meshes.status }),
    display(mode) {
      displaySelect.value = mode;
      displaySelect.dispatchEvent(new Event("change"));
      return hand ? hand.display : null;
    },
    plotStats: () => state.plotStats,
    camera,
    play,
    pause,
    playing: () => state.playing,
  };

  // a link can open a run at a frame: viewer.html#run=1&frame=250
  const hash = new URLSearchParams(location.hash.slice(1));
  selectRun(Number(hash.get("run")) || 0);
  if (hash.has("frame")) setFrame(Number(hash.get("frame")) || 0);
  if (hash.has("display")) window.dexhandViewer.display(hash.get("display"));

  // what was left out of the visuals, and why
  $("notes").textContent = (data.notes || []).join("\n");
  $("notes").hidden = !(data.notes || []).length;

  // the meshes: the stick figure until they are in, then the parts; the signal for tests
  const used = usedMeshes(visuals);
  meshes.load(used).then(() => {
    for (const f of meshes.failed) console.error(`mesh ${f.name}: ${f.error}`);
    showModel(true);
    drawView();
    document.body.dataset.meshes = `${meshes.loaded()}/${meshes.total}`;
  });
})();
