//! The README's column table of the designs table agrees with the columns the code declares
//! (`whipple::analysis::RESULT_COLUMNS`): every result column is listed once, with its type, unit and
//! when it is present, and nothing else is listed.

use whipple::analysis::{Presence, RESULT_COLUMNS};

use crate::support::root;

/// The rows of the README's column table under `### The tables`: (names, type, unit, meaning).
fn readme_columns() -> Vec<(Vec<String>, String, String, String)> {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = text
        .find("### The tables")
        .expect("README has `### The tables`");
    let rest = &text[start..];
    let table = rest
        .lines()
        .skip_while(|l| !l.starts_with("| column |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'));
    let mut rows = Vec::new();
    for line in table {
        // `\|` is a pipe inside a cell.
        let cells: Vec<String> = line
            .replace("\\|", "\u{1}")
            .trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().replace('\u{1}', "|"))
            .collect();
        assert_eq!(cells.len(), 4, "README column row `{line}`");
        let names = cells[0]
            .split(", ")
            .filter_map(|n| n.strip_prefix('`')?.strip_suffix('`'))
            .map(str::to_string)
            .collect();
        rows.push((names, cells[1].clone(), cells[2].clone(), cells[3].clone()));
    }
    rows
}

#[test]
fn the_readme_column_table_matches_the_declared_columns() {
    let rows = readme_columns();
    assert!(!rows.is_empty());
    let fixed = ["design", "status", "reason"];
    let mut seen = Vec::new();
    for (names, ty, unit, meaning) in &rows {
        for n in names {
            if fixed.contains(&n.as_str()) {
                continue;
            }
            let c = RESULT_COLUMNS
                .iter()
                .find(|c| c.name == n)
                .unwrap_or_else(|| panic!("README lists `{n}`, which is not a result column"));
            assert_eq!(ty, c.value_type.as_str(), "type of `{n}` in the README");
            assert_eq!(unit, c.unit, "unit of `{n}` in the README");
            let note = match c.presence {
                Presence::Always => None,
                Presence::Margins => Some("with `margins = true`"),
                Presence::DoubleRoots => Some("with `double_roots = true`"),
                Presence::Control => Some("with `control`"),
                Presence::ControlTorque => Some("with `control.lean_acceleration_torque = true`"),
                Presence::Simulate => Some("with `simulate`"),
            };
            for other in [
                "with `margins = true`",
                "with `double_roots = true`",
                "with `control`",
                "with `control.lean_acceleration_torque = true`",
                "with `simulate`",
            ] {
                assert_eq!(
                    meaning.contains(other),
                    note == Some(other),
                    "README says of `{n}` {:?}; the code: present {:?}",
                    meaning,
                    c.presence
                );
            }
            assert!(!seen.contains(n), "README lists `{n}` twice");
            seen.push(n.clone());
        }
    }
    for c in RESULT_COLUMNS {
        assert!(
            seen.iter().any(|n| n == c.name),
            "the README's column table lacks `{}`",
            c.name
        );
    }
    // The order of the README is the table's order.
    let order: Vec<&str> = RESULT_COLUMNS.iter().map(|c| c.name).collect();
    assert_eq!(seen, order, "README column order");
}
