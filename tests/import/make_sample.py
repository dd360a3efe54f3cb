#!/usr/bin/python3
"""Makes the import sample of tests/import/ (docs/IMPORT.md) from a real drumbeat run of
tests/scenes/tiny-drum.json: sample-events.csv (the collision CSV: the events of the first
1.5 ms) and sample-frames.csv (the particle CSV: the frames at 0 and 10 ms).

    PYTHONPATH=build/python /usr/bin/python3 tests/import/make_sample.py build/bin/drumbeat-sim
"""

import pathlib
import subprocess
import sys
import tempfile

import drumbeat

HERE = pathlib.Path(__file__).resolve().parent
SCENE = HERE.parent / "scenes" / "tiny-drum.json"


def main():
    sim = sys.argv[1] if len(sys.argv) > 1 else "build/bin/drumbeat-sim"
    with tempfile.TemporaryDirectory() as tmp:
        run_file = pathlib.Path(tmp) / "tiny.h5"
        subprocess.run([sim, str(SCENE), "--threads", "1", "--duration", "0.02", "--out",
                        str(run_file)], check=True, capture_output=True)
        run = drumbeat.open(run_file)
        scratch = pathlib.Path(tmp) / "events.csv"
        drumbeat.export_csv(run, scratch, HERE / "sample-frames.csv",
                            window=(0.0, run.frame_times[1] + 1e-9))
        drumbeat.export_csv(run, HERE / "sample-events.csv", window=(0.0, 0.0015))


if __name__ == "__main__":
    main()
