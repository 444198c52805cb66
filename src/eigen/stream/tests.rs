//! The stream against [`labelled_table`] over the whole list: every grid, block size and delivery
//! gives the same rows, bit for bit, in the promised order.

use super::*;
use crate::bike::Benchmark;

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
/// heavy front frame (its weave and capsize meet elsewhere), and matrices whose eigenvalues coincide
/// everywhere (no step is ever clear, no speed has one complex pair).
fn designs() -> Vec<Matrices> {
    let mut b = Benchmark::meijaard2007();
    b.c = 0.02;
    b.mH = 10.0;
    let z = [[0.0; 2]; 2];
    let degenerate = Matrices {
        M0: [[1.0, 0.0], [0.0, 1.0]],
        C1: z,
        K0: z,
        K2: z,
        g: 9.81,
    };
    vec![benchmark(), Matrices::from_benchmark(&b), degenerate]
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
fn repeated_speeds_are_labelled_whole() {
    let s = speeds(-1.0000000000000002, -1.0, 7);
    assert!(LabelStream::new(&benchmark(), s).start.is_none());
    check(&benchmark(), s, &[1, 2, 3, 64]);
}

/// The positions, in the order of |v|, where the number of complex eigenvalues changes or where a
/// step is ambiguous for some labels: where labels switch.
fn switches(m: &Matrices, s: Speeds) -> (Vec<u64>, usize) {
    let order = Order::new(s).unwrap();
    let cp = CharPoly::new(m);
    let (r, values) = find_reference(&cp, &order);
    let reference = State {
        speed: order.at(r).1,
        values,
        modes: reference_labels(&values),
    };
    let b = Blocks::new(cp, order, s.count, r, reference);
    let pre = b.pre(0);
    let complex = |e: &[C64; 4]| e.iter().filter(|z| z.im != 0.0).count();
    let mut at: Vec<u64> = (1..s.count as usize)
        .filter(|&t| complex(&pre.values[t]) != complex(&pre.values[t - 1]))
        .map(|t| t as u64)
        .collect();
    let ambiguous = pre.step.iter().filter(|st| !st.clear).count();
    at.extend(
        pre.step
            .iter()
            .enumerate()
            .filter(|(_, st)| !st.clear)
            .map(|(t, _)| t as u64),
    );
    at.push(r);
    (at, ambiguous)
}

#[test]
fn block_boundaries_at_label_switches() {
    for s in [speeds(0.0, 10.0, 1001), speeds(0.0, 10.0, 11)] {
        let m = benchmark();
        let (at, _) = switches(&m, s);
        assert!(at.len() > 1, "{s:?}: the weave bifurcation is a switch");
        let mut blocks: Vec<u64> = at
            .iter()
            .flat_map(|&p| [p.saturating_sub(1), p, p + 1])
            .filter(|&b| b > 0)
            .collect();
        blocks.sort_unstable();
        blocks.dedup();
        check(&m, s, &blocks);
    }
    // Coarse steps are ambiguous somewhere, so the exact carry is taken inside blocks too.
    let (_, ambiguous) = switches(&benchmark(), speeds(0.0, 10.0, 11));
    assert!(ambiguous > 0);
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
