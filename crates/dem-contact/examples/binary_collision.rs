//! One binary impact, measured.
//!
//! ```text
//! cargo run --release -p dem-contact --example binary_collision -- \
//!     --kn 1.28e5 --e 0.9 --mu 0.3 --v 1.0 --angle-deg 0 [--wall] [--law linear|hertz-mindlin]
//!     [--youngs 1e8] [--poisson 0.3] [--steps 500] [--integrator verlet|euler]
//! ```
//! prints one JSON object with `restitution`, `contact_time`, `max_overlap`,
//! `tangential_restitution` (and the analytic values for the linear law).

// The validation harness lives with the tests; this example uses part of it.
#[allow(dead_code)]
#[path = "../tests/support/collision.rs"]
mod collision;

use collision::{Impact, linear_analytic};
use dem_contact::{ContactLaw, HertzMindlin, Integrator, LinearSpringDashpot};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |name: &str, default: &str| -> String {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1).cloned())
            .unwrap_or_else(|| default.to_string())
    };
    let num = |name: &str, default: &str| -> f64 {
        let v = get(name, default);
        v.parse().unwrap_or_else(|_| {
            eprintln!("error: {name} {v}: not a number");
            std::process::exit(2)
        })
    };
    let (k_n, e, mu, v) = (
        num("--kn", "1.28e5"),
        num("--e", "0.9"),
        num("--mu", "0.3"),
        num("--v", "1.0"),
    );
    let law = match get("--law", "linear").as_str() {
        "linear" => ContactLaw::Linear(LinearSpringDashpot::new(k_n, e, mu)),
        "hertz-mindlin" => ContactLaw::HertzMindlin(HertzMindlin {
            youngs_modulus: num("--youngs", "1e8"),
            poisson_ratio: num("--poisson", "0.3"),
            restitution: e,
            friction: mu,
        }),
        other => {
            eprintln!("error: --law {other}: expected linear or hertz-mindlin");
            std::process::exit(2)
        }
    };
    let mut imp = Impact::new(law, v);
    imp.angle_deg = num("--angle-deg", "0");
    imp.wall = args.iter().any(|a| a == "--wall");
    imp.steps_per_collision = num("--steps", "500");
    imp.integrator = match get("--integrator", "verlet").as_str() {
        "euler" => Integrator::Euler,
        _ => Integrator::VelocityVerlet,
    };
    match imp.run() {
        Ok(r) => {
            let m = 2700.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.002f64.powi(3);
            let m_eff = if imp.wall { m } else { 0.5 * m };
            let (t_a, x_a) = linear_analytic(k_n, e, m_eff, v * imp.angle_deg.to_radians().cos());
            let analytic = if matches!(law, ContactLaw::Linear(_)) {
                format!(r#", "analytic_contact_time": {t_a:e}, "analytic_max_overlap": {x_a:e}"#)
            } else {
                String::new()
            };
            println!(
                r#"{{"restitution": {}, "contact_time": {:e}, "max_overlap": {:e}, "tangential_restitution": {}, "dt": {:e}{analytic}}}"#,
                r.restitution, r.contact_time, r.max_overlap, r.tangential_restitution, r.dt
            );
        }
        Err(err) => {
            eprintln!("error: {err}");
            std::process::exit(1)
        }
    }
}
