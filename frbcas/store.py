"""HDF5 store of a transient run: the output rows written chunk by chunk as the run goes.

Why HDF5 (through h5py): its datasets are chunked and resizable, so a chunk of output rows is
appended by growing the datasets and writing only the new rows -- the cost of a run's output is
linear in its length and nothing already written is rewritten (a CSV or ``.npy`` file would be
rewritten, or kept whole in memory, to stay a valid file).  The store is flushed after every
chunk, so a run that is interrupted, killed or crashes leaves a file that reads back up to the
last accepted chunk.  Columns are read one at a time without loading the rest (bounded memory for
long run-ups), and the file is a standard, self-describing format (h5py, HDF5 tools, MATLAB,
pandas).

Layout (one file, ``run.h5``)
-----------------------------
* ``t`` (N,): output times, s.
* ``x`` (n_x, N): scaled states of :class:`frbcas.system.TurbochargerModel` (one column per row
  of the run; stored column-major so that one state or output over the whole run is one
  contiguous read).
* ``series`` (n_series, N): the time-series outputs (``model.series_names``), SI.
* ``outputs`` (n_outputs, N): all outputs (``model.output_names``), written on first access.
* attributes: ``meta`` (JSON: settings, parameter vector, names, status, solver counters, the
  chunk schedule position) updated at every checkpoint.
"""

from __future__ import annotations

import json
import os

import numpy as np

#: rows per HDF5 chunk (per column): 2048 float64 = 16 kB
CHUNK_ROWS = 2048
#: raw-data chunk cache per open file (all columns' partial chunks stay cached between appends)
CACHE_BYTES = 64 * 1024 * 1024


def _h5py():
    try:
        import h5py
    except ImportError as err:  # pragma: no cover
        raise ImportError("frbcas stores transients in HDF5: install h5py (pip install 'h5py>=3.8')") from err
    return h5py


class RunStore:
    """Resizable HDF5 datasets of one run (see the module docstring).

    ``path=None`` keeps the file in memory (HDF5 core driver, nothing written to disk): the same
    code path for runs without an output folder.
    """

    def __init__(self, h5file, path):
        self.f = h5file
        self.path = path

    # ---------------------------------------------------------------- open / create
    @classmethod
    def create(cls, path, n_x, series_names, meta=None):
        h5py = _h5py()
        if path is None:
            import uuid
            f = h5py.File(f"mem-{uuid.uuid4().hex}.h5", "w", driver="core", backing_store=False,
                          rdcc_nbytes=CACHE_BYTES)
        else:
            os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
            f = h5py.File(path, "w", rdcc_nbytes=CACHE_BYTES, libver="latest")
        f.create_dataset("t", shape=(0,), maxshape=(None,), chunks=(CHUNK_ROWS,), dtype="f8")
        f.create_dataset("x", shape=(n_x, 0), maxshape=(n_x, None), chunks=(1, CHUNK_ROWS), dtype="f8")
        ns = len(series_names)
        f.create_dataset("series", shape=(ns, 0), maxshape=(ns, None), chunks=(1, CHUNK_ROWS), dtype="f8")
        f.attrs["series_names"] = json.dumps(list(series_names))
        st = cls(f, path)
        st.write_meta(meta or {})
        return st

    @classmethod
    def open(cls, path, mode="r"):
        """Open an existing store (``mode`` "r" or "a")."""
        if not os.path.isfile(path):
            raise FileNotFoundError(f"no run store {path!r}")
        h5py = _h5py()
        f = h5py.File(path, mode, rdcc_nbytes=CACHE_BYTES)
        for k in ("t", "x", "series"):
            if k not in f:
                raise ValueError(f"{path!r} is not a frbcas run store (no dataset {k!r})")
        return cls(f, path)

    # ---------------------------------------------------------------- metadata
    def write_meta(self, meta: dict):
        self.f.attrs["meta"] = json.dumps(meta, default=_json_default)

    def read_meta(self) -> dict:
        return json.loads(self.f.attrs["meta"])

    @property
    def series_names(self):
        return json.loads(self.f.attrs["series_names"])

    # ---------------------------------------------------------------- rows
    @property
    def n(self) -> int:
        return int(self.f["t"].shape[0])

    def append(self, t, X, Y):
        """Append rows: times t (k,), states X (k, n_x), series Y (k, n_series); flushed to disk."""
        k = len(t)
        if k == 0:
            return
        n = self.n
        ds_t, ds_x, ds_s = self.f["t"], self.f["x"], self.f["series"]
        ds_t.resize((n + k,))
        ds_t[n:] = t
        ds_x.resize((ds_x.shape[0], n + k))
        ds_x[:, n:] = np.asarray(X).T
        ds_s.resize((ds_s.shape[0], n + k))
        ds_s[:, n:] = np.asarray(Y).T
        if "outputs" in self.f:  # full outputs of earlier rows are stale for none, missing for the new
            self.f["outputs"].attrs["n_valid"] = min(int(self.f["outputs"].attrs["n_valid"]), n)
        self.flush()

    def truncate(self, n):
        """Keep the first n rows (a resumed run restarts from its last chunk boundary)."""
        for k in ("t", "x", "series", "outputs"):
            if k in self.f:
                ds = self.f[k]
                ds.resize((n,) if ds.ndim == 1 else (ds.shape[0], min(n, ds.shape[1])))
        if "outputs" in self.f:
            self.f["outputs"].attrs["n_valid"] = min(int(self.f["outputs"].attrs["n_valid"]), n)
        self.flush()

    def t(self):
        return self.f["t"][:]

    def column(self, dataset, k, rows=slice(None)):
        return self.f[dataset][k, rows]

    def block(self, dataset, start, stop):
        """Rows [start, stop) of a column-major dataset as a (rows, columns) array."""
        return self.f[dataset][:, start:stop].T

    def last_state(self):
        n = self.n
        return float(self.f["t"][n - 1]), self.f["x"][:, n - 1]

    # ---------------------------------------------------------------- all outputs
    def outputs_valid(self) -> int:
        return int(self.f["outputs"].attrs["n_valid"]) if "outputs" in self.f else 0

    def ensure_outputs(self, n_out, evaluate, block=8192):
        """Write the full outputs of rows not yet evaluated, ``evaluate(X, t) -> (rows, n_out)``,
        block by block (bounded memory)."""
        n = self.n
        if "outputs" not in self.f:
            ds = self.f.create_dataset("outputs", shape=(n_out, n), maxshape=(n_out, None),
                                       chunks=(1, CHUNK_ROWS), dtype="f8")
            ds.attrs["n_valid"] = 0
        ds = self.f["outputs"]
        if ds.shape[1] != n:
            ds.resize((n_out, n))
        start = int(ds.attrs["n_valid"])
        if start >= n:
            return
        t_all = self.f["t"]
        for a in range(start, n, block):
            b = min(a + block, n)
            ds[:, a:b] = np.asarray(evaluate(self.block("x", a, b), t_all[a:b])).T
        ds.attrs["n_valid"] = n
        self.flush()

    # ---------------------------------------------------------------- file
    def flush(self):
        self.f.flush()

    def close(self):
        try:
            self.f.close()
        except Exception:  # pragma: no cover - already closed
            pass


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return str(o)
