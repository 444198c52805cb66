use super::*;

fn within(f: impl FnOnce() -> Exact) -> Value {
    scope(|| f().value()).expect("supported")
}

#[test]
fn the_circle_identity_is_exact_and_signs_come_from_the_true_sine() {
    let one = within(|| {
        let (s, c) = Exact::of(0.3).sin_cos();
        s * s + c * c
    });
    assert_eq!(one.parts(), (&[Q::one()][..], &[][..]));
    // sin 0.3 lies between the f64 below and above libm's value.
    let sf = 0.3f64.sin();
    for (x, want) in [
        (f64::from_bits(sf.to_bits() - 1), Ordering::Greater),
        (f64::from_bits(sf.to_bits() + 1), Ordering::Less),
    ] {
        let d = within(|| Exact::of(0.3).sin_cos().0 - Exact::of(x));
        assert_eq!(d.sign(), Some(want), "{x}");
        assert!((d.to_f64() - (sf - x)).abs() <= 2.0 * f64::EPSILON * sf);
    }
}

#[test]
fn a_zero_angle_gives_rationals_and_unsupported_operations_are_reported() {
    let v = within(|| {
        let (s, c) = Exact::of(0.0).sin_cos();
        c * 2.5 + s / Exact::of(3.0)
    });
    assert_eq!(v.parts().1.len(), 0);
    assert_eq!(v.to_f64(), 2.5);
    assert_eq!(
        scope(|| {
            let (s, c) = Exact::of(0.2).sin_cos();
            (c / s).value()
        }),
        Err(Unsupported)
    );
    assert_eq!(
        scope(|| (Exact::of(1.0) / Exact::of(0.0)).value()),
        Err(Unsupported)
    );
    assert_eq!(
        scope(|| {
            let _ = Exact::of(0.2).sin_cos();
            Exact::of(0.3).sin_cos().0.value()
        }),
        Err(Unsupported)
    );
}

#[test]
fn one_tenth_times_three_is_not_three_tenths() {
    // 0.1 · 3 − 0.3 in the f64 inputs' exact values: 2⁻⁵⁴·(…) ≠ 0, of the sign exact arithmetic says.
    let d = within(|| Exact::of(0.1) * 3.0 - Exact::of(0.3));
    let want =
        Q::from_float(0.1).unwrap() * Q::from_integer(3.into()) - Q::from_float(0.3).unwrap();
    assert_eq!(d.parts().0, &[want.clone()][..]);
    assert_eq!(d.sign(), Some(want.cmp(&Q::zero())));
    // And a product and its reverse cancel exactly.
    let z = within(|| Exact::of(0.1) * Exact::of(0.3) - Exact::of(0.3) * Exact::of(0.1));
    assert!(z.is_zero());
    assert_eq!(z.sign(), Some(Ordering::Equal));
}

#[test]
fn values_cross_scopes_of_the_same_angle() {
    let s = within(|| Exact::of(-0.4).sin_cos().0);
    let twice = within(|| Exact::import(&s) + Exact::import(&s));
    assert!((twice.to_f64() - 2.0 * (-0.4f64).sin()).abs() < 1e-15);
    let other = scope(|| {
        let _ = Exact::of(0.1).sin_cos();
        Exact::import(&s).value()
    });
    assert_eq!(other, Err(Unsupported));
}
