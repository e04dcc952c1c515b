"""What a cluster node needs to run a campaign's samples, checked on every worker before they start.

A worker of an existing Dask cluster (``--scheduler``) runs :class:`~mbs_jitter.campaign.task.SampleTask`
on the scenario it receives pickled; what the pickle does not carry must be on the node:

1. this package, importable by the worker's Python, at the command's version (the task and this
   check are pickled by reference to its modules: without the package the check cannot even be
   loaded, and :func:`mbs_jitter.parallel.run_parallel` says so naming the worker);
2. for every finite-element appendage (``[appendages.<name>.structure]``): its entry in the
   finite-element cache (``$MBS_JITTER_CACHE_DIR/structures``, else
   ``$XDG_CACHE_HOME/mbs-jitter/structures``; the entry's name is a digest of the appendage's
   inputs and of the code that builds it), or NGSolve installed to rebuild it (10-20 s, once per node);
3. for every Nastran appendage: its input files at the path the scenario gives (relative paths
   resolved against the scenario file's folder on the command's machine).

:class:`NodeCheck` is a picklable callable returning None when the node has all of it, else one
sentence naming the first missing piece.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

__all__ = ["NodeCheck", "node_check"]


@dataclass(frozen=True)
class NodeCheck:
    """The check run on every worker (see the module's docstring).

    Attributes
    ----------
    version : str
        the command's ``mbs_jitter.__version__``.
    fe_entries : tuple[tuple[str, str], ...]
        ``(appendage, cache key)`` of each finite-element appendage.
    nastran_files : tuple[tuple[str, str], ...]
        ``(appendage, path)`` of each Nastran input file.
    """

    version: str
    fe_entries: tuple[tuple[str, str], ...] = ()
    nastran_files: tuple[tuple[str, str], ...] = ()

    def __call__(self) -> str | None:
        """None when this node can run the samples, else what it lacks (one sentence).

        Returns
        -------
        str or None
            None, else the first missing piece and how to supply it.
        """
        import importlib.util

        import mbs_jitter

        if mbs_jitter.__version__ != self.version:
            return (f"mbs_jitter {mbs_jitter.__version__} is installed on this node, the command runs "
                    f"{self.version}: install the same version on every node")
        for name, path in self.nastran_files:
            if not Path(path).is_file():
                return (f"appendage {name!r}: its Nastran input {path} is absent on this node: copy the scenario's "
                        f"data to the same path")
        if self.fe_entries:
            from structures import cache

            folder = cache.cache_dir()
            missing = [(n, k) for n, k in self.fe_entries if not (folder / f"{k}.npz").is_file()]
            if missing and importlib.util.find_spec("ngsolve") is None:
                names = ", ".join(n for n, _ in missing)
                return (f"the finite-element cache entry of appendage(s) {names} is absent ({folder}/"
                        f"{missing[0][1]}.npz) and NGSolve is not installed to rebuild it: copy the cache folder "
                        f"to the node (or set MBS_JITTER_CACHE_DIR) or install NGSolve")
        return None


def node_check(scenario) -> NodeCheck:
    """The :class:`NodeCheck` of a validated scenario (built on the command's machine).

    Parameters
    ----------
    scenario : Scenario
        a validated scenario.

    Returns
    -------
    NodeCheck
        the check of its finite-element cache entries and Nastran input files.
    """
    import mbs_jitter

    fe, files = [], []
    base = Path(scenario.source).parent if not scenario.source.startswith("<") else Path.cwd()
    for name, cfg in scenario.appendages.items():
        if cfg.structure is not None:
            from structures import cache

            kind = "wing" if type(cfg.structure).__name__ == "WingStructure" else "antenna"
            fe.append((name, cache.cache_key(f"hybrid-{kind}", cfg.structure.model_dump(mode="json"))))
        elif cfg.nastran is not None:
            for p in (cfg.nastran.f06, cfg.nastran.bdf, cfg.nastran.punch):
                if p is not None:
                    files.append((name, str(Path(p) if Path(p).is_absolute() else (base / p).resolve())))
    return NodeCheck(mbs_jitter.__version__, tuple(fe), tuple(files))
