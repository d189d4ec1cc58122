"""Scenes as data: read a scene file, change keys by their dotted names, write it back.

A dotted key names a scene value: `sample.seed`, `contact.kappa`, or a stage's key by the
stage's name, `stage.biaxial.zeta`, `stage.biaxial.until.eps11`, `stage.compress.xx.stress`
(docs/scene.md lists them). The app validates what is written (`dem-biaxial --check`).
"""
import json
import os
import tomllib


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
    if isinstance(v, dict):  # an inline table (a stage's xx, until, output)
        return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }" if v else "{}"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")


def dump(scene, header):
    """The scene as TOML text: sections, then the stages in order."""
    out = [f"# {header}"]
    for sec, tab in scene.items():
        if sec == "stage":
            continue
        out.append(f"\n[{sec}]")
        for k, v in tab.items():
            out.append(f"{k} = {value(v)}")
    for st in scene.get("stage", []):
        out.append("\n[[stage]]")
        for k, v in st.items():
            out.append(f"{k} = {value(v)}")
    return "\n".join(out) + "\n"
