use super::*;
use proptest::prelude::*;

/// The value of an expression without names.
fn value(text: &str) -> f64 {
    Expr::parse(text)
        .unwrap_or_else(|e| panic!("{text}: {e}"))
        .resolve(|_| None)
        .unwrap()
        .eval(&[])
}

fn err(text: &str) -> ExprError {
    Expr::parse(text).expect_err(text)
}

fn cerr(text: &str) -> ExprError {
    Constraint::parse(text).expect_err(text)
}

#[test]
fn precedence_and_associativity() {
    assert_eq!(value("2^3^2"), 512.0);
    assert_eq!(value("(2^3)^2"), 64.0);
    assert_eq!(value("-2^2"), -4.0);
    assert_eq!(value("(-2)^2"), 4.0);
    assert_eq!(value("2^-1"), 0.5);
    assert_eq!(value("1 + 2 * 3"), 7.0);
    assert_eq!(value("(1 + 2) * 3"), 9.0);
    assert_eq!(value("8 / 4 / 2"), 1.0);
    assert_eq!(value("10 - 4 - 3"), 3.0);
    assert_eq!(value("2 * -3"), -6.0);
    assert_eq!(value("2 - -3"), 5.0);
    assert_eq!(value("--3"), 3.0);
    assert_eq!(value("-3 * 2 ^ 2"), -12.0);
}

#[test]
fn numbers() {
    assert_eq!(value("1e-3"), 1e-3);
    assert_eq!(value("1E3"), 1000.0);
    assert_eq!(value("2.5e+2"), 250.0);
    assert_eq!(value("1_000"), 1000.0);
    assert_eq!(value("1_000.000_5"), 1000.0005);
    assert_eq!(value(".5"), 0.5);
    assert_eq!(value("5."), 5.0);
    for bad in [
        "1_", "1__0", "1._5", "1e", "1e+", "1.2.3", "2x", "1e999", "3_e5",
    ] {
        assert!(
            matches!(err(bad), ExprError::BadNumber { column: 1, .. }),
            "{bad}: {}",
            err(bad)
        );
    }
}

#[test]
fn functions_and_constants() {
    assert_eq!(value("pi"), std::f64::consts::PI);
    assert_eq!(value("abs(-2)"), 2.0);
    assert_eq!(value("sqrt(16)"), 4.0);
    assert_eq!(value("sin(0) + cos(0) + tan(0)"), 1.0);
    assert_eq!(value("exp(0)"), 1.0);
    assert_eq!(value("ln(exp(2))"), 2.0);
    assert_eq!(value("log10(1000)"), 3.0);
    assert_eq!(value("min(3, 1, 2)"), 1.0);
    assert_eq!(value("max(3, 1, 2) * 2"), 6.0);
    assert_eq!(value("max(1, 2)^2"), 4.0);
    assert!(value("min(0/0, 1)").is_nan());
    assert!(value("max(1, 0/0)").is_nan());
    assert!(value("ln(-1)").is_nan());
    assert_eq!(value("1/0"), f64::INFINITY);
}

#[test]
fn names_are_resolved_to_slots() {
    let e = Expr::parse("total_com_x / w + rider.mass * w - head_angle_deg").unwrap();
    assert_eq!(
        e.names(),
        ["total_com_x", "w", "rider.mass", "head_angle_deg"]
    );
    let slots = ["w", "head_angle_deg", "total_com_x", "rider.mass"];
    let c = e.resolve(|n| slots.iter().position(|s| *s == n)).unwrap();
    assert_eq!(c.eval(&[2.0, 10.0, 1.0, 3.0]), 1.0 / 2.0 + 3.0 * 2.0 - 10.0);
    assert_eq!(c.max_slot(), Some(3));
    // A slot past the end reads as NaN.
    assert!(c.eval(&[2.0]).is_nan());
    let u = Expr::parse("1 + w * bogus")
        .unwrap()
        .resolve(|n| (n == "w").then_some(0));
    assert_eq!(
        u,
        Err(UnknownName {
            name: "bogus".into(),
            column: 9
        })
    );
    assert_eq!(u.unwrap_err().to_string(), "column 9: unknown name `bogus`");
    assert!(Expr::parse("pi * 2").unwrap().names().is_empty());
}

#[test]
fn constraints() {
    let c = Constraint::parse("total_com_x < 0.5 * w").unwrap();
    assert_eq!(c.names(), ["total_com_x", "w"]);
    assert_eq!(c.op, Comparison::Less);
    assert_eq!(c.to_string(), "total_com_x < 0.5 * w");
    let r = c
        .resolve(|n| c.names().iter().position(|s| *s == n))
        .unwrap();
    assert!(r.holds(&[0.4, 1.0]));
    assert!(!r.holds(&[0.5, 1.0]));
    assert!(!r.holds(&[f64::NAN, 1.0]));
    for (text, want) in [
        ("1 < 2", true),
        ("2 <= 2", true),
        ("2 > 2", false),
        ("2 >= 2", true),
        ("2 == 2", true),
        ("2 != 2", false),
        ("0/0 != 1", false),
        ("0/0 == 0/0", false),
        ("x > 0", false),
    ] {
        let c = Constraint::parse(text).unwrap();
        assert_eq!(c.resolve(|_| Some(7)).unwrap().holds(&[]), want, "{text}");
    }
}

#[test]
fn bad_input_names_column_and_rule() {
    assert_eq!(err(""), ExprError::Empty { column: 1 });
    assert_eq!(err("   "), ExprError::Empty { column: 1 });
    assert_eq!(cerr(""), ExprError::Empty { column: 1 });
    assert_eq!(err("(1 + 2"), ExprError::Unclosed { column: 1 });
    assert_eq!(err("2 * (1 + (2)"), ExprError::Unclosed { column: 5 });
    assert_eq!(err("1 + 2)"), ExprError::Unopened { column: 6 });
    assert_eq!(err("max(1, 2"), ExprError::Unclosed { column: 4 });
    assert_eq!(
        err("1 +"),
        ExprError::MissingOperand {
            column: 4,
            found: "the end".into()
        }
    );
    assert_eq!(
        err("()"),
        ExprError::MissingOperand {
            column: 2,
            found: "`)`".into()
        }
    );
    assert_eq!(
        err("2 3"),
        ExprError::MissingOperator {
            column: 3,
            expected: "or the end",
            found: "`3`".into()
        }
    );
    assert_eq!(
        cerr("0 < x < 1"),
        ExprError::SecondComparison { column: 7, op: "<" }
    );
    assert_eq!(cerr("x + 1"), ExprError::NoComparison { column: 6 });
    assert_eq!(cerr("x = 1"), ExprError::SingleEquals { column: 3 });
    assert_eq!(
        err("x > 1"),
        ExprError::ComparisonInExpression { column: 3, op: ">" }
    );
    assert_eq!(
        cerr("x >"),
        ExprError::MissingOperand {
            column: 4,
            found: "the end".into()
        }
    );
    assert!(matches!(
        err("1 + $"),
        ExprError::BadCharacter { column: 5, .. }
    ));
    assert!(matches!(
        err("é"),
        ExprError::BadCharacter { column: 1, .. }
    ));
    // Columns count characters, not bytes.
    assert!(matches!(
        err("\"é\" + #"),
        ExprError::BadCharacter { column: 1, .. }
    ));
    assert!(matches!(
        cerr("x ! 1"),
        ExprError::BadCharacter { column: 3, .. }
    ));
    let e = err("sinn(1)");
    assert_eq!(
        e,
        ExprError::UnknownFunction {
            column: 1,
            name: "sinn".into(),
            suggestion: Some("sin")
        }
    );
    assert!(e.to_string().contains("did you mean `sin`?"), "{e}");
    assert_eq!(
        err("sqrt + 1"),
        ExprError::FunctionWithoutArguments {
            column: 1,
            name: "sqrt"
        }
    );
    assert!(matches!(
        err("sqrt(1, 2)"),
        ExprError::Arity { found: 2, .. }
    ));
    assert!(matches!(err("max(1)"), ExprError::Arity { found: 1, .. }));
    assert!(matches!(
        err("max()"),
        ExprError::MissingOperand { column: 5, .. }
    ));
    assert!(matches!(
        err("max(1,)"),
        ExprError::MissingOperand { column: 7, .. }
    ));
    assert_eq!(err("1 + 2)").column(), 6);
    assert_eq!(
        err("1 +").to_string(),
        "column 4: expected a number, a name or `(`, found the end"
    );
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let deep = format!("{}1{}", "(".repeat(100_000), ")".repeat(100_000));
    assert!(matches!(err(&deep), ExprError::TooDeep { .. }));
    let tower = format!("{}2", "2^".repeat(100_000));
    assert!(matches!(err(&tower), ExprError::TooDeep { .. }));
    let minus = format!("{}2", "-".repeat(100_001));
    assert_eq!(value(&minus), -2.0);
    // Within the limits, nesting works.
    let ok = format!("{}1{}", "(".repeat(MAX_DEPTH), ")".repeat(MAX_DEPTH));
    assert_eq!(value(&ok), 1.0);
    // Pending values beyond the stack: a + (b + (c + …)) with three pending per level.
    let pending = format!("{}1{}", "1 + 1 * 2^(".repeat(40), ")".repeat(40));
    assert!(matches!(err(&pending), ExprError::TooDeep { .. }));
    let long = "1 + ".repeat(10_000) + "1";
    assert_eq!(value(&long), 10_001.0);
}

/// A random expression and its value, by a reference evaluation of the tree.
fn tree() -> impl Strategy<Value = (String, f64)> {
    let leaf = prop_oneof![
        (0u32..1000).prop_map(|n| (format!("{n}"), f64::from(n))),
        (0u32..1000).prop_map(|n| (format!("{n}e-2"), f64::from(n) / 100.0)),
        Just(("x".to_string(), 1.5)),
        Just(("y.z".to_string(), -2.0)),
        Just(("pi".to_string(), std::f64::consts::PI)),
    ];
    leaf.prop_recursive(5, 40, 3, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone(), 0usize..5).prop_map(|((a, x), (b, y), k)| {
                let (op, v) = match k {
                    0 => ("+", x + y),
                    1 => ("-", x - y),
                    2 => ("*", x * y),
                    3 => ("/", x / y),
                    _ => ("^", x.powf(y)),
                };
                (format!("({a}) {op} ({b})"), v)
            }),
            inner.clone().prop_map(|(a, x)| (format!("-({a})"), -x)),
            inner
                .clone()
                .prop_map(|(a, x)| (format!("abs({a})"), x.abs())),
            (inner.clone(), inner).prop_map(|((a, x), (b, y))| {
                (format!("max({a}, {b})"), nan_or(x, y, f64::max))
            }),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(text in "[-+*/^()<>=!,. 0-9a-z_eE\\PC]{0,40}") {
        if let Ok(e) = Expr::parse(&text) {
            let c = e.resolve(|_| Some(0)).unwrap();
            let _ = c.eval(&[1.0]);
            let _ = c.eval(&[]);
        }
        if let Ok(c) = Constraint::parse(&text) {
            let _ = c.resolve(|_| Some(3)).unwrap().holds(&[1.0]);
        }
        let _ = Expr::parse(&text).map_err(|e| e.to_string());
    }

    #[test]
    fn any_string_never_panics(text in "\\PC{0,60}") {
        let _ = Expr::parse(&text).map(|e| e.resolve(|_| Some(0)).map(|c| c.eval(&[2.0])));
        let _ = Constraint::parse(&text).map(|c| c.resolve(|_| Some(0)).map(|c| c.holds(&[2.0])));
    }

    #[test]
    fn parsed_trees_evaluate_as_the_reference((text, want) in tree()) {
        let e = Expr::parse(&text).unwrap();
        let c = e.resolve(|n| match n { "x" => Some(0), "y.z" => Some(1), _ => None }).unwrap();
        let got = c.eval(&[1.5, -2.0]);
        prop_assert!(got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
            "{text}: {got} vs {want}");
    }
}
