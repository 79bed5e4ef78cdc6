"""Parquet files and data sets (directories of Parquet files), read with pyarrow.

Internal to :mod:`ogahc_nx.io`: needs the ``io`` extra.
"""
import os

from ..errors import TransitionFileError
from .chunks import Chunk, check_columns, require_pyarrow

__all__ = ["parquet_chunks"]


def parquet_chunks(path, needed, chunk_size):
    """The ``needed`` columns of a Parquet file or data set, file by file (sorted by path)."""
    require_pyarrow("Parquet")
    import pyarrow as pa
    import pyarrow.dataset as ds

    if os.path.isdir(path) and not any(
            name.lower().endswith((".parquet", ".pq")) for _, _, files in os.walk(path)
            for name in files):
        raise TransitionFileError(path, f"no Parquet files in {path} (a data set is a "
                                  "directory of .parquet or .pq files)")
    try:
        dataset = ds.dataset(path, format="parquet")
    except (pa.ArrowInvalid, OSError) as exc:
        raise TransitionFileError(path, f"not a readable Parquet file or data set: {exc}") from None
    check_columns(path, dataset.schema.names, needed, where="the Parquet schema")
    fragments = sorted(dataset.get_fragments(), key=lambda frag: frag.path)
    if not fragments:
        raise TransitionFileError(path, "the Parquet data set has no files")
    schema = pa.schema([dataset.schema.field(n) for n in needed])
    for frag in fragments:
        row = 0
        try:
            for batch in frag.to_batches(
                schema=dataset.schema, columns=needed, batch_size=chunk_size,
                batch_readahead=0, fragment_readahead=0, use_threads=False,
            ):
                cols = {name: batch.column(name) for name in needed}
                yield Chunk(frag.path, cols, row)
                row += batch.num_rows
        except (pa.ArrowInvalid, pa.ArrowTypeError) as exc:
            raise TransitionFileError(frag.path, f"cannot read as {schema}: {exc}") from None
