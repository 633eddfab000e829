// delta-bt viewer: the tree of a run (live over server-sent events, or a replayed log) and its
// 3D scene (meshcat, in the frame on the right). Snapshot schema: README, "Watching a run".
"use strict";

const GLYPHS = { RUNNING: "▶", SUCCESS: "✔", FAILURE: "✘", INVALID: "·" };
const $ = (id) => document.getElementById(id);

const view = {
  info: null,
  pending: null,        // newest snapshot not drawn yet (drawing is coalesced to animation frames)
  frame: 0,
  structure: "",        // the ids of the tree drawn; a new tree (replanning) is drawn anew
  rows: new Map(),      // id -> row element
  folded: new Map(),    // id -> folded by the user (true/false)
  statuses: new Map(),  // id -> status drawn last
  atoms: new Set(),     // /plan/state atoms drawn last
  received: 0,
  statusChanges: 0,
  seen: new Set(),      // every status any row has shown
  ended: false,
  last: null,
};

function el(tag, cls, text) {
  const node = document.createElement(tag);
  if (cls) node.className = cls;
  if (text !== undefined) node.textContent = text;
  return node;
}

function setConnection(text) { $("connection").textContent = text; }

function schedule(snapshot) {
  view.pending = snapshot;
  if (!view.frame) {
    view.frame = requestAnimationFrame(() => {
      view.frame = 0;
      const next = view.pending;
      view.pending = null;
      if (next) draw(next);
    });
  }
}

// -- tree ------------------------------------------------------------------------------------
function isAction(snapshot, node) {
  const first = node.children && node.children[0];
  return node.kind === "sequence" && first && (snapshot.behaviours[first] || {}).kind === "guard";
}

function buildTree(snapshot) {
  const tree = $("tree");
  tree.replaceChildren();
  view.rows.clear();
  const walk = (id, depth, parentId) => {
    const node = snapshot.behaviours[id];
    if (!node) return;
    const row = el("div", "row");
    row.dataset.id = id;
    row.dataset.name = node.name;
    row.dataset.parent = parentId || "";
    row.dataset.action = isAction(snapshot, node) ? "1" : "";
    row.style.paddingLeft = `${8 + depth * 16}px`;
    const fold = el("span", "fold", node.children.length ? "▾" : "");
    fold.addEventListener("click", () => {
      view.folded.set(id, !isFolded(id));
      if (view.last) applyFolding(view.last);
    });
    row.append(fold, el("span", "glyph"), el("span", "name", node.name), el("span", "feedback"));
    row.title = `${node.data.Type}` + (node.data.Blackboard ? `\nblackboard: ${node.data.Blackboard.join(", ")}` : "");
    row.setAttribute("role", "treeitem");
    tree.append(row);
    view.rows.set(id, row);
    for (const child of node.children) walk(child, depth + 1, id);
  };
  walk(snapshot.root, 0, null);
}

function isFolded(id) {
  if (view.folded.has(id)) return view.folded.get(id);
  const row = view.rows.get(id);
  if (!row || !row.dataset.action || !$("auto-fold").checked) return false;
  return row.dataset.status === "SUCCESS" && !row.classList.contains("on-path");
}

function applyFolding(snapshot) {
  for (const [id, row] of view.rows) {
    let parent = row.dataset.parent, hidden = false;
    while (parent) {
      if (isFolded(parent)) { hidden = true; break; }
      parent = view.rows.get(parent).dataset.parent;
    }
    row.classList.toggle("hidden", hidden);
    const node = snapshot.behaviours[id];
    if (node && node.children.length) row.querySelector(".fold").textContent = isFolded(id) ? "▸" : "▾";
  }
}

function drawTree(snapshot) {
  const structure = snapshot.root + ":" + Object.keys(snapshot.behaviours).join(",");
  if (structure !== view.structure) {
    buildTree(snapshot);
    view.structure = structure;
    view.statuses.clear();
  }
  const path = new Set(snapshot.running_path || []);
  let runningLeaf = null;
  for (const [id, row] of view.rows) {
    const node = snapshot.behaviours[id];
    const previous = view.statuses.get(id);
    if (previous !== undefined && previous !== node.status) view.statusChanges += 1;
    view.statuses.set(id, node.status);
    view.seen.add(node.status);
    row.className = `row status-${node.status} kind-${node.kind}` + (path.has(id) ? " on-path" : "") +
      (node.children.length ? "" : " leaf");
    row.dataset.status = node.status;
    row.querySelector(".glyph").textContent = GLYPHS[node.status] || "?";
    const feedback = node.data.Feedback || "";
    row.querySelector(".feedback").textContent = feedback ? `— ${feedback}` : "";
    if (path.has(id) && !node.children.some((c) => path.has(c))) runningLeaf = row;
  }
  applyFolding(snapshot);
  if (runningLeaf && runningLeaf !== view.runningLeaf) runningLeaf.scrollIntoView({ block: "nearest" });
  view.runningLeaf = runningLeaf;
}

// -- panels ----------------------------------------------------------------------------------
function kv(pairs) {
  const box = el("div", "kv");
  for (const [k, v] of pairs) box.append(el("span", "k", k), el("span", "v", v));
  return box;
}

function drawAction(snapshot) {
  const box = $("action");
  const a = snapshot.action;
  box.replaceChildren();
  box.className = a ? "" : "empty";
  if (!a) { box.textContent = "none"; return; }
  box.append(el("div", "action-name", `${a.name}(${a.args.join(", ")})`));
  const params = Object.entries(a.parameters).map(([k, v]) => [k, v]);
  const since = Math.max(0, snapshot.t - a.since_t);
  box.append(kv([["status", a.status], ["phase", a.phase || "–"], ["attempt", `${a.attempt + 1} of ${a.attempts}`],
    ["for", `${since.toFixed(1)} s (since tick ${a.since_tick})`], ...params, ["feedback", a.feedback || "–"]]));
}

function formatValue(value) {
  return typeof value === "string" ? value : JSON.stringify(value);
}

function drawBlackboard(snapshot) {
  const box = $("blackboard");
  const data = (snapshot.blackboard || {}).data || {};
  box.replaceChildren();
  box.className = Object.keys(data).length ? "" : "empty";
  const atomsNow = new Set();
  for (const [key, value] of Object.entries(data)) {
    box.append(el("div", "k", key));
    if (Array.isArray(value) && value.every(Array.isArray)) {
      const chips = el("div", "chips");
      for (const atom of value) {
        const text = `(${atom.join(" ")})`;
        atomsNow.add(text);
        chips.append(el("span", "chip" + (view.atoms.size && !view.atoms.has(text) ? " new" : ""), text));
      }
      box.append(chips);
    } else {
      box.append(el("div", "v", formatValue(value)));
    }
  }
  view.atoms = atomsNow;
}

function drawObjects(snapshot) {
  const box = $("objects");
  const scene = snapshot.scene;
  box.replaceChildren();
  if (!scene) { box.className = "empty"; box.textContent = "no scene in this run"; return; }
  box.className = "";
  box.append(kv([["holding", scene.held || "nothing"], ["gripper", `${(scene.gripper_width * 1000).toFixed(1)} mm`]]));
  const table = el("table", "objects");
  const head = el("tr");
  for (const h of ["object", "estimated", "error"]) head.append(el("th", "", h));
  table.append(head);
  // The truth is only in a live simulated run (never in a log): without it, errors are unknown.
  const known = scene.truth || Object.fromEntries(Object.keys(scene.estimated).map((n) => [n, null]));
  for (const [name, truth] of Object.entries(known)) {
    const est = scene.estimated[name];
    const row = el("tr");
    let error = truth ? "–" : "no truth";
    if (name === scene.held && scene.held_in_tool) {
      // in the hand: its saved estimate is where it was picked, not where it is; say where it is held
      const p = scene.held_in_tool.position.map((v) => (v * 1000).toFixed(0));
      error = `in the gripper at (${p.join(", ")}) mm of the tool`;
    } else if (est && truth) {
      const d = est.position.map((v, i) => v - truth.position[i]);
      error = `${(Math.hypot(...d) * 1000).toFixed(1)} mm`;
    }
    const liquid = truth && truth.liquid ? ` (${truth.liquid.ml.toFixed(0)} mL ${truth.liquid.color})` : "";
    row.append(el("td", "", name + (truth && truth.upright === false ? " (toppled)" : "") + liquid),
      el("td", "", est ? "yes" : "not yet"), el("td", "", error));
    table.append(row);
  }
  box.append(table);
}

function drawFailures(snapshot) {
  const box = $("failures");
  box.replaceChildren();
  const items = [...(snapshot.failures || [])];
  for (const node of Object.values(snapshot.behaviours)) {
    if (node.status === "FAILURE" && !node.children.some((c) => snapshot.behaviours[c].status === "FAILURE")) {
      const text = `${node.name}: ${node.data.Feedback || "failed"}`;
      if (!items.some((i) => i.includes(text))) items.push(text);
    }
  }
  box.className = items.length ? "" : "empty";
  if (!items.length) { box.textContent = "none"; return; }
  for (const item of items) box.append(el("div", "failure-item", item));
}

function draw(snapshot) {
  view.last = snapshot;
  // the run's verdict (the task check the command reports) once it has one; the tree's status before
  const badge = $("run-status");
  const verdict = snapshot.verdict;
  const status = verdict ? (verdict.success ? "SUCCESS" : "FAILURE") : snapshot.status;
  badge.textContent = verdict && verdict.interrupted ? "INTERRUPTED"
    : verdict && !verdict.success && verdict.failure ? `FAILED at ${verdict.failure.node}` : status;
  badge.dataset.status = status;
  badge.className = `badge status status-${status}`;
  if (verdict && verdict.failure) badge.title = verdict.failure.reason;
  else if (snapshot.status !== "RUNNING" && snapshot.feedback) badge.title = snapshot.feedback;
  $("clock").textContent = `tick ${snapshot.tick} · ${snapshot.t.toFixed(2)} s` +
    (snapshot.replans ? ` · ${snapshot.replans} replan(s)` : "");
  drawTree(snapshot);
  drawAction(snapshot);
  drawBlackboard(snapshot);
  drawObjects(snapshot);
  drawFailures(snapshot);
  const stats = $("stats");
  stats.dataset.received = String(view.received);
  stats.dataset.statusChanges = String(view.statusChanges);
  stats.dataset.seen = [...view.seen].sort().join(" ");
  stats.textContent = `snapshots ${view.received} · status changes ${view.statusChanges}`;
}

// -- live ------------------------------------------------------------------------------------
function live() {
  const events = new EventSource("events");
  events.onopen = () => setConnection("live");
  events.onmessage = (e) => { view.received += 1; schedule(JSON.parse(e.data)); };
  events.addEventListener("end", () => {
    view.ended = true;
    events.close();
    setConnection("run over: the viewer has stopped");
    document.body.dataset.ended = "1";
  });
  events.onerror = () => { if (!view.ended) setConnection("connection lost, retrying…"); };
}

// -- replay ----------------------------------------------------------------------------------
const replay = { entries: [], index: 0, playing: false, timer: 0, inFlight: false, wanted: null };

async function seek(index) {
  index = Math.max(0, Math.min(replay.entries.length - 1, index));
  replay.index = index;
  $("scrubber").value = String(index);
  const e = replay.entries[index];
  $("position").textContent = `${index + 1}/${replay.entries.length} · tick ${e.tick} · ${e.t.toFixed(2)} s` +
    (e.failed.length ? ` · failed: ${e.failed.join(", ")}` : e.action ? ` · ${e.action}` : "");
  if (replay.inFlight) { replay.wanted = index; return; }
  replay.inFlight = true;
  try {
    const answer = await fetch(`api/snapshot?index=${index}`);
    view.received += 1;
    schedule(await answer.json());
  } finally {
    replay.inFlight = false;
    if (replay.wanted !== null) { const next = replay.wanted; replay.wanted = null; seek(next); }
  }
}

function failureIndices() { return replay.entries.flatMap((e, i) => (e.failed.length ? [i] : [])); }

function jumpFailure(direction) {
  const marks = failureIndices();
  const target = direction > 0 ? marks.find((i) => i > replay.index) : [...marks].reverse().find((i) => i < replay.index);
  if (target !== undefined) { pause(); seek(target); }
}

function pause() {
  replay.playing = false;
  clearTimeout(replay.timer);
  $("play").textContent = "play";
}

function play() {
  if (replay.index >= replay.entries.length - 1) seek(0);
  replay.playing = true;
  $("play").textContent = "pause";
  const step = () => {
    if (!replay.playing) return;
    if (replay.index >= replay.entries.length - 1) { pause(); return; }
    const dt = replay.entries[replay.index + 1].t - replay.entries[replay.index].t;
    seek(replay.index + 1);
    replay.timer = setTimeout(step, Math.max(10, (dt * 1000) / Number($("speed").value)));
  };
  step();
}

async function setupReplay() {
  const timeline = await (await fetch("api/timeline")).json();
  replay.entries = timeline.entries;
  $("timeline").hidden = false;
  const scrubber = $("scrubber");
  scrubber.max = String(timeline.count - 1);
  scrubber.addEventListener("input", () => { pause(); seek(Number(scrubber.value)); });
  const markers = $("markers");
  for (const i of failureIndices()) {
    const mark = el("div", "marker");
    mark.style.left = `${(100 * i) / Math.max(1, timeline.count - 1)}%`;
    mark.title = replay.entries[i].failed.join(", ");
    markers.append(mark);
  }
  $("first").onclick = () => { pause(); seek(0); };
  $("last").onclick = () => { pause(); seek(replay.entries.length - 1); };
  $("step-back").onclick = () => { pause(); seek(replay.index - 1); };
  $("step-forward").onclick = () => { pause(); seek(replay.index + 1); };
  $("prev-failure").onclick = () => jumpFailure(-1);
  $("next-failure").onclick = () => jumpFailure(1);
  $("play").onclick = () => (replay.playing ? pause() : play());
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "SELECT") return;
    if (e.key === " ") { e.preventDefault(); $("play").click(); }
    else if (e.key === "ArrowLeft") { e.preventDefault(); e.shiftKey ? jumpFailure(-1) : $("step-back").click(); }
    else if (e.key === "ArrowRight") { e.preventDefault(); e.shiftKey ? jumpFailure(1) : $("step-forward").click(); }
    else if (e.key === "Home") $("first").click();
    else if (e.key === "End") $("last").click();
  });
  setConnection(timeline.truncated ? "replay (the log's last line was cut off)" : "replay");
  await seek(0);
}

// -- start -----------------------------------------------------------------------------------
async function start() {
  const info = await (await fetch("api/info")).json();
  view.info = info;
  $("mode").textContent = info.mode;
  $("title").textContent = info.title || "";
  document.title = `delta-bt ${info.mode}: ${info.title || ""}`;
  const frame = $("scene");
  if (info.meshcat_port) {
    frame.src = `http://${location.hostname}:${info.meshcat_port}/static/`;
  } else {
    frame.hidden = true;
    const note = $("scene-note");
    note.hidden = false;
    note.textContent = "no 3D scene for this run";
  }
  $("auto-fold").addEventListener("change", () => { if (view.last) applyFolding(view.last); });
  if (info.mode === "replay") await setupReplay(); else live();
}

start();
