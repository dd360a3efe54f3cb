#!/usr/bin/python3
"""The stage boundaries of docs/ARCHITECTURE.md, checked on the sources.

Usage: check_boundaries.py ROOT

Scans the C++ sources (.cpp .hpp .h) and the CMake files (CMakeLists.txt, *.cmake) of the stage
directories schema/ recorder/ sim/ analyzer/ tools/ and fails (exit 1) on a forbidden include or
link, printing FILE:LINE: RULE: TEXT for each. The rules:

  analyzer-no-sim      analyzer/ never includes drumbeat/sim/ nor links drumbeat::sim
  schema-standalone    schema/ includes and links no other stage
  hdf5-only-schema     <hdf5.h>, <hdf5_hl.h>, <H5*.h> only in schema/src/; HDF5 linked only by schema/
  zmq-only-recorder    <zmq.h>, <zmq.hpp>, <zmq_addon.hpp> only in recorder/; cppzmq/libzmq linked
                       only by recorder/
  xdmf-in-schema       the XDMF document (its <Xdmf> root element) is written only in schema/
  sim-needs-event-sink the sim library (sim/src, sim/include) includes only event_sink.hpp from
                       the recorder and does not link drumbeat::recorder (drumbeat-sim in
                       sim/app may)

tests/ is not scanned: a test may open a file with the HDF5 C API to corrupt it, or talk ZeroMQ
to a process under test.

ALLOWED lists the known exceptions, each with its reason; a listed exception that no longer
occurs fails too (remove it from the list), so the list only shrinks.
"""
import pathlib
import re
import sys

STAGES = ("schema", "recorder", "sim", "analyzer", "tools")

# (rule, file relative to ROOT, text that occurs on the offending line): known exceptions.
ALLOWED = [
    # An entry: ("rule", "path/of/file", "text on the offending line"), with a comment saying why
    # it stays and what would remove it.
    # A standalone benchmark, not part of the build: tools/bench/mpi_write_bench.sh compiles it
    # against the MPI build of HDF5 to measure writing one run file with parallel HDF5 itself,
    # which the schema does not link (docs/DECISIONS.md item 10). It goes if that bench does.
    ("hdf5-only-schema", "tools/bench/mpi_phdf5_bench.cpp", "#include <hdf5.h>"),
]

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
HDF5_HEADER = re.compile(r"^(hdf5(_hl)?\.h|H5[A-Za-z0-9_]*\.h)$")
ZMQ_HEADER = re.compile(r"^(zmq\.h|zmq\.hpp|zmq_addon\.hpp)$")
STAGE_HEADER = re.compile(r"^drumbeat/(schema|recorder|sim|analyzer)/")
LINK_CALL = re.compile(r"target_link_libraries\s*\(([^)]*)\)", re.S)
STAGE_LIB = re.compile(r"^drumbeat(?:::|_)(schema|recorder|sim|analyzer)$")
HDF5_LIB = re.compile(r"^(HDF5::|hdf5)", re.I)
ZMQ_LIB = re.compile(r"^(cppzmq|libzmq|zmq)", re.I)


def stage_of(rel):
    return rel.parts[0]


def in_sim_library(rel):
    return rel.parts[0] == "sim" and len(rel.parts) > 1 and rel.parts[1] in ("src", "include")


def check_source(rel, lines, out):
    stage = stage_of(rel)
    for n, line in enumerate(lines, 1):
        if "<Xdmf" in line and stage != "schema":
            out.append((rel, n, "xdmf-in-schema", line))
        m = INCLUDE.match(line)
        if not m:
            continue
        header = m.group(1)
        s = STAGE_HEADER.match(header)
        if s:
            other = s.group(1)
            if stage == "analyzer" and other == "sim":
                out.append((rel, n, "analyzer-no-sim", line))
            if stage == "schema" and other != "schema":
                out.append((rel, n, "schema-standalone", line))
            if (in_sim_library(rel) and other == "recorder"
                    and header != "drumbeat/recorder/event_sink.hpp"):
                out.append((rel, n, "sim-needs-event-sink", line))
        name = pathlib.PurePosixPath(header).name
        if HDF5_HEADER.match(name) and rel.parts[:2] != ("schema", "src"):
            out.append((rel, n, "hdf5-only-schema", line))
        if ZMQ_HEADER.match(name) and stage != "recorder":
            out.append((rel, n, "zmq-only-recorder", line))


def check_cmake(rel, text, out):
    stage = stage_of(rel)
    for call in LINK_CALL.finditer(text):
        words = [(w.group(0), call.start(1) + w.start()) for w in re.finditer(r"[^\s]+", call.group(1))]
        if not words:
            continue
        target = words[0][0]
        for lib, pos in words[1:]:
            n = text.count("\n", 0, pos) + 1
            line = text.splitlines()[n - 1]
            s = STAGE_LIB.match(lib)
            if s:
                other = s.group(1)
                if stage == "analyzer" and other == "sim":
                    out.append((rel, n, "analyzer-no-sim", line))
                if stage == "schema" and other != "schema":
                    out.append((rel, n, "schema-standalone", line))
                if target == "drumbeat_sim" and other == "recorder":
                    out.append((rel, n, "sim-needs-event-sink", line))
            if HDF5_LIB.match(lib) and stage != "schema":
                out.append((rel, n, "hdf5-only-schema", line))
            if ZMQ_LIB.match(lib) and stage != "recorder":
                out.append((rel, n, "zmq-only-recorder", line))


def main():
    if len(sys.argv) != 2:
        print("usage: check_boundaries.py ROOT", file=sys.stderr)
        return 2
    root = pathlib.Path(sys.argv[1])
    found = []
    scanned = 0
    for stage in STAGES:
        for path in sorted((root / stage).rglob("*")):
            if not path.is_file():
                continue
            rel = path.relative_to(root)
            if path.suffix in (".cpp", ".hpp", ".h"):
                check_source(rel, path.read_text(errors="replace").splitlines(), found)
            elif path.name == "CMakeLists.txt" or path.suffix == ".cmake":
                check_cmake(rel, path.read_text(errors="replace"), found)
            else:
                continue
            scanned += 1
    if scanned == 0:
        print(f"check_boundaries.py: no sources under {root}", file=sys.stderr)
        return 2
    failed = False
    used = set()
    for rel, n, rule, line in found:
        key = next((a for a in ALLOWED
                    if a[0] == rule and a[1] == rel.as_posix() and a[2] in line), None)
        if key is not None:
            used.add(key)
            continue
        print(f"{rel.as_posix()}:{n}: {rule}: {line.strip()}")
        failed = True
    for a in ALLOWED:
        if a not in used:
            print(f"check_boundaries.py: allowed exception no longer occurs, remove it: {a}")
            failed = True
    print(f"check_boundaries.py: {scanned} files scanned, {len(found)} findings, "
          f"{len(used)} of them allowed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
