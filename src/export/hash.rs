//! # The GBD hash of a CNF formula
//!
//! The identifier the Global Benchmark Database (GBD) gives a CNF file, so that one
//! formula has one name whatever its comments, header or layout. The definition (GBD's
//! `gbdhash`, hash version 2 and later; Iser and Sinz, "A Problem Meta-Data Library for
//! Research in SAT", PoS 2019):
//!
//! > the MD5 digest, in lowercase hex, of the clause section of the file with every
//! > comment line and the p-line removed and all whitespace normalised: each literal and
//! > each clause-ending `0`, in file order, as written, separated by exactly one space,
//! > with nothing before the first or after the last. A last clause without its `0`
//! > gets one.
//!
//! So `p cnf 2 2` / `1 -2 0` / `2 0` hashes as the 10 bytes `1 -2 0 2 0`. Comments, the
//! p-line, blank lines, line breaks inside or between clauses and runs of spaces or
//! tabs change nothing; reordering clauses or literals changes the hash.
//!
//! [`of_cnf`] hashes a formula in memory the way [`Cnf::write_dimacs`] would print it;
//! [`of_dimacs`] hashes DIMACS text (any layout); the two agree on every file the
//! writer produces (tested, and cross-checked against GBD's own `gbd_tools` package).

use crate::cnf::Cnf;
use md5::{Digest, Md5};
use std::io::{self, BufRead};

/// Returns the GBD hash of `cnf`: the hash of the DIMACS text [`Cnf::write_dimacs`]
/// writes for it, whatever the comments.
#[must_use]
pub fn of_cnf(cnf: &Cnf) -> String {
    let mut md5 = Md5::new();
    let mut num = itoa::Buffer::new();
    let mut buf = Vec::with_capacity(1 << 16);
    let mut first = true;
    for clause in cnf.clauses() {
        for &lit in clause.iter().chain(&[0]) {
            if !first {
                buf.push(b' ');
            }
            first = false;
            buf.extend_from_slice(num.format(lit).as_bytes());
        }
        if buf.len() >= 1 << 16 {
            md5.update(&buf);
            buf.clear();
        }
    }
    md5.update(&buf);
    hex(&md5.finalize())
}

/// Returns the GBD hash of the DIMACS text read from `input`.
///
/// Lines whose first non-blank character is `c` or `p` are skipped; every other
/// whitespace-separated token counts, as written.
///
/// # Errors
/// Any error reading `input` (including text that is not UTF-8).
pub fn of_dimacs(mut input: impl BufRead) -> io::Result<String> {
    let mut md5 = Md5::new();
    let mut line = String::new();
    let mut first = true;
    let mut last_was_zero = true;
    loop {
        line.clear();
        if input.read_line(&mut line)? == 0 {
            break;
        }
        let body = line.trim_start();
        if body.starts_with('c') || body.starts_with('p') {
            continue;
        }
        for token in body.split_ascii_whitespace() {
            if !first {
                md5.update(b" ");
            }
            first = false;
            md5.update(token.as_bytes());
            last_was_zero = token == "0";
        }
    }
    if !last_was_zero {
        md5.update(b" 0");
    }
    Ok(hex(&md5.finalize()))
}

fn hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut out = String::with_capacity(2 * bytes.len());
    for &b in bytes {
        out.push(char::from(DIGITS[usize::from(b >> 4)]));
        out.push(char::from(DIGITS[usize::from(b & 15)]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn md5_hex(text: &str) -> String {
        hex(&Md5::digest(text.as_bytes()))
    }

    #[test]
    fn hashes_the_normalised_clause_text() {
        let mut cnf = Cnf::new();
        let (a, b) = (cnf.fresh(), cnf.fresh());
        cnf.add(&[a, -b]);
        cnf.add(&[b]);
        let want = md5_hex("1 -2 0 2 0");
        assert_eq!(of_cnf(&cnf), want);
        let mut text = Vec::new();
        cnf.write_dimacs(&["any comment".into(), "c".into()], &mut text).unwrap();
        assert_eq!(of_dimacs(&text[..]).unwrap(), want);
        // Layout, comments and the p-line do not matter; a missing last 0 is added.
        for text in [
            "c other\np cnf 2 2\n1   -2\t0\n\n2 0\n",
            "p cnf 2 2\n1\n-2 0 2\n0",
            "  c indented comment\r\np cnf 2 2\r\n1 -2 0\r\n2 0\r\n",
            "p cnf 2 2\n1 -2 0\n2\n",
        ] {
            assert_eq!(of_dimacs(text.as_bytes()).unwrap(), want, "{text:?}");
        }
        assert_ne!(of_dimacs("p cnf 2 2\n2 0\n1 -2 0\n".as_bytes()).unwrap(), want);
    }

    #[test]
    fn agrees_with_gbd() {
        // Computed by GBD's own `gbdc.gbdhash` (gbdc 0.4.3 from PyPI) on these files.
        let a = "c hello\np cnf 2 2\n1 -2 0\n2 0\n";
        let b = "p cnf 3 2\n1   -2\t3 0\n\n-3\n0\n";
        assert_eq!(of_dimacs(a.as_bytes()).unwrap(), "177c0b03f0c47b5f973797b2f46c901d");
        assert_eq!(of_dimacs(b.as_bytes()).unwrap(), "e311e704cbf5ed6612cdc25cd6bacafc");
    }

    #[test]
    fn known_digests() {
        // MD5 test vectors of RFC 1321, through the same hex formatting.
        assert_eq!(md5_hex(""), "d41d8cd98f00b204e9800998ecf8427e");
        assert_eq!(md5_hex("abc"), "900150983cd24fb0d6963f7d28e17f72");
        assert_eq!(of_cnf(&Cnf::new()), "d41d8cd98f00b204e9800998ecf8427e");
    }
}
