//! Oblique sphere-wall impacts over the incidence angle, against rigid-body theory
//! (Thornton, Cummins & Cleary 2011, Powder Technol. 210: 189-197, test 6; Di Renzo &
//! Di Maio 2004): prints `angle_deg,psi1,psi2,omega_r_over_theory,vt_over_theory`.
//!
//! ```text
//! cargo run --release -p dem-contact --example oblique_scan [-- --e 1.0 --no-tangential-damping]
//! ```
//! psi1 = v_t / (mu (1 + e) v_n): incidence; psi2: the same for the rebound contact-point
//! slip. Rigid-body sliding (psi1 >= 3.5): omega' R = 2.5 mu (1 + e) v_n and
//! v_t' = v_t - mu (1 + e) v_n.

// The validation harness lives with the tests; this example uses part of it.
#[allow(dead_code)]
#[path = "../tests/support/collision.rs"]
mod collision;

use collision::Impact;
use dem_contact::{ContactLaw, LinearSpringDashpot};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let e: f64 = args
        .iter()
        .position(|a| a == "--e")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.9);
    let mut law = LinearSpringDashpot::new(1.28e5, e, 0.3);
    law.tangential_damping = !args.iter().any(|a| a == "--no-tangential-damping");
    println!("angle_deg,psi1,psi2,omega_r_over_theory,vt_over_theory");
    for angle in [
        1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 40.0, 45.0, 50.0, 60.0, 70.0, 80.0, 85.0,
    ] {
        let mut imp = Impact::new(ContactLaw::Linear(law), 1.0);
        imp.wall = true;
        imp.angle_deg = angle;
        let r = imp.run().expect("impact");
        let th = f64::to_radians(angle);
        let (vn, vt) = (th.cos(), th.sin());
        let j = 0.3 * (1.0 + r.restitution) * vn;
        let psi1 = vt / j;
        let psi2 = (r.tangential_restitution * vt) / j;
        let spin_theory = -2.5 * j;
        let vt_theory = vt - j;
        println!(
            "{angle},{psi1:.4},{psi2:.4},{:.4},{:.4}",
            r.spin_speed / spin_theory,
            r.tangential_velocity / vt_theory
        );
    }
}
