"""A study file (docs/study.md): a base scene, sweeps over its keys, engine and aggregate
settings. Read and checked here; every error is `file:line: key: why`.
"""
import itertools
import os
import re
import tomllib
from dataclasses import dataclass, field


class StudyError(Exception):
    pass


@dataclass
class Study:
    path: str
    name: str
    scene: str                       # the base scene, absolute
    out: str                         # the study folder, absolute
    threads: int = 1                 # OpenMP threads per run (Slurm: cpus-per-task)
    analyze: bool = True             # dem-analyze each finished run
    figures: bool = False            # scripts/figures.py for each finished run
    sweeps: list = field(default_factory=list)   # [[(key, [values])...], ...]: zipped within, product across
    group_by: list = None            # keys whose values split the statistics (default: swept keys but the seed)
    quantities: list = field(default_factory=list)  # the summary.md table (summary.csv has all)
    frequencies: list = field(default_factory=list) # non-numeric summary fields counted per group
    curves: list = field(default_factory=list)      # [{x, y, stage}]
    slurm: dict = field(default_factory=dict)       # partition, time, mem_mb, jobs, extra


DEFAULT_QUANTITIES = ["peak.q_over_s0", "peak.eps11", "residual.q_over_s0", "final.e", "final.z",
                      "final.z_no_rattlers", "bands.angle_to_horizontal_deg"]
SLURM_KEYS = {"partition": str, "time": str, "mem_mb": int, "jobs": int, "extra": list}


def line_of(text, table, key=None, index=0):
    """1-based line of `key` in the index-th `[table]` / `[[table]]` of a TOML text (or of the
    table's header when key is None); 1 when not found. tomllib gives no positions."""
    current, seen, header = None, -1, 1
    for n, line in enumerate(text.splitlines(), 1):
        m = re.match(r"\s*\[\[?\s*([^\]]+?)\s*\]\]?", line)
        if m:
            current = m.group(1)
            if current == table:
                seen += 1
                if seen == index:
                    header = n
            continue
        if current == table and seen == index and key is not None:
            if re.match(r'\s*["\']?' + re.escape(key) + r'["\']?\s*=', line):
                return n
    return header


def load(path):
    path = os.path.abspath(path)
    try:
        text = open(path, encoding="utf-8").read()
    except OSError as e:
        raise StudyError(f"{path}: cannot read: {e.strerror}")
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{path}: {e}")

    def fail(table, key, why, index=0):
        raise StudyError(f"{path}:{line_of(text, table, key, index)}: {key or table}: {why}")

    def only(table, tab, keys):
        for k in tab:
            if k not in keys:
                fail(table, k, f"unknown key (known: {', '.join(sorted(keys))})")

    def typed(table, tab, key, t, default):
        v = tab.get(key, default)
        if not isinstance(v, t) or (isinstance(v, bool) and t is not bool):
            fail(table, key, f"expected {t.__name__}, got {type(v).__name__}")
        return v

    for k in d:
        if k not in ("study", "sweep", "aggregate", "slurm"):
            raise StudyError(f"{path}:{line_of(text, k)}: {k}: unknown table (known: study, sweep, aggregate, slurm)")
    st = d.get("study")
    if not isinstance(st, dict):
        raise StudyError(f"{path}:1: study: a study file needs a [study] table with scene = \"FILE.toml\"")
    only("study", st, {"name", "scene", "out", "threads", "analyze", "figures"})
    here = os.path.dirname(path)
    if "scene" not in st:
        fail("study", None, "scene = \"FILE.toml\" is required")
    scene = os.path.normpath(os.path.join(here, typed("study", st, "scene", str, "")))
    if not os.path.isfile(scene):
        fail("study", "scene", f"{scene}: no such file")
    name = typed("study", st, "name", str, os.path.splitext(os.path.basename(path))[0])
    if not re.fullmatch(r"[A-Za-z0-9._-]+", name):
        fail("study", "name", "letters, digits, '.', '_' and '-' only")
    out = typed("study", st, "out", str, os.path.join("results", "studies", name))
    s = Study(path=path, name=name, scene=scene,
              out=os.path.abspath(out if os.path.isabs(out) else os.path.join(os.getcwd(), out)))
    s.threads = typed("study", st, "threads", int, 1)
    if not 1 <= s.threads <= 4096:
        fail("study", "threads", "must be in [1, 4096]")
    s.analyze = typed("study", st, "analyze", bool, True)
    s.figures = typed("study", st, "figures", bool, False)

    sweeps = d.get("sweep", [])
    if isinstance(sweeps, dict):
        sweeps = [sweeps]
    if not isinstance(sweeps, list):
        fail("sweep", None, "[[sweep]] tables: keys varied together within one, combined as a grid across them")
    for i, sw in enumerate(sweeps):
        if not sw or list(sw) == ["label"]:
            fail("sweep", None, "a sweep needs at least one scene key", i)
        n = None
        keys = []
        for k, vals in sw.items():
            if k == "label" and isinstance(vals, list) and not all(isinstance(v, str) and re.fullmatch(r"[A-Za-z0-9._]+", v) for v in vals):
                fail("sweep", k, "labels are names: letters, digits, '.' and '_'", i)
            if not isinstance(vals, list) or not vals:
                fail("sweep", k, "a sweep key takes a non-empty list of values", i)
            if n is not None and len(vals) != n:
                fail("sweep", k, f"{len(vals)} values, but the other keys of this [[sweep]] have {n} "
                                 "(keys of one sweep vary together; use another [[sweep]] for a grid)", i)
            n = len(vals)
            if any(k == kk for sw2 in s.sweeps for kk, _ in sw2):
                fail("sweep", k, "swept twice", i)
            keys.append((k, vals))
        s.sweeps.append(keys)

    ag = d.get("aggregate", {})
    only("aggregate", ag, {"group_by", "quantities", "frequencies", "curves"})
    swept = [k for sw in s.sweeps for k, _ in sw]
    if swept.count("label") > 1:
        fail("sweep", "label", "only one sweep can carry labels", [i for i, sw in enumerate(s.sweeps) if "label" in dict(sw)][1])
    default_groups = []
    for sw in s.sweeps:  # a labelled sweep is grouped by its label, the others by their keys
        ks = dict(sw)
        default_groups += ["label"] if "label" in ks else [k for k in ks if k != "sample.seed"]
    s.group_by = typed("aggregate", ag, "group_by", list, default_groups)
    for k in s.group_by:
        if k not in swept:
            fail("aggregate", "group_by", f"{k!r} is not a swept key")
    s.quantities = typed("aggregate", ag, "quantities", list, DEFAULT_QUANTITIES)
    s.frequencies = typed("aggregate", ag, "frequencies", list, ["bands.direction"])
    for k in ("group_by", "quantities", "frequencies"):
        if not all(isinstance(x, str) for x in getattr(s, k)):
            fail("aggregate", k, "a list of names (strings)")
    s.curves = typed("aggregate", ag, "curves", list, [{"x": "eps11", "y": "q_over_s0"}])
    for c in s.curves:
        if not isinstance(c, dict) or not {"x", "y"} <= set(c) or not set(c) <= {"x", "y", "stage"}:
            fail("aggregate", "curves", "each curve is { x = COLUMN, y = COLUMN, stage = NAME (optional) }")

    sl = d.get("slurm", {})
    only("slurm", sl, set(SLURM_KEYS))
    for k, t in SLURM_KEYS.items():
        if k in sl:
            typed("slurm", sl, k, t, None)
    s.slurm = dict(sl)
    return s


def short_name(key, keys):
    """The shortest tail of a dotted key that no other swept key shares."""
    parts = key.split(".")
    for n in range(1, len(parts) + 1):
        tail = ".".join(parts[-n:])
        if not any(k != key and k.endswith(tail) for k in keys):
            return tail.replace(".", "_")
    return key.replace(".", "_")


def fmt_value(v):
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (dict, list)):
        return re.sub(r"[^A-Za-z0-9.-]+", "", str(v))
    return str(v)


def runs(study):
    """The runs of a study: [(name, {key: value})], the grid of its sweeps in file order. A
    sweep's `label` names its variants in the run names (and is a column of study.csv);
    without one, each swept key and value does."""
    keys = [k for sw in study.sweeps for k, _ in sw if k != "label"]
    axes = [[dict((k, vals[j]) for k, vals in sw) for j in range(len(sw[0][1]))] for sw in study.sweeps]
    out = []
    for combo in itertools.product(*axes) if axes else [()]:
        values, parts = {}, []
        for part in combo:
            values.update(part)
            parts += [part["label"]] if "label" in part else [f"{short_name(k, keys)}{fmt_value(v)}" for k, v in part.items()]
        out.append(("-".join(parts) or "base", values))
    names = [n for n, _ in out]
    if len(set(names)) != len(names):
        raise StudyError(f"{study.path}: sweep: two runs would share a name ({names}): give distinct values")
    return out
