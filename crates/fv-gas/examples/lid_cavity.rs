//! Lid-driven cavity against Ghia, Ghia & Shin (1982).
//!
//! ```text
//! cargo run --release -p fv-gas --example lid_cavity -- --re 100 --n 64
//! ```
//! prints CSV `line,coord,velocity`: `vertical` rows give u at height y on the vertical
//! centreline, `horizontal` rows v at x on the horizontal centreline (scaled by the
//! cavity size and lid speed); the largest deviation from Ghia's points goes to stderr.

#[path = "../tests/support/cavity.rs"]
mod cavity;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let get = |name: &str, default: f64| -> f64 {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .map_or(default, |v| {
                v.parse().unwrap_or_else(|_| {
                    eprintln!("error: {name} {v}: not a number");
                    std::process::exit(2)
                })
            })
    };
    let re = get("--re", 100.0);
    let n = get("--n", 64.0) as usize;
    if n < 4 || !n.is_multiple_of(2) {
        eprintln!(
            "error: --n {n}: an even number of cells >= 4 is needed (the centrelines lie on faces)"
        );
        std::process::exit(2);
    }
    let r = cavity::run(re, n).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1)
    });
    println!("line,coord,velocity");
    for (y, u) in &r.vertical {
        println!("vertical,{y},{u}");
    }
    for (x, v) in &r.horizontal {
        println!("horizontal,{x},{v}");
    }
    eprintln!(
        "Re {re}, {n}x{n}: steady at t = {:.1}; max |u - Ghia| = {:.4}, max |v - Ghia| = {:.4}",
        r.time, r.max_error.0, r.max_error.1
    );
}
