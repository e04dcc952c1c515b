"""``R E A L   E I G E N V E C T O R   N O .`` blocks: grid and scalar-point rows over pages."""

from __future__ import annotations

import math
from array import array

import numpy as np

from ..results import Eigenvectors
from ._kernel import _grid_rows_fast
from ._text import (_same_printed, _same_value, _CTRL, _CTRL_B, _END_OF_JOB, _VEC_TITLE, _blank, _float, _is_int, _is_page_header)


class _VectorGroup:
    """Real eigenvectors of one (superelement, subcase): values in print order, one buffer."""

    def __init__(self, key, line: int) -> None:
        self.key = key
        self.line = line
        self.modes: list[int] = []
        self.cycles: list[float] = []
        self.eigenvalues: list[float] = []
        self.lines: list[int] = []
        self.ref_ids: np.ndarray | None = None      # grid ids of the first vector, once complete
        self.first_ids: list[np.ndarray] = []
        self.ref_sids: list[int] | None = None
        self.first_sids: list[int] = []
        self.buf = array("d")
        self.sbuf = array("d")
        self.count = 0       # grid rows of the open vector
        self.scount = 0      # scalar values of the open vector
        self.open = False
        #: grid groups: the same modes printed again for other grids (MSC SOL 145 prints the
        #: structural grids of every mode, then the aerodynamic grids of every mode); this
        #: group is the first, each later one holds its own grids and values
        self.passes: list[_VectorGroup] = [self]
        self.matched = ""    # how the vectors were matched to an eigenvalue table
        self.matched_table: tuple[int, int, int] | None = None

    @property
    def n_grids(self) -> int:
        return int(self.ref_ids.size) if self.ref_ids is not None else sum(a.size for a in self.first_ids)



class EigenvectorBlocks:
    """Reader of the real eigenvectors (mixed into the parser)."""

    # ---- REAL EIGENVECTOR
    def _group(self, key) -> _VectorGroup:
        """The grid group now printed of (superelement, subcase) ``key``."""
        g = self.groups.get(key)
        if g is None:
            g = self.groups[key] = _VectorGroup(key, self.src.lineno)
            self.group_order.append(key)
        return g.passes[-1]

    def _new_pass(self, key, line: int) -> _VectorGroup:
        first = self.groups[key]
        g = _VectorGroup(key, line)
        first.passes.append(g)
        return g

    def _close_vector(self, g: _VectorGroup, line: int) -> None:
        """The open vector of ``g`` is complete: fix the first vector's grid list, or check the
        vector against it."""
        if not g.open:
            return
        g.open = False
        mode = g.modes[-1]
        if g.ref_ids is None:
            ids = np.concatenate(g.first_ids) if g.first_ids else np.zeros(0, np.int64)
            uniq, counts = np.unique(ids, return_counts=True)
            if np.any(counts > 1):
                raise self.error(f"eigenvector {mode} lists grid {int(uniq[counts > 1][0])} twice", g.lines[-1])
            g.ref_ids, g.first_ids = ids, []
            g.ref_sids, g.first_sids = list(g.first_sids), []
            if len(set(g.ref_sids)) != len(g.ref_sids):
                raise self.error(f"eigenvector {mode} lists a scalar point twice", g.lines[-1])
            if not ids.size and not g.ref_sids:
                raise self.error(f"eigenvector {mode} has no rows", g.lines[-1])
            return
        if g.count != g.ref_ids.size or g.scount != len(g.ref_sids):
            raise self.error(f"eigenvector {mode} has {g.count} grid rows and {g.scount} scalar values where the "
                             f"first eigenvector of the subcase has {g.ref_ids.size} and {len(g.ref_sids)}: "
                             f"rows are missing", g.lines[-1])

    def eigenvector(self, lineno: int, text: str) -> None:
        """A real eigenvector, or its continuation on a new page: the title's cycles and mode
        number, then its grid and scalar-point rows.

        Parameters
        ----------
        lineno : int
            the line number of the title, named in an error.
        text : str
            the title line.
        """
        m = _VEC_TITLE.match(text.replace(" ", ""))
        if m is None:
            raise self.error(f"eigenvector title not understood: {text.strip()[:80]!r}", lineno)
        try:
            cycles = _float(m.group(1)) if m.group(1) is not None else float("nan")
            mode = int(m.group(2))
        except ValueError:
            raise self.error(f"eigenvector title not understood: {text.strip()[:80]!r}", lineno) from None
        key = (self.se, self.subcase)
        g = self._group(key)
        eig, eig_line = self.last_eigenvalue
        self.last_eigenvalue = (float("nan"), 0)
        if g.open and g.modes[-1] == mode and self.last_group is g:
            # the next page of the same vector
            if not _same_value(cycles, g.cycles[-1]):
                raise self.error(f"eigenvector {mode} continues with CYCLES {cycles:g}, was {g.cycles[-1]:g}", lineno)
        else:
            self._close_vector(g, lineno)
            if mode in g.modes:
                # printed again: the next grid group of the subcase's vectors (checked when the
                # groups are joined: the same modes, no grid in two groups)
                g = self._new_pass(key, lineno)
            g.modes.append(mode)
            g.cycles.append(cycles)
            g.eigenvalues.append(eig)
            g.lines.append(lineno)
            g.count = g.scount = 0
            g.open = True
        self.last_group = g
        self._vector_pages(g, mode)

    def _vector_header(self) -> None:
        item = self.next_content()
        if item is None:
            raise self.error("file ends before the eigenvector column header")
        up = item[1].upper()
        if not ("POINT" in up and "TYPE" in up):
            raise self.error(f"expected the column header POINT ID. TYPE T1 ..., found {item[1].strip()[:60]!r}", item[0])

    def _vector_pages(self, g: _VectorGroup, mode: int) -> None:
        """Rows of one vector, over its pages; converted when the vector ends (or every 20000 rows)."""
        self._vector_header()
        rows: list[bytes] = []
        segs: list[list[int]] = []    # [line number of the first row, row count] per run of rows
        ctx = (self.se, self.subcase)
        while True:
            before = len(rows)
            first = self.src.lineno + 1
            stop = self.src.take_rows(rows, peek=True)
            if len(rows) > before:
                segs.append([first, len(rows) - before])
            if len(rows) >= 20000:
                self._vector_rows(g, mode, rows, segs)
            if stop is True:
                if self.src.vector_page(mode, ctx[0], ctx[1], g.cycles[-1], g.eigenvalues[-1]):
                    self.n_pages += 1
                    self.se = ctx[0]
                    continue
                stop = self.src.next()
            if stop is None:
                self._vector_rows(g, mode, rows, segs)
                raise self.error(f"file ends inside eigenvector {mode}")
            m = _CTRL.search(stop[1])
            if m:
                self._vector_rows(g, mode, rows, segs)
                raise self.error(f"control byte 0x{ord(m.group()):02X} at column {m.start() + 1}: "
                                 "the file is damaged here", stop[0])
            ln, t = stop
            if _is_page_header(t):
                self.consume_header(t, row_test=lambda s: " G " in s or " S " in s)
                nxt = self.next_content()
                if nxt is None:
                    raise self.error(f"file ends after a page break inside eigenvector {mode}")
                if (self.se, self.subcase) == ctx and nxt[1].strip().startswith("EIGENVALUE ="):
                    title = self.next_content()
                    if title is not None:
                        mt = _VEC_TITLE.match(title[1].replace(" ", ""))
                        if mt and int(mt.group(2)) == mode:
                            try:
                                e = _float(nxt[1].split("=", 1)[1].split()[0])
                            except (ValueError, IndexError):
                                raise self.error(f"EIGENVALUE line not understood: {nxt[1].strip()[:60]!r}",
                                                 nxt[0]) from None
                            prev = g.eigenvalues[-1]
                            if prev == prev and e != prev:
                                raise self.error(f"eigenvector {mode} continues with EIGENVALUE {e:g}, was {prev:g}",
                                                 nxt[0])
                            if not _same_value(_float(mt.group(1)) if mt.group(1) is not None else float("nan"),
                                               g.cycles[-1]):
                                raise self.error(f"eigenvector {mode} continues with CYCLES {mt.group(1)}, was "
                                                 f"{g.cycles[-1]:g}", title[0])
                            self._vector_header()
                            continue
                        self.src.push(title)
                    self.src.push(nxt)
                    break
                toks = nxt[1].split()
                if (self.se, self.subcase) == ctx and len(toks) >= 3 and _is_int(toks[0]) and toks[1] in ("G", "S", "E", "H"):
                    self.src.push(nxt)      # a repeated page-header line: the rows go on
                    continue
                self.src.push(nxt)
                break
            self.src.push(stop)
            if not _blank(t) and not (t[:1] == "1" and _END_OF_JOB.match(t)):
                toks = t.split()
                if len(toks) >= 3 and any(x in ("G", "S", "E", "H") for x in toks[:3]):
                    raise self.error(f"malformed eigenvector row: {t.strip()[:80]!r}", ln)
            break
        self._vector_rows(g, mode, rows, segs)

    def _vector_rows(self, g: _VectorGroup, mode: int, rows: list[bytes], segs) -> None:
        """Convert and store rows of the open vector of ``g`` (the lists are emptied)."""
        if not rows:
            return True
        blob = b"".join(rows)
        bad = _CTRL_B.search(blob)
        res = None
        if bad is None and len(rows) >= 24:
            res = _grid_rows_fast(rows)
        if res is None:
            ids, vals, sids, svals = self._vector_rows_slow(rows, segs, bad is not None)
        else:
            ids, vals = res
            sids, svals = [], []
        if ids.size:
            if g.ref_ids is None:
                g.first_ids.append(ids)
            else:
                ref = g.ref_ids[g.count:g.count + ids.size]
                if ref.size != ids.size or not np.array_equal(ref, ids):
                    n = min(ref.size, ids.size)
                    diff = np.flatnonzero(ref[:n] != ids[:n])
                    k = int(diff[0]) if diff.size else n
                    ln = self._row_line(segs, k)
                    got = f"grid {int(ids[k])}" if k < ids.size else "no row"
                    want = f"grid {int(ref[k])}" if k < ref.size else "no more rows"
                    raise self.error(f"eigenvector {mode}: {got} where the first eigenvector of the subcase has "
                                     f"{want}: a row is missing, repeated or damaged", ln)
            g.count += ids.size
            g.buf.frombytes(np.ascontiguousarray(vals, dtype=np.float64).tobytes())
        if sids:
            if g.ref_sids is None:
                g.first_sids.extend(sids)
            elif g.ref_sids[g.scount:g.scount + len(sids)] != sids:
                raise self.error(f"eigenvector {mode}: scalar points differ from the first eigenvector of the "
                                 f"subcase", segs[0][0])
            g.scount += len(sids)
            g.sbuf.extend(svals)
        rows.clear()
        segs.clear()

    @staticmethod
    def _row_line(segs, k: int) -> int:
        for s, n in segs:
            if k < n:
                return s + k
            k -= n
        return segs[-1][0] + segs[-1][1]

    def _vector_rows_slow(self, rows, segs, has_ctrl: bool):
        """Per-token conversion (scalar points, irregular layouts, damage): every line must be a
        grid or scalar-point row."""
        lines = [s + i for s, n in segs for i in range(n)]
        gids: list[int] = []
        gvals: list[float] = []
        sids: list[int] = []
        svals: list[float] = []
        for raw, ln in zip(rows, lines):
            t = raw.decode("latin-1").rstrip("\r\n")
            if has_ctrl:
                m = _CTRL.search(t)
                if m:
                    raise self.error(f"control byte 0x{ord(m.group()):02X} at column {m.start() + 1}: "
                                     "the file is damaged here", ln)
            toks = t.split()
            if len(toks) == 8 and toks[1] == "G" and toks[0].isdigit():
                try:
                    vals = [_float(x) for x in toks[2:]]
                except ValueError:
                    raise self.error(f"malformed eigenvector row: {t.strip()[:80]!r}", ln) from None
                gids.append(int(toks[0]))
                gvals.extend(vals)
                continue
            if 3 <= len(toks) <= 8 and toks[1] in ("S", "E", "H") and toks[0].isdigit():
                try:
                    vals = [_float(x) for x in toks[2:]]
                except ValueError:
                    raise self.error(f"malformed eigenvector row: {t.strip()[:80]!r}", ln) from None
                first = int(toks[0])
                sids.extend(range(first, first + len(vals)))
                svals.extend(vals)
                continue
            raise self.error(f"malformed eigenvector row: {t.strip()[:80]!r}", ln)
        ids = np.array(gids, dtype=np.int64)
        if ids.size and ids.max() >= 2 ** 53:
            raise self.error("grid id out of range", lines[0])
        return ids, np.array(gvals, dtype=np.float64).reshape(-1, 6), sids, svals


    @staticmethod
    def _pass_arrays(g: _VectorGroup):
        """(grid ids, (N, n, 6) values, scalar ids, (N, s) values) of one grid group; a vector
        cut by the end of a partial read is padded with NaN."""
        N = len(g.modes)
        ids = g.ref_ids if g.ref_ids is not None else (
            np.concatenate(g.first_ids) if g.first_ids else np.zeros(0, np.int64))
        sids = g.ref_sids if g.ref_sids is not None else list(g.first_sids)
        n, s = ids.size, len(sids)
        vals = np.frombuffer(g.buf, dtype=np.float64) if len(g.buf) else np.zeros(0)
        svals = np.frombuffer(g.sbuf, dtype=np.float64) if len(g.sbuf) else np.zeros(0)
        if vals.size != N * n * 6 or svals.size != N * s:
            v2 = np.full(N * n * 6, np.nan)
            v2[:min(vals.size, v2.size)] = vals[:v2.size]
            vals = v2
            s2 = np.full(N * s, np.nan)
            s2[:min(svals.size, s2.size)] = svals[:s2.size]
            svals = s2
        return ids, vals.reshape(N, n, 6), list(sids), svals.reshape(N, s)

    def _join_passes(self, first: _VectorGroup, complete: bool):
        """The grid groups of one subcase as one set of vectors: every group must hold the modes
        of the first (in any order), and no grid or scalar point may be in two groups."""
        ids, vals, sids, svals = self._pass_arrays(first)
        for k, g in enumerate(first.passes[1:], start=2):
            gi, gv, gs, gsv = self._pass_arrays(g)
            if complete and sorted(g.modes) != sorted(first.modes):
                missing = sorted(set(first.modes) ^ set(g.modes))
                self.block = "REAL EIGENVECTOR"
                raise self.error(f"eigenvectors of subcase {first.key[1]}: grid group {k} (from line {g.line}) holds "
                                 f"modes {g.modes[0]}..{g.modes[-1]}, the first group {first.modes[0]}.."
                                 f"{first.modes[-1]} (mode {missing[0]} is in one only): a vector printed twice "
                                 f"or missing", g.line)
            order = [g.modes.index(m) if m in g.modes else -1 for m in first.modes]
            common = np.intersect1d(ids, gi)
            if common.size or set(sids) & set(gs):
                self.block = "REAL EIGENVECTOR"
                what = f"grid {int(common[0])}" if common.size else f"scalar point {sorted(set(sids) & set(gs))[0]}"
                raise self.error(f"eigenvectors of subcase {first.key[1]}: {what} printed in grid groups 1 and {k}: "
                                 f"a vector printed twice", g.line)
            take = np.array([max(o, 0) for o in order], dtype=int)
            gv, gsv = gv[take], gsv[take]
            gv[np.array(order) < 0] = np.nan
            gsv[np.array(order) < 0] = np.nan
            ids = np.concatenate([ids, gi])
            vals = np.concatenate([vals, gv], axis=1)
            sids = sids + gs
            svals = np.concatenate([svals, gsv], axis=1)
            for m, c, e in zip(g.modes, g.cycles, g.eigenvalues):
                if m in first.modes:
                    j = first.modes.index(m)
                    if not (_same_value(c, first.cycles[j]) and (math.isnan(e) or math.isnan(first.eigenvalues[j])
                                                                    or _same_printed(e, first.eigenvalues[j]))):
                        self.block = "REAL EIGENVECTOR"
                        raise self.error(f"eigenvector {m} of subcase {first.key[1]}: grid group {k} prints CYCLES "
                                         f"{c:.6E}, the first group {first.cycles[j]:.6E}", g.line)
        return ids, vals, sids, svals

    def _vectors(self, complete: bool):
        for key in self.group_order:
            g = self.groups[key]
            if not g.modes:
                continue
            se, sc = key
            ids, vals, sids, svals = self._join_passes(g, complete)
            yield Eigenvectors(se, sc, np.array(g.modes, dtype=int), np.array(g.eigenvalues, dtype=float),
                               np.array(g.cycles, dtype=float), ids.astype(int), vals,
                               np.array(sids, dtype=int), svals, g.line, grid_groups=len(g.passes),
                               matched=g.matched, matched_table=g.matched_table)

    def _check_vectors_against_tables(self, g: _VectorGroup) -> None:
        """Every vector's mode number, CYCLES and EIGENVALUE are those of a row of an eigenvalue
        table, compared at print precision (a title and its row may differ in the last digit).
        The table is the vectors' own subcase's (and superelement's); where none matches (SOL
        146 prints the table without SUBCASE and the vectors under it; superelement data
        recovery prints the system modes under the component's label; a buckling run prints
        a table without SUBCASE before its vectors), the table of the same subcase, else of
        another one, in which every vector finds its row, said in ``matched``; a vector that
        matches no table anywhere is refused."""
        se, sc = g.key
        own = [t for t in self.eig_tables if t["key"][:2] == g.key]
        same_sc = [t for t in self.eig_tables if t["key"][1] == sc and t["key"][:2] != g.key]
        others = [t for t in self.eig_tables if t["key"][1] != sc and t["key"][:2] != g.key]
        if not self.eig_tables:
            g.matched = "no eigenvalue table in the file: not checked"
            return
        bad = None
        for label, tables in ((f"the eigenvalue table of superelement {se}, subcase {sc}", own),
                              (f"the eigenvalue table of subcase {sc}", same_sc),
                              ("an eigenvalue table of another subcase or superelement", others)):
            for t in reversed(tables):
                miss = self._vector_miss(g, t)
                if miss is None:
                    tse, tsc = t["key"][:2]
                    g.matched_table = (tse, tsc, t["line"])
                    how = ("mode number and EIGENVALUE (buckling vectors print no CYCLES)"
                           if all(math.isnan(c) for p in g.passes for c in p.cycles) else
                           "mode number, CYCLES and EIGENVALUE")
                    g.matched = f"{label} (superelement {tse}, subcase {tsc}, line {t['line']}) by {how}"
                    if tables is not own:
                        g.matched += (f": the vectors are printed under superelement {se}, subcase {sc}, "
                                      + ("whose tables they do not match" if own else "which has no table of its own"))
                    return
                if bad is None:
                    bad = miss
        mode, cyc, ln = bad if bad is not None else (g.modes[0], g.cycles[0], g.lines[0])
        raise self.error(f"eigenvector {mode} (CYCLES {cyc:.6E}) of superelement {se}, subcase {sc} matches no row of "
                         f"the REAL EIGENVALUES table{'' if own else 's'} of "
                         f"{'its subcase' if own else 'the file'}: the title or the table is damaged", ln)

    @staticmethod
    def _vector_miss(g: _VectorGroup, t: dict):
        """None when every vector of ``g`` (all its grid groups) has its row in table ``t``, else
        (mode, cycles, line) of the first that has not."""
        rows = t["rows"]
        for p in g.passes:
            for mode, cyc, eig, ln in zip(p.modes, p.cycles, p.eigenvalues, p.lines):
                if not 1 <= mode <= len(rows):
                    return mode, cyc, ln
                row = rows[mode - 1]
                if math.isnan(cyc):     # a buckling vector: its EIGENVALUE line must match
                    if math.isnan(eig) or not _same_printed(eig, row[2]):
                        return mode, cyc, ln
                elif not (_same_printed(cyc, row[4]) and (math.isnan(eig) or _same_printed(eig, row[2]))):
                    return mode, cyc, ln
        return None
