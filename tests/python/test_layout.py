"""The library's stage folders (README's map) as the code has them: every header and source
sits in one of the seven stages, a stage includes only itself and the stages above it in
the map (core, io, surface, measure, convert, simplify, match), the front ends (CLI, Python
module) include only public headers, and each stage has one binding file."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
NATIVE = ROOT / "native"
STAGES = ["core", "io", "surface", "measure", "convert", "simplify", "match"]
# "uos/<stage>/..." (public or internal) or "<stage>/..." (a source-private header).
INCLUDE = re.compile(r'#include "(?:uos/)?(' + "|".join(STAGES) + r')/([^"]+)"')


def library_files():
    for top in (NATIVE / "src", NATIVE / "include" / "uos"):
        for path in sorted(top.rglob("*")):
            if path.is_file():
                yield top, path


def test_every_library_file_is_in_a_stage_folder():
    stray = [str(p.relative_to(NATIVE)) for top, p in library_files() if p.relative_to(top).parts[0] not in STAGES]
    assert stray == []
    for stage in STAGES:
        assert (NATIVE / "src" / stage).is_dir() and (NATIVE / "include" / "uos" / stage).is_dir(), stage


def test_a_stage_includes_only_the_stages_above_it():
    rank = {s: i for i, s in enumerate(STAGES)}
    upward = []
    checked = 0
    for top, path in library_files():
        stage = path.relative_to(top).parts[0]
        for line in path.read_text().splitlines():
            m = INCLUDE.match(line.strip())
            if not m:
                continue
            checked += 1
            if rank[m.group(1)] > rank[stage]:
                upward.append(f"{path.relative_to(NATIVE)} includes {m.group(1)}/{m.group(2)}")
    assert checked > 100  # the pattern sees the includes
    assert upward == []


def test_public_headers_include_no_source_private_header():
    bad = []
    for path in sorted((NATIVE / "include" / "uos").rglob("*.h")):
        for line in path.read_text().splitlines():
            if line.startswith('#include "') and not line.startswith('#include "uos/'):
                bad.append(f"{path.relative_to(NATIVE)}: {line}")
    assert bad == []


def test_front_ends_include_only_public_headers():
    bad = []
    for folder in ("cli", "python"):
        for path in sorted((NATIVE / folder).glob("*.[ch]*")):
            for line in path.read_text().splitlines():
                m = INCLUDE.match(line.strip())
                if m and ("/internal/" in line or not line.strip().startswith('#include "uos/')):
                    bad.append(f"{folder}/{path.name}: {line.strip()}")
    assert bad == []


def test_one_binding_file_per_stage():
    python = NATIVE / "python"
    assert sorted(p.stem for p in python.glob("bind_*.cpp")) == sorted(f"bind_{s}" for s in STAGES)
    for stage in STAGES:
        text = (python / f"bind_{stage}.cpp").read_text()
        assert f"void bind_{stage}(py::module_& m)" in text
        assert f"bind_{stage}(m);" in (python / "uos_module.cpp").read_text()
        # A binding file binds its own stage (and may use the stages above it).
        used = {m.group(1) for m in INCLUDE.finditer(text)}
        assert stage in used, stage
        assert all(STAGES.index(u) <= STAGES.index(stage) for u in used), (stage, used)
