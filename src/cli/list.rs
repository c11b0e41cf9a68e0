//! Parsing of numeric lists: `a,b,c` or `start:end:step`.

/// Parses `a,b,c` or an inclusive range `start:end:step` (step > 0, end >= start).
pub fn parse_list(text: &str) -> Result<Vec<f64>, String> {
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("'{t}' is not a number"))
    };
    let parts: Vec<&str> = text.split(':').collect();
    match parts.as_slice() {
        [start, end, step] => {
            let (a, b, h) = (num(start)?, num(end)?, num(step)?);
            if !(h > 0.0 && h.is_finite()) {
                return Err(format!("step {h} must be > 0"));
            }
            if b < a {
                return Err(format!("end {b} is below start {a}"));
            }
            // Tolerate round-off in (b - a)/h so that the end point is included.
            let n = ((b - a) / h + 1e-9).floor() as usize;
            if n > 10_000_000 {
                return Err(format!("{} values is too many", n + 1));
            }
            Ok((0..=n).map(|i| round12(a + i as f64 * h)).collect())
        }
        [_] => text.split(',').map(num).collect(),
        _ => Err(format!(
            "'{text}' is neither a comma list nor start:end:step"
        )),
    }
}

/// Rounds to 12 significant digits, so that `0.4 + 3*0.005` prints as 0.415.
fn round12(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(11 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

#[cfg(test)]
mod tests {
    use super::parse_list;

    #[test]
    fn ranges_include_their_end() {
        let v = parse_list("0.4:1.0:0.005").unwrap();
        assert_eq!(v.len(), 121);
        assert_eq!(v[3], 0.415);
        assert_eq!(*v.last().unwrap(), 1.0);
    }

    #[test]
    fn lists_and_errors() {
        assert_eq!(parse_list("0.5,1,2").unwrap(), vec![0.5, 1.0, 2.0]);
        assert!(parse_list("1:0:0.1").unwrap_err().contains("below"));
        assert!(parse_list("0:1:0").unwrap_err().contains("step"));
        assert!(parse_list("a,b").unwrap_err().contains("not a number"));
    }
}
