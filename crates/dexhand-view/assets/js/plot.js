"use strict";
// The trace plot: one signal against its time column, axes with round ticks, gaps where a
// value is missing (null), a cursor at the current time, and for a joint's angle the joint's
// limits as dashed lines.

// Round tick positions covering [lo, hi] (about `count` of them).
function niceTicks(lo, hi, count) {
  const span = hi - lo;
  const raw = span / Math.max(1, count);
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
  const ticks = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
    ticks.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  }
  return ticks;
}

function formatNumber(v) {
  if (v === null || !Number.isFinite(v)) return "n/a";
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(2);
  return String(Number(v.toPrecision(4)));
}

// Value of the series at time t: the last sample at or before t (null before the first).
function valueAt(time, values, t) {
  let lo = 0;
  let hi = time.length - 1;
  if (hi < 0 || t < time[0]) return null;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (time[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  return values[lo];
}

// Draws `series` = {name, time, values, unit, limits ([lower, upper] or null)} with a cursor
// at `cursor`; returns {points, cursorX, value, limits (the limit lines drawn)}.
function drawPlot(ctx, width, height, series, cursor) {
  ctx.fillStyle = "#ffffff";
  ctx.fillRect(0, 0, width, height);
  const stats = { points: 0, cursorX: null, value: null, limits: 0 };
  if (!series) {
    ctx.fillStyle = "#6a7280";
    ctx.font = "13px system-ui, sans-serif";
    ctx.fillText("no traces recorded for this run", 16, 28);
    return stats;
  }
  const m = { left: 62, right: 14, top: 22, bottom: 34 };
  const w = Math.max(10, width - m.left - m.right);
  const h = Math.max(10, height - m.top - m.bottom);
  const t = series.time;
  const y = series.values;
  let t0 = t[0];
  let t1 = t[t.length - 1];
  if (!(t1 > t0)) { t0 -= 0.5; t1 += 0.5; }
  let y0 = Infinity;
  let y1 = -Infinity;
  for (const v of y) {
    if (v !== null && Number.isFinite(v)) { y0 = Math.min(y0, v); y1 = Math.max(y1, v); }
  }
  const limits = (series.limits || []).filter((v) => v !== null && Number.isFinite(v));
  for (const v of limits) { y0 = Math.min(y0, v); y1 = Math.max(y1, v); }
  if (!Number.isFinite(y0)) { y0 = -1; y1 = 1; }
  if (y1 - y0 < 1e-12 * Math.max(1, Math.abs(y0))) {
    const pad = Math.abs(y0) > 0 ? Math.abs(y0) * 0.1 : 1;
    y0 -= pad; y1 += pad;
  } else {
    const pad = (y1 - y0) * 0.06;
    y0 -= pad; y1 += pad;
  }
  const X = (v) => m.left + ((v - t0) / (t1 - t0)) * w;
  const Y = (v) => m.top + (1 - (v - y0) / (y1 - y0)) * h;

  // grid, ticks, labels
  ctx.font = "11px system-ui, sans-serif";
  ctx.strokeStyle = "#e6e8ec";
  ctx.fillStyle = "#4b5563";
  ctx.lineWidth = 1;
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  for (const v of niceTicks(y0, y1, Math.max(2, Math.floor(h / 40)))) {
    ctx.beginPath(); ctx.moveTo(m.left, Y(v)); ctx.lineTo(m.left + w, Y(v)); ctx.stroke();
    ctx.fillText(formatNumber(v), m.left - 6, Y(v));
  }
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  for (const v of niceTicks(t0, t1, Math.max(2, Math.floor(w / 80)))) {
    ctx.beginPath(); ctx.moveTo(X(v), m.top); ctx.lineTo(X(v), m.top + h); ctx.stroke();
    ctx.fillText(formatNumber(v), X(v), m.top + h + 4);
  }
  ctx.strokeStyle = "#9aa1ab";
  ctx.strokeRect(m.left, m.top, w, h);
  ctx.textAlign = "left";
  ctx.fillStyle = "#1d2430";
  ctx.font = "12px system-ui, sans-serif";
  ctx.fillText(series.name, m.left, 4);
  ctx.textAlign = "right";
  ctx.fillStyle = "#6a7280";
  ctx.fillText(series.unit, m.left + w, m.top + h + 18);

  // the signal, broken where a value is missing, over the limits
  ctx.save();
  ctx.beginPath();
  ctx.rect(m.left, m.top, w, h);
  ctx.clip();
  ctx.strokeStyle = "#8a94a3";
  ctx.lineWidth = 1.2;
  ctx.setLineDash([6, 4]);
  for (const v of limits) {
    ctx.beginPath(); ctx.moveTo(m.left, Y(v)); ctx.lineTo(m.left + w, Y(v)); ctx.stroke();
    stats.limits++;
  }
  ctx.setLineDash([]);
  ctx.strokeStyle = "#2563eb";
  ctx.lineWidth = 1.6;
  ctx.beginPath();
  let pen = false;
  for (let i = 0; i < t.length; i++) {
    const v = y[i];
    if (v === null || !Number.isFinite(v)) { pen = false; continue; }
    if (pen) ctx.lineTo(X(t[i]), Y(v));
    else ctx.moveTo(X(t[i]), Y(v));
    pen = true;
    stats.points++;
  }
  ctx.stroke();
  if (stats.points === 1) {
    const i = y.findIndex((v) => v !== null && Number.isFinite(v));
    ctx.fillStyle = "#2563eb";
    ctx.beginPath(); ctx.arc(X(t[i]), Y(y[i]), 3, 0, 2 * Math.PI); ctx.fill();
  }
  ctx.restore();

  // the cursor
  if (cursor !== null && Number.isFinite(cursor)) {
    const cx = X(Math.max(t0, Math.min(t1, cursor)));
    ctx.strokeStyle = "#d62839";
    ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(cx, m.top); ctx.lineTo(cx, m.top + h); ctx.stroke();
    const v = valueAt(t, y, cursor);
    if (v !== null && Number.isFinite(v)) {
      ctx.fillStyle = "#d62839";
      ctx.beginPath(); ctx.arc(cx, Y(v), 3.5, 0, 2 * Math.PI); ctx.fill();
    }
    stats.cursorX = cx;
    stats.value = v;
  }
  return stats;
}
