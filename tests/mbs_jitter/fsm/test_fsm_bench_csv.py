"""Tests of the simulated bench and of the (time, input, output) CSV files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mbs_jitter.fsm.bench import CsvFormatError, IoData, read_io_csv, simulate_bench, write_io_csv
from mbs_jitter.fsm.model import FsmParameterError, identified_parameters


def test_bench_noise_level_is_the_requested_snr():
    # SNR = 10 log10(var(theta) / var(noise)): compare the noisy output with a noise-free run (same seed
    # draws the same PRBS, then the noise)
    p = identified_parameters()
    clean = simulate_bench(p, snr_db=400.0, duration_s=0.5, seed=8)
    noisy = simulate_bench(p, snr_db=40.0, duration_s=0.5, seed=8)
    np.testing.assert_array_equal(clean.u, noisy.u)
    noise = noisy.y - clean.y
    snr = 10 * np.log10(np.var(clean.y) / np.var(noise))
    assert snr == pytest.approx(40.0, abs=0.1)
    assert noisy.intersample == "zoh"
    # static gain: the mean response to a +-1 V PRBS is G_pz times the mean input (Eq. 15, F(0) = G_pz)
    assert np.mean(clean.y) == pytest.approx(p.g_pz_rad_per_V * np.mean(clean.u), abs=2e-3 * p.g_pz_rad_per_V)


def test_bench_input_validated():
    p = identified_parameters()
    with pytest.raises(FsmParameterError, match="excitation"):
        simulate_bench(p, excitation="step")
    with pytest.raises(FsmParameterError, match="chirp_band_hz"):
        simulate_bench(p, excitation="chirp", chirp_band_hz=(10.0, 2e4))
    with pytest.raises(FsmParameterError, match="fs_hz"):
        simulate_bench(p, fs_hz=0.0)


def test_csv_round_trip(tmp_path):
    data = simulate_bench(identified_parameters(), duration_s=0.01, seed=1)
    path = write_io_csv(tmp_path / "bench.csv", data)
    back = read_io_csv(path)
    np.testing.assert_allclose(back.t_s, data.t_s, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(back.u, data.u)
    np.testing.assert_array_equal(back.y, data.y)
    assert back.source == str(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bench.csv"]  # no temporary file left


def _write(tmp_path, text: str):
    p = tmp_path / "data.csv"
    p.write_text(text, encoding="utf-8")
    return p


def _rows(n: int, dt: float = 1e-3) -> list[str]:
    return [f"{i * dt:.6f},{np.sin(i):.6f},{np.cos(i):.6f}" for i in range(n)]


def test_csv_header_and_comments_accepted(tmp_path):
    p = _write(tmp_path, "# bench run\ntime,volt,angle\n\n" + "\n".join(_rows(12)) + "\n")
    d = read_io_csv(p)
    assert d.t_s.size == 12
    assert d.u[1] == pytest.approx(np.sin(1), abs=1e-6)


@pytest.mark.parametrize(
    "lines, line_no, match",
    [
        (["t,u,y"] + _rows(5) + ["0.005,1.0"] + _rows(12)[6:], 7, "3 comma-separated columns"),
        (["t,u,y"] + _rows(4) + ["0.004,abc,1.0"] + _rows(12)[5:], 6, "'abc' is not a number"),
        (_rows(6) + ["0.004,1.0,1.0"] + _rows(12)[7:], 7, "does not increase"),
        (_rows(6) + ["0.0065,1.0,1.0"] + _rows(12)[7:], 7, "non-uniform time step"),
        (_rows(3) + ["0.003,nan,1.0"] + _rows(12)[4:], 4, "non-finite"),
    ],
)
def test_malformed_csv_names_file_and_line(tmp_path, lines, line_no, match):
    p = _write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(CsvFormatError, match=match) as err:
        read_io_csv(p)
    assert f"{p}:{line_no}:" in str(err.value)
    assert "np.float64" not in str(err.value)          # plain numbers, as the file prints them


def test_csv_missing_or_short_file(tmp_path):
    with pytest.raises(CsvFormatError, match="file not found"):
        read_io_csv(tmp_path / "none.csv")
    p = _write(tmp_path, "\n".join(_rows(5)) + "\n")
    with pytest.raises(CsvFormatError, match="at least 10"):
        read_io_csv(p)


def test_io_data_shapes_checked():
    with pytest.raises(CsvFormatError, match="one length"):
        IoData(t_s=np.arange(3.0), u=np.arange(2.0), y=np.arange(3.0), source="test")


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero", "/dev/urandom"])
def test_a_fifo_or_a_device_is_refused_unread(tmp_path, kind):
    import os

    if kind == "fifo":
        path = tmp_path / "io.csv"
        os.mkfifo(path)
        reason = "is a FIFO (named pipe): reading it could wait forever, not a file"
    else:
        path, reason = Path(kind), "is a character device, not a file"
    with pytest.raises(CsvFormatError) as info:
        read_io_csv(path)
    assert str(info.value) == f"{path}: cannot be read: {reason}"


def test_a_time_step_too_small_to_check_is_refused_naming_the_file(tmp_path):
    # at a 1e-12 s step the uniformity check's 1e-12 s rounding allowance is the whole step: a
    # missing sample passed unseen (rows at 0, 1, 2, 4, ... ps read as uniform)
    lines = [f"{i * 1e-12!r},{float(np.sin(i))!r},{float(np.cos(i))!r}" for i in (0, 1, 2, 4, 5, 6, 7, 8, 9, 10, 11)]
    p = _write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(CsvFormatError, match=r"time step 1e-12 s: at least 1e-06 s") as err:
        read_io_csv(p)
    assert str(err.value).startswith(f"{p}: ")


def test_times_with_a_large_offset_are_refused_saying_why(tmp_path):
    # times from 1e9 s (an epoch in seconds) are held to 1.2e-7 s in a double: their 1 ms step
    # varies by that much, and the file was refused as non-uniform, which it is not
    lines = [f"{1e9 + i * 1e-3!r},{float(np.sin(i))!r},{float(np.cos(i))!r}" for i in range(50)]
    p = _write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(CsvFormatError) as err:
        read_io_csv(p)
    message = str(err.value)
    assert message.startswith(f"{p}:") and "held to 1.19e-07 s in a double" in message
    assert "subtract 1e+09 s" in message and "non-uniform" not in message
    # the same file with the time from its first sample is read, at the step of the file
    lines = [f"{i * 1e-3!r},{float(np.sin(i))!r},{float(np.cos(i))!r}" for i in range(50)]
    assert read_io_csv(_write(tmp_path, "\n".join(lines) + "\n")).t_s[1] == pytest.approx(1e-3, rel=1e-12)


def test_a_value_a_double_cannot_square_is_refused_naming_line_and_column(tmp_path):
    # 1e300 squared overflows: the fit ended in numpy's LinAlgError, a traceback (exit 1)
    lines = _rows(12)
    lines[4] = "0.004000,1e300,0.5"
    p = _write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(CsvFormatError, match=r"input = 1e300 is beyond 1e\+100 in magnitude") as err:
        read_io_csv(p)
    assert str(err.value).startswith(f"{p}:5: ")
