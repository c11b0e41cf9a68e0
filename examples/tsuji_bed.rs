//! The seed's Tsuji-type bubbling bed. Until the coupled bed model lands, this prints
//! the seed's Fig. 9: the drag force on one 4 mm particle in air for the three drag
//! models, over eps_g, at slip 0.5, 1 and 2 m/s.
//!
//! ```text
//! cargo run --release --example tsuji_bed
//! ```

use fluidbed::drag::{DragCorrelation, DragModel, DragState};

fn main() {
    println!("Seed Fig. 9: drag force on one 4 mm particle in air at 293 K (mN)");
    for slip in [0.5, 1.0, 2.0] {
        println!("\nslip |u_g - v_p| = {slip} m/s");
        print!("{:>7}", "eps_g");
        for m in DragModel::SEED {
            print!("{:>12}", m.name());
        }
        println!();
        for i in 0..=12 {
            let eps_g = 0.4 + 0.05 * i as f64;
            let s = DragState::try_new(eps_g, slip, 4e-3, 1.205, 1.8e-5)
                .expect("eps_g in (0, 1] and positive properties");
            print!("{eps_g:>7.2}");
            for m in DragModel::SEED {
                print!("{:>12.4}", 1e3 * m.force_coefficient(&s) * slip);
            }
            println!();
        }
    }
}
