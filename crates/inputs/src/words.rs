//! Counts in words, as a person reads them: `1 segment`, `2 segments`.

/// `n` and `noun`, the noun in the plural unless `n` is 1 (`noun` + `s`;
/// nouns that take `es` or change are given whole with [`counted_as`]).
pub fn counted(n: impl Into<u64>, noun: &str) -> String {
    let n = n.into();
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// `n` with `one` if it is 1, else with `many`.
pub fn counted_as(n: impl Into<u64>, one: &str, many: &str) -> String {
    let n = n.into();
    format!("{n} {}", if n == 1 { one } else { many })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_is_singular_and_every_other_count_plural() {
        assert_eq!(counted(1u32, "segment"), "1 segment");
        assert_eq!(counted(0u32, "segment"), "0 segments");
        assert_eq!(counted(4u64, "move"), "4 moves");
        assert_eq!(counted_as(2u32, "match", "matches"), "2 matches");
        assert_eq!(counted_as(1u32, "match", "matches"), "1 match");
    }
}
