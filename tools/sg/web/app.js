// sg web's page: follows /cell/<name>/api/stream (server-sent events) and
// shows the graph (drawn by Graphviz on the server), the watched conditions,
// sgd's status and the event timeline. It writes nothing to the cell.
"use strict";

const base = location.pathname.endsWith("/") ? location.pathname : location.pathname + "/";
const cellName = decodeURIComponent(base.split("/")[2] || "");
const $ = (id) => document.getElementById(id);
const kMaxRows = 2000;

// Every graph the page drew, in order (what the browser test reads):
// {event, run, facts: ["x rel y", ...], drawnAt: ms since navigation}.
const shown = [];
window.sgShown = shown;
window.sgFirstGraphAt = null;

const fact = (t) => (t[0] === t[2] ? `${t[0]} ${t[1]}` : `${t[0]} ${t[1]} ${t[2]}`);
const seconds = (t) => (typeof t === "number" ? t.toFixed(3) : String(t));

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  for (const c of children) e.append(c);
  return e;
}

// --- the graph: drawn at the next frame, the newest one only -------------------
let pendingGraph = null;
function showGraph(g) {
  pendingGraph = g;
  requestAnimationFrame(() => {
    if (pendingGraph === null) return;
    const graph = pendingGraph;
    pendingGraph = null;
    const box = $("graph");
    if (graph.svg) {
      box.innerHTML = graph.svg;
    } else {
      box.replaceChildren(el("p", { class: "empty" }, graph.svg_error || "no picture"));
    }
    box.dataset.event = String(graph.event_number);
    $("graph-title").textContent = `event ${graph.event_number}, t=${seconds(graph.t)} s, ${graph.triplets.length} triplets`;
    const entry = { event: graph.event_number, run: graph.run_id, facts: graph.triplets.map(fact).sort(), drawnAt: performance.now() };
    shown.push(entry);
    if (window.sgFirstGraphAt === null && graph.seen) window.sgFirstGraphAt = entry.drawnAt;
  });
}

// --- conditions -------------------------------------------------------------------
function showConditions(c) {
  const list = $("conditions");
  if (c.watches.length === 0) {
    list.replaceChildren(el("li", { class: "empty" }, "no watch in this cell"));
    return;
  }
  list.replaceChildren(
    ...c.watches.map((w) => {
      const li = el(
        "li",
        { class: w.holds ? "held" : "not-held", "data-name": w.name, "data-holds": String(w.holds) },
        el("span", { class: "mark" }, w.holds ? "\u2714 held" : "\u2718 not held"),
        el("b", {}, w.name),
        ": ",
        el("code", {}, w.condition),
      );
      li.title = `since event ${w.since_event_number} (${w.origin})`;
      if (!w.holds) li.append(el("pre", {}, w.explanation || "asking sgd why\u2026"));
      return li;
    }),
  );
}

// --- status -----------------------------------------------------------------------
function showStatus(s) {
  if (s.cycles === undefined) return;
  const rows = [
    ["sgd", `${s.host} pid ${s.pid}, up ${Math.round(s.uptime_s)} s`],
    ["step()", `p50 ${s.compute_p50_us} µs, p99 ${s.compute_p99_us} µs, max ${s.compute_max_us} µs (period ${s.period_us} µs)`],
    ["cycles", `${s.cycles}, ${s.overruns} overruns`],
    ["frames", `${s.frames_received} received, ${s.frames_lost} lost, ${s.frames_rejected} rejected`],
    ["input errors", String(s.input_errors) + (s.input_errors_by_reason.length ? " (" + s.input_errors_by_reason.map((e) => `${e.reason} ${e.count}`).join(", ") + ")" : "")],
    ["objects", `${s.objects}; ${s.objects_retired} retired, ${s.objects_removed} removed`],
    ["stale", s.stale_objects.length ? s.stale_objects.join(", ") : "none"],
    ["sources", s.sources.length ? s.sources.map((x) => `${x.name} (${x.frames} frames, ${x.age_s.toFixed(1)} s ago)`).join("; ") : "none"],
    ["triplet pool", `${s.pool_used} / ${s.pool_capacity}`],
    ["real time", s.realtime],
  ];
  $("status").replaceChildren(...rows.flatMap(([k, v]) => [el("dt", {}, k), el("dd", {}, v)]));
}

// --- connection ---------------------------------------------------------------------
function showConnection(up, why, label) {
  const badge = $("connection");
  badge.className = "badge " + (up ? "up" : "down");
  badge.textContent = label || (up ? "sgd up" : "sgd gone");
  const banner = $("banner");
  banner.hidden = up;
  if (!up) banner.textContent = why;
}

// --- the timeline -------------------------------------------------------------------
let lastSeq = 0;
const rows = [];
function matchesFilter(e) {
  const o = $("filter-object").value.trim(), r = $("filter-relation").value.trim();
  if (!o && !r) return true;
  return [...e.added, ...e.removed].some((t) => (!o || t[0] === o || t[2] === o) && (!r || t[1] === r));
}
function row(e) {
  const changes = el("td", { class: "changes" });
  for (const t of e.added) changes.append(el("span", { class: "add" }, "+ " + fact(t)));
  for (const t of e.removed) changes.append(el("span", { class: "del" }, "\u2212 " + fact(t)));
  const tr = el("tr", { "data-seq": String(e.seq), "data-event": String(e.event_number) },
                el("td", {}, String(e.event_number)), el("td", {}, seconds(e.t)), changes);
  tr.hidden = !matchesFilter(e);
  tr.sgEvent = e;
  return tr;
}
function addEvents(list) {
  const body = $("timeline").tBodies[0];
  const fresh = list.filter((e) => e.seq > lastSeq);
  if (fresh.length === 0) return;
  body.querySelector("tr.newest")?.classList.remove("newest");
  for (const e of fresh) {
    const tr = row(e);
    body.prepend(tr);
    rows.push(tr);
    lastSeq = e.seq;
  }
  body.firstElementChild.classList.add("newest");
  while (rows.length > kMaxRows) rows.shift().remove();
}
function refilter() {
  for (const tr of rows) tr.hidden = !matchesFilter(tr.sgEvent);
}
$("filter-object").addEventListener("input", refilter);
$("filter-relation").addEventListener("input", refilter);

// --- the stream ---------------------------------------------------------------------
function apply(u) {
  if (u.graph) showGraph(u.graph);
  if (u.events) {
    addEvents(u.events.events);
    $("timeline-count").textContent = `${rows.length} kept here; ${u.events.total} since sg web started`;
  }
  if (u.conditions) showConditions(u.conditions);
  if (u.status) showStatus(u.status);
  if (u.connection) {
    const c = u.connection;
    const age = c.status_age_s === null ? "never" : `${c.status_age_s.toFixed(0)} s ago`;
    showConnection(c.connected, `sgd is not answering for cell ${c.cell} (its last status: ${age}). ` +
      "The page shows what it had, and follows sgd again when it is back.");
  }
}

document.title = `sg web: ${cellName}`;
$("cell").textContent = cellName;
$("where").textContent = location.host;
const stream = new EventSource(base + "api/stream");
stream.onmessage = (m) => apply(JSON.parse(m.data));
stream.onerror = () => showConnection(false, "The page lost sg web; it reconnects by itself.", "sg web gone");
stream.onopen = () => $("connection").textContent === "sg web gone" && showConnection(false, "", "connecting");
