"""The result of ``evaluate``/``sweep`` and its conversions (pyarrow, pandas, polars)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Literal

import numpy as _np

from ._native import StewartError, Summary, _column_units, _grid_axes, column_info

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


# the columns `Result.summary` reads, in this order
_SUMMARY_COLUMNS = (
    "pose_id",
    "x_m",
    "y_m",
    "z_m",
    "roll_deg",
    "pitch_deg",
    "yaw_deg",
    "reachable",
    "singular",
    "overdamped",
    "margin",
    "xi_req_s",
)
# read by `Result.summary` too when the result has it (the `design` group)
_DESIGN_COLUMN = "damping_scale_req"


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

    @property
    def grid(self) -> Grid | None:
        """The sweep's :class:`Grid` (None for ``evaluate``)."""
        text = self.metadata.get("stewart_vib.grid")
        return None if text is None else Grid(text, self.platform)

    @property
    def missing(self) -> list[tuple[int, int]]:
        """Pose-id ranges ``[start, stop)`` of the grid that this result does not hold (the
        other shards; the gaps between the files of ``read_map``)."""
        if "stewart_vib.grid_poses" not in self.metadata:
            return []
        total = int(self.metadata["stewart_vib.grid_poses"])
        out, at = [], 0
        for a, b in _ranges(self.metadata.get("stewart_vib.pose_ids", f"0..{total}")):
            if a > at:
                out.append((at, a))
            at = b
        if at < total:
            out.append((at, total))
        return out

    def to_xarray(self) -> Any:
        """The sweep as an ``xarray.Dataset`` on its grid: the varying axes are dimensions
        (``x_m``, …, ``yaw_deg``; values in grid order, exactly the grid's), pinned axes
        scalar coordinates, every other column a data variable with its ``units`` in
        ``attrs``. Nulls are NaN. Boolean columns (``reachable``, ``singular``,
        ``overdamped``) become float64 1.0 / 0.0, NaN where null, so that they too can be
        plotted and hold nulls. ``pose_id`` is the grid's id of every cell. Grid points this
        result does not hold (other shards) are NaN. The Dataset's ``attrs`` hold the
        metadata (``platform`` as JSON, ``grid``, ``grid_spec``, ``frame``, ``columns``,
        ``version``, ``shard``, ``pose_ids``). Built by reshaping the columns in pose-id
        (C) order. Needs xarray (``pip install stewart-vib[xarray]``)."""
        xr = _need("xarray", "xarray")
        grid = self.grid
        if grid is None:
            raise StewartError("to_xarray: needs the result of a sweep (a grid); evaluate's poses have none")
        dims, shape, total = grid.dims, grid.shape, len(grid)
        if total > _MAX_CELLS:
            raise StewartError(
                f"to_xarray: the grid has {total} poses, more than {_MAX_CELLS} cells per variable in memory "
                f"(got grid {self.metadata['stewart_vib.grid']!r}); map a smaller grid or read the CLI's Parquet in parts"
            )
        ids = _np.asarray(self["pose_id"], dtype=_np.int64)
        complete = len(ids) == total and bool((ids == _np.arange(total)).all())
        units = _column_units()
        coords: dict[str, Any] = {}
        for c, values in grid.axes.items():
            attrs = {"units": units[c]}
            coords[c] = (c, values, attrs) if c in dims else ((), values[0], attrs)
        data_vars: dict[str, Any] = {}
        for name, col in self.items():
            if name in grid.axes:
                continue
            if name == "pose_id":
                data_vars[name] = (dims, _np.arange(total, dtype=_np.uint64).reshape(shape), {})
                continue
            data = _np.ma.getdata(col)
            flat = _np.where(_np.ma.getmaskarray(col), _np.nan, data.astype(_np.float64))
            if not complete:
                full = _np.full(total, _np.nan)
                full[ids] = flat
                flat = full
            attrs = {"units": units.get(name) or "1"}
            if data.dtype == bool:
                attrs = {"flag_meanings": "1.0 true, 0.0 false, NaN null"}
            data_vars[name] = (dims, flat.reshape(shape), attrs)
        attrs = {k.removeprefix("stewart_vib."): v for k, v in self.metadata.items()}
        return xr.Dataset(data_vars, coords=coords, attrs=attrs)

    def to_arrow(self) -> pyarrow.Table:
        """A ``pyarrow.Table`` with real nulls, the CLI's schema and its metadata."""
        return to_arrow(self, self.metadata)

    def summary(self) -> Summary:
        """The sweep's :class:`Summary` of these rows (what ``stewart-sweep`` prints after a
        sweep, and ``stewart-sweep summary`` of its files): needs the columns ``pose_id``,
        ``x_m … yaw_deg``, ``reachable``, ``singular``, ``overdamped``, ``margin`` and
        ``xi_req_s`` (all in the default columns), rows in pose-id order. With the column
        ``damping_scale_req`` (the ``design`` group) the summary has the damping design too
        (``Summary.damping_scale_req``, the design line of ``str(summary)``)."""
        missing = [c for c in _SUMMARY_COLUMNS if c not in self]
        if missing:
            raise StewartError(
                f"summary: needs the columns {', '.join(missing)} (got columns {', '.join(self)}); "
                "sweep with columns that include them, e.g. the default"
            )

        def filled(name: str, fill: float, dtype: Any) -> Any:
            return _np.ascontiguousarray(_np.ma.filled(self[name], fill), dtype=dtype)

        coords = _np.ascontiguousarray(
            _np.column_stack([_np.asarray(self[c], dtype=_np.float64) for c in _SUMMARY_COLUMNS[1:7]])
        ).reshape(-1, 6)
        return Summary._from_columns(
            self.platform,
            filled("pose_id", 0, _np.uint64),
            coords,
            filled("reachable", False, bool),
            filled("singular", False, bool),
            filled("overdamped", False, bool),
            filled("margin", _np.nan, _np.float64),
            filled("xi_req_s", _np.nan, _np.float64),
            filled(_DESIGN_COLUMN, _np.nan, _np.float64) if _DESIGN_COLUMN in self else None,
            # a loaded platform's map: the `load` group
            filled("stable", False, bool) if "stable" in self else None,
            filled("overloaded", False, bool) if "overloaded" in self else None,
            _np.ascontiguousarray(
                _np.column_stack([filled(f"leg_force{i}_n", _np.nan, _np.float64) for i in range(1, 7)])
            ).reshape(-1, 6)
            if all(f"leg_force{i}_n" in self for i in range(1, 7))
            else None,
        )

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


# the most grid cells `to_xarray` allocates per variable (as `sweep`'s in-memory limit)
_MAX_CELLS = 50_000_000

class Grid:
    """A pose grid in the CLI's syntax (``"x=-0.1:0.1:41,yaw=-10:10:5"``; axes not named
    stay at the platform's home pose), with its axis values computed as the sweep computes
    them: by index, each the double nearest to ``start + (stop − start)·i/(count − 1)``
    with ``start`` and ``stop`` the decimals as written (so ``-0.1:0.1:5`` holds ``-0.05``).

    ``axes`` maps every column ``x_m … yaw_deg`` to its values (m, deg) in grid order;
    ``dims`` lists the varying ones (more than one value), in pose-id order (C order, yaw
    fastest); ``shape`` their lengths; ``len(grid)`` the number of poses. Two grids are
    equal when they hold the same poses in the same order.
    """

    def __init__(self, spec: str = "", platform: Platform | None = None) -> None:
        from ._native import Platform

        p = Platform.default() if platform is None else platform
        normalised, axes = _grid_axes(spec, p)
        self.spec: str = spec
        self.normalised: str = normalised
        self.axes: dict[str, _np.ndarray] = {column: values for _axis, column, _named, values in axes}

    @property
    def dims(self) -> list[str]:
        return [c for c, v in self.axes.items() if len(v) > 1]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(self.axes[c]) for c in self.dims)

    def __len__(self) -> int:
        return int(_np.prod([len(v) for v in self.axes.values()], dtype=_np.int64))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Grid) and other.normalised == self.normalised

    def __hash__(self) -> int:
        return hash(self.normalised)

    def __repr__(self) -> str:
        return f"Grid({self.normalised!r})"


def _ranges(text: str) -> list[tuple[int, int]]:
    """``"0..10,20..30"`` → ``[(0, 10), (20, 30)]``."""
    out = []
    for part in filter(None, text.split(",")):
        a, b = part.split("..")
        out.append((int(a), int(b)))
    return out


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


_META = ("stewart_vib.platform", "stewart_vib.grid", "stewart_vib.frame", "stewart_vib.columns")


def _read_verified(pq: Any, pa: Any, f: str) -> Any:
    """The table of the map file ``f``, every page's checksum verified by pyarrow
    (``page_checksum_verification``); a damaged file raises ``StewartError`` naming the
    file, the column and the row group."""
    try:
        return pq.read_table(f, page_checksum_verification=True)
    except (OSError, pa.ArrowException) as e:
        raise StewartError(f"path: {f!r} is damaged: {_locate_damage(pq, pa, f) or e}") from e


def _locate_damage(pq: Any, pa: Any, f: str) -> str | None:
    """Where ``f`` fails to read: ``"column C, row group G: ..."``, or ``None``."""
    try:
        pf = pq.ParquetFile(f, page_checksum_verification=True)
        for g in range(pf.metadata.num_row_groups):
            for name in pf.schema_arrow.names:
                try:
                    pf.read_row_group(g, columns=[name])
                except (OSError, pa.ArrowException) as e:
                    return f"column {name}, row group {g}: {e}"
    except (OSError, pa.ArrowException) as e:
        return f"its footer cannot be read: {e}"
    return None


def _parquet_below(folder: str) -> list[str]:
    """Every ``*.parquet`` file below ``folder``, sorted, as the CLI walks a folder: Hive-style
    ``shard=K/`` folders included, names starting with ``.`` or ``_`` skipped (a sweep's
    hidden temporary file, ``_SUCCESS``), folders that are symbolic links not followed."""
    import os

    out = []
    for root, dirs, names in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith((".", "_")))
        for n in sorted(names):
            if not n.startswith((".", "_")) and n.lower().endswith(".parquet"):
                out.append(os.path.join(root, n))
    return sorted(out)


def _platform_difference(a: str, b: str) -> str:
    """How the platform JSON ``b`` differs from ``a``: the first field that does (the CLI's
    wording: ``legs.damping[0] is 90000.0, not 80000.0``)."""
    import json

    def first(x: Any, y: Any, where: str) -> tuple[str, Any, Any] | None:
        if isinstance(x, dict) and isinstance(y, dict):
            for k in list(x) + [k for k in y if k not in x]:
                d = first(x.get(k), y.get(k), f"{where}.{k}" if where else k)
                if d:
                    return d
            return None
        if isinstance(x, list) and isinstance(y, list) and len(x) == len(y):
            for i, (u, v) in enumerate(zip(x, y)):
                d = first(u, v, f"{where}[{i}]")
                if d:
                    return d
            return None
        return None if x == y else (where, x, y)

    try:
        d = first(json.loads(a), json.loads(b), "")
    except ValueError:
        d = None
    if d is None:
        return "another platform"
    where, x, y = d
    return f"another platform: {where} is {json.dumps(y)}, not {json.dumps(x)}"


def _odd_one_out(parts: list[tuple[str, dict[str, str]]]) -> None:
    """Raise ``StewartError`` unless every file holds the same value of each of ``_META``:
    the value most files hold (the first file's on a tie) is the map's, and the message
    names the first file holding another, the key and both values — the odd one out, not
    the file that sorts first — and, with two files, both (either may be the odd one)."""
    for key in _META:
        values = [md.get(key) for _, md in parts]
        common = max(values, key=values.count)  # the first of the most frequent
        odd = next((i for i, v in enumerate(values) if v != common), None)
        if odd is None:
            continue
        ref = parts[values.index(common)][0]
        f, v = parts[odd][0], values[odd]
        if key == "stewart_vib.platform" and v is not None and common is not None:
            what = _platform_difference(common, v)
        else:
            what = f"{v!r}, not {common!r} as in {ref!r}"
        if len(parts) == 2:
            others = f"; with two files the other, {ref!r}, may be the odd one"
        else:
            others = f"; {values.count(common)} of the {len(parts)} files agree with {ref!r}"
        raise StewartError(f"path: {f!r} is not a shard of the same map: its {key} is {what}{others}")


def read_map(path: Any) -> Result:
    """Read a map written by ``stewart-sweep`` (Parquet), or the shards of one: ``path`` is a
    file, a folder (every ``*.parquet`` below it, as the CLI reads one: the Hive-style
    ``shard=K/part.parquet`` folder of :func:`stewart_vib.dask.sweep_to_parquet` too), a
    glob (``"map-*.parquet"``) or a list of files. Returns a :class:`Result` in pose-id
    order with the ``Platform`` rebuilt from the footer metadata (``.platform``), the
    ``Grid`` (``.grid``), the frame and columns, ``.missing`` (pose-id ranges of the grid no
    file holds), and ``to_arrow()``, ``to_pandas()``, ``to_polars()``, ``to_xarray()``.
    The files must belong to one map: the same platform, grid, frame and columns, and no
    overlapping pose ids (``StewartError`` otherwise, naming the odd file out, as the CLI
    does: the file whose value differs from the one most files hold). Every page's checksum
    is verified (pyarrow's ``page_checksum_verification``): a damaged file raises
    ``StewartError`` naming the file, the column and the row group. Needs pyarrow."""
    import glob
    import os

    from ._native import Platform

    pq = _need("pyarrow.parquet", "arrow")
    pa = _need("pyarrow", "arrow")
    if isinstance(path, (str, os.PathLike)):
        text = os.fspath(path)
        if os.path.isdir(text):
            files = _parquet_below(text)
            if not files:
                raise StewartError(f"path: the folder holds no .parquet file (got {text!r})")
        else:
            files = sorted(glob.glob(text)) if any(ch in text for ch in "*?[") else [text]
    elif isinstance(path, (list, tuple)):
        files = [os.fspath(f) for f in path]
    else:
        raise TypeError(f"path: must be a path, a folder, a glob or a list of paths (got {type(path).__name__})")
    if not files:
        raise StewartError(f"path: no file matches (got {path!r})")
    parts = []
    for f in files:
        try:
            raw = pq.read_metadata(f).metadata or {}
        except (OSError, pa.ArrowInvalid) as e:
            with open(f, "rb") as fh:
                parquet = fh.read(4) == b"PAR1"
            why = "is damaged: its Parquet footer cannot be read (truncated?)" if parquet else "is not a Parquet file"
            raise StewartError(f"path: {f!r} {why}: {e}") from e
        md = {k.decode(): v.decode() for k, v in raw.items() if k.startswith(b"stewart_vib.")}
        if "stewart_vib.grid" not in md or "stewart_vib.pose_ids" not in md:
            raise StewartError(f"path: is not a stewart-sweep map, its footer has no stewart_vib.grid (got {f!r})")
        parts.append((f, md))
    _odd_one_out(parts)
    ref = parts[0][1]
    parts.sort(key=lambda fm: _ranges(fm[1]["stewart_vib.pose_ids"])[0])
    covered: list[tuple[int, int]] = []
    tables = []
    for f, md in parts:
        (a, b) = _ranges(md["stewart_vib.pose_ids"])[0]
        if covered and a < covered[-1][1]:
            raise StewartError(f"path: {f!r} overlaps another file: pose ids {a}..{b} (the other ends at {covered[-1][1]})")
        t = _read_verified(pq, pa, f)
        if t.num_rows != b - a:
            raise StewartError(f"path: {f!r} has {t.num_rows} rows, its pose ids {a}..{b} say {b - a}")
        tables.append(t)
        if covered and covered[-1][1] == a:
            covered[-1] = (covered[-1][0], b)
        else:
            covered.append((a, b))
    table = pa.concat_tables(tables) if len(tables) > 1 else tables[0]
    columns: dict[str, Any] = {}
    for field in table.schema:
        col = table.column(field.name)
        if field.nullable:
            fill = False if pa.types.is_boolean(field.type) else float("nan")
            data = col.fill_null(fill).to_numpy()
            columns[field.name] = _np.ma.MaskedArray(data, mask=col.is_null().to_numpy())
        else:
            columns[field.name] = col.to_numpy()
    metadata = dict(ref)
    metadata["stewart_vib.pose_ids"] = ",".join(f"{a}..{b}" for a, b in covered)
    metadata["stewart_vib.shard"] = ",".join(md["stewart_vib.shard"] for _, md in parts if "stewart_vib.shard" in md)
    return Result(columns, metadata, Platform.from_json(ref["stewart_vib.platform"]))
