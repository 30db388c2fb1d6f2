//! Level vectors as numbers: a vector of levels read as the digits of one code, base the
//! number of levels, the first entry most significant (so that lexicographic order is code
//! order). The tabular learners number their states and actions so, and the torque-driven
//! snake its actions.

/// `base^exp`, saturating.
pub fn power(base: u64, exp: usize) -> u64 {
    (0..exp).fold(1u64, |acc, _| acc.saturating_mul(base))
}

/// The code of `config`: its levels as digits base `levels`, the first most significant.
pub fn code(config: &[u8], levels: u64) -> u64 {
    config.iter().fold(0u64, |acc, &l| acc * levels + u64::from(l))
}

/// The `n` digits of `code` base `base` into `out`, most significant first.
pub fn decode(mut code: u64, base: u64, n: usize, out: &mut Vec<u8>) {
    out.clear();
    out.resize(n, 0);
    for slot in out.iter_mut().rev() {
        *slot = (code % base) as u8;
        code /= base;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_inverts_code() {
        // Base 3 over three digits: 2·9 + 0·3 + 1 = 19, and back.
        assert_eq!(code(&[2, 0, 1], 3), 19);
        let mut out = Vec::new();
        decode(19, 3, 3, &mut out);
        assert_eq!(out, [2, 0, 1]);
        for c in 0..power(3, 3) {
            decode(c, 3, 3, &mut out);
            assert_eq!(code(&out, 3), c);
        }
        assert_eq!(power(u64::MAX, 2), u64::MAX);
    }
}
