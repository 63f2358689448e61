//! The speed guard's prints: a result printed with `{:?}`
//! (shortest round-trip floats), split into its text (names, enums, `NaN`,
//! counts) and its numbers, and compared with a fixture: the text exactly, the numbers to [`TOL`] (absolute
//! and relative). Used by `tests/planning/speed_guard.rs` and
//! `tests/plant/speed_guard_plant.rs`.

use acroboter::planning::{Path, Plan};
use std::collections::BTreeMap;

/// The tolerance of the numbers, absolute and relative.
pub const TOL: f64 = 1e-12;

/// Text and numbers of a `{:?}` print.
#[derive(Debug, Default, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct Print {
    pub text: String,
    pub numbers: Vec<f64>,
    /// Sums over a series with the sums of their magnitudes (the sum's scale).
    pub sums: Vec<(f64, f64)>,
}

/// `debug` split into its text and its numbers.
pub fn split(debug: &str) -> Print {
    let b = debug.as_bytes();
    let mut out = Print::default();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let prev_ident = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        let starts =
            c.is_ascii_digit() || (c == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && !prev_ident {
            let mut j = i + 1;
            while j < b.len() {
                let d = b[j];
                let ok = d.is_ascii_digit()
                    || d == b'.'
                    || d == b'e'
                    || ((d == b'-' || d == b'+') && b[j - 1] == b'e');
                if !ok {
                    break;
                }
                j += 1;
            }
            out.numbers
                .push(debug[i..j].parse().expect("a number in the print"));
            out.text.push('#');
            i = j;
        } else {
            out.text.push(c as char);
            i += 1;
        }
    }
    out
}

/// A series' print: every `every`-th item and the last in full, then per
/// field the sum over all of them (with the sum of magnitudes, its scale).
pub fn series_print<T: std::fmt::Debug>(out: &mut Print, items: &[T], every: usize) {
    let n = items.len();
    let mut sums: Vec<(f64, f64)> = Vec::new();
    for (i, s) in items.iter().enumerate() {
        let one = split(&format!("{s:?}"));
        if i % every == 0 || i + 1 == n {
            out.text.push_str(&one.text);
            out.numbers.extend(&one.numbers);
        }
        sums.resize(one.numbers.len(), (0.0, 0.0));
        for (k, v) in one.numbers.iter().enumerate() {
            sums[k].0 += v;
            sums[k].1 += v.abs() + 1.0;
        }
    }
    out.text.push_str(&format!("|{n} items|"));
    out.sums.extend(sums);
}

/// A plan's print: all but the samples and the path (its internal tables),
/// then the samples as a series.
pub fn plan_print(p: &Plan) -> Print {
    let mut head = p.clone();
    head.samples = Vec::new();
    head.path = Path::new();
    let mut out = split(&format!("{head:?}"));
    out.text
        .push_str(&format!("|path {} segments|", p.path.segments.len()));
    out.numbers.push(p.path.duration_s());
    series_print(&mut out, &p.samples, 397);
    out
}

/// Whether `a` and `b` agree to [`TOL`] (of the larger, or of `scale`).
pub fn close(a: f64, b: f64, scale: f64) -> bool {
    a == b || (a - b).abs() <= TOL * (1.0 + a.abs().max(b.abs()).max(scale))
}

/// Compare `now` with the fixture at `fixture` (a path from the package
/// root): the cases' names, each case's text exactly and its numbers to
/// [`TOL`]; `SPEED_GUARD_WRITE=1` writes the fixture from `now` instead.
pub fn check_against_fixture(fixture: &str, now: BTreeMap<String, Print>) {
    if std::env::var_os("SPEED_GUARD_WRITE").is_some() {
        std::fs::create_dir_all("tests/fixtures").expect("tests/fixtures made");
        std::fs::write(
            fixture,
            serde_json::to_string(&now).expect("the cases as JSON"),
        )
        .expect("the fixture written");
        return;
    }
    let text =
        std::fs::read_to_string(fixture).expect("the fixture (SPEED_GUARD_WRITE=1 writes it)");
    let then: BTreeMap<String, Print> = serde_json::from_str(&text).expect("the fixture parses");
    assert_eq!(
        now.keys().collect::<Vec<_>>(),
        then.keys().collect::<Vec<_>>(),
        "the cases"
    );
    let mut bad = Vec::new();
    for (name, a) in &now {
        let b = &then[name];
        if a.text != b.text {
            let at = a
                .text
                .bytes()
                .zip(b.text.bytes())
                .position(|(x, y)| x != y)
                .unwrap_or(a.text.len().min(b.text.len()));
            let lo = at.saturating_sub(120);
            bad.push(format!(
                "{name}: text differs at {at}:\n now  …{}\n then …{}",
                &a.text[lo..(at + 80).min(a.text.len())],
                &b.text[lo..(at + 80).min(b.text.len())]
            ));
            continue;
        }
        assert_eq!(a.numbers.len(), b.numbers.len(), "{name}: number count");
        assert_eq!(a.sums.len(), b.sums.len(), "{name}: sum count");
        let differ: Vec<(usize, f64, f64)> = a
            .numbers
            .iter()
            .zip(&b.numbers)
            .map(|(x, y)| (*x, *y, 0.0))
            .chain(a.sums.iter().zip(&b.sums).map(|(x, y)| (x.0, y.0, x.1)))
            .enumerate()
            .filter(|(_, (x, y, scale))| !close(*x, *y, *scale))
            .map(|(i, (x, y, _))| (i, x, y))
            .collect();
        if !differ.is_empty() {
            bad.push(format!(
                "{name}: {} numbers differ, first {:?}",
                differ.len(),
                &differ[..differ.len().min(5)]
            ));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
