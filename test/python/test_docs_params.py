"""The parameter tables of the README and docs/ that document a core Params struct list exactly its
fields, each with the C++ in-class default (read through _core from a default-constructed
object) and, where the table has a unit column, a unit ("-" for none).

Every table with a default column is looked at: one whose names are mostly the fields of a core
struct documents that struct, so a new table of AStarParams, DWAParams or ObstacleTrackerParams
fields is checked without being listed here; EXPECTED says which tables there are, so a table
that goes (or stops looking like one) fails too."""
import pathlib
import re

import pytest

from orchard_plugins import _core

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: The core structs a table may document (the Params structs the bindings expose, and the DWA's
#: parts, so that a table of the parts is recognised as theirs).
STRUCTS = {name: getattr(_core, name) for name in dir(_core)
           if name.endswith("Params") or name == "KinematicLimits"}

#: (document, struct) of every parameter table, in document order, with the rows a table may have
#: that are not fields of the struct (the ROS adapter's own parameters).
EXPECTED = [
    ("docs/global_planner.md", "AStarParams", set()),
    ("docs/local_planner.md", "DWAParams", set()),
    ("docs/local_planner.md", "SafetyLayerParams", set()),
    ("docs/local_planner.md", "ObstacleTrackerParams", set()),
    ("docs/ros.md", "AStarParams", {"preset", "publish_clearance", "footprint_from_costmap"}),
]

#: Read-only values derived from the parameters, not parameters.
DERIVED = {"smoother_params"}

NAME = re.compile(r"^[a-z_][a-z0-9_]*$")


def fields(obj):
    return {n for n in dir(obj) if not n.startswith("_") and not callable(getattr(obj, n))} - DERIVED


def cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def tables(text):
    """Every Markdown table of `text` with a default column: (line number, header, rows)."""
    lines = text.splitlines()
    out, i = [], 0
    while i < len(lines):
        if lines[i].startswith("|") and i + 1 < len(lines) and re.match(r"^\|[-| :]+\|$", lines[i + 1]):
            header = [h.lower() for h in cells(lines[i])]
            rows, j = [], i + 2
            while j < len(lines) and lines[j].startswith("|"):
                rows.append((j + 1, cells(lines[j])))
                j += 1
            if "default" in header:
                out.append((i + 1, header, rows))
            i = j
        else:
            i += 1
    return out


def row_name(cell):
    """The parameter a row documents, or None for a group row (`*robot*`) or anything else."""
    name = cell.replace("`", "").strip()
    return name if NAME.match(name) else None


def struct_of(rows):
    """The core struct whose fields most of the rows name (None when there is no such)."""
    names = {row_name(r[0]) for _, r in rows} - {None}
    best, hits = None, 0
    for sname, cls in STRUCTS.items():
        n = len(names & fields(cls()))
        if n > hits:
            best, hits = sname, n
    return best if hits >= 3 and 2 * hits > len(names) else None


def parse_default(text, cpp_value):
    """The documented default as a value of the C++ field's type, or a string when it is not one.

    The value is the cell's first word (a remark may follow: `true (traditional: false)`)."""
    word = re.split(r"[\s(]", text.replace("`", "").strip(), maxsplit=1)[0]
    if hasattr(cpp_value, "name"):  # enums (heuristic) are written by name
        return word
    if isinstance(cpp_value, bool):
        return {"true": True, "false": False}.get(word, word)
    try:
        return int(word) if isinstance(cpp_value, int) else float(word)
    except ValueError:
        return word


def same(doc_value, cpp_value):
    if hasattr(cpp_value, "name"):
        return doc_value == cpp_value.name
    return type(doc_value) is type(cpp_value) and doc_value == cpp_value


def problems(header, rows, cls, extra=frozenset()):
    """What is wrong with one table that documents `cls`: missing and unknown fields, defaults
    other than the C++ ones, rows without a unit where the table has a unit column."""
    cpp = cls()
    want = fields(cpp)
    col_default = header.index("default")
    col_unit = header.index("unit") if "unit" in header else None
    out, seen = [], set()
    for line, r in rows:
        name = row_name(r[0])
        if name is None:
            if not re.match(r"^\*.+\*$", r[0]):  # a group row is *italic*
                out.append(f"line {line}: {r[0]!r} is not a parameter name")
            continue
        if name in seen:
            out.append(f"line {line}: {name} twice")
        seen.add(name)
        if col_unit is not None and (len(r) <= col_unit or not r[col_unit]):
            out.append(f"line {line}: {name} has no unit (write - for none)")
        if name in extra:
            continue
        if name not in want:
            out.append(f"line {line}: {name} is not a field of {cls.__name__}")
            continue
        doc = parse_default(r[col_default] if len(r) > col_default else "", getattr(cpp, name))
        if not same(doc, getattr(cpp, name)):
            out.append(f"line {line}: {name} default {r[col_default]!r} != C++ {getattr(cpp, name)!r}")
    out += [f"{n}: field of {cls.__name__} missing from the table" for n in sorted(want - seen)]
    return out


def found_tables():
    out = []
    for doc in DOCS:
        for line, header, rows in tables(doc.read_text(encoding="utf-8")):
            sname = struct_of(rows)
            if sname:
                out.append((str(doc.relative_to(ROOT)), sname, line, header, rows))
    return out


def test_every_parameter_table_is_known():
    assert [(d, s) for d, s, *_ in found_tables()] == [(d, s) for d, s, _ in EXPECTED]


@pytest.mark.parametrize("index", range(len(EXPECTED)), ids=[f"{d}:{s}" for d, s, _ in EXPECTED])
def test_table_equals_cpp_struct(index):
    doc, sname, extra = EXPECTED[index]
    found = [t for t in found_tables() if t[:2] == (doc, sname)]
    assert found, f"no {sname} table in {doc}"
    # The same document may hold several tables of one struct; each one is checked.
    for _, _, line, header, rows in found:
        bad = problems(header, rows, STRUCTS[sname], extra)
        assert not bad, f"{doc}:{line} ({sname}): " + "; ".join(bad)


def _table(text):
    (_, header, rows), = tables(text)
    return header, rows


GOOD = """
| name | default | unit | meaning |
|---|---|---|---|
| *group* | | | |
| `lookahead` | 0.5 | m | |
| `replan_lateral_error` | 0.3 | m | |
| `xy_goal_tolerance` | 0.2 | m | |
| `yaw_goal_tolerance` | 0.3 | rad | |
| `projection_back_window` | 1.0 | m | |
| `projection_forward_window` | 3.0 | m | |
"""


def test_the_check_finds_drift():
    cls = _core.FusionParams
    assert problems(*_table(GOOD), cls) == []
    assert struct_of(_table(GOOD)[1]) == "FusionParams"
    drift = {
        "0.3 | m": "0.35 | m",                   # another default
        "| `lookahead` | 0.5 | m | |\n": "",      # a field missing
        "| *group* | | | |": "| `lookahed` | 0.5 | m | |",  # a field that does not exist
        "| 0.3 | rad |": "| 0.3 | |",             # no unit
        "| *group* | | | |\n": "| group | | | |\n",            # neither a name nor a group
    }
    for old, new in drift.items():
        assert old in GOOD
        assert problems(*_table(GOOD.replace(old, new, 1)), cls), f"{old!r} -> {new!r} not found"


def test_defaults_are_compared_by_type_and_value():
    heuristic = _core.AStarParams().heuristic
    assert same(parse_default("0.60", 0.6), 0.6)
    assert same(parse_default("true (traditional: false)", True), True)
    assert same(parse_default("`octile`", heuristic), heuristic)
    assert not same(parse_default("0.5", 0.4), 0.4)
    assert not same(parse_default("1", True), True)
    assert not same(parse_default("20.0", 20), 20)  # an int field written as a float
    assert not same(parse_default("euclidean", heuristic), heuristic)
    assert not same(parse_default("", 0.0), 0.0)
