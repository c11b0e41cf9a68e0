//! Oblique sphere-wall impacts with friction against the benchmark of Thornton,
//! Cummins & Cleary (2011, Powder Technol. 210, test 6; the normalised angles of Maw,
//! Barber & Fawcett 1976), as also used by Di Renzo & Di Maio (2004).
//!
//! Normalised incidence psi1 = v_t / (mu (1 + e) v_n); psi2 the same for the rebound
//! contact-point slip. Rigid-body Coulomb theory for a solid sphere (I = 2/5 m R^2) in
//! gross sliding: tangential impulse mu (1 + e) m v_n, so omega' R = 5/2 mu (1 + e) v_n,
//! v_t' = v_t - mu (1 + e) v_n and psi2 = psi1 - 7/2. For small psi1 the contact sticks
//! and, with k_t/k_n = 2/7 (tangential and normal periods equal), the contact-point slip
//! reverses: psi2 = -psi1.

use dem_contact::{ContactLaw, LinearSpringDashpot};

mod support;
use support::collision::{Impact, ImpactReport};

fn impact(e: f64, angle_deg: f64, tangential_damping: bool) -> ImpactReport {
    let mut law = LinearSpringDashpot::new(1.28e5, e, 0.3);
    law.tangential_damping = tangential_damping;
    let mut imp = Impact::new(ContactLaw::Linear(law), 1.0);
    imp.wall = true;
    imp.angle_deg = angle_deg;
    imp.run().unwrap()
}

#[test]
fn gross_sliding_matches_rigid_body_theory() {
    for angle in [60.0, 70.0, 80.0, 85.0] {
        let r = impact(0.9, angle, true);
        let th = f64::to_radians(angle);
        let (vn, vt) = (th.cos(), th.sin());
        let j = 0.3 * (1.0 + r.restitution) * vn;
        // Spin sense: friction on the bottom contact point turns the sphere about -z.
        let spin = -r.spin_speed;
        assert!(
            (spin / (2.5 * j) - 1.0).abs() < 0.01,
            "{angle}: {spin} vs {}",
            2.5 * j
        );
        assert!(
            (r.tangential_velocity / (vt - j) - 1.0).abs() < 0.01,
            "{angle}"
        );
        let (psi1, psi2) = (vt / j, r.tangential_restitution * vt / j);
        assert!(
            (psi2 - (psi1 - 3.5)).abs() < 0.02,
            "{angle}: psi1 {psi1} psi2 {psi2}"
        );
    }
}

#[test]
fn small_angles_stick_and_reverse_the_contact_point() {
    for angle in [1.0, 2.0, 5.0] {
        // Elastic, no tangential dashpot: the full reversal of the matched-frequency case.
        let r = impact(1.0, angle, false);
        assert!(
            (r.tangential_restitution + 1.0).abs() < 0.01,
            "{angle}: {}",
            r.tangential_restitution
        );
        // With the seed's e = 0.9 and the tangential dashpot, the reversal is damped.
        let d = impact(0.9, angle, true);
        assert!(
            d.tangential_restitution < -0.8 && d.tangential_restitution > -0.95,
            "{}",
            d.tangential_restitution
        );
    }
}
