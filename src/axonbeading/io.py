"""Atomic output files: a crash never leaves a half-written result."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import tempfile
from pathlib import Path

__all__ = ["atomic_path", "atomic_write_text", "write_json", "csv_text", "write_csv", "append_text", "save_figure",
           "save_animation", "save_npz", "AppendableArray"]


@contextlib.contextmanager
def atomic_path(path, suffix=None):
    """Yield a temporary path beside ``path``; on success it replaces ``path`` (mode 0644)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=suffix or path.suffix)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file, fsync and ``os.replace``."""
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    return Path(path)


def write_json(path, obj) -> Path:
    """Atomically write ``obj`` as indented JSON (NaN written as ``null``)."""
    return atomic_write_text(path, json.dumps(_nan_to_none(obj), indent=2) + "\n")


def csv_text(rows, fieldnames, header: bool = True) -> str:
    """Dict rows as CSV text in the given column order: floats by ``repr`` (exact round trip), NaN as an empty cell."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fieldnames, lineterminator="\n")
    if header:
        w.writeheader()
    for row in rows:
        w.writerow({k: ("" if isinstance(v, float) and v != v else repr(float(v)) if isinstance(v, float) else v) for k, v in row.items()})
    return buf.getvalue()


def write_csv(path, rows, fieldnames) -> Path:
    """Atomically write dict rows as CSV with the given column order (NaN as an empty cell)."""
    return atomic_write_text(path, csv_text(rows, fieldnames))


def append_text(path, text: str) -> None:
    """Append ``text`` to ``path`` and fsync (an append-only log: a crash loses at most the line being written)."""
    with open(path, "a", encoding="utf-8", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())


def save_figure(fig, path) -> Path:
    """Atomically save a matplotlib figure (format from the suffix)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, bbox_inches="tight")
    return Path(path)


def save_animation(anim, path, fps: int = 12) -> Path:
    """Atomically save a matplotlib animation as a GIF (Pillow) and close its figure."""
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter

    with atomic_path(path) as tmp:
        anim.save(tmp, writer=PillowWriter(fps=fps))
    plt.close(anim._fig)
    return Path(path)


def save_npz(path, **arrays) -> Path:
    """Atomically write numpy arrays to ``path`` (``.npz``)."""
    import numpy as np

    with atomic_path(path, ".npz") as tmp:
        np.savez(tmp, **arrays)
    return Path(path)


def _nan_to_none(obj):
    if isinstance(obj, float):
        return None if obj != obj or obj in (float("inf"), float("-inf")) else obj
    if isinstance(obj, dict):
        return {k: _nan_to_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_nan_to_none(v) for v in obj]
    return obj


class AppendableArray:
    """An append-only ``.npy`` file of fixed-shape records (O(1) per record; readable by ``np.load`` at any time).

    Each ``append`` writes the record at the end and then rewrites the header (fixed size, one
    write) with the new count, so a crash leaves a valid file holding every record appended
    before it.  ``truncate(n)`` keeps the first ``n`` records (a resume).
    """

    HEADER = 128  # bytes: room for shapes up to ~10^15 records

    def __init__(self, path, record_shape, dtype="<f8"):
        import numpy as np

        self.path = Path(path)
        self.shape, self.dtype = tuple(record_shape), np.dtype(dtype)
        self.record_bytes = int(np.prod(self.shape, dtype=np.int64)) * self.dtype.itemsize
        if self.path.exists():
            with open(self.path, "rb") as f:
                np.lib.format.read_magic(f)
                shape, _, dt = np.lib.format.read_array_header_1_0(f)
            if tuple(shape[1:]) != self.shape or np.dtype(dt) != self.dtype:
                raise ValueError(f"{self.path} holds records of shape {shape[1:]}, not {self.shape}")
            self.count = shape[0]
        else:
            self.count = 0
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with open(self.path, "wb") as f:
                f.write(self._header(0))

    def _header(self, count: int) -> bytes:
        import numpy as np

        d = {"descr": np.lib.format.dtype_to_descr(self.dtype), "fortran_order": False, "shape": (count, *self.shape)}
        text = repr(d).encode("latin1")
        pad = self.HEADER - len(np.lib.format.MAGIC_PREFIX) - 2 - 2 - len(text) - 1
        return np.lib.format.MAGIC_PREFIX + bytes([1, 0]) + (self.HEADER - 10).to_bytes(2, "little") + text + b" " * pad + b"\n"

    def append(self, record) -> None:
        import numpy as np

        data = np.ascontiguousarray(record, dtype=self.dtype)
        if data.shape != self.shape:
            raise ValueError(f"record of shape {data.shape}, expected {self.shape}")
        with open(self.path, "r+b") as f:
            f.seek(self.HEADER + self.count * self.record_bytes)
            f.write(data.tobytes())
            f.flush()
            os.fsync(f.fileno())
            self.count += 1
            f.seek(0)
            f.write(self._header(self.count))
            f.flush()
            os.fsync(f.fileno())

    def truncate(self, count: int) -> None:
        """Keep the first ``count`` records."""
        count = min(count, self.count)
        with open(self.path, "r+b") as f:
            f.write(self._header(count))
            f.truncate(self.HEADER + count * self.record_bytes)
        self.count = count

    def read(self):
        import numpy as np

        return np.load(self.path)
