use super::*;
use crate::bike::jbike6::planar_tensor;

/// The in-plane tensor `[Ixx, Iyy, Ixy]` of a dumbbell (kg m²): its six point masses about its centre.
fn dumbbell_tensor(m: f64, arms: [f64; 3], alpha: f64) -> ([f64; 3], f64) {
    let (s, c) = alpha.sin_cos();
    let [l1, l2, lz] = arms;
    let pts = [
        (l1 * c, l1 * s, 0.0),
        (-l1 * c, -l1 * s, 0.0),
        (-l2 * s, l2 * c, 0.0),
        (l2 * s, -l2 * c, 0.0),
        (0.0, 0.0, lz),
        (0.0, 0.0, -lz),
    ];
    let mut t = [0.0; 3];
    let mut zz = 0.0;
    for (x, y, z) in pts {
        let q = m / 6.0;
        t[0] += q * (y * y + z * z);
        t[1] += q * (x * x + z * z);
        t[2] -= q * x * y;
        zz += q * (x * x + y * y);
    }
    (t, zz)
}

#[test]
fn dumbbells_reproduce_the_inertia() {
    // The Schwinn Crown's rider and frame, and a slender rod (Izz = I11 + I22 is the limit).
    for (m, i11, i22, izz, alpha) in [
        (80.0, 10.531129, 2.468871, 12.0, -0.2596),
        (2.5, 0.058579, 0.341421, 0.4, 0.4),
        (1.5, 0.05879, 0.000588, 0.05879, 0.332),
        (3.0, 1.0, 0.0, 1.0, 0.0),
    ] {
        let arms = dumbbell_arms(m, i11, i22, izz).unwrap();
        let (t, zz) = dumbbell_tensor(m, arms, alpha);
        let want = planar_tensor(i11, i22, alpha);
        for k in 0..3 {
            assert!(
                (t[k] - want[k]).abs() < 1e-12,
                "{k}: {} vs {}",
                t[k],
                want[k]
            );
        }
        assert!((zz - izz).abs() < 1e-12);
    }
    assert_eq!(dumbbell_arms(0.0, 1.0, 1.0, 1.0), None);
    // Inertias that break the triangle inequality: the arm is 0, not NaN.
    let a = dumbbell_arms(1.0, 5.0, 1.0, 1.0).unwrap();
    assert_eq!(a[0], 0.0);
    assert!(a.iter().all(|x| x.is_finite()));
}

#[test]
fn disks_and_rims_follow_the_seed() {
    // 400 π R² = m/6.
    let r = disk_radius(6.0);
    assert!((400.0 * PI * r * r - 1.0).abs() < 1e-12);
    // 400 π (R0² − Ri²) = m.
    let ri = rim_inner_radius(0.35, 3.0);
    assert!((400.0 * PI * (0.35f64.powi(2) - ri * ri) - 3.0).abs() < 1e-12);
    assert_eq!(rim_inner_radius(0.01, 100.0), 0.0);
}

/// The diagram of `bike` drawn as SVG at `size`: the text, the labels as placed and the plotting
/// area; `None` without a font.
fn drawn_at(
    bike: &Bike,
    opts: &DiagramOptions,
    size: (u32, u32),
) -> Option<(String, Vec<labels::Placed>, shapes::Boxed)> {
    let font = Font::load(None).ok()?;
    let scene = Scene::new(bike);
    let page = super::super::Page::screen(size);
    let fig = DiagramFigure {
        scene: &scene,
        font: &font,
        name: &bike.name,
        axes: opts.axes,
        inertia: opts.inertia,
        labels: Default::default(),
        page: &page,
    };
    let svg = super::super::scene(&fig, &page).unwrap();
    let (placed, area) = fig.labels.into_inner();
    Some((svg, placed, area.expect("the plotting area")))
}

/// [`drawn_at`] 1200 × 800.
fn drawn(
    bike: &Bike,
    opts: &DiagramOptions,
) -> Option<(String, Vec<labels::Placed>, shapes::Boxed)> {
    drawn_at(bike, opts, (1200, 800))
}

/// Every bike of `bikes/`.
fn shipped() -> Vec<Bike> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("bikes");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 4, "{paths:?}");
    paths.iter().map(|p| Bike::load(p).unwrap()).collect()
}

#[test]
fn no_label_of_a_shipped_bike_overlaps_another_or_leaves_the_picture() {
    for bike in shipped() {
        for axes in [false, true] {
            for inertia in [Inertia::Disks, Inertia::Ellipse] {
                let opts = DiagramOptions {
                    axes,
                    inertia,
                    ..Default::default()
                };
                let Some((_, placed, area)) = drawn(&bike, &opts) else {
                    return;
                };
                let what = format!("{} (axes {axes}, {inertia:?})", bike.name);
                // The wheelbase, trail and steer-axis labels and one per body at least.
                assert!(
                    placed.len() >= 3 + scene::Scene::new(&bike).bodies.len(),
                    "{what}"
                );
                for (i, a) in placed.iter().enumerate() {
                    let b = a.bx;
                    assert!(
                        b.x0 >= area.x0 && b.x1 <= area.x1 && b.y0 >= area.y0 && b.y1 <= area.y1,
                        "{what}: {:?} at {b:?} leaves the plotting area {area:?}",
                        a.text
                    );
                    for o in &placed[i + 1..] {
                        assert!(
                            !a.bx.overlaps(&o.bx),
                            "{what}: {:?} {:?} overlaps {:?} {:?}",
                            a.text,
                            a.bx,
                            o.text,
                            o.bx
                        );
                    }
                    assert_eq!(a.marks_hit, 0, "{what}: {:?} covers a mark", a.text);
                }
            }
        }
    }
}

#[test]
fn at_the_smallest_size_the_labels_still_stay_apart_and_inside() {
    for bike in shipped() {
        let opts = DiagramOptions {
            axes: true,
            ..Default::default()
        };
        let Some((_, placed, area)) = drawn_at(&bike, &opts, (640, 420)) else {
            return;
        };
        for (i, a) in placed.iter().enumerate() {
            let b = a.bx;
            assert!(
                b.x0 >= area.x0 && b.x1 <= area.x1 && b.y0 >= area.y0 && b.y1 <= area.y1,
                "{}: {:?} leaves the plotting area",
                bike.name,
                a.text
            );
            for o in &placed[i + 1..] {
                assert!(
                    !b.overlaps(&o.bx),
                    "{}: {:?} and {:?}",
                    bike.name,
                    a.text,
                    o.text
                );
            }
        }
    }
}

#[test]
fn the_two_mass_skate_legend_lists_only_what_is_drawn() {
    let tms = Bike::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("bikes/tms.toml")).unwrap();
    let sc = Scene::new(&tms);
    assert!(!sc.fork_offset_drawn());
    let texts: Vec<String> = draw::legend_entries(&sc, false, false)
        .into_iter()
        .map(|e| e.text)
        .collect();
    assert!(
        texts
            .iter()
            .all(|t| !t.contains("wheel") && !t.contains("fork offset")),
        "{texts:?}"
    );
    assert!(texts.iter().any(|t| t.contains("skate")), "{texts:?}");
    // A bike with wheels and a fork offset lists both.
    let sc = Scene::new(&Bike::meijaard2007());
    assert!(sc.fork_offset_drawn());
    let texts: Vec<String> = draw::legend_entries(&sc, false, false)
        .into_iter()
        .map(|e| e.text)
        .collect();
    assert!(texts.iter().any(|t| t.starts_with("wheels")), "{texts:?}");
    assert!(texts.iter().any(|t| t == "fork offset"), "{texts:?}");
    assert!(texts.iter().all(|t| !t.contains("skate")), "{texts:?}");
    // The TMS's zero trail is a labelled point, the label on the picture.
    if let Some((svg, placed, _)) = drawn(&tms, &DiagramOptions::default()) {
        assert!(placed.iter().any(|p| p.text == "trail 0 m"));
        assert!(!svg.contains("fork offset"), "the TMS has no fork offset");
    }
}

#[test]
fn the_steer_axis_starts_on_the_ground() {
    let mut bikes = shipped();
    // Tilted back past the horizontal, and forward: the drawn line still rises from the ground.
    for lam in [100f64, -30.0, 90.0] {
        let mut b = Bike::meijaard2007().benchmark();
        b.lam = lam.to_radians();
        bikes.push(Bike::new("tilted", crate::bike::Description::Benchmark(b)));
    }
    for bike in &bikes {
        let sc = Scene::new(bike);
        let (lo, hi) = sc.steer_axis_line(2.0);
        assert!(lo.1 >= 0.0 && hi.1 >= 0.0, "{}: {lo:?} {hi:?}", bike.name);
        assert!(
            lo.1.min(hi.1) == 0.0,
            "{}: it starts on the ground",
            bike.name
        );
        // On the axis: through w + c on the ground.
        assert!((lo.0 - (sc.wheelbase + sc.trail)).abs() < 1e-12);
    }
}

#[test]
fn the_ellipse_style_draws_the_radii_of_gyration() {
    let bike = Bike::meijaard2007();
    let sc = Scene::new(&bike);
    // B: the in-plane principal moments of IBxx = 9.2, IBzz = 2.8, IBxz = 2.4, 85 kg.
    let b = &sc.bodies[0];
    let (i1, i2) = (b.gyration[1].powi(2) * 85.0, b.gyration[0].powi(2) * 85.0);
    let (tr, det) = (9.2 + 2.8, 9.2 * 2.8 - 2.4 * 2.4);
    assert!(
        (i1 + i2 - tr).abs() < 1e-9 && (i1 * i2 - det).abs() < 1e-9,
        "{i1} {i2}"
    );
    let Some((disks, _, _)) = drawn(&bike, &DiagramOptions::default()) else {
        return;
    };
    let opts = DiagramOptions {
        inertia: Inertia::Ellipse,
        ..Default::default()
    };
    let (ellipse, _, _) = drawn(&bike, &opts).unwrap();
    assert_ne!(disks, ellipse);
    assert!(ellipse.contains("inertia ellipse") && !disks.contains("inertia ellipse"));
}
