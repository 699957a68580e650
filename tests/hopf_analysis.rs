//! The valve Hopf answers of `prv_analysis::hopf`.

use prv::analysis::hopf_continuation as hopf;
use prv_model::ValvePoint;

use prv_continuation::HopfKind;

#[test]
fn hopf_records_at_zeta_0_39() {
    let sub = hopf::hopf_points(
        &ValvePoint::from_vector([0.39, 3.0, 12.0, 1.0]).unwrap(),
        (1.0, 20.0),
    )
    .unwrap();
    assert_eq!(sub.len(), 1);
    assert_eq!(sub[0].kind, "subcritical");
    assert!((sub[0].q - 4.5244466294).abs() < 1e-8);
    let sup = hopf::hopf_points(
        &ValvePoint::from_vector([0.39, 3.0, 6.0, 1.0]).unwrap(),
        (1.0, 20.0),
    )
    .unwrap();
    assert_eq!(sup[0].kind, "supercritical");
    let json = serde_json::to_value(&sub).unwrap();
    for key in ["q", "omega", "l1", "kind", "amplitude_coefficient"] {
        assert!(json[0].get(key).is_some(), "{key} missing in {json}");
    }
}

#[test]
fn bautin_point_of_the_zeta_0_39_contour() {
    let gh = hopf::bautin_points(
        &ValvePoint::from_vector([0.39, 3.0, 1.0, 5.0]).unwrap(),
        (0.5, 400.0),
        (0.05, 40.0),
    )
    .unwrap();
    assert_eq!(gh.len(), 1, "{gh:?}");
    assert!(
        (gh[0].q - 5.3166942297).abs() < 1e-8 && (gh[0].beta - 9.8111705966).abs() < 1e-8,
        "{gh:?}"
    );
    assert!(gh[0].l2 > 0.0);
}

#[test]
fn hopf_type_map_agrees_with_equilibrium_continuation() {
    let map = hopf::hopf_type_map((2.0, 12.0), (0.3, 15.0), 6, 5, 3.0);
    // two independent routes to l1 at a mesh point: the map evaluates the normal form at the
    // closed-form Hopf point; continuation in q at ζ = ζ_min(q, β) locates it numerically
    for (ib, &beta) in map.beta.iter().enumerate().step_by(2) {
        for (iq, &q) in map.q.iter().enumerate().step_by(2) {
            let k = ib * map.q.len() + iq;
            let z = map.zeta_min[k];
            let recs = hopf::hopf_points(
                &ValvePoint::from_vector([z, 3.0, beta, q * 0.7]).unwrap(),
                (q * 0.7, q * 1.3),
            )
            .unwrap();
            let r = recs
                .iter()
                .min_by(|a, b| (a.q - q).abs().total_cmp(&(b.q - q).abs()))
                .unwrap();
            assert!((r.q - q).abs() < 1e-9 * q, "({q}, {beta}): {}", r.q);
            assert!(
                (r.l1 - map.l1[k]).abs() < 1e-9 * map.l1[k].abs(),
                "({q}, {beta}): {} vs {}",
                r.l1,
                map.l1[k]
            );
            assert!((r.omega - map.omega[k]).abs() < 1e-9);
        }
    }
    // Fig 4: small β supercritical; at ζ = 0.39 the β = 12 point (q ≈ 4.52) subcritical
    assert_eq!(map.kind(0, 0), Some(HopfKind::Supercritical));
    let (_, l1, _) =
        hopf::hopf_type_at(&ValvePoint::from_vector([0.0, 3.0, 12.0, 4.5244466294]).unwrap())
            .unwrap();
    assert!(l1 > 0.0);
}

#[test]
fn bautin_line_records() {
    let line = hopf::bautin_line((0.32, 0.42), 0.39, 3.0, (0.5, 600.0), (0.05, 60.0)).unwrap();
    assert!(line.len() > 10);
    assert!(
        (line[0].zeta - 0.32).abs() < 1e-12 && (line.last().unwrap().zeta - 0.42).abs() < 1e-12
    );
    for r in &line {
        let z = prv_model::closed_form::vessel_valve::zeta_min(
            &ValvePoint::from_vector([0.0, 3.0, r.beta, r.q]).unwrap(),
        )
        .unwrap();
        assert!((z - r.zeta).abs() < 1e-10);
        assert!(r.l2 > 0.0);
    }
    // q decreases and β increases along the line as ζ grows (Fig 4)
    assert!(line
        .windows(2)
        .all(|w| w[1].q < w[0].q && w[1].beta > w[0].beta));
    let json = serde_json::to_value(&line[0]).unwrap();
    for key in ["zeta", "q", "beta", "omega", "l2"] {
        assert!(json.get(key).is_some());
    }
}

#[test]
fn bautin_points_of_an_open_contour_and_of_a_contour_away_from_the_start() {
    // ζ = 0.3: the contour does not close; its GH point (q ≈ 46.6, β ≈ 2.10) is on the upper side
    let gh = hopf::bautin_points(
        &ValvePoint::from_vector([0.3, 3.0, 1.0, 5.0]).unwrap(),
        (0.5, 600.0),
        (0.05, 60.0),
    )
    .unwrap();
    assert_eq!(gh.len(), 1, "{gh:?}");
    assert!(
        (gh[0].q - 46.5776407839).abs() < 1e-6 && (gh[0].beta - 2.1013631268).abs() < 1e-8,
        "{gh:?}"
    );
    // the same contour seeded from q = 0.001, outside the q range: the seed is searched
    let again = hopf::bautin_points(
        &ValvePoint::from_vector([0.3, 3.0, 1.0, 1e-3]).unwrap(),
        (0.5, 600.0),
        (0.05, 60.0),
    )
    .unwrap();
    assert_eq!(again.len(), 1, "{again:?}");
    assert!(
        (again[0].q - gh[0].q).abs() < 1e-8 * gh[0].q,
        "{again:?} vs {gh:?}"
    );
}
