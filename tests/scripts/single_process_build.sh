#!/bin/sh
# A build without MPI still works (docs/MPI.md, "Build"): configure a second build folder with
# -DDRUMBEAT_WITH_MPI=OFF, build drumbeat-sim there, check that it links no MPI library, and
# require that it writes the same run file as the MPI-enabled drumbeat-sim started without a
# launcher (every event, frame, ledger and particle dataset and every /meta attribute but run_id).
# Run by tools/test after the main suite when the main build has MPI.
# Usage: single_process_build.sh SOURCE_DIR BUILD_DIR MPI_SIM JOBS
set -eu
src=$1 build=$2 mpi_sim=$3 jobs=$4
launcher=""
if command -v ccache >/dev/null; then
    launcher="-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache"
fi
# shellcheck disable=SC2086
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release -DDRUMBEAT_WERROR=ON \
    -DDRUMBEAT_WITH_MPI=OFF -DDRUMBEAT_BUILD_PYTHON=OFF -DDRUMBEAT_BUILD_BENCH=OFF $launcher \
    >"$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
grep -q "MPI support not built" "$build.configure.log" ||
    { echo "single_process_build: configure did not turn MPI off" >&2; exit 1; }
cmake --build "$build" -j "$jobs" --target drumbeat-sim >"$build.build.log" 2>&1 ||
    { tail -40 "$build.build.log"; exit 1; }
sim="$build/bin/drumbeat-sim"
if ldd "$sim" | grep -qi "libmpi"; then
    echo "single_process_build: $sim links MPI" >&2
    exit 1
fi
work="$build/single-process-check"
rm -rf "$work" && mkdir -p "$work"
scene="$src/tests/scenes/tiny-drum.json"
"$sim" "$scene" --duration 0.1 --threads 1 --out "$work/plain.h5" >"$work/plain.log" 2>&1 ||
    { cat "$work/plain.log"; exit 1; }
"$mpi_sim" "$scene" --duration 0.1 --threads 1 --out "$work/mpi.h5" >"$work/mpi.log" 2>&1 ||
    { cat "$work/mpi.log"; exit 1; }
/usr/bin/python3 "$src/tests/scripts/compare_runs.py" --ignore-meta run_id "$work/plain.h5" \
    "$work/mpi.h5"
echo "single_process_build: drumbeat-sim without MPI builds and writes the same run"
