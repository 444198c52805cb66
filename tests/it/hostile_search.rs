//! A hostile pass over samples, constraints and searches: a results folder with a `best/` folder
//! that whipple did not write, an objective on a derived quantity that the table does not hold or
//! that excluded designs have, and a search with no design to start from.

use std::path::PathBuf;

use crate::support::{benchmark_study, ok, root, run_unchecked, stderr, whipple};

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("whipple-hsearch-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const SEARCH: &str = "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.02, to = 0.12, count = 5 }\n\
    [search]\nobjective = \"maximize stable_width\"\nstarts = 2\nbudget = 40\n";

/// A `best/` folder of the user's in a results folder: before, the run computed everything and then
/// failed at its very end, on every rerun, with a message about disk space. Now it is refused
/// before anything is computed, the user's files are left, and `--fresh` does not delete a `.toml`
/// file that whipple did not write.
#[test]
fn a_best_folder_that_whipple_did_not_write_is_refused_before_the_run_and_kept() {
    let dir = scratch("stray-best");
    let study = benchmark_study(&dir, "stray", SEARCH);
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("best")).unwrap();
    std::fs::write(out.join("best/notes.txt"), "mine").unwrap();
    std::fs::write(out.join("best/mine.toml"), "x = 1").unwrap();
    for args in [&[][..], &["--fresh"][..]] {
        let o = run_unchecked(&study, &out, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("best/"), "{e}");
        assert!(e.contains("notes.txt") && e.contains("mine.toml"), "{e}");
        assert!(!e.contains("disk"), "{e}");
        assert!(
            !out.join("partial").exists(),
            "{args:?}: computed before refusing"
        );
        assert_eq!(std::fs::read(out.join("best/notes.txt")).unwrap(), b"mine");
        assert_eq!(std::fs::read(out.join("best/mine.toml")).unwrap(), b"x = 1");
    }
    // Moved away, the run completes; `--fresh` then removes whipple's best designs only.
    std::fs::remove_dir_all(out.join("best")).unwrap();
    ok(run_unchecked(&study, &out, &[]));
    assert!(out.join("best/1.toml").exists());
    std::fs::write(out.join("best/mine.toml"), "x = 1").unwrap();
    let o = run_unchecked(&study, &out, &["--fresh"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("mine.toml"), "{}", stderr(&o));
    assert!(!out.join("best/1.toml").exists());
    assert_eq!(std::fs::read(out.join("best/mine.toml")).unwrap(), b"x = 1");
}
/// An objective on a derived quantity that `[output] derived` does not list: the search starts from
/// the table's best designs, so the quantity is written as a column too (before, the run failed at
/// its end with "no numeric column", on every rerun).
#[test]
fn a_derived_objective_not_in_the_table_becomes_a_column() {
    let dir = scratch("derived-objective");
    let body = "[[axis]]\nparam = \"c\"\nlinspace = { from = 0.02, to = 0.12, count = 5 }\n\
        [search]\nobjective = \"maximize front_offset\"\nstarts = 2\nbudget = 20\n";
    let study = benchmark_study(&dir, "derived", body);
    let out = dir.join("out");
    ok(run_unchecked(&study, &out, &[]));
    let header = std::fs::read_to_string(out.join("designs.csv")).unwrap();
    let header = header.lines().next().unwrap_or("");
    assert!(header.ends_with(",front_offset"), "{header}");
    let trace = std::fs::read_to_string(out.join("search.csv")).unwrap();
    assert!(trace.lines().count() > 2, "{trace}");
}

/// Excluded designs have derived values, but they are never a search's start; with every design
/// excluded the search has no start, and the run says so instead of "from 3 starts".
#[test]
fn excluded_designs_are_never_starts_and_no_start_is_said() {
    let dir = scratch("excluded-starts");
    let body = "[[axis]]\nparam = \"c\"\nlinspace = { from = -0.1, to = 0.1, count = 5 }\n\
        [constraints]\nwhere = [\"c > 0.5\"]\n[output]\nderived = [\"front_offset\"]\n\
        [search]\nobjective = \"maximize front_offset\"\nstarts = 3\nbudget = 30\n";
    let study = benchmark_study(&dir, "excluded", body);
    let out = dir.join("out");
    let o = ok(run_unchecked(&study, &out, &[]));
    let csv = std::fs::read_to_string(out.join("search.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1, "rows from excluded starts:\n{csv}");
    let e = stderr(&o);
    assert!(e.contains("no design to start from"), "{e}");
    assert!(!e.contains("from 3 starts"), "{e}");
}

/// A control character in a constraint: each of several errors quotes the expression, and before
/// only the last line of the output went through `visible_controls`, so an ESC reached the
/// terminal raw from the others (one file and several alike).
#[test]
fn control_characters_in_several_errors_are_shown_not_sent() {
    let dir = scratch("controls");
    let body = "[[axis]]\nparam = \"c\"\nvalues = [0.0, 0.1]\n\
        [constraints]\nwhere = [\"c > \\u001b[31m\", \"c >\"]\n";
    let study = benchmark_study(&dir, "controls", body);
    let other = benchmark_study(&dir, "other", body);
    for args in [vec![&study], vec![&study, &other]] {
        let o = whipple().arg("check").args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2));
        let e = stderr(&o);
        assert!(e.contains("\\x1b[31m"), "{e}");
        assert!(!e.contains('\u{1b}'), "a raw ESC: {e:?}");
    }
}

/// Every value of a table as text: CSV's (empty for null, floats in their shortest round-trip
/// form), Arrow's and Parquet's (formatted the same way).
fn arrow_cells(batches: &[arrow_array::RecordBatch]) -> Vec<Vec<String>> {
    use arrow_array::Array;
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, UInt32Type, UInt64Type};
    use arrow_schema::DataType;
    let mut rows = Vec::new();
    for b in batches {
        for i in 0..b.num_rows() {
            let row = b
                .columns()
                .iter()
                .map(|c| {
                    if c.is_null(i) {
                        return String::new();
                    }
                    match c.data_type() {
                        DataType::Float64 => {
                            let x = c.as_primitive::<Float64Type>().value(i);
                            // The CSV writer's form: ryu's shortest round trip.
                            ryu::Buffer::new().format(x).to_string()
                        }
                        DataType::UInt64 => c.as_primitive::<UInt64Type>().value(i).to_string(),
                        DataType::UInt32 => c.as_primitive::<UInt32Type>().value(i).to_string(),
                        _ => c.as_string::<i32>().value(i).to_string(),
                    }
                })
                .collect();
            rows.push(row);
        }
    }
    rows
}

/// Derived and sensitivity columns, with excluded and invalid designs among the rows: the CSV, the
/// Arrow and the Parquet tables hold the same values, nulls in the same places.
#[test]
fn csv_arrow_and_parquet_agree_on_derived_and_sensitivity_columns() {
    let dir = scratch("formats");
    let body = "[sample]\nmethod = \"random\"\ncount = 40\nseed = 5\n\
        [[axis]]\nparam = \"c\"\nuniform = { from = -0.05, to = 0.15 }\n\
        [[axis]]\nparam = \"mH\"\nloguniform = { from = 10.0, to = 0.5 }\n\
        [[axis]]\nparam = \"rF\"\nvalues = [0.35, -0.1]\n\
        [constraints]\nwhere = [\"trail > 0\"]\n\
        [analysis]\nmargins = true\ndouble_roots = true\nsensitivities = \"all\"\n\
        [output]\nformats = [\"arrow\", \"csv\", \"parquet\"]\nderived = \"all\"\n\
        [run]\nchunk = 7\n";
    let study = benchmark_study(&dir, "formats", body);
    let out = dir.join("out");
    ok(run_unchecked(&study, &out, &["--quiet"]));
    let arrow = whipple::output::ipc::read_file(&out.join("designs.arrow")).unwrap();
    let pq: Vec<arrow_array::RecordBatch> =
        parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(
            std::fs::File::open(out.join("designs.parquet")).unwrap(),
        )
        .unwrap()
        .build()
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let mut r = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(out.join("designs.csv"))
        .unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    let names: Vec<String> = arrow[0]
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    assert_eq!(header, names);
    assert!(names.iter().any(|n| n == "d_stable_width_d_lam"));
    assert!(names.iter().any(|n| n == "steer_gravity_stiffness"));
    let csv: Vec<Vec<String>> = r
        .records()
        .map(|rec| rec.unwrap().iter().map(str::to_string).collect())
        .collect();
    let a = arrow_cells(&arrow);
    assert_eq!(a.len(), 80);
    let statuses: Vec<&str> = a.iter().map(|r| r[4].as_str()).collect();
    assert!(statuses.contains(&"excluded") && statuses.contains(&"invalid"));
    assert!(a == csv, "CSV and Arrow differ");
    assert!(a == arrow_cells(&pq), "Parquet and Arrow differ");
}

/// A JBike6 bike's `trail` and `head_angle_deg` are both study parameters and derived quantities:
/// with `derived = "all"` the designs table had two columns named `trail` (which pandas, polars and
/// `read_f64_column` cannot tell apart). Now `all` leaves out the quantities that are varied
/// parameters' columns already, and naming one is an error with the line and the rule; an
/// objective on one reads the varied parameter's column.
#[test]
fn a_derived_quantity_that_is_a_varied_parameter_is_not_a_second_column() {
    let dir = scratch("duplicate-column");
    let bike = root().join("bikes/schwinn-crown.toml");
    let text = |derived: &str| {
        format!(
            "name = \"dup\"\nbike = \"{}\"\n[[axis]]\nparam = \"trail\"\nlinspace = {{ from = 0.05, to = 0.09, count = 2 }}\n\
             [[axis]]\nparam = \"head_angle_deg\"\nvalues = [70.0]\n[output]\nderived = {derived}\n\
             [search]\nobjective = \"minimize trail\"\nstarts = 1\nbudget = 10\n",
            bike.display()
        )
    };
    let study = dir.join("dup.toml");
    std::fs::write(&study, text("\"all\"")).unwrap();
    let out = dir.join("out");
    ok(run_unchecked(&study, &out, &["--quiet"]));
    let csv = std::fs::read_to_string(out.join("designs.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for name in ["trail", "head_angle_deg"] {
        assert_eq!(
            header.iter().filter(|h| **h == name).count(),
            1,
            "{header:?}"
        );
    }
    assert!(header.contains(&"head_angle") && header.contains(&"front_offset"));
    std::fs::write(&study, text("[\"front_offset\", \"trail\"]")).unwrap();
    let o = whipple().arg("check").arg(&study).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("dup.toml:10:") && e.contains("`trail`"), "{e}");
    assert!(e.contains("varied"), "{e}");
}
