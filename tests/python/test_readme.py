"""Every shell and Python example of README.md runs (issue 25): an example that breaks
fails this test, and so CI.

The fenced blocks are taken from README.md in order. ```sh / ```bash blocks run in bash
(`set -euo pipefail`) with `target/release` (the `tunnel-cosim` CLI) and this Python's
bin folder first on PATH; ```python blocks run as scripts (`python block.py`, so a
missing `if __name__ == "__main__":` guard shows as it would for a user). All of them
run in one temporary folder that stands for the repository root: `dist/` and
`scenarios/` are copies, so nothing an example writes can reach the repository (checked
after each block). A block runs after every block above it, so files one example writes
(`run.csv`) are there for the next (`summary run.csv`), also when a single block is
selected with -k.

Markers, an HTML comment on the line right above a block (invisible when rendered):
- `<!-- readme-test: skip: REASON -->`: the block does not run (the set-up commands that
  run the whole CI, long experiments); the reason is required.
- `<!-- readme-test: file NAME -->`: the block (a route CSV, an .ssd) is written to NAME
  in the folder, as the text around it tells the reader to save it.

Stand-ins: a cluster's scheduler `tcp://scheduler:8786` is a Dask LocalCluster this test
starts (one single-threaded worker process), a cluster's shared folder `/shared/...` a
folder of the temporary one. Blocks that use the peer masters (libcosim, Ecos) are
skipped as test_peers.py is when tools/toolchain could not install them.
"""
import dataclasses
import os
import re
import shutil
import subprocess
import sys

import pytest

from conftest import PEER_MODULES, ROOT, cosim_binary, peers_or_skip

README = ROOT / "README.md"
RUN = {"sh": "bash", "bash": "bash", "python": "python"}
# Languages of blocks that are shown, not run (data a run block may save with `file`).
SHOWN = {"csv", "xml", "json", "text", "toml", "yaml", "rust", "c"}
MARKER = re.compile(r"^<!--\s*readme-test:\s*(?P<kind>skip|file)\b:?\s*(?P<arg>.*?)\s*-->\s*$")
FENCE = re.compile(r"^```(?P<lang>[^`\s]*)\s*$")
SCHEDULER = "tcp://scheduler:8786"
SHARED = "/shared/"
BLOCK_TIMEOUT = 300  # s; the whole file takes a few tens of seconds


@dataclasses.dataclass
class Block:
    line: int  # of the opening fence, 1-based
    lang: str
    text: str
    skip: str | None = None
    file: str | None = None

    @property
    def runs(self):
        return self.lang in RUN and self.skip is None

    def id(self):
        return f"line{self.line}-{self.lang}"


def parse(text):
    """The fenced blocks of a Markdown text with their markers; a malformed marker, a
    marker above no block, a block without language or of an unknown one is an error."""
    blocks, marker, fence = [], None, None
    for number, line in enumerate(text.splitlines(), 1):
        if fence is not None:
            if line.strip() == "```":
                blocks.append(dataclasses.replace(fence, text="\n".join(body) + "\n"))
                fence = None
            else:
                body.append(line)
            continue
        m = FENCE.match(line)
        if m:
            lang = m["lang"]
            if lang not in RUN and lang not in SHOWN:
                raise ValueError(f"README.md:{number}: a block of language {lang or '(none)'!r}: "
                                 f"name it one of {sorted(RUN)} to run it or {sorted(SHOWN)} to show it")
            fence, body = Block(number, lang, ""), []
            if marker is not None:
                kind, arg, at = marker
                if kind == "skip":
                    fence.skip = arg
                else:
                    if lang in RUN:
                        raise ValueError(f"README.md:{at}: `file` marks data, not a {lang} block")
                    fence.file = arg
                marker = None
            continue
        if marker is not None:
            raise ValueError(f"README.md:{marker[2]}: a readme-test marker must stand right above a block")
        if line.lstrip().startswith("<!--") and "readme-test" in line:
            m = MARKER.match(line.strip())
            if not m:
                raise ValueError(f"README.md:{number}: malformed marker {line.strip()!r}")
            if not m["arg"]:
                raise ValueError(f"README.md:{number}: a `{m['kind']}` marker needs "
                                 + ("its reason" if m["kind"] == "skip" else "a file name"))
            marker = (m["kind"], m["arg"], number)
    if fence is not None:
        raise ValueError(f"README.md:{fence.line}: block not closed")
    if marker is not None:
        raise ValueError(f"README.md:{marker[2]}: a readme-test marker must stand right above a block")
    return blocks


BLOCKS = parse(README.read_text(encoding="utf-8"))


def test_the_readme_markers_and_blocks_are_well_formed():
    """parse() raised at import for a malformed README; here the rules themselves."""
    ok = parse("a\n<!-- readme-test: skip: takes an hour -->\n```sh\nsleep 3600\n```\n"
               "<!-- readme-test: file r.csv -->\n```csv\n0,0\n```\n```python\nprint(1)\n```\n")
    assert [(b.lang, b.skip, b.file, b.runs) for b in ok] == [
        ("sh", "takes an hour", None, False), ("csv", None, "r.csv", False), ("python", None, None, True)]
    for bad, why in [("<!-- readme-test: skip -->\n```sh\nx\n```\n", "reason"),
                     ("<!-- readme-test: skip: x -->\n\n```sh\nx\n```\n", "right above"),
                     ("<!-- readme-test: file a.sh -->\n```sh\nx\n```\n", "data"),
                     ("```console\n$ x\n```\n", "console"),
                     ("```\nx\n```\n", "(none)"),
                     ("<!-- readme-test: skipp: x -->\n```sh\nx\n```\n", "malformed")]:
        with pytest.raises(ValueError, match=re.escape(why)):
            parse(bad)
    assert any(b.runs for b in BLOCKS) and all(b.skip for b in BLOCKS if b.lang in RUN and not b.runs)


def _snapshot():
    """Every file of the repository outside target/, .venv/, .git and caches, with its size
    and modification time: what an example must not touch."""
    seen = {}
    for folder, dirs, files in os.walk(ROOT):
        rel = os.path.relpath(folder, ROOT)
        if rel == ".":
            dirs[:] = [d for d in dirs if d not in ("target", ".venv", ".git", ".pytest_cache")]
        dirs[:] = [d for d in dirs if d != "__pycache__"]
        for f in files:
            st = os.lstat(os.path.join(folder, f))
            seen[os.path.join(rel, f)] = (st.st_size, st.st_mtime_ns)
    return seen


class Workspace:
    """The temporary repository root the examples run in, and which blocks ran there."""

    def __init__(self, folder):
        self.folder = folder
        self.done = {}  # block line -> None (ok) or the failure message
        self.cluster = None
        for name in ("dist", "scenarios"):
            if not (ROOT / name).is_dir():
                pytest.fail(f"{ROOT / name} is missing: run `cargo run --release -p fmu-pack` (tools/test does)")
            shutil.copytree(ROOT / name, folder / name, symlinks=False)
        self.env = dict(os.environ, PATH=os.pathsep.join(
            [str(cosim_binary().parent), os.path.dirname(sys.executable), os.environ.get("PATH", "")]))

    def scheduler(self):
        if self.cluster is None:
            from dask.distributed import LocalCluster

            self.cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                        dashboard_address=None)
        return self.cluster.scheduler_address

    def stand_ins(self, block):
        text = block.text
        if SCHEDULER in text:
            text = text.replace(SCHEDULER, self.scheduler())
        if SHARED in text:
            (self.folder / "shared").mkdir(exist_ok=True)
            text = text.replace(SHARED, f"{self.folder / 'shared'}/")
        return text

    def run(self, block):
        """Runs (or writes) one block; returns None or why it failed."""
        if block.file:
            (self.folder / block.file).write_text(block.text, encoding="utf-8")
            return None
        text = self.stand_ins(block)
        if RUN[block.lang] == "bash":
            args = ["bash", "-c", "set -euo pipefail\n" + text]
        else:
            script = self.folder / f"readme_line{block.line}.py"
            script.write_text(text, encoding="utf-8")
            args = [sys.executable, script.name]
        before = _snapshot()
        try:
            r = subprocess.run(args, cwd=self.folder, env=self.env, capture_output=True, text=True,
                               timeout=BLOCK_TIMEOUT, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            return f"README.md:{block.line}: the {block.lang} example ran longer than {BLOCK_TIMEOUT} s"
        after = _snapshot()
        changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
        if r.returncode != 0:
            return (f"README.md:{block.line}: the {block.lang} example exits {r.returncode}\n"
                    f"--- stdout\n{r.stdout[-3000:]}\n--- stderr\n{r.stderr[-5000:]}")
        if changed:
            return f"README.md:{block.line}: the example changed files of the repository: {changed}"
        return None

    def close(self):
        if self.cluster is not None:
            self.cluster.close()


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    ws = Workspace(tmp_path_factory.mktemp("readme"))
    yield ws
    ws.close()
    shutil.rmtree(ws.folder, ignore_errors=True)  # the copies of dist/ and scenarios/: 55 MB


def _needs_peers(block):
    return block.lang == "python" and any(re.search(rf"^\s*(from|import)\s+{m}\b", block.text, re.M)
                                          for m in PEER_MODULES)


@pytest.mark.parametrize("block", [b for b in BLOCKS if b.runs], ids=Block.id)
def test_readme_example_runs(block, workspace):
    if _needs_peers(block):
        peers_or_skip()
    earlier = []
    for b in BLOCKS:
        if b.line >= block.line:
            break
        if (b.runs or b.file) and b.line not in workspace.done and not _needs_peers(b):
            workspace.done[b.line] = workspace.run(b)
        if workspace.done.get(b.line):
            earlier.append(b.line)
    failure = workspace.run(block)
    workspace.done[block.line] = failure
    if failure:
        if earlier:
            failure += f"\n(examples above it failed too, at README.md lines {earlier}: their files may be missing)"
        pytest.fail(failure, pytrace=False)
