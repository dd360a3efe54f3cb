"""drumbeat.live on a real stream (drumbeat-sim --stream) and drumbeat.Client against
drumbeat-analyze serve: the numbers equal those of the saved run file."""

import shutil
import socket
import subprocess
import time

import numpy as np
import pytest

import drumbeat
from conftest import ROOT, program, run_cli


def test_live_running_totals_end_with_the_replay_result(tmp_path):
    endpoint = f"ipc://{tmp_path}/live.ipc"
    stream = drumbeat.live(endpoint, every=0.05, timeout=120)
    out = tmp_path / "live.h5"
    sim = subprocess.Popen([program("drumbeat-sim"), str(ROOT / "tests/scenes/tiny-drum.json"),
                            "--threads", "1", "--duration", "0.15", "--out", str(out),
                            "--stream", endpoint], stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE, text=True)
    items = list(stream)
    assert sim.wait(timeout=120) == 0, sim.stderr.read()
    final = items[-1]
    progress = items[:-1]
    assert final["final"] is True and final["complete"] is True
    assert len(progress) >= 2
    times = [p["time"] for p in progress]
    assert times == sorted(times)
    replay = drumbeat.open(out).rrte()
    assert final["result"] == replay.json
    assert np.isfinite(progress[-1]["total_rrte"])


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def service(tiny_run, tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    shutil.copy(tiny_run, data / "tiny.h5")
    endpoint = f"tcp://127.0.0.1:{free_port()}"
    server = subprocess.Popen([program("drumbeat-analyze"), "serve", "--data-dir", str(data),
                               "--bind", endpoint, "--allow-shutdown"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    client = drumbeat.Client(endpoint, timeout=30)
    for _ in range(100):  # until it answers
        try:
            client.ping()
            break
        except TimeoutError:
            time.sleep(0.1)
    yield client, data / "tiny.h5"
    try:
        client.request("shutdown")
    finally:
        client.close()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()


def test_client_rrte_equals_the_cli(service):
    client, path = service
    assert client.list() == ["tiny.h5"]
    assert client.info("tiny.h5")["events"] == drumbeat.open(path).info()["events"]
    reply = client.rrte("tiny.h5", grid=[8, 10], window=[(0, 0.1), (0.1, 0.2)])
    cli, _ = run_cli("rrte", path, "--grid", "8", "--grid", "10", "--window", "0:0.1",
                     "--window", "0.1:0.2")
    assert len(reply["results"]) == len(cli) == 4
    for r, c in zip(reply["results"], cli):
        assert r["total_rrte"] == c["total_rrte"]
        expected = np.array([[np.nan if v is None else v for v in row] for row in c["radial"]])
        assert np.array_equal(r["radial"], expected, equal_nan=True)
    with pytest.raises(drumbeat.ServiceError) as e:
        client.info("../outside.h5")
    assert e.value.code == "bad_path"


def test_live_without_a_sender_times_out_with_os_error(tmp_path):
    stream = drumbeat.live(f"ipc://{tmp_path}/quiet.ipc", timeout=0.5)
    with pytest.raises(OSError, match="no hello received"):
        next(stream)
    with pytest.raises(ValueError, match="allow-remote|loopback"):
        drumbeat.live("tcp://0.0.0.0:5999")
