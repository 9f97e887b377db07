// amcf serve: the page. One session per tab; the server tracks, this page draws.
"use strict";

const $ = (id) => document.getElementById(id);
const canvas = $("canvas");
const ctx = canvas.getContext("2d");
const timeline = $("timeline");

const state = {
  session: null,      // the server's session info
  targets: new Map(), // id -> {results: per frame (index frame-1) or null, status}
  current: 1,         // the selected target: the one Track, the timeline and the .txt export use
  frame: 1,           // the frame shown
  image: null,        // the shown frame's image
  playing: false,
  follow: false,      // show each frame as it is tracked
  drawn: null,        // the box being drawn, image coordinates
  events: null,
  loading: false,
  wanted: null,
};

function showError(msg) { $("error").textContent = msg || ""; }

async function api(method, url, body) {
  const opts = { method, headers: {} };
  if (body !== undefined) {
    opts.headers["Content-Type"] = "application/json";
    opts.body = JSON.stringify(body);
  }
  const r = await fetch(url, opts);
  if (!r.ok) {
    let msg = r.status + " " + r.statusText;
    try { msg = (await r.json()).error || msg; } catch (_) { /* not JSON */ }
    throw new Error(msg);
  }
  return r.status === 204 ? null : r.json();
}

// ---- opening a source ------------------------------------------------------------------

async function browse(path) {
  try {
    const b = await api("GET", "/api/browse?path=" + encodeURIComponent(path));
    const crumbs = $("crumbs");
    crumbs.textContent = "";
    const parts = b.path ? b.path.split("/") : [];
    const root = document.createElement("span");
    root.textContent = "root";
    root.onclick = () => browse("");
    crumbs.append(root);
    parts.forEach((p, i) => {
      crumbs.append(" / ");
      const s = document.createElement("span");
      s.textContent = p;
      s.onclick = () => browse(parts.slice(0, i + 1).join("/"));
      crumbs.append(s);
    });
    const list = $("browser");
    list.textContent = "";
    for (const e of b.entries) {
      const li = document.createElement("li");
      li.className = "entry " + e.kind;
      li.dataset.path = e.path;
      li.dataset.kind = e.kind;
      li.textContent = e.name;
      li.onclick = () => (e.kind === "folder" ? browse(e.path) : open(e.path));
      list.append(li);
    }
    showError("");
  } catch (err) { showError(err.message); }
}

async function open(path) {
  try { useSession(await api("POST", "/api/sessions", { path })); }
  catch (err) { showError(err.message); }
}

$("upload").onchange = async () => {
  const file = $("upload").files[0];
  if (!file) return;
  $("upload-progress").textContent = "uploading " + file.name + "...";
  try {
    const r = await fetch("/api/upload?name=" + encodeURIComponent(file.name), { method: "PUT", body: file });
    const body = await r.json();
    if (!r.ok) throw new Error(body.error || r.statusText);
    $("upload-progress").textContent = "";
    useSession(body);
  } catch (err) {
    $("upload-progress").textContent = "";
    showError(err.message);
  }
};

function useSession(s) {
  if (state.session) api("DELETE", "/api/sessions/" + state.session.id).catch(() => {});
  if (state.events) state.events.close();
  state.session = s;
  state.targets = new Map();
  for (const t of s.targets) state.targets.set(t.id, { results: t.results.slice(), status: t.status });
  state.current = s.targets.length ? s.targets[0].id : 1;
  state.frame = 1;
  state.drawn = null;
  $("source-name").textContent = s.name + " — " + s.frames + " frames, " + s.width + "×" + s.height;
  $("controls").hidden = false;
  $("player").hidden = false;
  $("progress-row").hidden = false;
  $("scrub").max = s.frames;
  $("scrub").value = 1;
  canvas.width = s.width;
  canvas.height = s.height;
  const gt = s.groundtruth && s.groundtruth[0];
  $("box").value = gt ? gt.join(",") : "";
  setExportLinks();
  state.events = new EventSource("/api/sessions/" + s.id + "/events");
  state.events.addEventListener("results", (ev) => onResults(JSON.parse(ev.data)));
  showError("");
  showFrame(1);
  updateTargets();
  updateStatus();
}

function setExportLinks() {
  if (!state.session) return;
  const base = "/api/sessions/" + state.session.id + "/export?format=";
  $("export-txt").href = base + "txt&target=" + state.current;
  $("export-txt").download = state.session.name + "_target" + state.current + ".txt";
  $("export-csv").href = base + "csv";
  $("export-json").href = base + "json";
}

function target(id) {
  if (!state.targets.has(id)) state.targets.set(id, { results: [], status: null });
  return state.targets.get(id);
}

function current() { return state.targets.get(state.current) || { results: [], status: null }; }

const TARGET_COLOURS = ["#3fb8e8", "#ff7f50", "#b388ff", "#ffd54f", "#4dd0e1", "#f06292", "#aed581", "#90a4ae"];
function colourOf(id) { return TARGET_COLOURS[(id - 1) % TARGET_COLOURS.length]; }

function updateTargets() {
  const list = $("targets");
  list.textContent = "";
  const ids = [...new Set([...state.targets.keys(), state.current])].sort((a, b) => a - b);
  for (const id of ids) {
    const t = state.targets.get(id);
    const li = document.createElement("li");
    li.dataset.target = id;
    if (id === state.current) li.className = "selected";
    const sw = document.createElement("span");
    sw.className = "swatch";
    sw.style.background = colourOf(id);
    const label = document.createElement("span");
    const st = t && t.status;
    label.textContent = "target " + id + (st ? (st.running ? " — tracking" : " — " + st.tracked + " frames") : " — draw its box");
    li.append(sw, label);
    if (t) {
      const rm = document.createElement("button");
      rm.className = "remove";
      rm.textContent = "×";
      rm.title = "remove target " + id;
      rm.onclick = async (ev) => {
        ev.stopPropagation();
        try { await api("DELETE", "/api/sessions/" + state.session.id + "/targets/" + id); }
        catch (err) { showError(err.message); }
      };
      li.append(rm);
    }
    li.onclick = () => selectTarget(id);
    list.append(li);
  }
}

function selectTarget(id) {
  state.current = id;
  state.drawn = null;
  const r = current().results[state.frame - 1];
  if (r) $("box").value = r.bbox.map((v) => +v.toFixed(2)).join(",");
  setExportLinks();
  updateTargets();
  updateStatus();
  draw();
}

$("new-target").onclick = () => {
  if (!state.session) return;
  const ids = [...state.targets.keys(), state.current];
  selectTarget(Math.max(...ids) + 1);
  $("box").value = "";
};

// ---- results as they stream in -----------------------------------------------------------

function onResults(msg) {
  for (const id of msg.removed) state.targets.delete(id);
  for (const c of msg.changes) {
    const t = target(c.target);
    while (t.results.length < c.frame) t.results.push(null);
    t.results[c.frame - 1] = c.result;
  }
  for (const [id, st] of Object.entries(msg.targets)) {
    target(Number(id)).status = st;
    if (st.error) showError("target " + id + ": " + st.error);
  }
  const st = current().status;
  if (state.follow) {
    const last = lastTracked();
    if (last && last !== state.frame) showFrame(last);
    if (!(st && st.running)) state.follow = false;
  } else {
    draw();
  }
  updateTargets();
  updateStatus();
}

function lastTracked() {
  const r = current().results;
  for (let i = r.length - 1; i >= 0; i--) if (r[i]) return i + 1;
  return 0;
}

function updateStatus() {
  const s = current().status || { tracked: 0, running: false, fps: 0 };
  const n = state.session ? state.session.frames : 1;
  $("progress").max = n;
  $("progress").value = s.tracked;
  $("status").textContent = s.running ? "tracking" : (s.tracked ? "done" : "idle");
  $("status").dataset.running = s.running ? "1" : "0";
  $("fps").textContent = s.fps ? s.fps.toFixed(0) + " FPS" : "";
  drawTimeline();
  showScores();
}

function showScores() {
  const done = current().results.filter((r) => r && r.iou !== null && r.iou !== undefined);
  if (!done.length) { $("scores").textContent = ""; return; }
  const mean = done.reduce((a, r) => a + r.iou, 0) / done.length;
  const p20 = done.filter((r) => r.centre_error <= 20).length / done.length;
  const s50 = done.filter((r) => r.iou > 0.5).length / done.length;
  $("scores").textContent = "against the ground truth on " + done.length + " frames: mean IoU " +
    mean.toFixed(3) + ", P@20 " + p20.toFixed(3) + ", success@0.5 " + s50.toFixed(3);
}

// ---- frames ----------------------------------------------------------------------------------

function showFrame(n) {
  if (!state.session) return;
  n = Math.max(1, Math.min(state.session.frames, n));
  state.wanted = n;
  if (state.loading) return; // the newest wanted frame loads when this one is done
  state.loading = true;
  const img = new Image();
  img.onload = () => {
    state.loading = false;
    state.image = img;
    state.frame = n;
    $("scrub").value = n;
    $("frame-label").textContent = n + " / " + state.session.frames;
    draw();
    if (state.wanted !== n) showFrame(state.wanted);
    else if (state.playing) setTimeout(() => step(), 33);
  };
  img.onerror = () => { state.loading = false; showError("cannot load frame " + n); };
  img.src = "/api/sessions/" + state.session.id + "/frames/" + n;
}

function step() {
  if (!state.playing) return;
  const st = current().status;
  const last = st && st.running ? lastTracked() : state.session.frames;
  if (state.frame >= last) {
    if (!(st && st.running)) setPlaying(false);
    else setTimeout(() => step(), 33);
    return;
  }
  showFrame(state.frame + 1);
}

function setPlaying(on) {
  state.playing = on;
  state.follow = false;
  $("play").textContent = on ? "Pause" : "Play";
  if (on) step();
}

$("play").onclick = () => setPlaying(!state.playing);
$("scrub").oninput = () => { setPlaying(false); showFrame(Number($("scrub").value)); };
document.addEventListener("keydown", (e) => {
  if (e.target.tagName === "INPUT" || !state.session) return;
  if (e.key === " ") { e.preventDefault(); setPlaying(!state.playing); }
  if (e.key === "ArrowRight") { setPlaying(false); showFrame(state.frame + 1); }
  if (e.key === "ArrowLeft") { setPlaying(false); showFrame(state.frame - 1); }
});

// ---- drawing -------------------------------------------------------------------------------

function strokeBox(b, color, dashed) {
  // b: [x, y, w, h], 1-based: pixel x covers [x-1, x) on the canvas.
  ctx.save();
  ctx.strokeStyle = color;
  ctx.lineWidth = Math.max(2, canvas.width / 400);
  if (dashed) ctx.setLineDash([6, 4]);
  ctx.strokeRect(b[0] - 1, b[1] - 1, b[2], b[3]);
  ctx.restore();
}

const STATE_COLOURS = { tracking: "#2e7d32", uncertain: "#f9a825", lost: "#c62828" };

function draw() {
  if (state.image) ctx.drawImage(state.image, 0, 0);
  const s = state.session;
  if (!s) return;
  const gt = s.groundtruth && s.groundtruth[state.frame - 1];
  if (gt) strokeBox(gt, "#7bd67b", true);
  const several = state.targets.size > 1;
  for (const [id, t] of state.targets) {
    const o = t.results[state.frame - 1];
    if (!o || id === state.current) continue;
    strokeBox(o.bbox, colourOf(id), o.state !== "tracking");
    if (several) label(o.bbox, String(id), colourOf(id));
  }
  const r = current().results[state.frame - 1];
  if (r) {
    strokeBox(r.bbox, r.state === "tracking" ? colourOf(state.current) : STATE_COLOURS[r.state]);
    if (several) label(r.bbox, String(state.current), colourOf(state.current));
    ctx.save();
    ctx.font = Math.max(14, canvas.width / 50) + "px sans-serif";
    ctx.fillStyle = "rgba(0,0,0,0.6)";
    ctx.fillRect(0, 0, canvas.width, Math.max(22, canvas.width / 36));
    ctx.fillStyle = "#fff";
    ctx.fillText("frame " + state.frame + "  confidence " + r.confidence.toFixed(2) + "  " + r.state +
      (r.iou !== null && r.iou !== undefined ? "  IoU " + r.iou.toFixed(2) : ""), 8, Math.max(16, canvas.width / 48));
    ctx.restore();
  }
  if (state.drawn) strokeBox(state.drawn, "#ff40ff", false);
}

function label(b, text, colour) {
  ctx.save();
  const px = Math.max(11, canvas.width / 60);
  ctx.font = px + "px sans-serif";
  ctx.fillStyle = colour;
  const w = ctx.measureText(text).width + 6;
  ctx.fillRect(b[0] - 1, Math.max(0, b[1] - 1 - px - 4), w, px + 4);
  ctx.fillStyle = "#000";
  ctx.fillText(text, b[0] + 2, Math.max(px, b[1] - 4));
  ctx.restore();
}

function imagePoint(ev) {
  const rect = canvas.getBoundingClientRect();
  return [(ev.clientX - rect.left) * canvas.width / rect.width, (ev.clientY - rect.top) * canvas.height / rect.height];
}

let dragFrom = null;
canvas.addEventListener("mousedown", (ev) => {
  if (!state.session) return;
  setPlaying(false);
  dragFrom = imagePoint(ev);
});
canvas.addEventListener("mousemove", (ev) => {
  if (!dragFrom) return;
  state.drawn = boxFrom(dragFrom, imagePoint(ev));
  draw();
});
canvas.addEventListener("mouseup", (ev) => {
  if (!dragFrom) return;
  const b = boxFrom(dragFrom, imagePoint(ev));
  dragFrom = null;
  if (b[2] >= 2 && b[3] >= 2) {
    state.drawn = b;
    $("box").value = b.join(",");
  }
  draw();
});

function boxFrom(a, b) {
  // Whole pixels: the edges snap to the nearest pixel boundaries; the box is 1-based.
  const x0 = Math.round(Math.min(a[0], b[0])), y0 = Math.round(Math.min(a[1], b[1]));
  const x1 = Math.round(Math.max(a[0], b[0])), y1 = Math.round(Math.max(a[1], b[1]));
  return [x0 + 1, y0 + 1, Math.max(1, x1 - x0), Math.max(1, y1 - y0)];
}

$("box").onchange = () => {
  const v = $("box").value.split(/[ ,]+/).map(Number);
  state.drawn = v.length === 4 && v.every(Number.isFinite) ? v : null;
  draw();
};

// ---- tracking ------------------------------------------------------------------------------

$("track").onclick = async () => {
  const v = $("box").value.split(/[ ,]+/).filter((t) => t).map(Number);
  if (v.length !== 4 || !v.every(Number.isFinite)) { showError("give the box as x,y,w,h (or draw it)"); return; }
  try {
    const all = await api("POST", "/api/sessions/" + state.session.id + "/track",
      { frame: state.frame, box: v, preset: $("preset").value, target: state.current });
    for (const [id, st] of Object.entries(all)) target(Number(id)).status = st;
    state.drawn = null;
    state.follow = true;
    state.playing = false;
    $("play").textContent = "Play";
    showError("");
    updateStatus();
  } catch (err) { showError(err.message); }
};

$("cancel").onclick = async () => {
  if (!state.session) return;
  try {
    const all = await api("POST", "/api/sessions/" + state.session.id + "/cancel?target=" + state.current);
    for (const [id, st] of Object.entries(all)) target(Number(id)).status = st;
    updateStatus();
  }
  catch (err) { showError(err.message); }
};

// The rendered exports take a while: fetched here, so that an error shows on the page.
for (const id of ["export-gif", "export-mp4"]) {
  $(id).onclick = async () => {
    if (!state.session) return;
    const fmt = $(id).dataset.format;
    $("render-progress").textContent = "rendering " + fmt.toUpperCase() + "...";
    try {
      const r = await fetch("/api/sessions/" + state.session.id + "/export?format=" + fmt);
      if (!r.ok) throw new Error((await r.json()).error || r.statusText);
      const a = document.createElement("a");
      a.href = URL.createObjectURL(await r.blob());
      a.download = state.session.name + "." + fmt;
      document.body.append(a);
      a.click();
      a.remove();
      $("render-progress").textContent = "";
      showError("");
    } catch (err) {
      $("render-progress").textContent = "";
      showError(err.message);
    }
  };
}

window.addEventListener("beforeunload", () => {
  if (state.session) fetch("/api/sessions/" + state.session.id, { method: "DELETE", keepalive: true });
});

// ---- timeline: confidence, state, IoU ------------------------------------------------------

function drawTimeline() {
  const t = timeline.getContext("2d");
  const W = timeline.width = timeline.clientWidth || 640, H = timeline.height;
  t.clearRect(0, 0, W, H);
  const s = state.session;
  if (!s) return;
  const n = s.frames;
  const x = (f) => (f - 0.5) * W / n;
  const results = current().results;
  for (let i = 0; i < results.length; i++) {
    const r = results[i];
    if (!r) continue;
    t.fillStyle = STATE_COLOURS[r.state];
    t.fillRect(x(i + 1) - W / n / 2, H - 6, Math.max(1, W / n), 6);
  }
  const line = (key, colour, scale = 1) => {
    t.strokeStyle = colour;
    t.beginPath();
    let pen = false;
    for (let i = 0; i < results.length; i++) {
      const r = results[i];
      const v = r && r[key] !== null && r[key] !== undefined ? r[key] / scale : null;
      if (v === null || v === undefined) { pen = false; continue; }
      const y = (H - 10) * (1 - Math.max(0, Math.min(1, v)));
      if (pen) t.lineTo(x(i + 1), y); else t.moveTo(x(i + 1), y);
      pen = true;
    }
    t.stroke();
  };
  line("confidence", "#3fb8e8");
  line("iou", "#7bd67b");
  line("centre_error", "#c08cff", 50);
  t.strokeStyle = "#fff";
  t.beginPath();
  t.moveTo(x(state.frame), 0);
  t.lineTo(x(state.frame), H);
  t.stroke();
}

timeline.addEventListener("click", (ev) => {
  if (!state.session) return;
  const rect = timeline.getBoundingClientRect();
  setPlaying(false);
  showFrame(Math.round((ev.clientX - rect.left) / rect.width * state.session.frames + 0.5));
});

browse("");
