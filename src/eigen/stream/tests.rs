//! The stream against [`labelled_table`] over the whole list: every grid, block size and delivery
//! gives the same rows, bit for bit, in the promised order.

use super::*;
use crate::bike::Benchmark;
use crate::eigen::{Mode, labelled_table};

fn speeds(from: f64, to: f64, count: u64) -> Speeds {
    Speeds { from, to, count }
}

fn bits(t: &LabelledEigenvalues) -> (u64, [Mode; 4], [(u64, u64); 4]) {
    (
        t.speed.to_bits(),
        t.modes,
        t.values.map(|z| (z.re.to_bits(), z.im.to_bits())),
    )
}

/// The rows of `in_order`, checking that batches come in index order and within the block size.
fn in_order(m: &Matrices, s: Speeds, block: u64) -> Vec<LabelledEigenvalues> {
    let mut out = Vec::new();
    LabelStream::new(m, s)
        .with_block(block)
        .in_order(
            |first, rows| (first, rows.to_vec()),
            |first, (made_at, rows)| {
                assert_eq!(first, made_at);
                assert_eq!(first, out.len() as u64, "batches in index order");
                assert!(!rows.is_empty() && rows.len() as u64 <= block);
                out.extend(rows);
                Ok::<(), ()>(())
            },
        )
        .unwrap();
    out
}

/// The rows of `in_any_order`, put in their places, checking that each comes once.
fn in_any_order(m: &Matrices, s: Speeds, block: u64) -> Vec<LabelledEigenvalues> {
    let mut out: Vec<Option<LabelledEigenvalues>> = vec![None; s.count as usize];
    LabelStream::new(m, s)
        .with_block(block)
        .in_any_order(
            |_, rows| rows.to_vec(),
            |first, rows| {
                assert!(!rows.is_empty() && rows.len() as u64 <= block);
                for (k, row) in rows.into_iter().enumerate() {
                    let slot = &mut out[first as usize + k];
                    assert!(slot.is_none(), "row {} twice", first as usize + k);
                    *slot = Some(row);
                }
                Ok::<(), ()>(())
            },
        )
        .unwrap();
    out.into_iter()
        .map(|r| r.expect("every row delivered"))
        .collect()
}

fn check(m: &Matrices, s: Speeds, blocks: &[u64]) {
    let want: Vec<_> = labelled_table(m, &s.to_vec()).iter().map(bits).collect();
    for &block in blocks {
        let got: Vec<_> = in_order(m, s, block).iter().map(bits).collect();
        assert!(got == want, "in order, {s:?}, block {block}");
        let got: Vec<_> = in_any_order(m, s, block).iter().map(bits).collect();
        assert!(got == want, "any order, {s:?}, block {block}");
    }
}

fn benchmark() -> Matrices {
    Matrices::from_benchmark(&Benchmark::meijaard2007())
}

/// Designs whose labels switch differently: the benchmark bicycle, one with little trail and a
/// heavy front frame (its weave and capsize meet elsewhere), one without trail or gyroscopic effect
/// with two oscillatory pairs, and matrices whose eigenvalues coincide everywhere.
fn designs() -> Vec<Matrices> {
    let mut b = Benchmark::meijaard2007();
    b.c = 0.02;
    b.mH = 10.0;
    let z = [[0.0; 2]; 2];
    let degenerate = Matrices::given([[1.0, 0.0], [0.0, 1.0]], z, z, z, 9.81);
    let mut two = Benchmark::meijaard2007();
    (two.mH, two.xH, two.zH, two.lam, two.c, two.IRyy, two.IFyy) =
        (4.0, 1.02, -1.6, (-2f64).to_radians(), 0.0, 0.0, 0.0);
    vec![
        benchmark(),
        Matrices::from_benchmark(&b),
        Matrices::from_benchmark(&two),
        degenerate,
    ]
}

#[test]
fn every_grid_and_block_gives_the_whole_table() {
    let grids = [
        speeds(0.0, 10.0, 11),
        speeds(0.0, 10.0, 101),
        speeds(0.0, 10.0, 3),
        speeds(5.0, 5.0, 1),
        speeds(-10.0, 10.0, 201),
        speeds(-10.0, 10.0, 200),
        speeds(-3.0, 10.0, 57),
        speeds(-10.0, -1.0, 10),
        speeds(-10.0, -0.0, 10),
        speeds(-0.0, 4.0, 9),
        speeds(0.0, 0.5, 40),
        speeds(10.0, 10.0, 1),
    ];
    for m in designs() {
        for s in grids {
            check(&m, s, &[1, 2, 3, 7, 16, 64, 2048]);
        }
    }
}

#[test]
fn a_long_list_in_default_blocks() {
    check(&benchmark(), speeds(0.0, 10.0, 20_001), &[BLOCK, 1000]);
    check(&benchmark(), speeds(-10.0, 10.0, 20_001), &[BLOCK, 999]);
}

#[test]
fn repeated_speeds() {
    let s = speeds(-1.0000000000000002, -1.0, 7);
    check(&benchmark(), s, &[1, 2, 3, 64]);
}

#[test]
fn consume_errors_stop_the_stream() {
    let mut seen = 0;
    let r = LabelStream::new(&benchmark(), speeds(0.0, 10.0, 10_001))
        .with_block(10)
        .in_order(
            |_, rows| rows.len(),
            |_, n| {
                seen += n;
                if seen >= 30 { Err("closed") } else { Ok(()) }
            },
        );
    assert_eq!(r, Err("closed"));
    assert_eq!(seen, 30);
}
