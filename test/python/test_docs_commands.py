"""The commands the README and docs/ show are run, so a renamed flag or a moved file breaks the
tests, not a user who copies them.

A fenced block whose info string ends in ``runnable`` (```` ```bash runnable ````, ```` ```python
runnable ````) is run; a block that needs hardware, a real move_base, a cluster or a long job is
left unmarked. The commands run on small inputs (one episode, one repetition) in a scratch
folder that links the checkout's files, so default output folders (``reports/...``) land there."""
import os
import pathlib
import re
import shlex
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(?P<lang>\w+) runnable\s*$")
TIMEOUT_S = 240
BIN = pathlib.Path(sys.executable).parent

#: Options that set a run's size, and the value a docs run uses.
SMALL = {"--episodes": "1", "--reps": "1", "--cycles": "50", "--samples": "2000",
         "--paced": "0.2", "--candidates": "1", "--holdout-episodes": "1", "--top": "1",
         "--jobs": "1", "--dispatch": "2", "--configs": "improved"}
#: What a run of each command gets when the docs leave it out.
ADDED = {"bench": ["--episodes", "--jobs", "--configs", "--quiet", "--no-plots"],
         "demo": ["--episodes", "--jobs", "--quiet", "--no-plots"],
         "sweep": ["--episodes", "--candidates", "--holdout-episodes", "--top", "--jobs",
                   "--quiet"]}


def runnable_blocks(doc: pathlib.Path):
    """(line, language, text) of every runnable block of ``doc``."""
    out, lines = [], doc.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m:
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            assert j < len(lines), f"{doc.name}:{i + 1}: runnable block without its closing fence"
            out.append((i + 1, m.group("lang"), "\n".join(lines[i + 1:j])))
            i = j
        i += 1
    return out


def shrink(command: str) -> str:
    """``command`` with every size option at its small value, and the small options added to
    ``orchard-nav bench / demo / sweep`` where the docs leave them out."""
    words = shlex.split(command, comments=True)
    if not words:
        return ""
    out, i = [], 0
    while i < len(words):
        w = words[i]
        if w.startswith(".venv/bin/"):  # the venv the tests run in (ORCHARD_VENV may move it)
            w = str(BIN / w[len(".venv/bin/"):])
        name, eq, value = w.partition("=")
        if name in SMALL and eq:
            out.append(f"{name}={SMALL[name]}")
        elif w in SMALL and i + 1 < len(words):
            out += [w, SMALL[w]]
            i += 1
        else:
            out.append(w)
        i += 1
    if len(out) >= 2 and out[0].endswith("orchard-nav") and out[1] in ADDED:
        for opt in ADDED[out[1]]:
            if opt not in out and not any(o.startswith(opt + "=") for o in out):
                out += [opt] + ([SMALL[opt]] if opt in SMALL else [])
    return shlex.join(out)


def commands(text: str):
    """The commands of a shell block: continuation lines joined, comments and blanks dropped."""
    joined = re.sub(r"\\\n\s*", " ", text)
    return [c for c in (shrink(line) for line in joined.splitlines()) if c]


ALL = [(doc, line, lang, text) for doc in DOCS for line, lang, text in runnable_blocks(doc)]


def test_the_docs_have_runnable_blocks_and_only_known_languages():
    docs = {doc.name for doc, *_ in ALL}
    assert {"README.md", "benchmarks.md"} <= docs, docs
    assert {lang for _, _, lang, _ in ALL} <= {"bash", "python"}


def test_a_run_is_made_small():
    assert shrink("orchard-nav bench s3.yaml --episodes 400 --jobs 2") == (
        "orchard-nav bench s3.yaml --episodes 1 --jobs 1 --configs improved --quiet --no-plots")
    assert shrink("orchard-nav demo") == "orchard-nav demo --episodes 1 --jobs 1 --quiet --no-plots"
    assert shrink(".venv/bin/python bench/bench_global_planner.py --reps 30  # comment") == (
        f"{BIN / 'python'} bench/bench_global_planner.py --reps 1")
    assert shrink("orchard-nav cover job.yaml --out DIR") == "orchard-nav cover job.yaml --out DIR"
    assert commands("a \\\n  --b 1\n\n# only a comment\nc") == ["a --b 1", "c"]


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    """A folder that holds links to the checkout's files (reports/ excluded)."""
    d = tmp_path_factory.mktemp("docs_commands")
    for entry in ROOT.iterdir():
        if entry.name not in {"reports", ".git", "build"}:
            (d / entry.name).symlink_to(entry)
    return d


@pytest.mark.slow
@pytest.mark.parametrize("doc, line, lang, text", ALL,
                         ids=[f"{d.name}:{n}" for d, n, *_ in ALL])
def test_the_command_block_runs(doc, line, lang, text, scratch):
    env = dict(os.environ, MPLBACKEND="Agg", PATH=f"{BIN}{os.pathsep}{os.environ['PATH']}")
    if lang == "python":
        steps = [[sys.executable, "-c", text]]
    else:
        steps = [["bash", "-c", c] for c in commands(text)]
    for argv in steps:
        done = subprocess.run(argv, cwd=scratch, env=env, capture_output=True, text=True,
                              timeout=TIMEOUT_S, stdin=subprocess.DEVNULL)
        assert done.returncode == 0, (
            f"{doc.relative_to(ROOT)}:{line}: {argv[-1]!r} exited {done.returncode}\n"
            f"{done.stderr[-2000:]}")
