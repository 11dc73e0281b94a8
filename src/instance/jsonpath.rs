//! JSON paths for messages (`agents[2].path[3]`) and where a path's value starts in
//! the text, for the JSON readers' semantic errors: serde gives line and column only for
//! syntax and type errors.
//!
//! [`locate`] walks the text byte by byte without recursion, so any depth is fine; it
//! expects valid JSON (the readers call it after serde accepted the text) and returns
//! `None` rather than guess on anything else.

use std::fmt::Write as _;

/// One step of a JSON path: a key of an object or an index into an array.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// Returns the path as messages print it: `agents[2].path[3]`.
pub(crate) fn json_path(steps: &[Step<'_>]) -> String {
    let mut s = String::new();
    for step in steps {
        match step {
            Step::Key(k) if s.is_empty() => s.push_str(k),
            Step::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Step::Index(i) => {
                let _ = write!(s, "[{i}]");
            }
        }
    }
    s
}

/// Returns the 1-based line and column where the value at `steps` starts in `text`
/// (valid JSON), `None` if it is not there.
pub(crate) fn locate(text: &str, steps: &[Step<'_>]) -> Option<(usize, usize)> {
    let b = text.as_bytes();
    let mut i = skip_ws(b, 0);
    for step in steps {
        match *step {
            Step::Key(key) => {
                if b.get(i) != Some(&b'{') {
                    return None;
                }
                i = skip_ws(b, i + 1);
                loop {
                    let end = skip_string(b, i)?;
                    let name = text.get(i + 1..end - 1)?;
                    i = skip_ws(b, end);
                    if b.get(i) != Some(&b':') {
                        return None;
                    }
                    i = skip_ws(b, i + 1);
                    if name == key {
                        break;
                    }
                    i = skip_ws(b, skip_value(b, i)?);
                    if b.get(i) != Some(&b',') {
                        return None;
                    }
                    i = skip_ws(b, i + 1);
                }
            }
            Step::Index(n) => {
                if b.get(i) != Some(&b'[') {
                    return None;
                }
                i = skip_ws(b, i + 1);
                for _ in 0..n {
                    i = skip_ws(b, skip_value(b, i)?);
                    if b.get(i) != Some(&b',') {
                        return None;
                    }
                    i = skip_ws(b, i + 1);
                }
                if b.get(i) == Some(&b']') {
                    return None;
                }
            }
        }
    }
    let before = text.get(..i)?;
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, column))
}

fn skip_ws(b: &[u8], mut i: usize) -> usize {
    while b.get(i).is_some_and(|c| c.is_ascii_whitespace()) {
        i += 1;
    }
    i
}

/// Returns the index just after the string starting at `i`.
fn skip_string(b: &[u8], i: usize) -> Option<usize> {
    if b.get(i) != Some(&b'"') {
        return None;
    }
    let mut j = i + 1;
    loop {
        match b.get(j)? {
            b'\\' => j += 2,
            b'"' => return Some(j + 1),
            _ => j += 1,
        }
    }
}

/// Returns the index just after the value starting at `i`.
fn skip_value(b: &[u8], i: usize) -> Option<usize> {
    match b.get(i)? {
        b'"' => skip_string(b, i),
        b'{' | b'[' => {
            let mut depth = 0usize;
            let mut j = i;
            loop {
                match b.get(j)? {
                    b'"' => {
                        j = skip_string(b, j)?;
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth -= 1;
                        if depth == 0 {
                            return Some(j + 1);
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
        }
        _ => {
            let mut j = i;
            while b.get(j).is_some_and(|c| !matches!(c, b',' | b']' | b'}') && !c.is_ascii_whitespace()) {
                j += 1;
            }
            Some(j)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_walks_nested_values() {
        let text = "{\"a\": {\"x\": \"}\\\"]\", \"b\": [1, [2, 3], {\"c\": 4}]}}";
        let at = |steps: &[Step<'_>]| locate(text, steps);
        assert_eq!(at(&[Step::Key("a"), Step::Key("b"), Step::Index(2), Step::Key("c")]), Some((1, 44)));
        assert_eq!(at(&[Step::Key("a"), Step::Key("b"), Step::Index(1), Step::Index(1)]), Some((1, 34)));
        assert_eq!(at(&[Step::Key("a"), Step::Key("b"), Step::Index(3)]), None);
        assert_eq!(at(&[Step::Key("nope")]), None);
    }
}
