//! The plane reaction against the forces given to the points, in a running SHPB model (the
//! contact law itself is tested beside it, in src/mpm/contact/law.rs).

use nalgebra::Vector3;

#[test]
fn plane_reaction_equals_minus_the_forces_on_the_points() {
    use shpb_study::mesh::specimen_mesh;
    use shpb_study::shpb::model::{ShpbModel, INCIDENT, TRANSMISSION};
    let mut case = shpb_study::shpb::Case::default();
    case.specimen.mesh = "B0".into();
    case.grid.preset = "G2".into();
    case.loading.velocity = 50.0;
    case.loading.end_time = 12e-6;
    // The stable step: the balance holds step by step, whatever the step.
    case.time.dt = shpb_study::shpb::case::AutoOr::Auto(shpb_study::shpb::case::AutoKeyword::Auto);
    let mesh = specimen_mesh("B0", 4e-3, 4e-3).expect("mesh");
    let mut m = ShpbModel::new(&case, &mesh).expect("model");
    let mut checked = 0;
    for _ in 0..m.n_steps {
        m.solver.step().expect("step");
        let c = m.solver.contact.as_ref().expect("contact");
        // Contact forces act on the points (point contact) or on their corners (the default).
        let p = &m.solver.particles;
        let on_corners: Vector3<f64> = p.corner_force.iter().flatten().sum();
        let on_points: Vector3<f64> = p.external_force.iter().sum::<Vector3<f64>>() + on_corners;
        let reactions = c.reaction(INCIDENT) + c.reaction(TRANSMISSION);
        if c.active_pairs(INCIDENT) > 0 {
            checked += 1;
            // Round-off relative to the largest plane force summed.
            let scale = c.reaction(INCIDENT).norm().max(c.reaction(TRANSMISSION).norm());
            assert!((on_points + reactions).norm() <= 1e-12 * scale, "{on_points} vs {reactions}");
        }
    }
    assert!(checked > 10, "contact happened in {checked} steps only");
}

/// One cube domain (side `a`, m) rotated by `tilt` (rad) about z, its centroid placed so that
/// the centre of its lowest face lies `depth` (m) below the floor y = 0; returns the total force
/// the floor gives it and its corner forces, for contact on `points` with κ = 1e8 N/m.
fn tilted_cube_on_floor(
    points: shpb_study::mpm::ContactPoints,
    tilt: f64,
    depth: f64,
) -> (Vector3<f64>, [Vector3<f64>; 8]) {
    use nalgebra::{Rotation3, Unit};
    use shpb_study::material::NeoHooke;
    use shpb_study::mpm::{Contact, Particles, PenaltyLaw, RigidPlane};
    let a = 1e-3;
    let mesh = crate::common::box_mesh([1, 1, 1], [a, a, a], 0.0);
    let mut p =
        Particles::from_mesh(&mesh, &NeoHooke::from_young(200e9, 0.3, 7800.0)).expect("cube");
    let rotation = Rotation3::from_axis_angle(&Vector3::z_axis(), tilt).into_inner();
    p.def_grad[0] = rotation;
    // The lowest face's centre sits at −a/2 along the rotated y axis from the centroid.
    p.x[0] = rotation * Vector3::new(0.0, 0.5 * a, 0.0) - Vector3::new(0.0, depth, 0.0);
    let floor = RigidPlane {
        origin0: Vector3::zeros(),
        normal: Unit::new_normalize(Vector3::y()),
        velocity: Vector3::zeros(),
    };
    let law = PenaltyLaw { penalty: 1e8, friction: 0.0 };
    let mut contact = Contact::new(vec![floor], law, points, 1.0, 1);
    let corners = [p.corners(0)];
    contact.apply(&mut p, &corners, Vector3::zeros(), 0.0, 1e-9).expect("shallow");
    let total = p.external_force[0] + p.corner_force[0].iter().sum::<Vector3<f64>>();
    (total, p.corner_force[0])
}

#[test]
fn a_tilted_face_presses_with_the_penetration_of_its_centre() {
    use shpb_study::mpm::ContactPoints;
    // A face of side a tilted by θ with its centre δ deep: the continuum's flat surface would
    // bear κ δ; with the face centre as contact point that holds for every tilt, shared equally
    // by the face's 4 corners. On its corners the two leading ones press κ/4 (δ + a θ/2) each
    // and the trailing ones lift off once a θ/2 > δ, so the plane pushes back harder the more
    // the face tilts: the rotation stiffness that made corner contact overshoot at the rim.
    let (kappa, a, depth) = (1e8, 1e-3, 2e-6);
    for tilt in [0.0, 1e-3, 0.01, 0.05] {
        let (total, corners) = tilted_cube_on_floor(ContactPoints::Faces, tilt, depth);
        let expected = kappa * depth;
        assert!(
            (total.y - expected).abs() < 1e-9 * expected,
            "tilt {tilt}: {} vs κδ {expected}",
            total.y
        );
        let loaded: Vec<_> = corners.iter().filter(|f| f.norm() > 0.0).collect();
        assert_eq!(loaded.len(), 4, "tilt {tilt}: the face's 4 corners share its force");
        for f in loaded {
            assert!((f.y - expected / 4.0).abs() < 1e-9 * expected, "tilt {tilt}: share {f}");
        }
        let (on_corners, _) = tilted_cube_on_floor(ContactPoints::Corners, tilt, depth);
        // The lowest face's corners lie δ ± (a/2) sin θ deep, two on each side.
        let lead = depth + 0.5 * a * tilt.sin();
        let trail = (depth - 0.5 * a * tilt.sin()).max(0.0);
        let exact = 0.5 * kappa * (lead + trail);
        assert!(
            (on_corners.y - exact).abs() < 1e-6 * exact,
            "tilt {tilt}: {} vs {exact}",
            on_corners.y
        );
        if tilt >= 0.01 {
            assert!(on_corners.y > 1.5 * expected, "tilt {tilt}: corners {}", on_corners.y);
        }
    }
}
