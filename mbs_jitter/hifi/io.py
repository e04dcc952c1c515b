"""Saving and reading the datasets of the high-fidelity runs (netCDF-4/HDF5, through :mod:`mbs_io`).

:func:`save_dataset` writes with :func:`mbs_io.write_netcdf` (atomic; every variable with its
``units``, the dataset with its ``assumptions``, both checked there). netCDF attributes are
scalars or flat arrays, so list- and dict-valued attributes (the assumptions) are stored as
JSON strings; :func:`load_dataset` restores the assumptions as a list.
"""

from __future__ import annotations

import json
from pathlib import Path

from mbs_io import netcdf_engine, write_netcdf

__all__ = ["save_dataset", "load_dataset"]


def save_dataset(dataset, path: str | Path) -> Path:
    """Write an ``xarray.Dataset`` of a run to ``path`` (netCDF-4/HDF5), atomically.

    Parameters
    ----------
    dataset : xarray.Dataset
        the run's dataset: every data variable with ``units``, an ``assumptions`` attribute.
    path : str or Path
        the file written.

    Returns
    -------
    Path
        the path written.

    Raises
    ------
    ValueError
        A data variable without ``units`` or a dataset without ``assumptions`` (:func:`mbs_io.write_netcdf`).
    """
    ds = dataset.copy()
    ds.attrs = {k: (json.dumps(v) if isinstance(v, (list, dict, tuple)) else v) for k, v in ds.attrs.items()}
    return write_netcdf(ds, path)


def load_dataset(path: str | Path):
    """Read a dataset written by :func:`save_dataset` (assumptions back as a list).

    Parameters
    ----------
    path : str or Path
        the netCDF file.

    Returns
    -------
    xarray.Dataset
        the dataset, loaded in memory.
    """
    import xarray as xr

    with xr.open_dataset(path, engine=netcdf_engine()) as ds:
        out = ds.load()
    if isinstance(out.attrs.get("assumptions"), str):
        out.attrs["assumptions"] = json.loads(out.attrs["assumptions"])
    return out
