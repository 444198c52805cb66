"""Interop: read the tables of `whipple run studies/smoke.toml --out DIR` with pyarrow and DuckDB,
and run the README's Quickstart block on the tables of `whipple run studies/jbike6-batch.toml`.

Usage: python tests/interop.py DIR [--quickstart ROOT]

With `--quickstart ROOT`, ROOT is the folder where `whipple run studies/jbike6-batch.toml` ran (it
holds `results/jbike6-batch/`): the README's Quickstart Python block (pandas, polars, DuckDB) is run
there as written, and what it computed is checked against the CSV table read with the csv module.

Checks the Arrow schema (columns, types, units, study metadata), the row count, and values that must
agree between the Arrow, Parquet (read by DuckDB) and CSV tables and the manifest. `.ci/run` installs
pyarrow and duckdb into a virtual environment and runs this script.
"""

import csv
import json
import math
import sys
from pathlib import Path

import duckdb
import pyarrow as pa
import pyarrow.ipc as ipc


def main(out: Path) -> None:
    manifest = json.loads((out / "manifest.json").read_text())
    designs = ipc.open_file(out / "designs.arrow").read_all()

    # Schema: the index, the varied parameters, status and reason, the results.
    expect = [
        ("design", pa.uint64()),
        ("c", pa.float64()),
        ("lam_deg", pa.float64()),
        ("mH", pa.float64()),
        ("status", pa.string()),
        ("reason", pa.string()),
        ("weave_speed", pa.float64()),
        ("capsize_speed", pa.float64()),
        ("stable_from", pa.float64()),
        ("stable_to", pa.float64()),
        ("stable_intervals", pa.uint32()),
        ("stable_width", pa.float64()),
        ("max_stability", pa.float64()),
        ("max_stability_speed", pa.float64()),
        ("weave_frequency", pa.float64()),
        ("double_root_speed", pa.float64()),
        ("bounded_from", pa.float64()),
        ("bounded_to", pa.float64()),
        ("bounded_width", pa.float64()),
    ]
    got = [(f.name, f.type) for f in designs.schema]
    assert got == expect, got
    units = {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in designs.schema}
    assert units["weave_speed"] == "m/s", units
    assert units["lam_deg"] == "deg", units
    assert units["max_stability"] == "1/s", units
    assert units["weave_frequency"] == "rad/s", units
    assert units["bounded_width"] == "m/s", units
    meta = designs.schema.metadata
    assert set(meta) == {b"whipple.version", b"whipple.study"}, meta
    assert meta[b"whipple.study"].decode() == manifest["study"]["text"]
    assert meta[b"whipple.version"].decode() == manifest["version"]

    # Rows: 12 x 5 x 5 designs, in index order.
    n = 12 * 5 * 5
    assert designs.num_rows == n == manifest["designs"], designs.num_rows
    assert designs.column("design").to_pylist() == list(range(n))
    statuses = designs.column("status").to_pylist()
    counts = {s: statuses.count(s) for s in ("ok", "invalid", "failed")}
    assert counts == manifest["status"], (counts, manifest["status"])
    assert counts["invalid"] == 60, counts

    # One value: design 0 has mH = -1 kg, invalid; the benchmark's own trail and tilt give its
    # weave speed. Design index = ((c_i * 5) + lam_i) * 5 + mH_i, with c = -0.02 + 0.02 i.
    row0 = designs.slice(0, 1).to_pylist()[0]
    assert row0["mH"] == -1.0 and row0["status"] == "invalid", row0
    assert row0["reason"] == "parameter `mH` = -1: masses must be >= 0", row0
    assert row0["weave_speed"] is None
    # c = 0.08 (i = 5), lam = 18 deg (i = 2), mH = 5 kg (i = 3).
    i = (5 * 5 + 2) * 5 + 3
    row = designs.slice(i, 1).to_pylist()[0]
    assert math.isclose(row["c"], 0.08, abs_tol=1e-15) and row["lam_deg"] == 18.0, row
    assert row["status"] == "ok" and 3.0 < row["weave_speed"] < 6.0, row

    # The same value in the CSV table, as the shortest round-trip decimal.
    with open(out / "designs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == n
    assert float(rows[i]["weave_speed"]) == row["weave_speed"], rows[i]
    assert rows[0]["weave_speed"] == "" and rows[0]["status"] == "invalid"

    # DuckDB reads the Parquet table: the same rows and values.
    con = duckdb.connect()
    pq = str(out / "designs.parquet")
    assert con.execute(f"select count(*) from read_parquet('{pq}')").fetchone()[0] == n
    w = con.execute(f"select weave_speed from read_parquet('{pq}') where design = {i}").fetchone()[0]
    assert w == row["weave_speed"], (w, row["weave_speed"])
    by_status = dict(
        con.execute(f"select status, count(*) from read_parquet('{pq}') group by status").fetchall()
    )
    assert by_status == {k: v for k, v in counts.items() if v}, by_status
    nulls = con.execute(
        f"select count(*) from read_parquet('{pq}') where status = 'invalid' and weave_speed is null"
    ).fetchone()[0]
    assert nulls == 60, nulls

    # The Parquet file's own key-value metadata (what readers that do not decode ARROW:schema see).
    kv = {
        (k.decode() if isinstance(k, bytes) else k): (v.decode() if isinstance(v, bytes) else v)
        for k, v in con.execute(
            f"select key, value from parquet_kv_metadata('{pq}')"
        ).fetchall()
    }
    assert kv["whipple.study"] == manifest["study"]["text"], sorted(kv)
    assert kv["whipple.version"] == manifest["version"], sorted(kv)
    assert kv["whipple.unit.weave_speed"] == "m/s", sorted(kv)
    assert kv["whipple.unit.lam_deg"] == "deg", sorted(kv)
    assert kv["whipple.description.weave_speed"], sorted(kv)
    assert "ARROW:schema" in kv, sorted(kv)

    # The eigenvalue table: 4 eigenvalues at 3 speeds per valid design.
    eig = ipc.open_file(out / "eigenvalues.arrow").read_all()
    assert [f.name for f in eig.schema] == ["design", "speed", "mode", "re", "im"]
    assert eig.num_rows == 4 * 3 * counts["ok"] == manifest["eigenvalue_rows"], eig.num_rows
    epq = str(out / "eigenvalues.parquet")
    assert con.execute(f"select count(*) from read_parquet('{epq}')").fetchone()[0] == eig.num_rows
    modes = set(eig.column("mode").to_pylist())
    # The mode labels of eigen::Mode (pairs of two slots have their own names since "Mode labels are
    # a function of the design and the speed alone").
    assert modes <= {"weave", "capsize", "castor", "capsize-castor", "weave-capsize", "weave-castor"}, modes

    print(f"interop: ok ({n} designs, {eig.num_rows} eigenvalue rows; pyarrow {pa.__version__}, duckdb {duckdb.__version__})")


def quickstart(root: Path) -> None:
    """Runs the README's Quickstart Python block in `root` and checks its results."""
    import contextlib
    import io
    import os

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = readme[readme.index("## Quickstart") :]
    section = section[: section.index("\n## ", 1)]
    start = section.index("```python\n") + len("```python\n")
    block = section[start : section.index("```", start)]
    here = os.getcwd()
    printed = io.StringIO()
    scope: dict = {}
    os.chdir(root)
    try:
        with contextlib.redirect_stdout(printed):
            exec(compile(block, "README.md (Quickstart)", "exec"), scope)
        # A DuckDB relation is lazy: read it where its relative path means what it says.
        lowest = scope["lowest"].fetchall()
    finally:
        os.chdir(here)

    rows = list(csv.DictReader(open(root / "results/jbike6-batch/designs.csv", newline="")))
    stable = [r for r in rows if float(r["stable_width"] or 0) > 0]
    assert len(scope["df"]) == len(rows) == 3045, len(scope["df"])
    assert len(scope["stable"]) == len(stable) > 0, (len(scope["stable"]), len(stable))
    assert f"{len(stable)} of {len(rows)} designs are self-stable" in printed.getvalue(), printed.getvalue()

    # polars: the three widest stable ranges, widest first.
    widest = sorted((r for r in rows if r["status"] == "ok"), key=lambda r: -float(r["stable_width"]))[:3]
    got = scope["widest"].to_dicts()
    assert [(g["wheelbase"], g["head_angle_deg"], g["trail"]) for g in got] == [
        (float(r["wheelbase"]), float(r["head_angle_deg"]), float(r["trail"])) for r in widest
    ], got

    # DuckDB: per head angle, the stable designs and their lowest weave speed (null where none has one).
    want = {}
    for r in stable:
        n, low = want.get(float(r["head_angle_deg"]), (0, None))
        w = float(r["weave_speed"]) if r["weave_speed"] else None
        want[float(r["head_angle_deg"])] = (n + 1, w if low is None else (low if w is None else min(low, w)))
    got = lowest
    assert [(a, n, w) for a, n, w in got] == [(a, n, w) for a, (n, w) in sorted(want.items())], got
    print(f"interop: the README's Quickstart block ran ({len(stable)} of {len(rows)} designs stable)")


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) == 3 and args[1] == "--quickstart":
        main(Path(args[0]))
        quickstart(Path(args[2]))
    elif len(args) == 1:
        main(Path(args[0]))
    else:
        sys.exit(__doc__)
