#!/usr/bin/env python3
"""Evaluates `sg segment` and `sg learn` on generated demonstrations.

For each generated scene (generate_scenes.py) x noise level x backend: plays
the scene with sg-sim, cuts its log with `sg segment --format json`, and
scores the cut against the scene's ground truth:

- boundaries: a true action is matched to a found one when both its start
  and its end are within the tolerance (+-0.1 s), one to one; precision =
  matched / found, recall = matched / true, F1;
- effects, over the matched actions: the triplets added and deleted (signed)
  found against the true ones, precision and recall (summed over actions).

Then `sg learn` over all the scenes of one noise level and backend, and its
operators against the hand-written ones of reference_operators.toml: each
learned operator is matched (one to one) to the reference operator whose
effects it shares most, under the best renaming of its variables; the
literals of the preconditions and of the effects are scored (precision over
the learned operators, recall over the reference operators that the scenes'
true actions instantiate; an unmatched learned operator counts all its
literals as wrong, an unmatched reference all its literals as missed).

Output: a progress line per scene on stderr; a markdown table on stdout (or
JSON with --json). Exit 0; 1 when a run (sg-sim, sg segment, sg learn)
fails; 2 on bad options; 3 when the check (--check, implied by --quick)
fails: boundary F1 or effect recall below 1.0 at noise 0.
"""

from __future__ import annotations

import argparse
import concurrent.futures as futures
import itertools
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
from dataclasses import dataclass, field
from decimal import Decimal
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.dont_write_bytecode = True  # no __pycache__ beside the sources
import generate_scenes as gen  # noqa: E402

REPO = gen.REPO
EXIT_RUN_FAILED, EXIT_BAD_OPTIONS, EXIT_CHECK_FAILED = 1, 2, 3


class RunFailed(Exception):
    pass


# --- options ----------------------------------------------------------------

@dataclass(frozen=True)
class Noise:
    pos_mm: float
    rot_deg: float

    @property
    def label(self) -> str:
        if self.pos_mm == 0 and self.rot_deg == 0:
            return "0"
        return f"{self.pos_mm:g} mm / {self.rot_deg:g}°"

    @property
    def is_zero(self) -> bool:
        return self.pos_mm == 0 and self.rot_deg == 0


def parse_range(text: str, what: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", text)
    if not m:
        raise argparse.ArgumentTypeError(f"expected N or MIN-MAX, got '{text}'")
    lo = int(m.group(1))
    hi = int(m.group(2)) if m.group(2) else lo
    if not 2 <= lo <= hi <= 40:
        raise argparse.ArgumentTypeError(f"expected 2 <= MIN <= MAX <= 40, got '{text}'")
    return lo, hi


def parse_noise(text: str) -> list[Noise]:
    out = []
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"([0-9]*\.?[0-9]+)(?:\s*/\s*([0-9]*\.?[0-9]+))?", part)
        if not m:
            raise argparse.ArgumentTypeError(
                f"expected a list of MM/DEG (position sigma in mm / rotation sigma in degrees), e.g. "
                f"0/0,1/0.5,3/1.5; got '{part}'")
        pos = float(m.group(1))
        rot = float(m.group(2)) if m.group(2) is not None else (0.0 if pos == 0 else None)
        if rot is None:
            raise argparse.ArgumentTypeError(f"'{part}' needs its rotation too: MM/DEG, e.g. {part}/0.5")
        if pos > 50 or rot > 45:
            raise argparse.ArgumentTypeError(f"'{part}' is beyond 50 mm / 45 degrees")
        out.append(Noise(pos, rot))
    if len(set(out)) != len(out):
        raise argparse.ArgumentTypeError("a level is given twice")
    return out


def parse_backends(text: str) -> list[str]:
    out = [b.strip() for b in text.split(",") if b.strip()]
    for b in out:
        if b not in ("kinematic", "mujoco"):
            raise argparse.ArgumentTypeError(f"unknown backend '{b}'; expected kinematic, mujoco")
    if not out or len(set(out)) != len(out):
        raise argparse.ArgumentTypeError("expected a list of distinct backends: kinematic,mujoco")
    return out


def parse_seeds(text: str) -> list[int]:
    try:
        out = [int(s) for s in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected integers >= 0, comma-separated; got '{text}'")
    if any(s < 0 for s in out) or len(set(out)) != len(out):
        raise argparse.ArgumentTypeError(f"expected distinct integers >= 0; got '{text}'")
    return out


def positive_int(what: str):
    def f(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer >= 1, got '{text}'")
        if v < 1:
            raise argparse.ArgumentTypeError(f"expected an integer >= 1, got '{text}'")
        return v
    return f


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="evaluate.py", description=__doc__.split("\n\n")[0],
        epilog=__doc__.split("\n\n", 1)[1] +
        "\nDefaults: 10 kinematic scenes of 5..30 objects and 3 MuJoCo scenes of 5..30 objects (fewer: MuJoCo"
        "\ntakes ~0.3 s of wall time per simulated second at 30 objects, 2 min for a 30-object scene, against"
        "\n1.5 s kinematic), noise 0, 1 mm / 0.5 deg, 3 mm / 1.5 deg; one pick-and-place per object."
        "\n--quick: 3 kinematic scenes of 5..8 objects, noise 0 and 1 mm / 0.5 deg, with --check.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="the test suite's run (see below); other options override it")
    p.add_argument("--scenes", type=positive_int("--scenes"), help="kinematic scenes (default 10)")
    p.add_argument("--objects", type=lambda t: parse_range(t, "--objects"),
                   help="objects per kinematic scene, N or MIN-MAX, spread evenly over the scenes (default 5-30)")
    p.add_argument("--mujoco-scenes", type=positive_int("--mujoco-scenes"), help="MuJoCo scenes (default 3)")
    p.add_argument("--mujoco-objects", type=lambda t: parse_range(t, "--mujoco-objects"),
                   help="objects per MuJoCo scene, N or MIN-MAX (default 5-30)")
    p.add_argument("--actions", type=positive_int("--actions"), help="pick-and-places per scene (default: its number of objects)")
    p.add_argument("--seed", type=int, help="scene i (from 0) has seed SEED + i, also the noise's seed (default 1)")
    p.add_argument("--seeds", type=parse_seeds, help="the scenes' seeds, comma-separated (instead of --seed and --scenes; "
                   "MuJoCo takes the first --mujoco-scenes of them)")
    p.add_argument("--backends", type=parse_backends, help="kinematic,mujoco (default both; --quick: kinematic)")
    p.add_argument("--noise", type=parse_noise, help="noise levels, MM/DEG comma-separated (default 0/0,1/0.5,3/1.5)")
    p.add_argument("--tolerance", type=float, default=0.1, help="boundary tolerance in seconds (default 0.1)")
    p.add_argument("--bin-dir", type=Path, default=REPO / "build" / "bin", help="where sg and sg-sim are (default: build/bin)")
    p.add_argument("--cell", type=Path, default=gen.DEFAULT_CELL, help="the cell config (default config/thesis_cell.toml)")
    p.add_argument("--reference", type=Path, default=HERE / "reference_operators.toml",
                   help="the reference operators (default: reference_operators.toml beside this script)")
    p.add_argument("--work-dir", type=Path, help="where scenes, logs and learned operators go (kept); default: a "
                   "temporary directory, removed at the end unless --keep")
    p.add_argument("--keep", action="store_true", help="keep the temporary work directory")
    p.add_argument("--jobs", type=positive_int("--jobs"), default=os.cpu_count() or 1,
                   help="runs in parallel (default: the number of CPUs)")
    p.add_argument("--json", nargs="?", const="-", metavar="FILE",
                   help="write the results as JSON to FILE ('-' or nothing: to stdout, instead of the table)")
    p.add_argument("--check", action="store_true",
                   help="exit 3 when boundary F1 or effect recall at noise 0 is below 1.0 (--quick implies it)")
    p.add_argument("--verbose", action="store_true", help="also each mismatch (missed, spurious, wrong effects) on stderr")
    return p


def resolve(a: argparse.Namespace, p: argparse.ArgumentParser) -> argparse.Namespace:
    q = a.quick
    a.scenes = a.scenes or (3 if q else 10)
    a.objects = a.objects or ((5, 8) if q else (5, 30))
    a.mujoco_scenes = a.mujoco_scenes or 3
    a.mujoco_objects = a.mujoco_objects or (5, 30)
    a.backends = a.backends or (["kinematic"] if q else ["kinematic", "mujoco"])
    a.noise = a.noise or ([Noise(0, 0), Noise(1, 0.5)] if q else [Noise(0, 0), Noise(1, 0.5), Noise(3, 1.5)])
    a.check = a.check or q
    if a.seed is not None and a.seeds is not None:
        p.error("--seed and --seeds: give one of them")
    if a.seed is not None and a.seed < 0:
        p.error("--seed: expected an integer >= 0")
    if a.seeds is not None:
        a.scenes = len(a.seeds)
    else:
        a.seeds = [(a.seed or 1) + i for i in range(max(a.scenes, a.mujoco_scenes))]
    if not 0 < a.tolerance <= 10:
        p.error("--tolerance: expected seconds in (0, 10]")
    for tool in ("sg", "sg-sim"):
        f = a.bin_dir / tool
        if not (f.is_file() and os.access(f, os.X_OK)):
            p.error(f"--bin-dir: {f} is not an executable (build the project, or give --bin-dir DIR)")
    if not a.cell.is_file():
        p.error(f"--cell: {a.cell}: no such file")
    if not a.reference.is_file():
        p.error(f"--reference: {a.reference}: no such file")
    if a.work_dir is not None and a.work_dir.exists() and not a.work_dir.is_dir():
        p.error(f"--work-dir: {a.work_dir} exists and is not a directory")
    return a


def spread(lo: int, hi: int, k: int) -> list[int]:
    if k == 1:
        return [lo]
    return [round(lo + i * (hi - lo) / (k - 1)) for i in range(k)]


# --- literals and operators -------------------------------------------------

Literal = tuple  # (positive, relation, a, b): an attribute has a == b; variables without '?', '_' the wildcard


def split_top(text: str) -> list[str]:
    parts, depth, cur = [], 0, ""
    for ch in text:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    if cur.strip():
        parts.append(cur)
    return [s.strip() for s in parts if s.strip()]


def parse_literal(text: str) -> Literal:
    m = re.fullmatch(r"(not\s+)?([A-Za-z_][A-Za-z0-9_]*)\s*\(\s*([^,()]+?)\s*(?:,\s*([^,()]+?)\s*)?\)", text)
    if not m:
        raise ValueError(f"cannot read the literal '{text}' (expected [not] relation(?a[, ?b]))")
    a = m.group(3).lstrip("?")
    b = m.group(4).lstrip("?") if m.group(4) else a
    return (m.group(1) is None, m.group(2), a, b)


def literal_text(l: Literal) -> str:
    v = lambda s: s if s == "_" else "?" + s  # noqa: E731
    atom = f"{l[1]}({v(l[2])})" if l[2] == l[3] else f"{l[1]}({v(l[2])}, {v(l[3])})"
    return atom if l[0] else "not " + atom


@dataclass
class Operator:
    name: str
    params: list[str]
    pre: frozenset
    post: frozenset           # positive = added, negative = deleted
    examples: int = 0

    @property
    def variables(self) -> list[str]:
        return [p.split(":")[0].lstrip("?") for p in self.params]

    @property
    def others(self) -> list[str]:
        return [v for v in self.variables if v not in ("x", "g")]


def load_operators(path: Path) -> list[Operator]:
    text = path.read_text()
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    counts = [int(n) for n in re.findall(r"^# (\d+) examples?:", text, re.M)]
    out = []
    for i, a in enumerate(doc.get("action", [])):
        op = Operator(a["name"], list(a["params"]), frozenset(parse_literal(s) for s in split_top(a.get("pre", ""))),
                      frozenset(parse_literal(s) for s in split_top(a.get("post", ""))))
        if len(counts) == len(doc.get("action", [])):
            op.examples = counts[i]
        out.append(op)
    return out


def rename(lits, m: dict) -> frozenset:
    return frozenset((l[0], l[1], m.get(l[2], l[2]), m.get(l[3], l[3])) for l in lits)


def f1(a: frozenset, b: frozenset) -> float:
    return 2 * len(a & b) / (len(a) + len(b)) if (a or b) else 1.0


def best_mapping(learned: Operator, ref: Operator) -> tuple[float, float, dict]:
    """The renaming of the learned operator's other variables onto the
    reference's (or fresh names) that shares most effects (then most pre)."""
    lo, ro = learned.others, ref.others
    best = (-1.0, -1.0, {})
    # Each partial one-to-one map of the learned variables onto the
    # reference's; the rest get names of their own.
    for k in range(min(len(lo), len(ro)) + 1):
        for some in itertools.combinations(lo, k):
            for onto in itertools.permutations(ro, k):
                m = dict(zip(some, onto))
                m.update({v: f"_new{i}" for i, v in enumerate(lo) if v not in m})
                score = (f1(rename(learned.post, m), ref.post), f1(rename(learned.pre, m), ref.pre), m)
                if score[:2] > best[:2]:
                    best = score
    return best


def learnable(ref: Operator) -> frozenset:
    """The reference's pre literals of a form sg learn can learn: a positive
    atom over the variables, `not` an added effect, `not holding(?g, _)`."""
    adds = {(l[1], l[2], l[3]) for l in ref.post if l[0]}
    out = set()
    for l in ref.pre:
        if l[0] and "_" not in (l[2], l[3]):
            out.add(l)
        elif not l[0] and (l[1], l[2], l[3]) in adds:
            out.add(l)
        elif not l[0] and l[1] == "holding" and l[2] == "g" and l[3] == "_":
            out.add(l)
    return frozenset(out)


def true_operator_effects(action: dict) -> tuple[frozenset, list[str]]:
    """A true action's effects lifted as sg learn lifts them: the held object
    ?x, the other objects ?y, ?z in sorted order."""
    others = [o for o in action["objects"] if o != action["held"]]
    names = ["y", "z", "w", "u", "v"]
    m = {action["held"]: "x", **{o: names[i] for i, o in enumerate(others)}}
    post = frozenset((True, t[1], m[t[0]], m[t[2]]) for t in action["added"]) | \
        frozenset((False, t[1], m[t[0]], m[t[2]]) for t in action["deleted"])
    return post, [names[i] for i in range(len(others))]


def reference_of(action: dict, refs: list[Operator]) -> Operator | None:
    post, others = true_operator_effects(action)
    if not post:
        return None
    probe = Operator("truth", ["?x"] + [f"?{v}" for v in others] + ["?g"], frozenset(), post)
    for r in refs:
        if len(r.others) == len(others) and best_mapping(probe, r)[0] == 1.0:
            return r
    raise RunFailed(f"a true action (held {action['held']}, {action['source']} -> {action['target']}, effects "
                    f"{sorted(literal_text(l) for l in post)}) matches no reference operator: the reference file "
                    f"lacks one")


@dataclass
class Counts:
    tp: int = 0
    fp: int = 0
    fn: int = 0

    def add(self, found: frozenset | set, true: frozenset | set) -> None:
        self.tp += len(found & true)
        self.fp += len(found - true)
        self.fn += len(true - found)

    @property
    def p(self) -> float | None:
        return self.tp / (self.tp + self.fp) if self.tp + self.fp else None

    @property
    def r(self) -> float | None:
        return self.tp / (self.tp + self.fn) if self.tp + self.fn else None

    def json(self) -> dict:
        return {"p": self.p, "r": self.r, "tp": self.tp, "fp": self.fp, "fn": self.fn}


def compare_operators(learned: list[Operator], refs: list[Operator], present: dict[str, int]) -> dict:
    used_refs = [r for r in refs if r.name in present]
    pairs = []
    for i, l in enumerate(learned):
        for j, r in enumerate(used_refs):
            eff, pre, m = best_mapping(l, r)
            if eff > 0:
                pairs.append((eff, pre, i, j, m))
    pairs.sort(key=lambda t: (-t[0], -t[1], t[2], t[3]))
    match_l, match_r = {}, {}
    for eff, pre, i, j, m in pairs:
        if i not in match_l and j not in match_r:
            match_l[i], match_r[j] = (j, m, eff), i
    pre_c, post_c, learnable_c = Counts(), Counts(), Counts()
    details = []
    for i, l in enumerate(learned):
        if i in match_l:
            j, m, eff = match_l[i]
            r = used_refs[j]
            lp, lq = rename(l.pre, m), rename(l.post, m)
            pre_c.add(lp, r.pre)
            post_c.add(lq, r.post)
            learnable_c.add(lp & learnable(r), learnable(r))
            details.append({
                "learned": l.name, "examples": l.examples, "reference": r.name, "true_examples": present[r.name],
                "mapping": {f"?{k}": (v if v.startswith("_") else f"?{v}") for k, v in m.items()},
                "effects_exact": lq == r.post,
                "pre_extra": sorted(literal_text(x) for x in lp - r.pre),
                "pre_missing": sorted(literal_text(x) for x in r.pre - lp),
                "post_extra": sorted(literal_text(x) for x in lq - r.post),
                "post_missing": sorted(literal_text(x) for x in r.post - lq),
            })
        else:
            pre_c.add(l.pre, frozenset())
            post_c.add(l.post, frozenset())
            details.append({"learned": l.name, "examples": l.examples, "reference": None,
                            "post": sorted(literal_text(x) for x in l.post)})
    for j, r in enumerate(used_refs):
        if j not in match_r:
            pre_c.add(frozenset(), r.pre)
            post_c.add(frozenset(), r.post)
            learnable_c.add(frozenset(), learnable(r))
            details.append({"learned": None, "reference": r.name, "true_examples": present[r.name]})
    return {
        "operators_learned": len(learned),
        "references_present": len(used_refs),
        "matched": len(match_l),
        "matched_exact_effects": sum(1 for d in details if d.get("effects_exact")),
        "pre": {**pre_c.json(), "r_learnable": learnable_c.r},
        "effects": post_c.json(),
        "details": details,
    }


# --- runs -------------------------------------------------------------------

def run(cmd: list[str], what: str, ok=(0,)) -> subprocess.CompletedProcess:
    try:
        r = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:  # not there, not executable (a rebuild under way?)
        raise RunFailed(f"{what} could not run: {' '.join(cmd)}: {e}")
    if r.returncode not in ok:
        tail = (r.stderr.strip().splitlines() or ["(no output)"])[-5:]
        raise RunFailed(f"{what} failed (exit {r.returncode}): {' '.join(cmd)}\n  " + "\n  ".join(tail))
    return r


def signed(a: dict) -> set:
    return {("+",) + tuple(t) for t in a["added"]} | {("-",) + tuple(t) for t in a["deleted"]}


def score_scene(truth: dict, seg: dict, tol: Decimal) -> dict:
    found = seg["actions"]
    used: set[int] = set()
    matched, problems = [], []
    eff = Counts()
    for a in truth["actions"]:
        ts, te = Decimal(a["start"]), Decimal(a["end"])
        cands = [(abs(f["start"] - ts) + abs(f["end"] - te), k) for k, f in enumerate(found)
                 if k not in used and abs(f["start"] - ts) <= tol and abs(f["end"] - te) <= tol]
        if not cands:
            near = min(found, key=lambda f: abs(f["start"] - ts), default=None)
            problems.append({"kind": "missed", "true": a["index"], "held": a["held"], "start": a["start"], "end": a["end"],
                             "nearest_found": None if near is None else
                             {"start": str(near["start"]), "end": str(near["end"]), "held": near["held"]}})
            continue
        _, k = min(cands)
        used.add(k)
        f = found[k]
        t_eff, f_eff = signed(a), signed(f)
        eff.add(f_eff, t_eff)
        matched.append({"ds": float(f["start"] - ts), "de": float(f["end"] - te),
                        "held_ok": f["held"] == a["held"], "objects_ok": f["objects"] == a["objects"]})
        if f_eff != t_eff or f["objects"] != a["objects"] or f["held"] != a["held"]:
            problems.append({"kind": "effects", "true": a["index"], "held": a["held"], "start": a["start"],
                             "true_objects": a["objects"], "found_objects": f["objects"], "found_held": f["held"],
                             "missing": sorted(" ".join(t) for t in t_eff - f_eff),
                             "extra": sorted(" ".join(t) for t in f_eff - t_eff)})
    for k, f in enumerate(found):
        if k not in used:
            problems.append({"kind": "spurious", "held": f["held"], "start": str(f["start"]), "end": str(f["end"]),
                             "added": f["added"], "deleted": f["deleted"]})
    return {"true": len(truth["actions"]), "found": len(found), "matched": len(matched), "effects": eff,
            "errors": matched, "problems": problems, "flicker_dropped": int(seg.get("flicker_dropped", 0))}


@dataclass
class Job:
    backend: str
    noise: Noise
    seed: int
    n_objects: int
    scenario: Path
    truth_path: Path
    log: Path
    result: dict | None = None
    wall: dict = field(default_factory=dict)


def run_job(job: Job, a: argparse.Namespace, tol: Decimal) -> Job:
    sg_sim, sg = str(a.bin_dir / "sg-sim"), str(a.bin_dir / "sg")
    t0 = time.monotonic()
    cmd = [sg_sim, "--scenario", str(job.scenario), "--out", str(job.log), "--backend", job.backend,
           "--config", str(a.cell), "--seed", str(job.seed)]
    if not job.noise.is_zero:
        cmd += ["--noise-pos", repr(job.noise.pos_mm / 1000), "--noise-rot", repr(math.radians(job.noise.rot_deg))]
    run(cmd, "sg-sim")
    t1 = time.monotonic()
    r = run([sg, "segment", "--config", str(a.cell), "--poses", str(job.log), "--format", "json"], "sg segment")
    t2 = time.monotonic()
    seg = json.loads(r.stdout, parse_float=Decimal, parse_int=Decimal)
    truth = json.loads(job.truth_path.read_text())
    job.result = score_scene(truth, seg, tol)
    job.wall = {"sim_s": round(t1 - t0, 3), "segment_s": round(t2 - t1, 3)}
    return job


def fmt_num(v: float | None) -> str:
    return "—" if v is None else f"{v:.3f}"


def prf(tp: int, found: int, true: int) -> tuple[float | None, float | None, float | None]:
    p = tp / found if found else None
    r = tp / true if true else None
    f = 2 * p * r / (p + r) if p is not None and r is not None and p + r > 0 else (0.0 if found or true else None)
    return p, r, f


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    a = resolve(parser.parse_args(argv), parser)
    t_start = time.monotonic()
    try:
        cell = gen.load_cell(a.cell)
        refs = load_operators(a.reference)
    except (OSError, ValueError, KeyError, tomllib.TOMLDecodeError) as e:
        print(f"evaluate.py: {e}", file=sys.stderr)
        return EXIT_BAD_OPTIONS
    tol = Decimal(repr(a.tolerance))
    temp = a.work_dir is None
    work = Path(tempfile.mkdtemp(prefix="sg-eval-")) if temp else a.work_dir
    work.mkdir(parents=True, exist_ok=True)
    try:
        return evaluate(a, cell, refs, tol, work, t_start)
    except RunFailed as e:
        print(f"evaluate.py: {e}", file=sys.stderr)
        if temp:
            print(f"evaluate.py: the work directory is kept: {work}", file=sys.stderr)
            temp = False
        return EXIT_RUN_FAILED
    finally:
        if temp and not a.keep:
            shutil.rmtree(work, ignore_errors=True)
        elif temp:
            print(f"evaluate.py: the work directory: {work}", file=sys.stderr)


def evaluate(a, cell, refs, tol, work: Path, t_start: float) -> int:
    scenes_dir = work / "scenes"
    plan: dict[str, list[tuple[int, int]]] = {}
    if "kinematic" in a.backends:
        plan["kinematic"] = list(zip(a.seeds[:a.scenes], spread(*a.objects, a.scenes)))
    if "mujoco" in a.backends:
        k = min(a.mujoco_scenes, len(a.seeds))
        plan["mujoco"] = list(zip(a.seeds[:k], spread(*a.mujoco_objects, k)))
    scene_files: dict[tuple[int, int], tuple[Path, Path]] = {}
    for backend, scenes in plan.items():
        for seed, n in scenes:
            if (seed, n) not in scene_files:
                try:
                    scene_files[(seed, n)] = gen.write_scene(seed, n, scenes_dir, cell, a.actions)
                except ValueError as e:
                    raise RunFailed(f"generating scene {seed} of {n} objects: {e}")
    jobs: list[Job] = []
    for backend, scenes in plan.items():
        for noise in a.noise:
            for seed, n in scenes:
                sc, tr = scene_files[(seed, n)]
                log = work / "logs" / backend / f"noise_{noise.pos_mm:g}mm_{noise.rot_deg:g}deg" / f"scene_{seed}_{n}.jsonl"
                log.parent.mkdir(parents=True, exist_ok=True)
                jobs.append(Job(backend, noise, seed, n, sc, tr, log))
    # The longest first (MuJoCo, many objects), so that the pool ends together.
    order = sorted(jobs, key=lambda j: -(j.n_objects ** 1.5) * (8 if j.backend == "mujoco" else 1))
    lock = threading.Lock()
    done = 0
    with futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        pending = {pool.submit(run_job, j, a, tol): j for j in order}
        try:
            for fut in futures.as_completed(pending):
                j = fut.result()
                r = j.result
                with lock:
                    done += 1
                    e = r["effects"]
                    print(f"[{done}/{len(jobs)}] {j.backend}, noise {j.noise.label}: seed {j.seed}, {j.n_objects} objects: "
                          f"{r['true']} true, {r['found']} found, {r['matched']} matched; effects P {fmt_num(e.p)} "
                          f"R {fmt_num(e.r)}; sim {j.wall['sim_s']:.1f} s, segment {j.wall['segment_s']:.1f} s",
                          file=sys.stderr, flush=True)
                    if a.verbose:
                        for pr in r["problems"]:
                            print(f"    {json.dumps(pr)}", file=sys.stderr)
        except BaseException:
            for f in pending:
                f.cancel()
            raise

    # sg learn per row (noise x backend), in parallel too.
    groups = [(backend, noise, [j for j in jobs if j.backend == backend and j.noise == noise])
              for backend in plan for noise in a.noise]
    with futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        learned = list(pool.map(lambda g: learn_row(a, *g, work), groups))
    rows = [summarize(a, backend, noise, js, refs, lr) for (backend, noise, js), lr in zip(groups, learned)]
    wall = time.monotonic() - t_start
    check = None
    if a.check:
        check = {"ok": True, "failures": []}
        zero = [r for r in rows if r["noise"]["pos_mm"] == 0 and r["noise"]["rot_deg"] == 0]
        if not zero:
            check["failures"].append("no noise-0 row to check (add 0/0 to --noise)")
        for r in zero:
            if r["boundary"]["f1"] is None or r["boundary"]["f1"] < 1.0:
                check["failures"].append(f"{r['backend']}, noise 0: boundary F1 {fmt_num(r['boundary']['f1'])} < 1.0")
            if r["effects"]["r"] is not None and r["effects"]["r"] < 1.0:
                check["failures"].append(f"{r['backend']}, noise 0: effect recall {fmt_num(r['effects']['r'])} < 1.0")
        check["ok"] = not check["failures"]
    out = {
        "options": {"scenes": {b: [{"seed": s, "objects": n} for s, n in sc] for b, sc in plan.items()},
                    "actions_per_scene": a.actions or "objects", "noise": [n.label for n in a.noise],
                    "tolerance_s": a.tolerance, "cell": str(a.cell), "reference": str(a.reference),
                    "bin_dir": str(a.bin_dir), "work_dir": str(work)},
        "rows": rows, "check": check, "wall_s": round(wall, 1),
    }
    if a.json is not None:
        text = json.dumps(out, indent=1, default=str) + "\n"
        if a.json == "-":
            sys.stdout.write(text)
        else:
            Path(a.json).write_text(text)
    if a.json != "-":
        sys.stdout.write(markdown(rows))
        print(f"\nwall time {wall:.1f} s", file=sys.stderr)
    if check is not None:
        if check["ok"]:
            print("evaluate.py: check passed: boundary F1 and effect recall 1.0 at noise 0", file=sys.stderr)
        else:
            for f in check["failures"]:
                print(f"evaluate.py: check failed: {f}", file=sys.stderr)
            return EXIT_CHECK_FAILED
    return 0


def learn_row(a, backend: str, noise: Noise, js: list[Job], work: Path) -> dict:
    """sg learn over the row's demonstrations."""
    path = work / "learned" / f"{backend}_noise_{noise.pos_mm:g}mm_{noise.rot_deg:g}deg.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    r = run([str(a.bin_dir / "sg"), "learn", "--config", str(a.cell), "--out", str(path)] + [str(j.log) for j in js],
            "sg learn", ok=(0, 1))
    return {"path": path, "operators": load_operators(path) if r.returncode == 0 and path.exists() else [],
            "exit": r.returncode, "seconds": time.monotonic() - t0,
            "said": r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""}


def summarize(a, backend: str, noise: Noise, js: list[Job], refs: list[Operator], lr: dict) -> dict:
    true = sum(j.result["true"] for j in js)
    found = sum(j.result["found"] for j in js)
    matched = sum(j.result["matched"] for j in js)
    p, r, f = prf(matched, found, true)
    eff = Counts()
    for j in js:
        e = j.result["effects"]
        eff.tp, eff.fp, eff.fn = eff.tp + e.tp, eff.fp + e.fp, eff.fn + e.fn
    errs = [e for j in js for e in j.result["errors"]]
    learned, learn_s, learned_path = lr["operators"], lr["seconds"], lr["path"]
    present: dict[str, int] = {}
    for j in js:
        for act in json.loads(j.truth_path.read_text())["actions"]:
            ref = reference_of(act, refs)
            if ref is not None:
                present[ref.name] = present.get(ref.name, 0) + 1
    cmp = compare_operators(learned, refs, present)
    lp, le = cmp["pre"], cmp["effects"]
    print(f"{backend}, noise {noise.label}: sg learn over {len(js)} demonstrations: {len(learned)} operators, "
          f"{cmp['matched']} matched to {cmp['references_present']} references present "
          f"({cmp['matched_exact_effects']} with exactly their effects); {learn_s:.1f} s "
          f"({lr['said']})", file=sys.stderr, flush=True)
    problems = [dict(pr, seed=j.seed, objects=j.n_objects) for j in js for pr in j.result["problems"]]
    return {
        "backend": backend,
        "noise": {"pos_mm": noise.pos_mm, "rot_deg": noise.rot_deg, "label": noise.label},
        "scenes": len(js),
        "objects": [j.n_objects for j in js],
        "seeds": [j.seed for j in js],
        "actions_true": true, "actions_found": found, "matched": matched,
        "boundary": {"p": p, "r": r, "f1": f,
                     "start_error_s": {"mean_abs": mean_abs([e["ds"] for e in errs]), "max_abs": max_abs([e["ds"] for e in errs])},
                     "end_error_s": {"mean_abs": mean_abs([e["de"] for e in errs]), "max_abs": max_abs([e["de"] for e in errs])}},
        "effects": eff.json(),
        "held_agrees": sum(e["held_ok"] for e in errs), "objects_agree": sum(e["objects_ok"] for e in errs),
        "flicker_dropped": sum(j.result["flicker_dropped"] for j in js),
        "learned": {**cmp, "file": str(learned_path), "learn_s": round(learn_s, 2)},
        "problems": problems,
        "wall_s": {"sim": round(sum(j.wall["sim_s"] for j in js), 1), "segment": round(sum(j.wall["segment_s"] for j in js), 1),
                   "learn": round(learn_s, 1)},
    }


def mean_abs(v: list[float]) -> float | None:
    return round(sum(abs(x) for x in v) / len(v), 4) if v else None


def max_abs(v: list[float]) -> float | None:
    return round(max(abs(x) for x in v), 4) if v else None


def markdown(rows: list[dict]) -> str:
    head = ("| noise | backend | scenes | actions true/found | boundary P/R/F1 | effects P/R | learned pre P/R "
            "| learned effects P/R |\n|---|---|---|---|---|---|---|---|\n")
    body = ""
    for r in rows:
        b, e, l = r["boundary"], r["effects"], r["learned"]
        body += (f"| {r['noise']['label']} | {r['backend']} | {r['scenes']} | {r['actions_true']}/{r['actions_found']} "
                 f"| {fmt_num(b['p'])} / {fmt_num(b['r'])} / {fmt_num(b['f1'])} | {fmt_num(e['p'])} / {fmt_num(e['r'])} "
                 f"| {fmt_num(l['pre']['p'])} / {fmt_num(l['pre']['r'])} | {fmt_num(l['effects']['p'])} / "
                 f"{fmt_num(l['effects']['r'])} |\n")
    return head + body


if __name__ == "__main__":
    sys.exit(main())
