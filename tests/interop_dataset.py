"""Interop: read a dataset-layout run (`whipple run tests/data/studies/dataset.toml --out DIR`) as one
table with pyarrow.dataset, polars.scan_parquet and DuckDB's read_parquet, from the part files'
names alone, as a user would.

Usage: python tests/interop_dataset.py DIR

Checks that every reader sees every design once, in index order across the parts; that the Parquet,
Arrow and CSV parts hold the same rows; that the units, descriptions, version and study text are in
the Parquet files' own key-value metadata (what readers other than Arrow's see); and that the
manifest lists every part with its SHA-256. `.ci/run` installs pyarrow, polars and duckdb into a
virtual environment and runs this script.
"""

import csv
import glob
import hashlib
import json
import sys
from pathlib import Path

import duckdb
import polars as pl
import pyarrow.dataset as ds
import pyarrow.ipc as ipc


def main(out: Path) -> None:
    m = json.loads((out / "manifest.json").read_text())
    n = m["designs"]
    assert m["layout"] == "dataset", m["layout"]
    parts = sorted(glob.glob(str(out / "designs" / "*.parquet")))
    assert len(parts) == 6, parts
    # Every file the manifest lists is there with its SHA-256; nothing else is in the part folders.
    listed = {t["path"]: t for t in m["table_files"]}
    on_disk = {
        str(p.relative_to(out))
        for d in ("designs", "eigenvalues")
        for p in (out / d).iterdir()
    }
    assert on_disk == set(listed), sorted(on_disk ^ set(listed))
    for path, t in listed.items():
        data = (out / path).read_bytes()
        assert len(data) == t["bytes"] and hashlib.sha256(data).hexdigest() == t["sha256"], path

    # pyarrow.dataset: the Parquet parts are the table (the folder alone, when only Parquet is
    # written; here the Arrow and CSV parts are beside them, so the files are named).
    table = ds.dataset(parts, format="parquet").to_table()
    assert table.num_rows == n, table.num_rows
    assert table.column("design").to_pylist() == list(range(n))

    # polars, lazily, from a glob.
    lazy = pl.scan_parquet(str(out / "designs" / "*.parquet"))
    frame = lazy.select(["design", "weave_speed", "status"]).collect()
    assert frame.height == n
    assert frame["design"].to_list() == list(range(n))
    assert frame["weave_speed"].to_list() == table.column("weave_speed").to_pylist()

    # DuckDB, from the same glob; and the Parquet files' own key-value metadata.
    con = duckdb.connect()
    glob_ = str(out / "designs" / "*.parquet")
    count, ok = con.execute(
        f"SELECT count(*), count(*) FILTER (WHERE status = 'ok') FROM read_parquet('{glob_}')"
    ).fetchone()
    assert count == n and ok == m["status"]["ok"], (count, ok)
    first = con.execute(
        f"SELECT list(design ORDER BY file_row_number) FROM read_parquet('{glob_}', file_row_number = true, filename = true) GROUP BY filename ORDER BY filename"
    ).fetchall()
    flat = [d for (ds_,) in first for d in ds_]
    assert flat == list(range(n)), flat[:10]
    kv = dict(
        (k.decode(), v.decode())
        for k, v in con.execute(
            f"SELECT key, value FROM parquet_kv_metadata('{parts[0]}')"
        ).fetchall()
    )
    assert kv.get("whipple.study") == m["study"]["text"], sorted(kv)
    assert kv.get("whipple.version") == m["version"], sorted(kv)
    assert kv.get("whipple.unit.weave_speed") == "m/s", sorted(kv)
    assert "whipple.description.weave_speed" in kv, sorted(kv)

    # The Arrow and CSV parts hold the same rows as the Parquet parts.
    arrow_rows = []
    for p in sorted(glob.glob(str(out / "designs" / "*.arrow"))):
        arrow_rows += ipc.open_file(p).read_all().column("weave_speed").to_pylist()
    assert arrow_rows == table.column("weave_speed").to_pylist()
    csv_designs = []
    for p in sorted(glob.glob(str(out / "designs" / "*.csv"))):
        with open(p, newline="") as f:
            csv_designs += [int(r["design"]) for r in csv.DictReader(f)]
    assert csv_designs == list(range(n))

    # The eigenvalue table: 4 rows per design and speed, in design order.
    eig = ds.dataset(sorted(glob.glob(str(out / "eigenvalues" / "*.parquet")))).to_table()
    assert eig.num_rows == m["eigenvalue_rows"] == 4 * 2 * n, eig.num_rows
    d = eig.column("design").to_pylist()
    assert d == sorted(d)
    print(f"interop: the dataset of {n} designs in {len(parts)} parts reads back in pyarrow, polars and DuckDB")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
