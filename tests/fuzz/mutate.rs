//! Inputs for the fuzz tests: a seeded generator and the mutations stacked on fixtures.

use super::MAX_INPUT;

/// splitmix64 (Steele, Lea and Flood, OOPSLA 2014): one step of the sequence.
pub(super) fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A splitmix64 generator: small, seeded, the same on every platform.
pub(super) struct Rng(u64);

impl Rng {
    /// Returns the generator seeded with `seed`: the same seed, the same input.
    pub(super) fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub(super) fn next(&mut self) -> u64 {
        splitmix(&mut self.0)
    }

    /// Returns a number in `0..n` (0 for `n == 0`).
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }

    fn chance(&mut self, one_in: usize) -> bool {
        self.below(one_in) == 0
    }
}

/// Numbers that break parsers: type limits, the formats' own limits, floats, signs.
#[rustfmt::skip]
const NUMBERS: &[&str] = &[
    "18446744073709551615", "18446744073709551616", "9223372036854775807", "-9223372036854775808",
    "4294967295", "4294967296", "2147483647", "2147483648", "-2147483648", "-2147483647",
    "1073741824", "268435456", "268435457", "16777216", "65535", "65536", "65537", "16384", "1e308",
    "1e309", "-1e308", "1.5", "1e-300", "-0.0", "0.30000000000000004", "123456789.123456789", "NaN",
    "inf", "-1", "-0", "0", "00", "+1", "1", "2", "3", "999999999999999999999999999999999999999",
];

/// Bytes and strings to insert: the formats' punctuation and invalid or odd UTF-8.
#[rustfmt::skip]
const GARBAGE: &[&str] = &[
    "\0", "\t", "\n", "\r", "\r\n", " ", "(", ")", "[", "]", "{", "}", ",", ":", "=", "->", "\"",
    "\\", "-", ".", "@", "c ", "p ", "0", "é", "\u{feff}", "\u{2028}", "\u{fffd}", "\u{202e}", "𝄞",
    "\u{7f}", "\u{85}", "Agent ", "solution=", "layer ", "\"agents\":", "\"path\":", "1e5",
    "\u{a0}", "\nc agent 0 ", "instance map", "\"vertices\":", "version 1\n", "\u{feff}",
];

/// Returns one input: a seed with one to four mutations stacked.
pub(super) fn mutate(rng: &mut Rng, corpus: &[String]) -> String {
    let mut b = rng.pick(corpus).as_bytes().to_vec();
    for _ in 0..1 + rng.below(4) {
        mutate_once(rng, &mut b, corpus);
        // Stacked repeats grow fast; big inputs test nothing small ones do not.
        b.truncate(MAX_INPUT);
    }
    String::from_utf8_lossy(&b).into_owned()
}

fn mutate_once(rng: &mut Rng, b: &mut Vec<u8>, corpus: &[String]) {
    match rng.below(19) {
        // Truncate at a random byte.
        0 => b.truncate(rng.below(b.len() + 1)),
        // Flip a bit, or set a byte.
        1 if !b.is_empty() => {
            let i = rng.below(b.len());
            b[i] ^= 1 << rng.below(8);
        }
        2 if !b.is_empty() => {
            let i = rng.below(b.len());
            b[i] = if rng.chance(2) {
                rng.next() as u8
            } else {
                *rng.pick(b"\0\t\n\r (),:=-[]{}\"0123456789.@cpx")
            };
        }
        // Insert punctuation, garbage UTF-8 or random bytes.
        3 | 4 => {
            let at = rng.below(b.len() + 1);
            let insert: Vec<u8> = if rng.chance(4) {
                (0..1 + rng.below(8)).map(|_| rng.next() as u8).collect()
            } else {
                rng.pick(GARBAGE).as_bytes().to_vec()
            };
            b.splice(at..at, insert);
        }
        // Numbers: replace one, or one in the first lines (the header counts).
        5..=7 => replace_number(rng, b, false),
        8 => replace_number(rng, b, true),
        // Lines: duplicate, delete, swap, repeat, take one from another seed.
        9 => edit_lines(b, rng, |l, rng| {
            let i = rng.below(l.len());
            let line = l[i].clone();
            l.insert(i, line);
        }),
        10 => edit_lines(b, rng, |l, rng| {
            let i = rng.below(l.len());
            l.remove(i);
        }),
        11 => edit_lines(b, rng, |l, rng| {
            let (i, j) = (rng.below(l.len()), rng.below(l.len()));
            l.swap(i, j);
        }),
        12 => edit_lines(b, rng, |l, rng| {
            let i = rng.below(l.len());
            let line = l[i].clone();
            let times = 1 + rng.below(300);
            l.splice(i..i, std::iter::repeat(line).take(times));
        }),
        13 => {
            let other = rng.pick(corpus).as_bytes();
            let (cut, from) = (rng.below(b.len() + 1), rng.below(other.len() + 1));
            b.truncate(cut);
            b.extend_from_slice(&other[from..]);
        }
        // Line ends: CRLF, lone CR, none.
        14 => {
            let ends: [&[u8]; 4] = [b"\r\n", b"\r", b"\n\n", b""];
            let to = *rng.pick(&ends);
            *b = replace_all(b, b"\n", to);
        }
        // Tabs and spaces: swap all, or one.
        15 => {
            if rng.chance(2) {
                for c in b.iter_mut() {
                    *c = match *c {
                        b'\t' => b' ',
                        b' ' => b'\t',
                        c => c,
                    };
                }
            } else if let Some(i) = find_any(b, rng, b"\t ") {
                b[i] = if b[i] == b'\t' { b' ' } else { b'\t' };
            }
        }
        // Fields: drop or double one (separated by tab, space, comma).
        16 | 17 => {
            let fields = field_spans(b);
            if !fields.is_empty() {
                let (s, e) = *rng.pick(&fields);
                // Take the separator after the field along, so the count changes by one.
                let e = if e < b.len() && b"\t ,".contains(&b[e]) { e + 1 } else { e };
                if rng.chance(2) {
                    b.drain(s..e);
                } else {
                    let copy = b[s..e].to_vec();
                    b.splice(s..s, copy);
                }
            }
        }
        // Whole input: empty, blank, deeply nested.
        _ => match rng.below(4) {
            0 => b.clear(),
            1 => *b = b" \n\t\r\n\n".to_vec(),
            2 => {
                let at = rng.below(b.len() + 1);
                let open = *rng.pick(b"[{(");
                b.splice(at..at, std::iter::repeat(open).take(1 + rng.below(5000)));
            }
            _ => b.extend_from_slice(b"\n\n\n"),
        },
    }
}

/// Replaces one run of digits (with its sign) by a troublesome number, or by the
/// number plus or minus one, or doubled; `header` picks from the first five lines.
fn replace_number(rng: &mut Rng, b: &mut Vec<u8>, header: bool) {
    let limit = if header { nth_line_end(b, 5) } else { b.len() };
    let mut runs = Vec::new();
    let mut i = 0;
    while i < limit {
        if b[i].is_ascii_digit() {
            let s = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            runs.push((s, i));
        } else {
            i += 1;
        }
    }
    if runs.is_empty() {
        return;
    }
    let (s, e) = *rng.pick(&runs);
    let n: i128 = std::str::from_utf8(&b[s..e]).ok().and_then(|t| t.parse().ok()).unwrap_or(0);
    let new = match rng.below(5) {
        0 => n.saturating_add(1).to_string(),
        1 => n.saturating_sub(1).to_string(),
        2 => n.saturating_mul(2).to_string(),
        _ => (*rng.pick(NUMBERS)).to_owned(),
    };
    b.splice(s..e, new.into_bytes());
}

/// Splits into lines (keeping their ends), lets `f` edit the list, joins back.
fn edit_lines(b: &mut Vec<u8>, rng: &mut Rng, f: impl FnOnce(&mut Vec<Vec<u8>>, &mut Rng)) {
    let mut lines: Vec<Vec<u8>> = b.split_inclusive(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
    if lines.is_empty() {
        return;
    }
    f(&mut lines, rng);
    *b = lines.concat();
}

fn replace_all(b: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(b.len() * 2);
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(from) {
            out.extend_from_slice(to);
            i += from.len();
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    out
}

fn find_any(b: &[u8], rng: &mut Rng, set: &[u8]) -> Option<usize> {
    let hits: Vec<usize> = (0..b.len()).filter(|&i| set.contains(&b[i])).collect();
    (!hits.is_empty()).then(|| *rng.pick(&hits))
}

/// The byte ranges of the fields: runs of bytes other than tab, space, comma, newline.
fn field_spans(b: &[u8]) -> Vec<(usize, usize)> {
    let sep = |c: u8| b"\t ,\n\r".contains(&c);
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if sep(b[i]) {
            i += 1;
        } else {
            let s = i;
            while i < b.len() && !sep(b[i]) {
                i += 1;
            }
            spans.push((s, i));
        }
    }
    spans
}

fn nth_line_end(b: &[u8], n: usize) -> usize {
    b.iter().enumerate().filter(|(_, &c)| c == b'\n').nth(n - 1).map_or(b.len(), |(i, _)| i)
}
