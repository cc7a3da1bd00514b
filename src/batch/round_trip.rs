//! Numbers in rows that survive JSON exactly, so that `merge` and
//! `--resume` give back bit for bit what a sweep computed.

/// Steps per unit of the decimal numbers in rows (1 nm, 1 ns). Rounding
/// to them keeps every number short enough that JSON parsing (one exact
/// division by a power of ten) gives back exactly the double that was
/// written, which is what makes `merge` exact.
const PER_UNIT: f64 = 1e9;

/// `x` rounded to 1 / [`PER_UNIT`]: the double nearest `k / 10^9`.
pub fn quantize(x: f64) -> f64 {
    (x * PER_UNIT).round() / PER_UNIT
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantized_numbers_survive_json() {
        for x in [0.000_197_360_121_012, 1.002_911_712_345, 8.5, 0.1 + 0.2] {
            let q = quantize(x);
            let back: f64 = serde_json::from_str(&serde_json::to_string(&q).unwrap()).unwrap();
            assert_eq!(back.to_bits(), q.to_bits(), "{x}");
        }
    }
}
