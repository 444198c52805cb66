//! Every parser of a file a user gives whipple, fed arbitrary bytes: the bike readers (TOML, JBini
//! `.m`, BicycleParameters `.txt`, told apart by content as `whipple analyze` does), the study reader
//! (every section checked, the `[[plot]]` tables too), and the expression grammar of constraints and
//! objectives. Each must return a value or an error, never panic, overflow its stack or hang.
//!
//! The first byte picks the parser; the rest is the text (lossy UTF-8, as the readers see a file).

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let text = String::from_utf8_lossy(rest);
    match which % 6 {
        0 => {
            let _ = whipple::bike::Bike::parse(&text, Path::new("fuzz.toml"));
        }
        1 => {
            let _ = whipple::bike::Bike::parse(&text, Path::new("JBiniFuzz.m"));
        }
        2 => {
            let _ = whipple::bike::Bike::parse(&text, Path::new("FuzzBenchmark.txt"));
        }
        3 => {
            // A study whose bike is the shipped benchmark bike, so that its other sections are read.
            let study = format!("bike = \"bikes/benchmark.toml\"\n{text}");
            let _ = whipple::study::Study::from_toml_str(
                &study,
                Path::new("fuzz.toml"),
                whipple::study::Limits::default(),
            );
        }
        4 => {
            let _ = whipple::study::Study::from_toml_str(
                &text,
                Path::new("fuzz.toml"),
                whipple::study::Limits::default(),
            );
        }
        _ => {
            let _ = whipple::expr::Expr::parse(&text);
            let _ = whipple::expr::Constraint::parse(&text);
        }
    }
});
