#!/usr/bin/env python3
"""Generated demonstrations for evaluating `sg segment` and `sg learn`.

A scene is a random pick-and-place sequence over N objects (cubes mostly,
some cones; one gripper) in the thesis cell, deterministic from its seed. It
is written twice:

- a scenario TOML for `sg-sim` (docs/SCENARIOS.md), and
- a ground-truth JSON: per pick-and-place its true start and end time, the
  held object, the objects it touches and its true effects, as `sg segment
  --format json` reports them (docs/DEMONSTRATION.md, "Segmentation").

Layout. Objects stand on the table on a grid of 0.15 m pitch (the shipped
thesis scenes keep objects at least 0.15 m apart), each jittered by up to
+-25 mm in x and y, so that two footprints never overlap (centres >= 0.10 m
apart, a cube's footprint is at most 0.071 m across) and a MuJoCo finger pad
(at most 48 mm from the grasped centre) never touches a neighbour. The grid
has more cells than objects; the empty ones are the free table spots. Every
spot lies within REACH_M of the cell's origin. Nothing is yawed or tilted.

Each pick-and-place: the gripper moves over the object (at a height that
clears everything on the table by 0.1 m), down to its centre, waits, closes,
waits, lifts, moves over the target -- the table at a free spot, or the top
of a cube with nothing on it (towers, up to MAX_TOWER objects high) --,
lowers the object (the last 30 mm slowly) until its bottom rests exactly on
the target's top or the table, waits, opens, lifts clear and waits longer
than the cell's settle time. It never picks an object with something on top
of it and never places on a cone (nothing is on top of a cone, the cell's
predicate table) nor back where the object already stood.

Run it alone to write one scene: `generate_scenes.py --seed 7 --objects 12
--out-dir /tmp/scene7` (see --help); `evaluate.py` imports it.
"""

from __future__ import annotations

import argparse
import json
import math
import random
import sys
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
DEFAULT_CELL = REPO / "config" / "thesis_cell.toml"

PITCH_M = 0.15          # grid pitch on the table
JITTER_M = 0.025        # each spot jittered by up to this in x and y
REACH_M = 0.8           # every spot within this of the cell's origin (horizontally)
MAX_TOWER = 5           # objects in one tower at most
CONE_FRACTION = 0.2     # about one object in five is a cone (at least one)
P_ONTO_CUBE = 0.75      # chance that a step's target is a cube's top (when one is free), for an object on the table
P_ONTO_CUBE_FROM_CUBE = 0.5  # the same, for an object taken off a cube
CLEARANCE_M = 0.10      # a carried object's bottom clears every top by this
SLOW_M = 0.03           # the last 30 mm of a placement are slow
V_XY = 0.25             # m/s, horizontal moves
V_Z = 0.15              # m/s, vertical moves
V_SLOW = 0.05           # m/s, the last 30 mm of a placement
MIN_MOVE_S = 0.5
TICK_MS = 10            # every step starts on a 10 ms boundary (a frame at 100 Hz)


@dataclass
class Cell:
    """What the generator needs of the cell config."""

    path: Path
    settle_ms: float = 500.0   # [segment] settle_ms (docs/DEMONSTRATION.md)
    flicker_ms: float = 100.0  # [segment] flicker_ms
    dwell_ms: float = 50.0     # the longest [dwell] (docs/SEMANTICS.md "Dwell")
    heights: dict = field(default_factory=dict)  # type -> height (m)
    table_z: float = 0.0


def load_cell(path: Path = DEFAULT_CELL) -> Cell:
    with open(path, "rb") as f:
        cfg = tomllib.load(f)
    cell = Cell(path=Path(path).resolve())
    seg = cfg.get("segment", {})
    cell.settle_ms = float(seg.get("settle_ms", 500))
    cell.flicker_ms = float(seg.get("flicker_ms", 100))
    dwell = cfg.get("dwell", {})
    cell.dwell_ms = max([float(v) for v in dwell.values()] + [0.0])
    for name, t in cfg.get("types", {}).items():
        shape = t.get("shape", name)
        if shape == "cube":
            cell.heights[name] = float(t["edge_m"])
        elif shape == "cone":
            cell.heights[name] = float(t["height_m"])
    for needed in ("cube", "cone"):
        if needed not in cell.heights:
            raise ValueError(f"{path}: the generator needs a type '{needed}' (shape {needed})")
    return cell


@dataclass
class Obj:
    id: str
    type: str
    x: float
    y: float
    z: float                 # centre
    h: float                 # height
    support: str | None = None  # the object it rests on; None: the table
    spot: int = -1           # the grid cell of its tower

    @property
    def top(self) -> float:
        return self.z + self.h / 2


def fmt(v: float) -> str:
    """A number as TOML, short and exact enough (1e-6 m)."""
    s = f"{v:.6f}".rstrip("0").rstrip(".")
    return "0.0" if s in ("-0", "0") else (s if "." in s else s + ".0")


def seconds(ms: int) -> str:
    return f"{ms // 1000}.{ms % 1000:03d}"


def duration_ms(distance: float, speed: float, minimum: float = MIN_MOVE_S) -> int:
    s = max(minimum, distance / speed)
    return int(math.ceil(s * 1000 / TICK_MS - 1e-9)) * TICK_MS


# --- the derived semantics of the thesis cell (docs/SEMANTICS.md) -----------

def graph(objs: dict[str, Obj], held: str | None = None) -> set[tuple[str, str, str]]:
    """The objects' triplets in a state with nothing moving (gripper excluded).

    upright: every generated object stays upright; on_top_of(a, b): a rests
    on b; the plugin `derived`: blocked(b) when something is on top of b,
    stacked(a) when a is on top of something and not blocked, graspable(a)
    when a is neither blocked nor held, held(a) when a gripper holds it.
    """
    g: set[tuple[str, str, str]] = set()
    under = {o.support for o in objs.values() if o.support is not None}
    for o in objs.values():
        g.add((o.id, "upright", o.id))
        if o.support is not None:
            g.add((o.id, "on_top_of", o.support))
        blocked = o.id in under
        if blocked:
            g.add((o.id, "blocked", o.id))
        if o.support is not None and not blocked:
            g.add((o.id, "stacked", o.id))
        if not blocked and o.id != held:
            g.add((o.id, "graspable", o.id))
        if o.id == held:
            g.add((o.id, "held", o.id))
    return g


def effects(before: set, after: set, objects: set[str]) -> tuple[list, list]:
    """The triplets between `objects` added and deleted, as segment.cpp's
    close() restricts them: both subject and object among the action's
    objects (an attribute: its subject), the gripper never among them."""
    ours = lambda t: t[0] in objects and t[2] in objects  # noqa: E731
    added = sorted(t for t in after - before if ours(t))
    deleted = sorted(t for t in before - after if ours(t))
    return [list(t) for t in added], [list(t) for t in deleted]


# --- the generator ---------------------------------------------------------

def generate(seed: int, n_objects: int, cell: Cell | None = None, n_actions: int | None = None,
             cell_ref: str | None = None) -> tuple[str, dict]:
    """One scene: (scenario TOML text, ground truth as a dict).

    `cell_ref` is the scenario's `cell` value (default: the cell's absolute
    path). `n_actions` defaults to the number of objects.
    """
    if n_objects < 2:
        raise ValueError("a scene needs at least 2 objects")
    cell = cell or load_cell()
    rng = random.Random(seed)
    n_actions = n_objects if n_actions is None else n_actions
    hcube, hcone = cell.heights["cube"], cell.heights["cone"]
    tz = cell.table_z

    # The grid: more cells than objects, centred on the origin.
    n_cells = n_objects + max(3, (n_objects + 1) // 2)
    cols = math.ceil(math.sqrt(n_cells))
    rows = math.ceil(n_cells / cols)
    centres = [((c - (cols - 1) / 2) * PITCH_M, (r - (rows - 1) / 2) * PITCH_M)
               for r in range(rows) for c in range(cols)]
    for (cx, cy) in centres:
        if math.hypot(abs(cx) + JITTER_M, abs(cy) + JITTER_M) > REACH_M:
            raise ValueError(f"{n_objects} objects do not fit within reach ({REACH_M} m) on a {cols}x{rows} grid")

    def jittered(k: int) -> tuple[float, float]:
        cx, cy = centres[k]
        return (round(cx + rng.uniform(-JITTER_M, JITTER_M), 4), round(cy + rng.uniform(-JITTER_M, JITTER_M), 4))

    n_cones = max(1, round(CONE_FRACTION * n_objects))
    types = ["cone"] * n_cones + ["cube"] * (n_objects - n_cones)
    rng.shuffle(types)
    spots = rng.sample(range(len(centres)), n_objects)
    objs: dict[str, Obj] = {}
    counts = {"cube": 0, "cone": 0}
    order: list[str] = []
    for t, k in zip(types, spots):
        counts[t] += 1
        oid = f"{t}_{counts[t]}"
        x, y = jittered(k)
        h = hcube if t == "cube" else hcone
        objs[oid] = Obj(oid, t, x, y, tz + h / 2, h, None, k)
        order.append(oid)
    initial = {oid: (o.x, o.y, o.z) for oid, o in objs.items()}

    half_span = (rows - 1) / 2 * PITCH_M
    gx, gy, gz = 0.0, -(half_span + PITCH_M), tz + 0.3
    gripper_start = (gx, gy, gz)

    steps: list[dict] = []
    t_ms = 0
    truth_actions: list[dict] = []
    hold_ms = max(500, int(10 * cell.dwell_ms))          # before an open: the placement's dwell, 10 times over
    grasp_wait_ms = 300                                   # at the object's centre, before the close
    after_close_ms = 500                                  # closed, before the lift
    between_ms = max(1000, int(2 * cell.settle_ms))       # after the lift clear: longer than the settle time

    def add(step: dict, dur_ms: int = 0) -> None:
        nonlocal t_ms
        steps.append(step)
        t_ms += dur_ms

    def move(x: float, y: float, z: float, speed: float, label: str, minimum: float = MIN_MOVE_S) -> None:
        nonlocal gx, gy, gz
        d = math.dist((gx, gy, gz), (x, y, z))
        ms = duration_ms(d, speed, minimum)
        add({"action": "move", "label": label, "p": [x, y, z], "duration": ms}, ms)
        gx, gy, gz = x, y, z

    def wait(ms: int, label: str | None = None) -> None:
        s = {"action": "wait", "duration": ms}
        if label:
            s["label"] = label
        add(s, ms)

    def hover(exclude: str | None = None, carried_h: float = 0.0) -> float:
        tops = [o.top for o in objs.values() if o.id != exclude] + [tz]
        return round(max(tops) + CLEARANCE_M + carried_h / 2 + 0.02, 4)

    def on_top(o: Obj) -> list[Obj]:
        return [p for p in objs.values() if p.support == o.id]

    def tower_size(o: Obj) -> int:
        n = 1
        while o.support is not None:
            o = objs[o.support]
            n += 1
        return n

    wait(1000, "the initial state")
    for k in range(n_actions):
        free = [o for o in objs.values() if not on_top(o)]
        x = rng.choice(sorted(free, key=lambda o: o.id))
        occupied = {o.spot for o in objs.values() if o.id != x.id}
        free_spots = [s for s in range(len(centres)) if s not in occupied and s != x.spot]
        tops = [o for o in free if o.type == "cube" and o.id != x.id and o.id != x.support and tower_size(o) < MAX_TOWER]
        p_cube = P_ONTO_CUBE if x.support is None else P_ONTO_CUBE_FROM_CUBE
        onto_cube = bool(tops) and (not free_spots or rng.random() < p_cube)
        target = rng.choice(sorted(tops, key=lambda o: o.id)) if onto_cube else None
        if target is None:
            spot = rng.choice(free_spots)
            tx, ty = jittered(spot)
            rest_z = tz + x.h / 2
        else:
            spot = target.spot
            tx, ty = target.x, target.y
            rest_z = round(target.top + x.h / 2, 6)

        before = graph(objs)
        support_before = x.support
        touched = {x.id} | ({x.support} if x.support else set()) | ({target.id} if target else set())

        label = f"{k + 1}: {x.id}"
        move(x.x, x.y, hover(), V_XY, f"{label}: over it")
        move(x.x, x.y, x.z, V_Z, f"{label}: down to its centre")
        wait(grasp_wait_ms)
        t_close = t_ms
        add({"action": "close", "label": f"{label}: grasp"})
        wait(after_close_ms)
        h = hover(exclude=x.id, carried_h=x.h)
        move(x.x, x.y, h, V_Z, f"{label}: lift")
        move(tx, ty, h, V_XY, f"{label}: over {target.id if target else 'a free spot'}")
        move(tx, ty, round(rest_z + SLOW_M, 6), V_Z, f"{label}: lower")
        onto = f"{target.id}'s top" if target else "the table"
        move(tx, ty, rest_z, V_SLOW, f"{label}: its bottom onto {onto}", minimum=0.0)
        wait(hold_ms)
        t_open = t_ms
        add({"action": "open", "label": f"{label}: release"})
        # The world after: x where it was put.
        x.x, x.y, x.z = tx, ty, rest_z
        x.support = target.id if target else None
        x.spot = spot
        move(tx, ty, hover(), V_Z, f"{label}: lift clear")
        wait(between_ms)
        after = graph(objs)
        added, deleted = effects(before, after, touched)
        src = "table" if support_before is None else ("cube_on_cube" if objs[support_before].support else "cube_on_table")
        dst = "table" if target is None else ("cube_on_cube" if target.support else "cube_on_table")
        truth_actions.append({
            "index": k + 1,
            # The true boundary is the one `sg segment` defines (docs/DEMONSTRATION.md): an action
            # starts at its first graph change and ends at its last. The first is the close: holding
            # has no dwell ([dwell] holding = 0, the flag is exact) and the tool point is already at
            # the object's centre, so holding(g, x) and held(x) come in the close's own frame. The
            # last is the open: holding goes with the flag, at once, and with it held(x) (graspable(x)
            # comes back); the placement's on_top_of (dwell 50 ms) appeared during the wait before
            # the open (hold_ms >= 10 x the dwell), and lifting an open gripper clear changes nothing.
            # So the truth is the close step's and the open step's times; at noise 0 the kinematic
            # player gives exactly these (boundary errors 0), and the +-0.1 s tolerance covers a
            # dwell's delay (0.05 s) of a change that comes late under noise or physics.
            "start": seconds(t_close),
            "end": seconds(t_open),
            "held": x.id,
            "held_type": x.type,
            "from": support_before,
            "to": target.id if target else None,
            "source": src,
            "target": dst,
            "objects": sorted(touched),
            "added": added,
            "deleted": deleted,
        })
    move(gripper_start[0], gripper_start[1], hover(), V_XY, "park")
    wait(1000, "the final state")

    toml = scenario_toml(seed, n_objects, n_actions, cell_ref or str(cell.path), objs, order, initial,
                         gripper_start, steps, cell)
    truth = {
        "seed": seed,
        "n_objects": n_objects,
        "n_actions": n_actions,
        "cell": str(cell.path),
        "settle_ms": cell.settle_ms,
        "flicker_ms": cell.flicker_ms,
        "dwell_ms": cell.dwell_ms,
        "duration": seconds(t_ms),
        "objects": [{"id": oid, "type": objs[oid].type, "p": list(initial[oid])} for oid in order],
        "actions": truth_actions,
    }
    return toml, truth


def scenario_toml(seed, n_objects, n_actions, cell_ref, objs, order, initial, gripper_start, steps, cell) -> str:
    out = [
        f"# Generated by tests/demonstration/eval/generate_scenes.py --seed {seed} --objects {n_objects}"
        f" --actions {n_actions}",
        "# A random pick-and-place sequence; its ground truth is in the JSON beside this file.",
        "",
        "[scenario]",
        f'name = "generated_{seed}_{n_objects}"',
        f'description = "{n_actions} random pick-and-places over {n_objects} objects (seed {seed})"',
        f"cell = {json.dumps(cell_ref)}",
        "rate_hz = 100",
        f"table_z = {fmt(cell.table_z)}",
        "",
        "[[object]]",
        'id = "gripper_1"',
        'type = "gripper"',
        f"p = [{', '.join(fmt(v) for v in gripper_start)}]",
        "closed = false",
    ]
    for oid in order:
        x, y, z = initial[oid]
        out += ["", "[[object]]", f'id = "{oid}"', f'type = "{objs[oid].type}"', f"p = [{fmt(x)}, {fmt(y)}, {fmt(z)}]"]
    for s in steps:
        out += ["", "[[step]]", f'action = "{s["action"]}"']
        if "label" in s:
            out.append(f"label = {json.dumps(s['label'])}")
        if "p" in s:
            out.append(f"p = [{', '.join(fmt(v) for v in s['p'])}]")
        if "duration" in s:
            out.append(f"duration = {seconds(s['duration'])}")
    return "\n".join(out) + "\n"


def write_scene(seed: int, n_objects: int, out_dir: Path, cell: Cell | None = None,
                n_actions: int | None = None) -> tuple[Path, Path]:
    """Writes scene_<seed>_<n>.toml and scene_<seed>_<n>.truth.json into out_dir."""
    out_dir.mkdir(parents=True, exist_ok=True)
    toml, truth = generate(seed, n_objects, cell, n_actions)
    scenario = out_dir / f"scene_{seed}_{n_objects}.toml"
    truth_path = out_dir / f"scene_{seed}_{n_objects}.truth.json"
    scenario.write_text(toml)
    truth_path.write_text(json.dumps(truth, indent=1) + "\n")
    return scenario, truth_path


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0] + " Writes one scene: a scenario TOML and its ground truth.",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seed", type=int, required=True, help="the scene's seed (an integer >= 0)")
    p.add_argument("--objects", type=int, required=True, help="number of objects, 5..30 (2..40 accepted)")
    p.add_argument("--actions", type=int, default=None, help="pick-and-places (default: the number of objects)")
    p.add_argument("--cell", type=Path, default=DEFAULT_CELL, help="the cell config (default: config/thesis_cell.toml)")
    p.add_argument("--out-dir", type=Path, required=True, help="where scene_SEED_N.toml and scene_SEED_N.truth.json go")
    a = p.parse_args(argv)
    if a.seed < 0:
        p.error("--seed: expected an integer >= 0")
    if not 2 <= a.objects <= 40:
        p.error("--objects: expected 2..40")
    if a.actions is not None and a.actions < 1:
        p.error("--actions: expected an integer >= 1")
    try:
        cell = load_cell(a.cell)
    except (OSError, ValueError, tomllib.TOMLDecodeError, KeyError) as e:
        print(f"generate_scenes.py: {a.cell}: {e}", file=sys.stderr)
        return 2
    scenario, truth = write_scene(a.seed, a.objects, a.out_dir, cell, a.actions)
    print(f"{scenario}\n{truth}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
