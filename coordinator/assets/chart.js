// moorfarm dashboard charts: a small dependency-free canvas plotter (lines and
// scatter with axes, ticks and a legend), plus the page behaviours (live progress,
// trace viewer, training curves, predict form). Served at /assets/chart.js; no CDN.
"use strict";

const MF_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf"];

function mfTicks(lo, hi, n) {
  const span = hi - lo || Math.abs(hi) || 1;
  const raw = span / n;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || raw;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(v);
  return out;
}

function mfRange(values) {
  let lo = Infinity, hi = -Infinity;
  for (const v of values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!Number.isFinite(lo)) return [0, 1];
  const pad = (hi - lo) * 0.06 || Math.abs(hi) * 0.06 || 1;
  return [lo - pad, hi + pad];
}

// series: [{name, points: [[x, y], ...], style: "line"|"markers"|"reference"}]
function mfPlot(canvas, series, opts) {
  opts = opts || {};
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height;
  const m = { l: 62, r: 12, t: opts.title ? 24 : 10, b: 40 };
  ctx.clearRect(0, 0, w, h);
  ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, h);
  const xs = [], ys = [];
  for (const s of series) for (const p of s.points) { xs.push(p[0]); ys.push(p[1]); }
  const [x0, x1] = opts.xrange || mfRange(xs);
  const [y0, y1] = opts.yrange || mfRange(ys);
  const X = (x) => m.l + ((x - x0) / (x1 - x0 || 1)) * (w - m.l - m.r);
  const Y = (y) => h - m.b - ((y - y0) / (y1 - y0 || 1)) * (h - m.t - m.b);
  ctx.font = "11px sans-serif"; ctx.fillStyle = "#333"; ctx.strokeStyle = "#ddd"; ctx.lineWidth = 1;
  for (const t of mfTicks(x0, x1, 6)) {
    ctx.beginPath(); ctx.moveTo(X(t), m.t); ctx.lineTo(X(t), h - m.b); ctx.stroke();
    ctx.textAlign = "center"; ctx.fillText(+t.toPrecision(6), X(t), h - m.b + 14);
  }
  for (const t of mfTicks(y0, y1, 5)) {
    ctx.beginPath(); ctx.moveTo(m.l, Y(t)); ctx.lineTo(w - m.r, Y(t)); ctx.stroke();
    ctx.textAlign = "right"; ctx.fillText(+t.toPrecision(6), m.l - 4, Y(t) + 4);
  }
  ctx.strokeStyle = "#333"; ctx.strokeRect(m.l, m.t, w - m.l - m.r, h - m.t - m.b);
  ctx.textAlign = "center";
  if (opts.xlabel) ctx.fillText(opts.xlabel, (m.l + w - m.r) / 2, h - 6);
  if (opts.title) { ctx.font = "bold 12px sans-serif"; ctx.fillText(opts.title, w / 2, 15); ctx.font = "11px sans-serif"; }
  if (opts.ylabel) {
    ctx.save(); ctx.translate(12, (m.t + h - m.b) / 2); ctx.rotate(-Math.PI / 2);
    ctx.fillText(opts.ylabel, 0, 0); ctx.restore();
  }
  let k = 0, legendY = m.t + 12;
  for (const s of series) {
    const colour = s.style === "reference" ? "#888" : MF_COLOURS[k++ % MF_COLOURS.length];
    ctx.strokeStyle = colour; ctx.fillStyle = colour; ctx.lineWidth = s.style === "reference" ? 1 : 1.6;
    if (s.style === "markers") {
      for (const p of s.points) { ctx.beginPath(); ctx.arc(X(p[0]), Y(p[1]), 3, 0, 2 * Math.PI); ctx.fill(); }
    } else {
      ctx.beginPath();
      let pen = false;
      for (const p of s.points) {
        if (!Number.isFinite(p[1])) { pen = false; continue; }
        if (pen) ctx.lineTo(X(p[0]), Y(p[1])); else { ctx.moveTo(X(p[0]), Y(p[1])); pen = true; }
      }
      ctx.stroke();
    }
    if (series.length > 1 && s.name) {
      ctx.fillRect(w - m.r - 110, legendY - 7, 10, 3);
      ctx.fillStyle = "#222"; ctx.textAlign = "left"; ctx.fillText(s.name, w - m.r - 96, legendY - 2);
      legendY += 14;
    }
  }
}

async function mfJson(url) {
  const r = await fetch(url, { credentials: "same-origin" });
  if (!r.ok) throw new Error(url + ": " + r.status);
  return r.json();
}

// Live campaign progress: elements with data-field="done|failed|queued|leased|total|throughput|eta".
function mfLiveCampaign(id) {
  const tick = async () => {
    try {
      const c = await mfJson("/v1/campaigns/" + id);
      const v = { done: c.counts.done, failed: c.counts.failed, queued: c.counts.queued,
        leased: c.counts.leased, total: c.counts.done + c.counts.failed + c.counts.queued + c.counts.leased,
        throughput: c.throughput_cases_per_s.toFixed(2), eta: c.eta_s == null ? "—" : c.eta_s.toFixed(0) + " s",
        hydro: c.hydro_error ? c.hydro + ": " + c.hydro_error : c.hydro };
      for (const el of document.querySelectorAll("[data-field]")) {
        if (el.dataset.field in v) el.textContent = v[el.dataset.field];
      }
      const bar = document.getElementById("progress");
      if (bar) { bar.max = v.total; bar.value = v.done + v.failed; }
    } catch (e) { /* keep the last numbers */ }
  };
  setInterval(tick, 2000);
}

// Cancel or delete the campaign from its page, with the admin token typed into the form.
function mfCampaignAdmin() {
  const form = document.getElementById("campaign-admin");
  if (!form) return;
  const id = form.dataset.campaign;
  const out = document.getElementById("campaign-admin-result");
  const send = async (method, path, confirmText) => {
    const token = document.getElementById("admin-token").value.trim();
    if (!token) { out.textContent = "type the admin token first"; return; }
    if (!window.confirm(confirmText)) return;
    const r = await fetch(path, { method, headers: { Authorization: "Bearer " + token } });
    if (r.ok) {
      out.textContent = method === "DELETE" ? "deleted" : "cancelled: " + (await r.json()).cases_ended + " cases ended";
      if (method === "DELETE") window.location.href = "/";
    } else {
      const e = await r.json().catch(() => ({ reason: r.status }));
      out.textContent = "refused: " + e.reason;
    }
  };
  document.getElementById("campaign-cancel").addEventListener("click", () =>
    send("POST", "/v1/campaigns/" + id + "/cancel", "Cancel campaign " + id + "? Its queued and running cases end."));
  document.getElementById("campaign-delete").addEventListener("click", () =>
    send("DELETE", "/v1/campaigns/" + id, "Delete campaign " + id + " with its traces and training runs?"));
}
document.addEventListener("DOMContentLoaded", mfCampaignAdmin);

// The 9 channels of a case, one canvas each.
async function mfTrace(id) {
  const t = await mfJson("/v1/cases/" + id + "/trace?format=json");
  const names = ["surge [m]", "sway [m]", "heave [m]", "roll [deg]", "pitch [deg]", "yaw [deg]", "T1 [kN]", "T2 [kN]", "T3 [kN]"];
  const box = document.getElementById("trace");
  const stride = Math.max(1, Math.ceil(t.channels[0].length / 2000));
  t.channels.forEach((ch, c) => {
    const canvas = document.createElement("canvas");
    canvas.width = 380; canvas.height = 220; canvas.dataset.channel = c;
    box.appendChild(canvas);
    const scale = c >= 6 ? 1e-3 : 1;
    const pts = [];
    for (let i = 0; i < ch.length; i += stride) pts.push([i * t.dt_s, ch[i] * scale]);
    mfPlot(canvas, [{ name: names[c], points: pts, style: "line" }], { title: names[c], xlabel: "t [s]" });
  });
  box.dataset.ready = "1";
}

// Live training curves, metrics and the predicted-vs-actual plot of a run.
function mfTraining(id) {
  // The history arrives a page at a time, each poll asking only for the epochs after
  // the last one it has.
  const h = [];
  const draw = async () => {
    const r = await mfJson("/v1/training-runs/" + id);
    document.getElementById("run-status").textContent =
      r.status + (r.status === "running" && r.phase ? " — " + r.phase : "");
    document.getElementById("run-epoch").textContent = r.epoch;
    for (;;) {
      const last = h.length ? h[h.length - 1].epoch : 0;
      const page = await mfJson("/v1/training-runs/" + id + "/history?after_epoch=" + last);
      h.push(...page);
      if (page.length < 10000) break;
    }
    const log = (v) => (v > 0 ? Math.log10(v) : NaN);
    mfPlot(document.getElementById("history"), [
      { name: "training", points: h.map((e) => [e.epoch, log(e.train_loss)]), style: "line" },
      { name: "validation", points: h.map((e) => [e.epoch, log(e.validation_loss)]), style: "line" },
    ], { title: "training history", xlabel: "epoch", ylabel: "log10 MSE [%²]" });
    if (r.status === "done") {
      const p = await mfJson("/v1/training-runs/" + id + "/predictions");
      for (let l = 0; l < 3; l++) {
        const pts = p.map((q) => [q.actual_percent[l], q.predicted_percent[l]]);
        const hi = Math.max(1, ...pts.flat());
        mfPlot(document.getElementById("lhs-" + l), [
          { name: "LHS cases", points: pts, style: "markers" },
          { name: "ideal", points: [[0, 0], [hi, hi]], style: "reference" },
        ], { title: "line " + (l + 1), xlabel: "actual [%]", ylabel: "predicted [%]" });
      }
      return true;
    }
    return false;
  };
  const loop = async () => { let done = false; try { done = await draw(); } catch (e) {} if (!done) setTimeout(loop, 2000); };
  loop();
  const form = document.getElementById("predict-form");
  if (form) form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const file = document.getElementById("predict-file").files[0];
    const out = document.getElementById("predict-result");
    if (!file) { out.textContent = "choose a trace file first"; return; }
    const json = file.name.endsWith(".json");
    const offsets = document.getElementById("tension-offsets");
    const query = offsets && offsets.value.trim() ? "?tension_offset_kn=" + encodeURIComponent(offsets.value.trim()) : "";
    const r = await fetch("/v1/models/" + id + "/predict" + query, { method: "POST", credentials: "same-origin",
      headers: { "Content-Type": json ? "application/json" : "application/x-moorfarm-trace" }, body: await file.arrayBuffer() });
    const body = await r.json();
    out.textContent = r.ok ? mfPredictionText(body) : "error: " + body.reason;
  });
  // A commissioned identifier: each commissioning record's offsets from the API,
  // averaged into the platform's baseline, which the predictions then take.
  const baseline = document.getElementById("baseline-button");
  if (baseline) baseline.addEventListener("click", async () => {
    const files = Array.from(document.getElementById("baseline-files").files);
    const out = document.getElementById("baseline-result");
    if (files.length === 0) { out.textContent = "choose the commissioning records first"; return; }
    const sums = [];
    for (const file of files) {
      const json = file.name.endsWith(".json");
      const r = await fetch("/v1/models/" + id + "/baseline", { method: "POST", credentials: "same-origin",
        headers: { "Content-Type": json ? "application/json" : "application/x-moorfarm-trace" }, body: await file.arrayBuffer() });
      const body = await r.json();
      if (!r.ok) { out.textContent = file.name + ": " + body.reason; return; }
      body.tension_offset_kn.forEach((v, l) => { sums[l] = (sums[l] || 0) + v; });
    }
    const mean = sums.map((v) => (v / files.length).toFixed(2));
    document.getElementById("tension-offsets").value = mean.join(",");
    out.textContent = "mean of " + files.length + " record(s)";
  });
}

// A prediction in words: per line the reduction, and where the model gives them its
// 90 % interval and probability of damage; the verdict; the out-of-distribution flag.
function mfPredictionText(p) {
  const lines = p.percent.map((v, l) => {
    let t = "line " + (l + 1) + ": " + v.toFixed(1) + " %";
    if (p.lower && p.upper) t += " (90 %: " + p.lower[l].toFixed(1) + " … " + p.upper[l].toFixed(1) + ")";
    if (p.p_damaged) t += ", P(damaged) " + p.p_damaged[l].toFixed(3);
    return t;
  });
  let text = lines.join("   ");
  if (p.verdict) {
    text += p.verdict.state === "intact"
      ? " — verdict: intact (probability " + p.verdict.probability.toFixed(3) + ")"
      : " — verdict: line(s) " + p.verdict.lines.join(", ") + " damaged (probability " + p.verdict.probability.toFixed(3) + ")";
  }
  if (p.out_of_distribution) text += " — out of distribution (score " + p.ood_score.toFixed(2) + "): unlike the training records";
  return text;
}
