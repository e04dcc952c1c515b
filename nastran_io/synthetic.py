"""Writers of f06 text in the real layout, for tests and benchmarks.

They reproduce the MSC/NX page layout of the blocks read by :mod:`nastran_io.f06`:
page headers (``1`` carriage control, title, date stamp, ``PAGE n``), the eigenvalue
table, eigenvectors (one page per vector, or split over pages), the grid point weight
generator and the MEFFMASS tables, with Nastran's ``%13.6E`` number format and ``0.0``
for exact zeros.
"""

from __future__ import annotations

from typing import TextIO

import numpy as np

__all__ = ["F06Writer", "write_modes_f06"]


def _e(x: float) -> str:
    return "0.0          " if x == 0.0 else f"{x:13.6E}"


class F06Writer:
    """Accumulates f06 pages on a text stream (``newline`` chosen by the caller)."""

    def __init__(self, out: TextIO, title: str = "SYNTHETIC RUN", stamp: str = "MSC Nastran  5/30/13",
                 subcase: int | None = 1, lines_per_page: int = 55) -> None:
        self.out = out
        self.title = title
        self.stamp = stamp
        self.subcase = subcase
        self.page = 0
        self.lines_per_page = lines_per_page

    def header(self) -> None:
        """A page header: title, date stamp and page number, subtitle, subcase label."""
        self.page += 1
        w = self.out.write
        w(f"1    {self.title:<64s}  SEPTEMBER  13, 2016  {self.stamp}   PAGE {self.page:5d}\n")
        w("     DEFAULT\n")
        sc = f"SUBCASE {self.subcase}" if self.subcase is not None else ""
        w(f"0{sc:>122s}\n")

    def banner(self, product: str = "M S C   N a s t r a n", version: str = "2013.0.0") -> None:
        """The two banner lines that carry the product and version."""
        w = self.out.write
        w(f"                                              * *      {product}      * *\n")
        w(f"                                              * *        Version {version}         * *\n")

    def eigenvalues(self, omega2, generalized_mass, order=None) -> None:
        """REAL EIGENVALUES table over as many pages as needed."""
        omega2 = np.asarray(omega2, float)
        gm = np.asarray(generalized_mass, float)
        order = np.arange(1, omega2.size + 1) if order is None else np.asarray(order)
        w = self.out.write
        k = 0
        while k < omega2.size:
            self.header()
            w(" \n                                              R E A L   E I G E N V A L U E S\n")
            w("   MODE    EXTRACTION      EIGENVALUE            RADIANS             CYCLES            GENERALIZED         GENERALIZED\n")
            w("    NO.       ORDER                                                                       MASS              STIFFNESS\n")
            for i in range(k, min(k + self.lines_per_page - 8, omega2.size)):
                lam = omega2[i]
                rad = np.sqrt(abs(lam))
                w(f" {i + 1:8d}  {int(order[i]):8d}       {_e(lam)}       {_e(rad)}       {_e(rad / (2 * np.pi))}"
                  f"       {_e(gm[i])}       {_e(lam * gm[i])}\n")
                k = i + 1

    def eigenvector(self, mode: int, omega2: float, grid_ids, values, rows_per_page: int | None = None) -> None:
        """One REAL EIGENVECTOR block, values (n, 6), split over pages of ``rows_per_page`` rows."""
        values = np.asarray(values, float)
        rows = rows_per_page or (self.lines_per_page - 9)
        w = self.out.write
        cyc = np.sqrt(abs(omega2)) / (2 * np.pi)
        for start in range(0, len(grid_ids), rows):
            self.header()
            w(f"      EIGENVALUE = {_e(omega2)}\n")
            w(f"          CYCLES = {_e(cyc)}         R E A L   E I G E N V E C T O R   N O . {mode:10d}\n")
            w(" \n      POINT ID.   TYPE          T1             T2             T3             R1             R2             R3\n")
            parts = []
            for g, v in zip(grid_ids[start:start + rows], values[start:start + rows]):
                parts.append(f"  {int(g):12d}      G    " + "  ".join(_e(x) for x in v) + "\n")
            w("".join(parts))

    def gpwg(self, M0, reference_point: int = 0) -> None:
        """GRID POINT WEIGHT GENERATOR block for a given M0 (S = identity)."""
        M0 = np.asarray(M0, float)
        m = M0[0, 0]
        cg = np.array([M0[1, 5], -M0[0, 5], M0[0, 4]]) / m
        w = self.out.write
        self.header()
        w("                           O U T P U T   F R O M   G R I D   P O I N T   W E I G H T   G E N E R A T O R\n")
        w(f"0                                                     REFERENCE POINT = {reference_point:8d}\n")
        w("                                                                M O\n")
        for r in M0:
            w("                      * " + " ".join(f"{x:13.6E}" for x in r) + " *\n")
        w("                                                                 S\n")
        for r in np.eye(3):
            w("                                           * " + " ".join(f"{x:13.6E}" for x in r) + " *\n")
        w("                               DIRECTION\n")
        w("                          MASS AXIS SYSTEM (S)     MASS              X-C.G.        Y-C.G.        Z-C.G.\n")
        for k, lab in enumerate("XYZ"):
            c = cg.copy()
            c[k] = 0.0
            w(f"                                  {lab}           {m:13.6E}     " + " ".join(f"{x:13.6E}" for x in c) + "\n")
        S = np.array([[0, -cg[2], cg[1]], [cg[2], 0, -cg[0]], [-cg[1], cg[0], 0]])
        J = M0[3:, 3:] + m * S @ S
        w("                                                                I(S)\n")
        for r in J:
            w("                                           * " + " ".join(f"{x:13.6E}" for x in r) + " *\n")
        ev, Q = np.linalg.eigh(J)
        w("                                                                I(Q)\n")
        for k in range(3):
            w("                                           * " + " " * (14 * k) + f"{ev[k]:13.6E}" + " " * (14 * (2 - k)) + " *\n")
        w("                                                                 Q\n")
        for r in Q:
            w("                                           * " + " ".join(f"{x:13.6E}" for x in r) + " *\n")
        w("\n")

    def modal_table(self, title: str, freq_hz, values) -> None:
        """A MEFFMASS table (``MODAL PARTICIPATION FACTORS`` etc.), values (N, 6)."""
        values = np.asarray(values, float)
        w = self.out.write
        k = 0
        while k < values.shape[0]:
            self.header()
            w(f"0{title:^120s}\n")
            w("     MODE     FREQUENCY               T1                T2                T3                R1                R2                R3\n")
            w("      NO.\n")
            for i in range(k, min(k + self.lines_per_page - 8, values.shape[0])):
                w(f"  {i + 1:7d}   {freq_hz[i]:13.6E}     " + "     ".join(f"{x:13.6E}" for x in values[i]) + "\n")
                k = i + 1

    def end(self) -> None:
        """The END OF JOB line."""
        self.out.write("1                                        * * * END OF JOB * * *\n")


def write_modes_f06(out: TextIO, omega2, generalized_mass, grid_ids, vectors, M0=None,
                    participation=None, effective_mass=None, reference_point: int = 0,
                    rows_per_page: int | None = None) -> None:
    """Write a whole normal-modes f06: banner, GPWG (if M0), eigenvalues, eigenvectors
    (N, n, 6) and the MEFFMASS tables (participation (N, 6), effective mass (N, 6))."""
    wr = F06Writer(out)
    wr.banner()
    if M0 is not None:
        wr.gpwg(M0, reference_point)
    wr.eigenvalues(omega2, generalized_mass)
    for i, vec in enumerate(np.asarray(vectors, float)):
        wr.eigenvector(i + 1, float(np.asarray(omega2)[i]), grid_ids, vec, rows_per_page)
    freq = np.sqrt(np.abs(np.asarray(omega2, float))) / (2 * np.pi)
    if participation is not None:
        wr.header()
        out.write("0                                  M O D A L   E F F E C T I V E   M A S S   S U M M A R Y\n")
        wr.modal_table("MODAL PARTICIPATION FACTORS", freq, participation)
    if effective_mass is not None:
        wr.modal_table("MODAL EFFECTIVE MASS", freq, effective_mass)
    wr.end()


def write_large_f06(path, target_mb: float = 100.0, n_grids: int = 2000, seed: int = 0) -> dict:
    """Write a synthetic normal-modes f06 of about ``target_mb`` megabytes (many modes of
    ``n_grids`` grids, vectors split over pages) and return its sizes.

    The file is written to a temporary name and renamed when complete.
    """
    import os
    from pathlib import Path

    path = Path(path)
    rng = np.random.default_rng(seed)
    ids = np.arange(1, n_grids + 1)
    row_bytes = 105
    n_modes = max(1, int(target_mb * 1e6 / (row_bytes * n_grids * 1.06)))
    omega2 = np.sort(rng.uniform(1e2, 1e8, n_modes))
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="latin-1", newline="\n") as fh:
        wr = F06Writer(fh)
        wr.banner()
        wr.eigenvalues(omega2, np.ones(n_modes))
        base = rng.normal(size=(n_grids, 6))
        for i in range(n_modes):
            wr.eigenvector(i + 1, float(omega2[i]), ids, base * (1.0 + 1e-3 * i))
        wr.end()
    os.replace(tmp, path)
    return {"n_modes": n_modes, "n_grids": n_grids, "size_MB": path.stat().st_size / 1e6}


def benchmark_large_f06(target_mb: float = 100.0) -> dict:
    """Parse time and peak memory of a synthetic ``target_mb`` MB f06 (figures with units)."""
    import resource
    import tempfile
    import time
    from pathlib import Path

    from .f06 import read_f06

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "large.f06"
        sizes = write_large_f06(path, target_mb)
        rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        t0 = time.perf_counter()
        result = read_f06(path)
        dt = time.perf_counter() - t0
        rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        v = result.vectors()
        return {
            "f06_size_MB": sizes["size_MB"], "n_modes": v.n_modes, "n_grids": int(v.grid_ids.size),
            "parse_time_s": dt, "parse_rate_MB_per_s": sizes["size_MB"] / dt,
            "result_array_MB": v.values.nbytes / 1e6,
            "peak_rss_growth_MB": max(0, rss1 - rss0) / 1024.0,
        }
