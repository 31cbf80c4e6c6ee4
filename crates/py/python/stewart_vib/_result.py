"""The result of ``evaluate``/``sweep`` and its conversions (pyarrow, pandas, polars)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Literal

import numpy as _np

from ._native import StewartError, column_info

if TYPE_CHECKING:
    import pandas
    import polars
    import pyarrow

    from ._native import Platform


def _need(module: str, extra: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(f"this needs {module}: pip install {module} (or stewart-vib[{extra}])") from e


class Result(dict):  # type: ignore[type-arg]
    """The columns of ``Platform.evaluate``/``Platform.sweep``: a ``dict`` of numpy columns
    named as the CLI's (``pandas.DataFrame(result)`` and ``polars.DataFrame(result)`` take
    it as it is), with what made it.

    Nullable columns are ``numpy.ma.MaskedArray``, masked where null (data NaN for floats,
    False for booleans). ``metadata`` holds the CLI's Parquet footer keys
    (``stewart_vib.platform``, ``stewart_vib.grid``, ``stewart_vib.frame``, …; no grid keys
    for ``evaluate``).
    """

    metadata: dict[str, str]
    platform: Platform

    def __init__(self, columns: Mapping[str, Any], metadata: Mapping[str, str], platform: Platform) -> None:
        super().__init__(columns)
        self.metadata = dict(metadata)
        self.platform = platform

    @property
    def frame(self) -> str:
        """The frame of ``min_eig``: ``"base"``, ``"platform"``, ``"com"`` or ``"custom"``."""
        return self.metadata["stewart_vib.frame"]

    @property
    def columns(self) -> list[str]:
        """The column names, in order."""
        return list(self)

    def to_arrow(self) -> pyarrow.Table:
        """A ``pyarrow.Table`` with real nulls, the CLI's schema and its metadata."""
        return to_arrow(self, self.metadata)

    def to_pandas(self, dtype_backend: Literal["numpy_nullable", "pyarrow"] = "numpy_nullable") -> pandas.DataFrame:
        """A ``pandas.DataFrame`` whose nullable columns are pandas' nullable dtypes:
        ``boolean`` and ``Float64`` (``pd.NA`` where null) with ``"numpy_nullable"``,
        ``pd.ArrowDtype`` with ``"pyarrow"``; the never-null columns keep their numpy dtype.
        ``df[df.overdamped]`` then selects the over-damped poses (a null counts as False)."""
        pd = _need("pandas", "pandas")
        if dtype_backend == "pyarrow":
            return self.to_arrow().to_pandas(types_mapper=pd.ArrowDtype)
        if dtype_backend != "numpy_nullable":
            raise StewartError(f'dtype_backend: must be "numpy_nullable" or "pyarrow" (got {dtype_backend!r})')
        data: dict[str, Any] = {}
        for name, col in self.items():
            if isinstance(col, _np.ma.MaskedArray):
                values = _np.ma.getdata(col).copy()
                mask = _np.ma.getmaskarray(col).copy()
                if values.dtype == bool:
                    data[name] = pd.arrays.BooleanArray(values, mask)
                else:
                    data[name] = pd.arrays.FloatingArray(values.astype(_np.float64), mask)
            else:
                data[name] = col
        return pd.DataFrame(data)

    def to_polars(self) -> polars.DataFrame:
        """A ``polars.DataFrame`` with real nulls (by way of :meth:`to_arrow`)."""
        pl = _need("polars", "polars")
        return pl.from_arrow(self.to_arrow())

    def __repr__(self) -> str:
        n = len(next(iter(self.values()))) if self else 0
        return f"<stewart_vib.Result: {n} rows, columns {', '.join(self)}>"


_ARROW_TYPES = {"uint64": "uint64", "float64": "float64", "bool": "bool_"}


def _arrow_array(pa: Any, col: Any) -> Any:
    """One column as a ``pyarrow.Array``: masked entries, pandas' NaN / NA / None and
    polars' and pyarrow's nulls become nulls."""
    if isinstance(col, pa.ChunkedArray):
        return col.combine_chunks()
    if isinstance(col, pa.Array):
        return col
    if isinstance(col, _np.ma.MaskedArray):
        return pa.array(_np.ma.getdata(col), mask=_np.ma.getmaskarray(col))
    module = type(col).__module__.split(".")[0]
    if module == "polars":
        return col.to_arrow()
    if module == "pandas":
        return pa.array(col, from_pandas=True)
    return pa.array(_np.asarray(col))


def _column_names(table: Any) -> list[str]:
    names = getattr(table, "column_names", None)  # pyarrow
    if names is None:
        names = table.keys() if isinstance(table, Mapping) else getattr(table, "columns", None)
    if names is None:
        raise TypeError(f"columns: must be a dict of columns, a DataFrame or a pyarrow Table (got {type(table).__name__})")
    return [str(n) for n in names]


def to_arrow(columns: Any, metadata: Mapping[str, str] | None = None) -> pyarrow.Table:
    """A ``pyarrow.Table`` of a result of ``evaluate``/``sweep``, or of a pandas or polars
    DataFrame or pyarrow Table made from one, with the CLI's schema whatever the input:
    every known column gets its own type (``uint64``, ``float64``, ``bool``) and
    nullability, nulls are nulls (masked entries; in pandas NaN, ``pd.NA`` and None).
    Columns that are not the sweep's keep their inferred type and are nullable. A null in a
    never-null column raises ``StewartError``. ``metadata`` defaults to the result's own.
    Needs pyarrow (``pip install stewart-vib[arrow]``)."""
    pa = _need("pyarrow", "arrow")
    if metadata is None:
        metadata = getattr(columns, "metadata", None)
        if not isinstance(metadata, Mapping):
            metadata = None
    known = {name: (dtype, nullable) for name, dtype, nullable in column_info("all")}
    arrays = []
    fields = []
    for name in _column_names(columns):
        arr = _arrow_array(pa, columns[name])
        if name in known:
            dtype, nullable = known[name]
            target = getattr(pa, _ARROW_TYPES[dtype])()
            if not arr.type.equals(target):
                try:
                    arr = arr.cast(target)
                except (pa.ArrowInvalid, pa.ArrowNotImplementedError) as e:
                    raise StewartError(f"columns[{name!r}]: must be {dtype} (got {arr.type}: {e})") from e
            if not nullable and arr.null_count:
                raise StewartError(
                    f"columns[{name!r}]: must have no nulls, as in every stewart_vib table (got {arr.null_count} nulls)"
                )
        else:
            nullable = True
        arrays.append(arr)
        fields.append(pa.field(name, arr.type, nullable=nullable))
    schema = pa.schema(fields, metadata=dict(metadata) if metadata else None)
    return pa.Table.from_arrays(arrays, schema=schema)
