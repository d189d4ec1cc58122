"""Scenes as data: read a scene file, change keys by their dotted names, write it back.

A dotted key names a scene value: `sample.seed`, `contact.kappa`, or a stage's key by the
stage's name, `stage.biaxial.zeta`, `stage.biaxial.until.eps11`, `stage.compress.xx.stress`
(docs/scene.md lists them). The app validates what is written (`dem-biaxial --check`).
"""
import os
import tomllib

import tomli_w  # Debian: python3-tomli-w


def load(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def stage_name(stage, index):
    """A stage's name as the app gives it (docs/scene.md: `name`)."""
    return stage.get("name", "shake" if stage.get("kind") == "shake" else f"stage{index + 1}")


def set_key(scene, key, value):
    """Sets the dotted `key` of `scene` (a dict from load) to `value`; raises KeyError with
    a reason when the key cannot name a scene value."""
    parts = key.split(".")
    if len(parts) < 2 or not all(parts):
        raise KeyError("a scene key is SECTION.KEY or stage.NAME.KEY")
    if parts[0] == "stage":
        if len(parts) < 3:
            raise KeyError("a stage key is stage.NAME.KEY")
        stages = scene.get("stage", [])
        names = [stage_name(s, i) for i, s in enumerate(stages)]
        if parts[1] not in names:
            raise KeyError(f"the scene has no stage named {parts[1]!r} (its stages: {', '.join(names)})")
        node, rest = stages[names.index(parts[1])], parts[2:]
    else:
        node, rest = scene.setdefault(parts[0], {}), parts[1:]
        if not isinstance(node, dict):
            raise KeyError(f"{parts[0]} is not a table of the scene")
    for p in rest[:-1]:
        nxt = node.get(p)
        if nxt is None:
            nxt = node[p] = {}
        elif not isinstance(nxt, dict):
            raise KeyError(f"{p} is a value, not a table")
        node = nxt
    node[rest[-1]] = value


def absolute_paths(scene, src_dir):
    """Scene paths are relative to the scene file: makes [sample] table and state absolute
    for a copy of a scene from src_dir that lives elsewhere."""
    s = scene.get("sample", {})
    for k in ("table", "state"):
        if isinstance(s.get(k), str) and not os.path.isabs(s[k]):
            s[k] = os.path.normpath(os.path.join(src_dir, s[k]))


def value(v):
    """One value as inline TOML, on one line: a run's header comment names the swept values."""
    if isinstance(v, dict):  # tomli_w would write a table, over several lines
        return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }" if v else "{}"
    if isinstance(v, list):  # and an array one item a line
        return "[" + ", ".join(value(x) for x in v) + "]"
    return tomli_w.dumps({"v": v})[len("v = "):-1]


def dump(scene, header):
    """The scene as TOML text (tomli_w: the stages' inline tables such as `xx = { ... }`
    come out as [stage.xx] sub-tables, the same TOML), under a comment line."""
    return f"# {header}\n" + tomli_w.dumps(scene)
