//! Words for people: counts as a person reads them (`1 segment`, `2
//! segments`) and the nearest names to a mistyped one.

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

/// The names in `known` nearest to the mistyped `name`, nearest first, at
/// most three: those within an edit distance of a third of the longer name
/// (at least 2), and those that begin with `name` (`su.mass` for
/// `su.mass_kg`). Empty when nothing is near.
pub fn nearest_names<'k>(name: &str, known: impl IntoIterator<Item = &'k str>) -> Vec<&'k str> {
    let mut near: Vec<(usize, &str)> = known
        .into_iter()
        .filter_map(|k| {
            let d = edit_distance(name, k);
            let limit = (name.chars().count().max(k.chars().count()) / 3).max(2);
            if d <= limit {
                Some((d, k))
            } else if !name.is_empty() && k.starts_with(name) {
                Some((limit + 1, k))
            } else {
                None
            }
        })
        .collect();
    near.sort();
    near.dedup_by(|a, b| a.1 == b.1);
    near.into_iter().take(3).map(|(_, k)| k).collect()
}

/// "did you mean `a` or `b`?" for [`nearest_names`]' answer (None: nothing near).
pub fn did_you_mean(names: &[&str]) -> Option<String> {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.as_slice() {
        [] => None,
        [one] => Some(format!("did you mean {one}?")),
        [rest @ .., last] => Some(format!("did you mean {} or {last}?", rest.join(", "))),
    }
}

/// Levenshtein distance between `a` and `b`, in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (diagonal + usize::from(ca != *cb))
                .min(above + 1)
                .min(row[j] + 1);
            diagonal = above;
        }
    }
    row[b.len()]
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

    #[test]
    fn nearest_names_are_the_close_ones_nearest_first() {
        use super::{did_you_mean, edit_distance, nearest_names};
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        let known = ["su.mass_kg", "cc.mass_kg", "su.radius_m", "room.size_m"];
        assert_eq!(nearest_names("su.mass", known), vec!["su.mass_kg"]);
        assert_eq!(
            nearest_names("cc.mass_kq", known),
            vec!["cc.mass_kg", "su.mass_kg"]
        );
        assert!(nearest_names("zzzzzz", known).is_empty());
        assert_eq!(did_you_mean(&[]), None);
        assert_eq!(did_you_mean(&["a"]).unwrap(), "did you mean `a`?");
        assert_eq!(
            did_you_mean(&["a", "b", "c"]).unwrap(),
            "did you mean `a`, `b` or `c`?"
        );
    }
}
