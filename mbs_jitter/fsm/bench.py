"""A simulated identification bench (the paper's Fig. 14 as a model) and input/output CSV files.

Bench: a voltage excitation (PRBS held by the DAC, or a linear chirp), the mirror of
Eq. (15) simulated exactly (zero-order hold of the PRBS, first-order hold of the chirp),
and a vibrometer reading the tilt with white noise at a given signal-to-noise ratio
``SNR = 10 log10(var(theta) / var(noise))``.

CSV files hold three columns, time (s), input and output, with an optional header line
and ``#`` comment lines.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.signal import cont2discrete

from mbs_io import atomic_path, read_only
from mbs_jitter.config.limits import MAX_BENCH_VALUE, MIN_BENCH_STEP_S
from mbs_jitter.errors import InputError
from mbs_jitter._kernels.fsm import dlsim_kernel
from mbs_jitter.fsm.model import FsmParameterError, FsmParameters, check_positive, fsm_state_space

__all__ = ["CsvFormatError", "IoData", "simulate_bench", "read_io_csv", "write_io_csv"]


class CsvFormatError(InputError):
    """A malformed input/output CSV file (names the file and the line)."""


@dataclass(frozen=True)
class IoData:
    """Sampled input/output data of an identification experiment.

    Attributes
    ----------
    t_s : ndarray, shape (N,)
        time, s.
    u : ndarray, shape (N,)
        input (V on the bench).
    y : ndarray, shape (N,)
        output (rad on the bench).
    source : str
        file name or a description of the simulation.
    noise_std : float
        standard deviation of the added output noise, when known (nan otherwise).
    intersample : str
        input behaviour between samples (``"zoh"``, ``"foh"`` or ``"unknown"``).
    """

    t_s: np.ndarray
    u: np.ndarray
    y: np.ndarray
    source: str
    noise_std: float = float("nan")
    intersample: str = "unknown"

    def __post_init__(self) -> None:
        for name in ("t_s", "u", "y"):
            object.__setattr__(self, name, read_only(getattr(self, name)))
        if not (self.t_s.ndim == 1 and self.t_s.shape == self.u.shape == self.y.shape):
            raise CsvFormatError(f"{self.source}: t_s, u and y must be 1-D of one length")


def simulate_bench(
    params: FsmParameters,
    *,
    fs_hz: float = 20e3,
    duration_s: float = 1.0,
    excitation: str = "prbs",
    amplitude_V: float = 1.0,
    snr_db: float = 40.0,
    clock_samples: int = 1,
    chirp_band_hz: tuple[float, float] = (10.0, 5000.0),
    seed: int = 0,
) -> IoData:
    """Simulate the bench: excitation -> mirror -> vibrometer with noise.

    Parameters
    ----------
    params : FsmParameters
        the mirror being measured.
    fs_hz : float, optional
        sample rate of the acquisition, Hz.
    duration_s : float, optional
        record length, s.
    excitation : {"prbs", "chirp"}, optional
        ``"prbs"`` (random binary +-amplitude, held ``clock_samples`` samples) or ``"chirp"``
        (linear sweep over ``chirp_band_hz``).
    amplitude_V : float, optional
        excitation amplitude, V.
    snr_db : float, optional
        output signal-to-noise ratio, dB (noise: white, Gaussian).
    clock_samples : int, optional
        samples each PRBS level is held.
    chirp_band_hz : tuple[float, float], optional
        start and end frequency of the chirp, Hz.
    seed : int, optional
        random seed of the PRBS and of the noise.

    Returns
    -------
    IoData
        With the noise standard deviation and the input intersample behaviour recorded.
    """
    fs = check_positive("bench", "fs_hz", fs_hz)
    dur = check_positive("bench", "duration_s", duration_s)
    amp = check_positive("bench", "amplitude_V", amplitude_V)
    if not np.isfinite(snr_db):
        raise FsmParameterError(f"bench: snr_db must be finite, got {snr_db!r}")
    if not isinstance(clock_samples, (int, np.integer)) or clock_samples < 1:
        raise FsmParameterError(f"bench: clock_samples must be an integer >= 1, got {clock_samples!r}")
    rng = np.random.default_rng(seed)
    n = int(round(dur * fs))
    t = np.arange(n) / fs
    if excitation == "prbs":
        bits = rng.integers(0, 2, size=n // clock_samples + 1) * 2.0 - 1.0
        u = amp * np.repeat(bits, clock_samples)[:n]
        method = "zoh"
    elif excitation == "chirp":
        f0, f1 = chirp_band_hz
        if not (0 < f0 < f1 < fs / 2):
            raise FsmParameterError(f"bench: chirp_band_hz must satisfy 0 < f0 < f1 < fs/2, got {chirp_band_hz!r}")
        u = amp * np.sin(2 * np.pi * (f0 * t + 0.5 * (f1 - f0) / dur * t * t))
        method = "foh"
    else:
        raise FsmParameterError(f"bench: excitation must be 'prbs' or 'chirp', got {excitation!r}")
    sys = fsm_state_space(params)
    ad, bd, cd, dd, _ = cont2discrete((sys.A, sys.B, sys.C, sys.D), 1.0 / fs, method=method)
    y0 = dlsim_kernel(
        np.ascontiguousarray(ad), np.ascontiguousarray(bd), np.ascontiguousarray(cd), np.ascontiguousarray(dd), u[:, None]
    )[:, 0]
    noise_std = float(np.std(y0) / 10 ** (snr_db / 20.0))
    y = y0 + noise_std * rng.standard_normal(n)
    return IoData(
        t_s=t,
        u=u,
        y=y,
        source=f"simulated bench: {excitation}, {amp:g} V, fs {fs:g} Hz, {dur:g} s, SNR {snr_db:g} dB, seed {seed}",
        noise_std=noise_std,
        intersample=method,
    )


def read_io_csv(path: str | os.PathLike) -> IoData:
    """Read a (time, input, output) CSV file.

    The first non-comment line may be a header (three non-numeric names); ``#`` starts a
    comment line; blank lines are skipped. Time must increase uniformly.

    Raises
    ------
    CsvFormatError
        Naming the file and the line: missing file, wrong number of columns, a value that is
        not a finite number or beyond ``MAX_BENCH_VALUE`` in magnitude, non-increasing or
        non-uniform time (or times too large for a double to hold their step), a step below
        ``MIN_BENCH_STEP_S``, fewer than 10 rows.

    Parameters
    ----------
    path : str or os.PathLike
        the CSV file.

    Returns
    -------
    IoData
        its columns, ``source`` the file's path.
    """
    from mbs_io import InputFileError, check_input_file

    p = Path(path)
    try:  # a FIFO, a device or a folder is refused without being opened
        check_input_file(p, what="CSV")
        text = p.read_text(encoding="utf-8")
    except InputFileError as exc:
        raise CsvFormatError(f"{p}: file not found" if exc.reason == "no such file" else
                             f"{p}: cannot be read: {exc.reason}") from None
    except FileNotFoundError:
        raise CsvFormatError(f"{p}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CsvFormatError(f"{p}: cannot be read: {exc}") from None
    rows: list[tuple[float, float, float]] = []
    lines: list[int] = []
    header_seen = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = [f.strip() for f in line.split(",")]
        if len(fields) != 3:
            raise CsvFormatError(f"{p}:{lineno}: expected 3 comma-separated columns (time, input, output), got {len(fields)}")
        try:
            vals = tuple(float(f) for f in fields)
        except ValueError:
            if not rows and not header_seen and all(f and not _is_number(f) for f in fields):
                header_seen = True
                continue
            bad = next(f for f in fields if not _is_number(f))
            raise CsvFormatError(f"{p}:{lineno}: value {bad!r} is not a number") from None
        if not all(np.isfinite(vals)):
            raise CsvFormatError(f"{p}:{lineno}: non-finite value in {fields}")
        if any(abs(v) > MAX_BENCH_VALUE for v in vals):
            k = next(k for k, v in enumerate(vals) if abs(v) > MAX_BENCH_VALUE)
            raise CsvFormatError(f"{p}:{lineno}: {_COLUMNS[k]} = {fields[k]} is beyond {MAX_BENCH_VALUE:g} in magnitude "
                                 "(the fit squares and sums the values, which must stay within a double)")
        rows.append(vals)  # type: ignore[arg-type]
        lines.append(lineno)
    if len(rows) < 10:
        raise CsvFormatError(f"{p}: {len(rows)} data rows, at least 10 needed")
    data = np.array(rows)
    dt = np.diff(data[:, 0])
    if np.any(dt <= 0):
        i = int(np.nonzero(dt <= 0)[0][0]) + 1
        raise CsvFormatError(f"{p}:{lines[i]}: time {float(data[i, 0]):.9g} s does not increase (previous "
                             f"{float(data[i - 1, 0]):.9g} s)")
    mean = float(np.median(dt))
    if mean < MIN_BENCH_STEP_S:
        raise CsvFormatError(f"{p}: time step {mean:.9g} s: at least {MIN_BENCH_STEP_S:g} s (a 1 MHz sampler) is "
                             "read, the time column in seconds")
    off = np.abs(dt - mean) > 1e-6 * mean + 1e-12
    if np.any(off):
        i = int(np.nonzero(off)[0][0]) + 1
        t_max = float(np.max(np.abs(data[:, 0])))
        resolution = float(np.spacing(t_max))
        if 2.0 * resolution > 1e-6 * mean + 1e-12:
            # the step is uniform as far as a double holds the times: the offset hides it
            raise CsvFormatError(
                f"{p}:{lines[i]}: times up to {t_max:.9g} s are held to {resolution:.3g} s in a double, too coarse "
                f"to check the step {mean:.9g} s to 1e-6 of it; give the time from the first sample (subtract "
                f"{float(data[0, 0]):.9g} s)")
        raise CsvFormatError(
            f"{p}:{lines[i]}: non-uniform time step {float(dt[i - 1]):.9g} s (the file's step is {mean:.9g} s)"
        )
    # the text holds rounded times: rebuild the uniform grid from the first time and the step
    t = data[0, 0] + mean * np.arange(data.shape[0])
    return IoData(t_s=t, u=data[:, 1], y=data[:, 2], source=str(p))


#: the columns of an identification file, for the messages
_COLUMNS = ("time", "input", "output")


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def write_io_csv(path: str | os.PathLike, data: IoData) -> Path:
    """Write ``data`` as a (time, input, output) CSV with a header, atomically (:func:`mbs_io.atomic_path`).

    Parameters
    ----------
    path : str or os.PathLike
        the file written.
    data : IoData
        the record; its ``source`` is written as a comment line.

    Returns
    -------
    Path
        ``path``.
    """
    p = Path(path)
    body = np.column_stack([data.t_s, data.u, data.y])
    with atomic_path(p) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(f"# {data.source}\n")
            fh.write("time_s,input,output\n")
            np.savetxt(fh, body, delimiter=",", fmt="%.17g")
    return p
