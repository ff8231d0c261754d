"""Streaming the per-curve rows of a sweep to a Parquet file, one row group per block.

pyarrow's ``ParquetWriter`` appends row groups as blocks arrive, so memory stays bounded.
The file is written under a temporary name in the same folder and renamed when complete
(:mod:`opah._atomic`): an interrupted sweep leaves no partial file. The file's key-value
metadata holds the scenario (JSON), the seed and the block size, so the rows can be
traced back to their stream.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import _atomic
from .rows import COLUMNS


def _schema(pa):
    types = {"polygon": pa.int32(), "sample": pa.int64(), "side": pa.int8(), "valid": pa.bool_()}
    return pa.schema([(c, types.get(c, pa.float64())) for c in COLUMNS])


class ParquetSink:
    """Context manager: ``sink.write(rows)`` in canonical order; renamed on a clean exit."""

    def __init__(self, path, metadata: dict):
        self.path = Path(path)
        self.metadata = metadata
        self.rows = 0

    def __enter__(self):
        # pyarrow is the optional "sweep" extra: only writing a Parquet file needs it.
        import pyarrow as pa
        import pyarrow.parquet as pq

        self._pa = pa
        self._stage = _atomic.atomic_path(self.path)
        tmp = self._stage.__enter__()
        meta = {f"opah.{k}": json.dumps(v) for k, v in self.metadata.items()}
        self._schema = _schema(pa).with_metadata(meta)
        try:
            self._writer = pq.ParquetWriter(tmp, self._schema, compression="zstd")
        except BaseException as exc:  # e.g. a full disk: no temporary file, the file named
            self._stage.__exit__(type(exc), exc, exc.__traceback__)
            raise
        return self

    def write(self, rows: dict[str, np.ndarray]) -> None:
        table = self._pa.Table.from_pydict({c: rows[c] for c in COLUMNS}, schema=self._schema)
        self._writer.write_table(table)
        self.rows += table.num_rows

    def __exit__(self, kind, value, tb):
        try:
            self._writer.close()
        except BaseException as exc:
            self._stage.__exit__(type(exc), exc, exc.__traceback__)  # removes the temp file
            raise
        return self._stage.__exit__(kind, value, tb)
